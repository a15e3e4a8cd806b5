//! Exact pruning of the two search passes over *cells*: boxes of candidates, one range of
//! sample indices per finger.
//!
//! For a cell, [`CellBounds::bound`] gives an interval that provably holds every raw index
//! of every candidate in it, as the kernels compute them. Pass 1 then skips a cell whose
//! intervals lie strictly inside the running bounds (none of its candidates can move them);
//! pass 2 skips a cell whose best possible composite is below the running top-k threshold.
//! Other cells are split in two, down to small leaves that the kernels evaluate candidate by
//! candidate. The passes therefore return exactly what the exhaustive passes return, bit
//! for bit: the same bounds, excluded count and top-k (`tests/kernel.rs` compares them on
//! random problems of every dimension, contact model and finger count).
//!
//! The intervals are perturbation bounds, valid for any dimension and contact model:
//! - Singular values (Weyl): `|sigma_k(A + E) - sigma_k(A)| <= ||E||_2 <= ||E||_F`. `G`
//!   stacks per-finger blocks `G_f` and `B` concatenates per-finger blocks `B_f`, so over a
//!   cell `||E||_F^2 <= sum_f max_j ||X_f(j) - X_f(m_f)||_F^2`, `m_f` the finger's middle
//!   sample. Where the per-finger blocks are row blocks of the Gram matrix's factor, also
//!   the relative bound of [`crate::kernel::relative_bounds`] (Ostrowski), and the tighter of the two
//!   holds. The singular values at the middle candidate are bracketed by
//!   [`crate::certify::spectrum`].
//! - Vertex angles: a vector that stays within `r < |u|` of `u` turns by at most
//!   `asin(r / |u|)`, and the angle between two vectors is a metric on the sphere.
//! - Uncertainty: the sum of the per-finger minima (maxima), added in the kernels' order
//!   (rounding is monotone).
//! - Coincidence: two fingers' contacts in a cell are at least
//!   `|c_a - c_b| - r_a - r_b` apart.
//!
//! Every interval is widened by a margin (about 1e-12 of the largest singular value, 1e-10
//! in the stability index) far above the kernels' rounding, which agree with the SVD
//! reference to ~1e-14.

use crate::certify::spectrum::{grasp_intervals, ratio_interval, Kind, SingularBrackets, MARGIN};
use crate::kernel::blocks::Blocks;
use crate::kernel::candidates::{Kernel, Scored};
use crate::kernel::relative_bounds;
use crate::kernel::sampled::{each_digits, Sampled, COINCIDENCE_TOLERANCE};
use crate::model::composite::{Bounds, Scorer};
use crate::model::geometry::distance;
use crate::model::indices::{
    stability_constants, vertex_angle, Direction, Raw, DIRECTIONS, N_INDICES,
};
use crate::model::problem::MAX_FINGERS;
use crate::search::progress::Progress;
use crate::search::topk::TopK;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};

/// Cells of at most this many candidates are evaluated candidate by candidate.
const LEAF: u64 = 32;

/// Absolute margin on the stability index (degrees of rounding are far below it).
const ANGLE_MARGIN: f64 = 1e-10;

/// A box of candidates: sample indices `lo[f]..hi[f]` of each finger `f`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Cell {
    lo: [usize; MAX_FINGERS],
    hi: [usize; MAX_FINGERS],
}

impl Cell {
    /// Number of candidates in the cell.
    pub(crate) fn volume(&self, nf: usize) -> u64 {
        (0..nf).map(|f| (self.hi[f] - self.lo[f]) as u64).product()
    }

    /// The two halves of the cell along finger `f` (which must hold two samples or more).
    fn halves(&self, f: usize) -> (Cell, Cell) {
        let mid = self.lo[f] + (self.hi[f] - self.lo[f]) / 2;
        let (mut a, mut b) = (*self, *self);
        a.hi[f] = mid;
        b.lo[f] = mid;
        (a, b)
    }
}

/// How far the flat index moves per sample of each finger (finger 1 slowest).
fn strides(counts: &[usize]) -> [u64; MAX_FINGERS] {
    let mut strides = [1u64; MAX_FINGERS];
    for f in (0..counts.len().saturating_sub(1)).rev() {
        strides[f] = strides[f + 1] * counts[f + 1] as u64;
    }
    strides
}

/// The flat range `start..end` (finger 1 slowest) as disjoint cells, at most `2 nf - 1`.
pub(crate) fn range_cells(counts: &[usize], start: u64, end: u64) -> Vec<Cell> {
    let nf = counts.len();
    let strides = strides(counts);
    let mut out = Vec::new();
    let mut cell = Cell {
        lo: [0; MAX_FINGERS],
        hi: [1; MAX_FINGERS],
    };
    cell.hi[..nf].copy_from_slice(&counts[..nf]);
    split_range(&mut out, cell, 0, &strides, 0, start, end);
    out
}

/// Appends the cells of `[start, end)` inside `cell`, whose fingers before `f` are fixed
/// and which covers the flat indices from `base` on.
#[allow(clippy::too_many_arguments)]
fn split_range(
    out: &mut Vec<Cell>,
    cell: Cell,
    f: usize,
    strides: &[u64; MAX_FINGERS],
    base: u64,
    start: u64,
    end: u64,
) {
    let n = (cell.hi[f] - cell.lo[f]) as u64;
    let size = n * strides[f];
    let (s, e) = (start.max(base), end.min(base + size));
    if s >= e {
        return;
    }
    if s == base && e == base + size {
        out.push(cell);
        return;
    }
    let st = strides[f];
    let first_full = (s - base).div_ceil(st);
    let last_full = (e - base) / st; // exclusive
    if first_full < last_full {
        let mut c = cell;
        c.lo[f] = first_full as usize;
        c.hi[f] = last_full as usize;
        if first_full > (s - base) / st {
            // A partial block before the full ones.
            let d = (s - base) / st;
            let mut p = cell;
            p.lo[f] = d as usize;
            p.hi[f] = d as usize + 1;
            split_range(out, p, f + 1, strides, base + d * st, start, end);
        }
        out.push(c);
        if last_full * st < e - base {
            let mut p = cell;
            p.lo[f] = last_full as usize;
            p.hi[f] = last_full as usize + 1;
            split_range(out, p, f + 1, strides, base + last_full * st, start, end);
        }
    } else {
        // No full block: the range touches one or two partial blocks.
        for d in (s - base) / st..=(e - 1 - base) / st {
            let mut p = cell;
            p.lo[f] = d as usize;
            p.hi[f] = d as usize + 1;
            split_range(out, p, f + 1, strides, base + d * st, start, end);
        }
    }
}

/// What [`CellBounds::bound`] knows of a cell.
#[derive(Debug, Clone, Copy)]
pub(crate) struct CellInfo {
    /// Lower ends of the raw-index intervals.
    lo: Raw,
    /// Upper ends.
    hi: Raw,
    /// Whether two contacts of some candidate may coincide (then the cell is never skipped,
    /// so that the excluded count stays exact).
    coincide: bool,
    /// The finger to split next, `None` for a single candidate.
    split: Option<usize>,
    /// Whether the Jacobians' intervals were computed (brackets at the middle candidate).
    bracketed: bool,
}

/// Which intervals [`CellBounds::bound_with`] may leave out.
#[derive(Clone, Copy)]
enum Lazy<'s> {
    /// None.
    No,
    /// All but the split where the cell is split anyway ([`CellBounds::bound_or_split`]).
    Split,
    /// All but the cheap ones where those prune the cell, or where the brackets are not
    /// wanted (`false`) ([`CellBounds::bound_below`]).
    Below(&'s Scorer, f64, bool),
}

/// Per-sample blocks of `G` and `B` and the constants the cell bounds need.
pub(crate) struct CellBounds<'a> {
    s: &'a Sampled,
    nf: usize,
    blocks: &'a Blocks,
    strides: [u64; MAX_FINGERS],
    /// Whether the relative bounds apply to `B` ([`relative`]); if not, Weyl's alone.
    b_relative: bool,
    /// A stiffness isotropy no cell interval with a larger upper end can help with (the
    /// pass's bounds' maximum), infinity when unknown; see [`CellBounds::bound`].
    stiffness_cap: f64,
    /// Whether cells are split along the last finger only once it has more than [`ROW`]
    /// samples or no other finger can be split (see [`CellBounds::keep_rows`]).
    long_rows: bool,
}

/// The last finger's samples a cell keeps together under [`CellBounds::keep_rows`].
const ROW: usize = 16;

fn sq_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

impl<'a> CellBounds<'a> {
    pub(crate) fn new(s: &'a Sampled) -> Self {
        let nf = s.fingers();
        let strides = strides(&s.counts);
        let blocks = s.blocks();
        CellBounds {
            s,
            nf,
            b_relative: relative_bounds::applies(blocks, Kind::Stiffness, nf),
            long_rows: false,
            blocks,
            strides,
            stiffness_cap: f64::INFINITY,
        }
    }

    /// Sets the stiffness cap: a pass whose bounds put the stiffness isotropy at most at
    /// `max` (exactly, or from below: an interval reaching above it settles nothing there).
    pub(crate) fn cap_stiffness(&mut self, max: f64) {
        if max.is_finite() {
            self.stiffness_cap = max;
        }
    }

    /// Keeps rows of candidates (the last finger's samples) long in the cells' splits when
    /// the kernels evaluate them row by row ([`crate::kernel::rows`]): each row shares one
    /// factorization. (Pass 1 only: pass 2 prunes better with the usual splits.)
    pub(crate) fn keep_rows(&mut self) {
        self.long_rows = crate::kernel::rows::applies(self.blocks, Kind::Stiffness, self.nf);
    }

    /// Certified intervals of every raw index over the cell.
    pub(crate) fn bound(&self, cell: &Cell) -> CellInfo {
        self.bound_with(cell, Lazy::No)
    }

    /// [`CellBounds::bound`] for pass 2 at the running `threshold`: where the cheap
    /// intervals (stability, uncertainty) already put every composite of the cell below
    /// it (and no contacts can coincide), or where `brackets` is false, only those; the
    /// others are NaN (unknown, which [`best_possible`] leaves out). The threshold only
    /// rises: such a cell stays pruned.
    pub(crate) fn bound_below(
        &self,
        cell: &Cell,
        scorer: &Scorer,
        threshold: f64,
        brackets: bool,
    ) -> CellInfo {
        self.bound_with(cell, Lazy::Below(scorer, threshold, brackets))
    }

    /// [`CellBounds::bound`] for a cell that pass 1 splits unless every interval settles
    /// its index: where the stiffness isotropy's interval is certainly unknown (Weyl's
    /// useless, see [`CellBounds::cap_stiffness`], and no relative bound), that index is
    /// open and the other intervals (brackets and relative bounds at the middle
    /// candidate, angles) are not computed: left unknown.
    pub(crate) fn bound_or_split(&self, cell: &Cell) -> CellInfo {
        self.bound_with(cell, Lazy::Split)
    }

    fn bound_with(&self, cell: &Cell, lazy: Lazy) -> CellInfo {
        let nf = self.nf;
        let mut mid = [0usize; MAX_FINGERS];
        let mut rp = [0.0f64; MAX_FINGERS];
        let (mut rg2, mut rb2) = (0.0, 0.0);
        let (mut ulo, mut uhi) = (0.0, 0.0);
        let mut b_mid2 = 0.0; // ||B(mid)||_F^2
        let mut split: Option<(usize, f64, usize)> = None;
        // The Jacobians' perturbation radii only for their brackets (without them the
        // split goes by the positions' radii alone).
        let radii = !matches!(lazy, Lazy::Below(_, _, false));
        for f in 0..nf {
            let (a, z) = (cell.lo[f], cell.hi[f]);
            let c = a + (z - a) / 2;
            mid[f] = c;
            let pts = &self.s.points[f];
            let unc = &self.s.uncertainty[f];
            let (mut p2, mut g2, mut b2) = (0.0f64, 0.0f64, 0.0f64);
            let (mut umin, mut umax) = (f64::INFINITY, f64::NEG_INFINITY);
            for j in a..z {
                p2 = p2.max(distance(&pts[j], &pts[c]));
                umin = umin.min(unc[j]);
                umax = umax.max(unc[j]);
            }
            if radii {
                let (gc, bc) = (self.blocks.g(f, c), self.blocks.b(f, c));
                b_mid2 += bc.iter().map(|v| v * v).sum::<f64>();
                for j in a..z {
                    g2 = g2.max(sq_diff(self.blocks.g(f, j), gc));
                    b2 = b2.max(sq_diff(self.blocks.b(f, j), bc));
                }
            }
            rp[f] = p2 * (1.0 + 1e-12);
            rg2 += g2;
            rb2 += b2;
            ulo += umin;
            uhi += umax;
            let keep_row = self.long_rows
                && f == nf - 1
                && z - a <= ROW
                && (0..nf - 1).any(|g| cell.hi[g] - cell.lo[g] > 1);
            if z - a > 1 && !keep_row {
                let key = p2 + g2.sqrt() + b2.sqrt();
                let better = match split {
                    None => true,
                    Some((_, k, n)) => key > k || (key == k && z - a > n),
                };
                if better {
                    split = Some((f, key, z - a));
                }
            }
        }
        let mut positions = [[0.0; 3]; MAX_FINGERS];
        for f in 0..nf {
            positions[f] = self.s.points[f][mid[f]];
        }
        let positions = &positions[..nf];
        let coincide = self.s.close_pairs.iter().any(|&(a, b)| {
            distance(&positions[a], &positions[b]) - rp[a] - rp[b] <= 2.0 * COINCIDENCE_TOLERANCE
        });

        // Weyl's interval of the stiffness isotropy reaches at least r / (sigma_max + r) <=
        // r / (||B||_F + r): above the cap, it cannot settle anything, and its brackets
        // (several factorizations) are not worth computing.
        let rb = rb2.sqrt();
        let b_unknown = !self.b_relative && rb >= self.stiffness_cap * (b_mid2.sqrt() + rb);
        let split = split.map(|s| s.0);
        if matches!(lazy, Lazy::Split) && b_unknown {
            return CellInfo {
                lo: [f64::NEG_INFINITY; N_INDICES],
                hi: [f64::INFINITY; N_INDICES],
                coincide,
                split,
                bracketed: false,
            };
        }
        // The cheap intervals first.
        let mut lo = [f64::NAN; N_INDICES];
        let mut hi = [f64::NAN; N_INDICES];
        (lo[0], hi[0]) = self.stability(positions, &rp);
        let n = nf as f64;
        lo[1] = (ulo / n) * (1.0 - 1e-15);
        hi[1] = (uhi / n) * (1.0 + 1e-15);
        if let Lazy::Below(scorer, threshold, brackets) = lazy {
            let cheap = CellInfo {
                lo,
                hi,
                coincide,
                split,
                bracketed: false,
            };
            if !brackets || (!coincide && best_possible(&cheap, scorer) < threshold) {
                return cheap;
            }
        }
        // Brackets at the middle candidate, widened by the cell's perturbation radius.
        let mid = &mid[..nf];
        // Weyl's absolute bound, and the relative one where it applies.
        let (lo_f, hi_f) = (&cell.lo[..nf], &cell.hi[..nf]);
        let widened = |kind, r: f64| match self.blocks.brackets(kind, mid) {
            Some((b, cut)) => {
                let w = b.widened(r);
                match relative_bounds::factors(self.blocks, kind, lo_f, hi_f, mid, b.min.0) {
                    Some((fa, fb)) => (w.intersect(b.scaled(fa, fb)), cut),
                    None => (w, cut),
                }
            }
            None => (SingularBrackets::UNKNOWN, 0.0),
        };
        let (g, cut_g) = widened(Kind::Grasp, rg2.sqrt());
        let (b, cut_b) = if b_unknown {
            (SingularBrackets::UNKNOWN, 0.0)
        } else {
            widened(Kind::Stiffness, rb)
        };
        [(lo[2], hi[2]), (lo[3], hi[3])] = grasp_intervals(g, cut_g);
        (lo[4], hi[4]) = ratio_interval(b, cut_b);
        CellInfo {
            lo,
            hi,
            coincide,
            split,
            bracketed: true,
        }
    }

    /// The stability interval of the cell from its middle polygon and position radii.
    fn stability(&self, c: &[crate::model::geometry::Point], rp: &[f64]) -> (f64, f64) {
        let nf = self.nf;
        if nf < 3 {
            return (f64::NAN, f64::NAN);
        }
        let (bar, max) = stability_constants(nf);
        let (mut lo, mut hi) = (0.0, 0.0);
        for i in 0..nf {
            let (j, k) = ((i + nf - 1) % nf, (i + 1) % nf);
            let theta = vertex_angle(&c[j], &c[i], &c[k]);
            let (ru, rv) = (rp[j] + rp[i], rp[k] + rp[i]);
            let (du, dv) = (distance(&c[j], &c[i]), distance(&c[k], &c[i]));
            let (t_lo, t_hi) = if theta.is_finite() && ru < du && rv < dv {
                let turn = ((ru / du).asin() + (rv / dv).asin()).to_degrees();
                ((theta - turn).max(0.0), (theta + turn).min(180.0))
            } else {
                (0.0, 180.0)
            };
            let (a, b) = ((t_lo - bar).abs(), (t_hi - bar).abs());
            hi += a.max(b);
            if t_lo > bar || t_hi < bar {
                lo += a.min(b);
            }
        }
        ((lo / max - ANGLE_MARGIN).max(0.0), hi / max + ANGLE_MARGIN)
    }

    /// The flat index of the candidate with these sample indices (finger 1 slowest).
    #[inline]
    fn index(&self, digits: &[usize]) -> u64 {
        digits
            .iter()
            .zip(&self.strides)
            .map(|(&d, &s)| d as u64 * s)
            .sum()
    }

    /// Calls `f(digits)` for every candidate of the cell in index order.
    fn each(&self, cell: &Cell, f: impl FnMut(&[usize])) {
        each_digits(&cell.lo[..self.nf], &cell.hi[..self.nf], f);
    }
}

/// The indices for which some candidate of a cell with these intervals might move
/// `bounds` (stability is never wanted for fewer than three fingers: it is undefined).
fn wanted(info: &CellInfo, bounds: &Bounds, nf: usize) -> [bool; N_INDICES] {
    std::array::from_fn(|k| {
        !((k == 0 && nf < 3) || bounds.strictly_contains(k, info.lo[k], info.hi[k]))
    })
}

/// The largest composite any candidate of the cell can have.
fn best_possible(info: &CellInfo, scorer: &Scorer) -> f64 {
    let mut best = f64::INFINITY;
    for (k, dir) in DIRECTIONS.iter().enumerate() {
        if !scorer.used(k) {
            continue;
        }
        let v = match dir {
            Direction::Minimize => info.lo[k],
            Direction::Maximize => info.hi[k],
        };
        if v.is_nan() {
            continue;
        }
        let n = scorer.normalize_one(k, v);
        let w = if n > 0.0 { scorer.weighted(k, n) } else { n };
        best = best.min(w);
    }
    best * (1.0 + MARGIN) + MARGIN
}

/// An `f64` shared between threads, only ever lowered (`min`) or raised (`max`).
struct SharedF64(AtomicU64);

impl SharedF64 {
    fn new(v: f64) -> Self {
        SharedF64(AtomicU64::new(v.to_bits()))
    }

    fn get(&self) -> f64 {
        f64::from_bits(self.0.load(Ordering::Relaxed))
    }

    fn update(&self, v: f64, keep: impl Fn(f64, f64) -> bool) {
        let mut cur = self.0.load(Ordering::Relaxed);
        while keep(v, f64::from_bits(cur)) {
            match self.0.compare_exchange_weak(
                cur,
                v.to_bits(),
                Ordering::Relaxed,
                Ordering::Relaxed,
            ) {
                Ok(_) => return,
                Err(now) => cur = now,
            }
        }
    }
}

/// Pass-1 bounds shared by the threads: the exact extremes found so far.
struct SharedBounds {
    min: Vec<SharedF64>,
    max: Vec<SharedF64>,
}

impl SharedBounds {
    fn new() -> Self {
        SharedBounds {
            min: (0..N_INDICES)
                .map(|_| SharedF64::new(f64::INFINITY))
                .collect(),
            max: (0..N_INDICES)
                .map(|_| SharedF64::new(f64::NEG_INFINITY))
                .collect(),
        }
    }

    fn load(&self) -> Bounds {
        let mut b = Bounds::default();
        for k in 0..N_INDICES {
            b.min[k] = self.min[k].get();
            b.max[k] = self.max[k].get();
        }
        b
    }

    fn publish(&self, b: &Bounds) {
        for k in 0..N_INDICES {
            self.min[k].update(b.min[k], |v, cur| v < cur);
            self.max[k].update(b.max[k], |v, cur| v > cur);
        }
    }
}

/// Candidates per progress report and cancellation check.
const REPORT: u64 = 1 << 16;

/// Work units: the cells cut until none holds more than `limit` candidates.
fn units(cb: &CellBounds, cells: Vec<Cell>, limit: u64) -> Vec<Cell> {
    let nf = cb.nf;
    let mut out = Vec::new();
    let mut stack = cells;
    while let Some(c) = stack.pop() {
        let widest = (0..nf).max_by_key(|&f| c.hi[f] - c.lo[f]);
        match widest {
            Some(f) if c.volume(nf) > limit && c.hi[f] - c.lo[f] > 1 => {
                let (a, b) = c.halves(f);
                stack.push(b);
                stack.push(a);
            }
            _ => out.push(c),
        }
    }
    out
}

fn unit_limit(total: u64) -> u64 {
    (total / 256).clamp(1 << 12, 1 << 22)
}

/// Local progress, flushed every [`REPORT`] candidates.
struct Pending<'p, 'o> {
    progress: &'p Progress<'o>,
    n: u64,
}

impl Pending<'_, '_> {
    /// Counts `n` decided candidates; `false` once the search is stopped.
    fn add(&mut self, n: u64) -> bool {
        self.n += n;
        if self.n >= REPORT {
            self.progress.finish(self.n);
            self.n = 0;
        }
        !self.progress.stopped()
    }
}

impl Drop for Pending<'_, '_> {
    fn drop(&mut self) {
        if self.n > 0 {
            self.progress.finish(self.n);
        }
    }
}

/// Candidates spread over the cells (a lattice of at most about [`SEEDS`], and of at most
/// one in [`SEED_SHARE`] candidates), calling `f(digits, flat index)`. Evaluating them first
/// gives the passes bounds and a threshold close to the final ones, so that far fewer
/// candidates look as if they could move them.
#[allow(clippy::needless_range_loop)]
fn each_seed(cb: &CellBounds, cells: &[Cell], mut f: impl FnMut(&[usize], u64)) {
    let nf = cb.nf;
    let total: u64 = cells.iter().map(|c| c.volume(nf)).sum();
    let budget = (SEEDS as u64).min(total / SEED_SHARE).max(1);
    let per = ((budget as f64).powf(1.0 / nf as f64).floor() as usize).max(1);
    for cell in cells {
        let mut lattice = *cell;
        let mut picks = [[0usize; 8]; MAX_FINGERS];
        for d in 0..nf {
            let n = cell.hi[d] - cell.lo[d];
            let k = per.min(n).min(8);
            for (i, p) in picks[d][..k].iter_mut().enumerate() {
                *p = cell.lo[d] + (2 * i + 1) * n / (2 * k);
            }
            (lattice.lo[d], lattice.hi[d]) = (0, k);
        }
        cb.each(&lattice, |ix| {
            let mut digits = [0usize; MAX_FINGERS];
            for d in 0..nf {
                digits[d] = picks[d][ix[d]];
            }
            f(&digits[..nf], cb.index(&digits[..nf]));
        });
    }
}

/// About how many candidates seed each pass...
const SEEDS: usize = 256;
/// ... but no more than one in this many of the candidates.
const SEED_SHARE: u64 = 64;

/// Pass 1 over the cells: the bounds and the excluded count, exactly as the exhaustive
/// pass gives them.
pub(crate) fn pruned_bounds<K: Kernel>(
    kern: &K,
    cells: Vec<Cell>,
    progress: &Progress,
) -> (Bounds, u64) {
    let mut cb = CellBounds::new(kern.sampled());
    let nf = cb.nf;
    let total: u64 = cells.iter().map(|c| c.volume(nf)).sum();
    let shared = SharedBounds::new();
    let mut seeded = Bounds::default();
    each_seed(&cb, &cells, |d, _| {
        kern.include(d, &mut seeded);
    });
    shared.publish(&seeded);
    // The running maximum only grows from the seeds'.
    cb.cap_stiffness(seeded.max[4]);
    cb.keep_rows();
    let work = units(&cb, cells, unit_limit(total));
    let excluded: u64 = work
        .par_iter()
        .map(|unit| {
            let mut pending = Pending { progress, n: 0 };
            let mut excluded = 0;
            let mut bounds = shared.load();
            let mut stack = vec![*unit];
            while let Some(cell) = stack.pop() {
                if progress.stopped() {
                    break;
                }
                let vol = cell.volume(nf);
                let info = if vol > K::PASS1_LEAF {
                    cb.bound_or_split(&cell)
                } else {
                    cb.bound(&cell)
                };
                bounds = bounds.merge(&shared.load());
                let want = wanted(&info, &bounds, nf);
                if !info.coincide && !want.contains(&true) {
                    pending.add(vol);
                    continue;
                }
                if vol > K::PASS1_LEAF {
                    if let Some(f) = info.split {
                        let (a, b) = cell.halves(f);
                        stack.push(b);
                        stack.push(a);
                        continue;
                    }
                }
                // Indices the cell's intervals settle need no work per candidate.
                let before = bounds;
                excluded += kern.include_cell(&cell.lo[..nf], &cell.hi[..nf], &mut bounds, &want);
                if bounds != before {
                    shared.publish(&bounds);
                }
                if !pending.add(vol) {
                    break;
                }
            }
            shared.publish(&bounds);
            excluded
        })
        .sum();
    (shared.load(), excluded)
}

/// Whether pass 2's brackets pay, across its threads, by cell size. A bracketed cell costs
/// the brackets and relative bounds at its middle candidate (thousands of flops, the cost
/// of a hundred or more candidates' cheap terms), and on some problems the brackets rarely
/// prune what the cheap intervals leave: on the spatial four-finger benchmark about 2
/// candidates per bracketed cell (the plan ran ~15 % faster without them), on the cube
/// three-finger one about 40 (~10 % slower without them). Cells of a size (a power of
/// two) are bracketed during the first [`BRACKET_TRIAL`] of them, then while their
/// brackets pruned at least [`BRACKET_COST`] candidates per bracketed cell, and one in
/// [`BRACKET_RETRY`] after that (the threshold rises: they may pay later). The results do
/// not depend on it.
struct Payoff {
    asked: [AtomicU64; 64],
    tried: [AtomicU64; 64],
    saved: [AtomicU64; 64],
}

/// Candidates a bracketed cell must prune, on average, for pass 2 to go on bracketing.
const BRACKET_COST: u64 = 16;
/// Cells of each size bracketed before [`BRACKET_COST`] is applied.
const BRACKET_TRIAL: u64 = 8;
/// One in this many cells of a size is bracketed anyway.
const BRACKET_RETRY: u64 = 64;

impl Payoff {
    fn new() -> Self {
        Payoff {
            asked: std::array::from_fn(|_| AtomicU64::new(0)),
            tried: std::array::from_fn(|_| AtomicU64::new(0)),
            saved: std::array::from_fn(|_| AtomicU64::new(0)),
        }
    }

    /// The counters' index for a cell of `vol` candidates: its size's power of two.
    fn size_class(vol: u64) -> usize {
        vol.max(1).ilog2() as usize
    }

    /// Whether the brackets of a cell of `vol` candidates are worth computing.
    fn worth(&self, vol: u64) -> bool {
        let b = Self::size_class(vol);
        let asked = self.asked[b].fetch_add(1, Ordering::Relaxed);
        let tried = self.tried[b].load(Ordering::Relaxed);
        tried < BRACKET_TRIAL
            || self.saved[b].load(Ordering::Relaxed) >= BRACKET_COST * tried
            || asked.is_multiple_of(BRACKET_RETRY)
    }

    /// Counts a bound cell of `vol` candidates.
    fn tried(&self, info: &CellInfo, vol: u64) {
        if info.bracketed {
            self.tried[Self::size_class(vol)].fetch_add(1, Ordering::Relaxed);
        }
    }

    /// Counts a pruned cell of `vol` candidates.
    fn pruned(&self, info: &CellInfo, vol: u64) {
        if info.bracketed {
            self.saved[Self::size_class(vol)].fetch_add(vol, Ordering::Relaxed);
        }
    }
}

/// Pass 2 over the cells: the top `k` (exactly the exhaustive pass's) and the number
/// scored.
pub(crate) fn pruned_top<K: Kernel>(
    kern: &K,
    scorer: &Scorer,
    cells: Vec<Cell>,
    k: usize,
    progress: &Progress,
) -> (Vec<(f64, u64)>, u64) {
    let mut cb = CellBounds::new(kern.sampled());
    cb.cap_stiffness(scorer.bounds().max[4]);
    let nf = cb.nf;
    let total: u64 = cells.iter().map(|c| c.volume(nf)).sum();
    // The seeds' own top-k: its threshold is a lower bound of the final one. They are met
    // again below; the merge counts each candidate once.
    let mut seeds = TopK::new(k);
    // Once `k` are in, a seed below the k-th needs no exact score (ties may still enter
    // with a lower index, as below).
    each_seed(&cb, &cells, |d, index| {
        if let Scored::Above(score) = kern.score_above(d, scorer, seeds.threshold().next_down()) {
            seeds.push(score, index);
        }
    });
    let threshold = SharedF64::new(seeds.threshold());
    let payoff = Payoff::new();
    let work = units(&cb, cells, unit_limit(total));
    let lists: Vec<(TopK, u64)> = work
        .par_iter()
        .map(|unit| {
            let mut pending = Pending { progress, n: 0 };
            let mut top = TopK::new(k);
            let mut excluded = 0;
            let mut stack: Vec<(Cell, Option<CellInfo>)> = vec![(*unit, None)];
            while let Some((cell, info)) = stack.pop() {
                if progress.stopped() {
                    break;
                }
                let vol = cell.volume(nf);
                let t = threshold.get().max(top.threshold());
                if vol > LEAF {
                    let info = info.unwrap_or_else(|| {
                        let info = cb.bound_below(&cell, scorer, t, payoff.worth(vol));
                        payoff.tried(&info, vol);
                        info
                    });
                    if !info.coincide && best_possible(&info, scorer) < t {
                        payoff.pruned(&info, vol);
                        pending.add(vol);
                        continue;
                    }
                    if let Some(f) = info.split {
                        let (a, b) = cell.halves(f);
                        // Bound the halves now and visit the more promising one first.
                        let (va, vb) = (a.volume(nf), b.volume(nf));
                        let (ia, ib) = (
                            cb.bound_below(&a, scorer, t, payoff.worth(va)),
                            cb.bound_below(&b, scorer, t, payoff.worth(vb)),
                        );
                        payoff.tried(&ia, va);
                        payoff.tried(&ib, vb);
                        if best_possible(&ia, scorer) >= best_possible(&ib, scorer) {
                            stack.push((b, Some(ib)));
                            stack.push((a, Some(ia)));
                        } else {
                            stack.push((a, Some(ia)));
                            stack.push((b, Some(ib)));
                        }
                        continue;
                    }
                }
                // Ties at the threshold may still enter with a lower index.
                let mut t = t.next_down();
                cb.each(&cell, |d| match kern.score_above(d, scorer, t) {
                    Scored::Above(score) => {
                        top.push(score, cb.index(d));
                        t = t.max(top.threshold().next_down());
                    }
                    Scored::Below => {}
                    Scored::Excluded => excluded += 1,
                });
                threshold.update(top.threshold(), |v, cur| v > cur);
                if !pending.add(vol) {
                    break;
                }
            }
            let scored = unit.volume(nf) - excluded;
            (top, scored)
        })
        .collect();
    let scored = lists.iter().map(|l| l.1).sum();
    let lists = std::iter::once(seeds).chain(lists.into_iter().map(|l| l.0));
    (TopK::merge(lists.collect(), k), scored)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::needless_range_loop)]
mod tests {
    use super::*;
    use crate::kernel::candidates::GenericKernel;
    use crate::model::geometry::{Dim, Region, Segment};
    use crate::model::problem::Problem;

    fn seg(a: [f64; 2], b: [f64; 2]) -> Region {
        Region::Segment(Segment::new([a[0], a[1], 0.0], [b[0], b[1], 0.0]))
    }

    /// Every candidate's raw indices lie in its cell's intervals, for cells of every size,
    /// planar (point contacts) and spatial (soft fingers, normals varying over a point set).
    #[test]
    fn cell_intervals_hold_every_candidate() {
        let planar = Problem::new(
            Dim::Planar,
            vec![
                seg([-0.03, -0.07], [-0.03, -0.03]),
                seg([0.03, -0.07], [0.03, -0.04]),
                seg([-0.02, -0.1], [0.02, -0.1]),
            ],
            vec![21; 3],
        )
        .unwrap();
        let spatial = Problem::new(
            Dim::Spatial,
            vec![
                Region::Segment(
                    Segment::new([-0.05, -0.03, -0.02], [-0.05, 0.031, 0.017])
                        .with_normal([1.0, 0.0, 0.0]),
                ),
                Region::Points {
                    points: (0..9)
                        .map(|j| {
                            let t = j as f64 / 8.0;
                            [
                                0.05 - 0.01 * t * (1.0 - t),
                                -0.026 + 0.056 * t,
                                0.02 - 0.033 * t,
                            ]
                        })
                        .collect(),
                    normals: Some(
                        (0..9)
                            .map(|j| {
                                let a = 0.6 * (j as f64 / 8.0 - 0.5);
                                [-a.cos(), a.sin(), 0.0]
                            })
                            .collect(),
                    ),
                },
                Region::Segment(
                    Segment::new([-0.018, 0.05, -0.03], [0.024, 0.05, 0.029])
                        .with_normal([0.0, -1.0, 0.0]),
                ),
            ],
            vec![9; 3],
        )
        .unwrap()
        .with_contact(crate::model::contact::ContactModel::SoftFinger)
        .unwrap();
        for problem in [planar, spatial] {
            let s = Sampled::new(&problem).unwrap();
            let kern = GenericKernel::new(&s);
            let cb = CellBounds::new(&s);
            let count = problem.candidate_count().unwrap();
            let mut cells = range_cells(&s.counts, 0, count);
            let mut checked = 0;
            let task = crate::model::problem::Task::new(&[1.0; N_INDICES]).unwrap();
            let scorer = Scorer::new(Bounds::default(), &task, s.fingers()).unwrap();
            while let Some(cell) = cells.pop() {
                let info = cb.bound(&cell);
                // Without brackets (pass 2's choice where they do not pay): the cheap
                // intervals, the same, and nothing else.
                let cheap = cb.bound_below(&cell, &scorer, f64::NEG_INFINITY, false);
                assert!(!cheap.bracketed && info.bracketed);
                assert_eq!(
                    (&cheap.lo[..2], &cheap.hi[..2]),
                    (&info.lo[..2], &info.hi[..2])
                );
                assert!(cheap.lo[2..]
                    .iter()
                    .chain(&cheap.hi[2..])
                    .all(|v| v.is_nan()));
                cb.each(&cell, |d| {
                    let raw = kern.raw(d).unwrap();
                    for k in 0..N_INDICES {
                        assert!(
                            info.lo[k] <= raw[k] && raw[k] <= info.hi[k],
                            "index {k}: {} not in [{}, {}] for {d:?} in {cell:?}",
                            raw[k],
                            info.lo[k],
                            info.hi[k]
                        );
                    }
                    checked += 1;
                });
                if let Some(f) = info.split {
                    let (a, b) = cell.halves(f);
                    cells.push(a);
                    cells.push(b);
                }
            }
            assert!(checked as u64 > count);
        }
    }

    #[test]
    fn range_cells_cover_the_range_once() {
        let counts = [3, 4, 5];
        for start in 0..60 {
            for end in start..=60 {
                let cells = range_cells(&counts, start, end);
                assert!(cells.len() <= 5);
                let s = Sampled {
                    dim: Dim::Planar,
                    contact: crate::model::contact::ContactModel::PointFriction,
                    counts: counts.to_vec(),
                    points: vec![vec![[0.0; 3]; 3], vec![[0.0; 3]; 4], vec![[0.0; 3]; 5]],
                    normals: None,
                    uncertainty: vec![vec![0.0; 3], vec![0.0; 4], vec![0.0; 5]],
                    close_pairs: Vec::new(),
                    blocks: Default::default(),
                };
                let cb = CellBounds::new(&s);
                let mut seen = Vec::new();
                for c in &cells {
                    cb.each(c, |d| seen.push(cb.index(d)));
                }
                seen.sort_unstable();
                assert_eq!(seen, (start..end).collect::<Vec<_>>(), "{start}..{end}");
            }
        }
    }
}
