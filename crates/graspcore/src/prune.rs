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
//!   sample. The singular values at the middle candidate come from an SVD.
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

use crate::candidates::{Kernel, Sampled, Scored, COINCIDENCE_TOLERANCE};
use crate::composite::{Bounds, Scorer};
use crate::geometry::distance;
use crate::indices::{stability_constants, vertex_angle, Direction, Raw, DIRECTIONS, N_INDICES};
use crate::jacobian::{grasp_matrix_model, stiffness_matrix_model};
use crate::planar::MAX_FINGERS;
use crate::search::{Progress, TopK};
use nalgebra::DMatrix;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};

/// Cells of at most this many candidates are evaluated candidate by candidate.
const LEAF: u64 = 16;

/// Pass 1 stops splitting cells of this many candidates: each candidate then computes only
/// the indices its cell leaves open.
const LEAF_BOUNDS: u64 = 1024;

/// Relative rounding margin on singular values (of the largest one) and ratios.
const MARGIN: f64 = 1e-12;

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

/// The flat range `start..end` (finger 1 slowest) as disjoint cells, at most `2 nf - 1`.
pub(crate) fn range_cells(counts: &[usize], start: u64, end: u64) -> Vec<Cell> {
    let nf = counts.len();
    let mut strides = [1u64; MAX_FINGERS];
    for f in (0..nf.saturating_sub(1)).rev() {
        strides[f] = strides[f + 1] * counts[f + 1] as u64;
    }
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
}

/// Per-sample blocks of `G` and `B` and the constants the cell bounds need.
pub(crate) struct CellBounds<'a> {
    s: &'a Sampled,
    nf: usize,
    /// Per finger, per sample: `G_f` row-major (`m x t`).
    g: Vec<Vec<f64>>,
    /// Per finger, per sample: `B_f` row-major (`rows x m`).
    b: Vec<Vec<f64>>,
    m: usize,
    t: usize,
    b_rows: usize,
    strides: [u64; MAX_FINGERS],
}

fn sq_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// `[lo, hi]` of a singular value computed as `c` at the middle, within `r` over the cell.
fn widen(c: f64, r: f64) -> (f64, f64) {
    ((c - r).max(0.0), c + r)
}

/// Intervals of `sigma_min / sigma_max` and of `(sigma_min, sigma_max)` of the matrix whose
/// singular values at the middle are `sv`, perturbed by at most `r` in the cell. `cut` is
/// the kernels' rank cut-off factor: a smallest value at or below `cut * largest` is 0.
fn singular_intervals(sv: &[f64], r: f64, cut: f64) -> ((f64, f64), (f64, f64)) {
    let (mut lo, mut hi) = (f64::INFINITY, 0.0_f64);
    for &v in sv {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !(lo.is_finite() && hi.is_finite()) {
        return ((0.0, f64::INFINITY), (0.0, f64::INFINITY));
    }
    let r = r * (1.0 + 1e-10) + 2.0 * MARGIN * (hi + r);
    let (min_lo, min_hi) = widen(lo, r);
    let (max_lo, max_hi) = widen(hi, r);
    let min_lo = if min_lo <= 2.0 * cut * max_hi {
        0.0
    } else {
        min_lo
    };
    ((min_lo, min_hi), (max_lo, max_hi))
}

/// `[lo, hi]` of `sigma_min / sigma_max`, as the kernels' `ratio` (in `[0, 1]`).
fn ratio_interval(min: (f64, f64), max: (f64, f64)) -> (f64, f64) {
    let lo = if max.1 > 0.0 { min.0 / max.1 } else { 0.0 };
    let hi = if max.0 > 0.0 {
        (min.1 / max.0).min(1.0)
    } else {
        1.0
    };
    (lo * (1.0 - MARGIN), hi * (1.0 + MARGIN) + MARGIN)
}

impl<'a> CellBounds<'a> {
    pub(crate) fn new(s: &'a Sampled) -> Self {
        let nf = s.fingers();
        let mut g = Vec::with_capacity(nf);
        let mut b = Vec::with_capacity(nf);
        let (mut m, mut t, mut b_rows) = (0, 0, 0);
        for f in 0..nf {
            let (mut gf, mut bf) = (Vec::new(), Vec::new());
            for (j, p) in s.points[f].iter().enumerate() {
                let n = s.normals.as_ref().map(|all| all[f][j]);
                let n = n.as_ref().map(std::slice::from_ref);
                let gm = grasp_matrix_model(std::slice::from_ref(p), n, s.dim, s.contact);
                let bm = stiffness_matrix_model(std::slice::from_ref(p), n, s.dim, s.contact);
                (m, t, b_rows) = (gm.nrows(), gm.ncols(), bm.nrows());
                gf.extend(gm.transpose().iter());
                bf.extend(bm.transpose().iter());
            }
            g.push(gf);
            b.push(bf);
        }
        let mut strides = [1u64; MAX_FINGERS];
        for f in (0..nf.saturating_sub(1)).rev() {
            strides[f] = strides[f + 1] * s.counts[f + 1] as u64;
        }
        CellBounds {
            s,
            nf,
            g,
            b,
            m,
            t,
            b_rows,
            strides,
        }
    }

    /// Certified intervals of every raw index over the cell.
    pub(crate) fn bound(&self, cell: &Cell) -> CellInfo {
        let nf = self.nf;
        let (gl, bl) = (self.m * self.t, self.b_rows * self.m);
        let mut mid = [0usize; MAX_FINGERS];
        let mut rp = [0.0f64; MAX_FINGERS];
        let (mut rg2, mut rb2) = (0.0, 0.0);
        let (mut ulo, mut uhi) = (0.0, 0.0);
        let mut split: Option<(usize, f64, usize)> = None;
        for f in 0..nf {
            let (a, z) = (cell.lo[f], cell.hi[f]);
            let c = a + (z - a) / 2;
            mid[f] = c;
            let pts = &self.s.points[f];
            let gc = &self.g[f][c * gl..(c + 1) * gl];
            let bc = &self.b[f][c * bl..(c + 1) * bl];
            let unc = &self.s.uncertainty[f];
            let (mut p2, mut g2, mut b2) = (0.0f64, 0.0f64, 0.0f64);
            let (mut umin, mut umax) = (f64::INFINITY, f64::NEG_INFINITY);
            for j in a..z {
                let d = distance(&pts[j], &pts[c]);
                p2 = p2.max(d);
                g2 = g2.max(sq_diff(&self.g[f][j * gl..(j + 1) * gl], gc));
                b2 = b2.max(sq_diff(&self.b[f][j * bl..(j + 1) * bl], bc));
                umin = umin.min(unc[j]);
                umax = umax.max(unc[j]);
            }
            rp[f] = p2 * (1.0 + 1e-12);
            rg2 += g2;
            rb2 += b2;
            ulo += umin;
            uhi += umax;
            if z - a > 1 {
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

        let (rows_g, rows_b) = (self.m * nf, self.b_rows);
        let gmat = DMatrix::from_fn(rows_g, self.t, |r, c| {
            self.g[r / self.m][mid[r / self.m] * gl + (r % self.m) * self.t + c]
        });
        let bmat = DMatrix::from_fn(rows_b, self.m * nf, |r, c| {
            let f = c / self.m;
            self.b[f][mid[f] * bl + r * self.m + c % self.m]
        });
        let cut_g = rows_g.max(self.t) as f64 * f64::EPSILON;
        let cut_b = rows_b.max(self.m * nf) as f64 * f64::EPSILON;
        let (gmin, gmax) = singular_intervals(gmat.singular_values().as_slice(), rg2.sqrt(), cut_g);
        let (bmin, bmax) = singular_intervals(bmat.singular_values().as_slice(), rb2.sqrt(), cut_b);

        let mut lo = [0.0; N_INDICES];
        let mut hi = [0.0; N_INDICES];
        (lo[0], hi[0]) = self.stability(positions, &rp);
        let n = nf as f64;
        lo[1] = (ulo / n) * (1.0 - 1e-15);
        hi[1] = (uhi / n) * (1.0 + 1e-15);
        // force_ratio = 1 / lambda_min (inf when lambda_min is 0).
        lo[2] = (1.0 / gmin.1) * (1.0 - MARGIN);
        hi[2] = if gmin.0 > 0.0 {
            (1.0 / gmin.0) * (1.0 + MARGIN)
        } else {
            f64::INFINITY
        };
        (lo[3], hi[3]) = ratio_interval(gmin, gmax);
        (lo[4], hi[4]) = ratio_interval(bmin, bmax);
        CellInfo {
            lo,
            hi,
            coincide,
            split: split.map(|s| s.0),
        }
    }

    /// The stability interval of the cell from its middle polygon and position radii.
    fn stability(&self, c: &[crate::geometry::Point], rp: &[f64]) -> (f64, f64) {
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

    /// Calls `f(digits, flat index)` for every candidate of the cell in index order.
    fn each(&self, cell: &Cell, mut f: impl FnMut(&[usize], u64)) {
        let nf = self.nf;
        let mut d = [0usize; MAX_FINGERS];
        d[..nf].copy_from_slice(&cell.lo[..nf]);
        loop {
            let index = (0..nf).map(|k| d[k] as u64 * self.strides[k]).sum();
            f(&d[..nf], index);
            let mut k = nf;
            loop {
                if k == 0 {
                    return;
                }
                k -= 1;
                d[k] += 1;
                if d[k] < cell.hi[k] {
                    break;
                }
                d[k] = cell.lo[k];
            }
        }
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

/// Pass 1 over the cells: the bounds and the excluded count, exactly as the exhaustive
/// pass gives them.
pub(crate) fn pruned_bounds<K: Kernel>(
    kern: &K,
    cells: Vec<Cell>,
    progress: &Progress,
) -> (Bounds, u64) {
    let cb = CellBounds::new(kern.sampled());
    let nf = cb.nf;
    let total: u64 = cells.iter().map(|c| c.volume(nf)).sum();
    let shared = SharedBounds::new();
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
                let info = cb.bound(&cell);
                bounds = bounds.merge(&shared.load());
                let want = wanted(&info, &bounds, nf);
                if !info.coincide && !want.contains(&true) {
                    pending.add(vol);
                    continue;
                }
                if vol > LEAF_BOUNDS {
                    if let Some(f) = info.split {
                        let (a, b) = cell.halves(f);
                        stack.push(b);
                        stack.push(a);
                        continue;
                    }
                }
                // Indices the cell's intervals settle need no work per candidate.
                let before = bounds;
                cb.each(&cell, |d, _| {
                    if !kern.include_some(d, &mut bounds, &want) {
                        excluded += 1;
                    }
                });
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

/// Pass 2 over the cells: the top `k` (exactly the exhaustive pass's) and the number
/// scored.
pub(crate) fn pruned_top<K: Kernel>(
    kern: &K,
    scorer: &Scorer,
    cells: Vec<Cell>,
    k: usize,
    progress: &Progress,
) -> (Vec<(f64, u64)>, u64) {
    let cb = CellBounds::new(kern.sampled());
    let nf = cb.nf;
    let total: u64 = cells.iter().map(|c| c.volume(nf)).sum();
    let threshold = SharedF64::new(f64::NEG_INFINITY);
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
                    let info = info.unwrap_or_else(|| cb.bound(&cell));
                    if !info.coincide && best_possible(&info, scorer) < t {
                        pending.add(vol);
                        continue;
                    }
                    if let Some(f) = info.split {
                        let (a, b) = cell.halves(f);
                        // Bound the halves now and visit the more promising one first.
                        let (ia, ib) = (cb.bound(&a), cb.bound(&b));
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
                cb.each(&cell, |d, index| match kern.score_above(d, scorer, t) {
                    Scored::Above(score) => {
                        top.push(score, index);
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
    (
        TopK::merge(lists.into_iter().map(|l| l.0).collect(), k),
        scored,
    )
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::needless_range_loop)]
mod tests {
    use super::*;
    use crate::candidates::GenericKernel;
    use crate::geometry::{Dim, Region, Segment};
    use crate::problem::Problem;

    fn seg(a: [f64; 2], b: [f64; 2]) -> Region {
        Region::Segment(Segment::new([a[0], a[1], 0.0], [b[0], b[1], 0.0]))
    }

    /// Every candidate's raw indices lie in its cell's intervals, for cells of every size.
    #[test]
    fn cell_intervals_hold_every_candidate() {
        let problem = Problem::new(
            Dim::Planar,
            vec![
                seg([-0.03, -0.07], [-0.03, -0.03]),
                seg([0.03, -0.07], [0.03, -0.04]),
                seg([-0.02, -0.1], [0.02, -0.1]),
            ],
            vec![21; 3],
        )
        .unwrap();
        let s = Sampled::new(&problem).unwrap();
        let kern = GenericKernel::new(&s);
        let cb = CellBounds::new(&s);
        let mut cells = range_cells(&s.counts, 0, 21 * 21 * 21);
        let mut checked = 0;
        while let Some(cell) = cells.pop() {
            let info = cb.bound(&cell);
            cb.each(&cell, |d, _| {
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
        assert!(checked > 21 * 21 * 21);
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
                    contact: crate::problem::ContactModel::PointFriction,
                    counts: counts.to_vec(),
                    points: vec![vec![[0.0; 3]; 3], vec![[0.0; 3]; 4], vec![[0.0; 3]; 5]],
                    normals: None,
                    uncertainty: vec![vec![0.0; 3], vec![0.0; 4], vec![0.0; 5]],
                    close_pairs: Vec::new(),
                };
                let cb = CellBounds::new(&s);
                let mut seen = Vec::new();
                for c in &cells {
                    cb.each(c, |_, i| seen.push(i));
                }
                seen.sort_unstable();
                assert_eq!(seen, (start..end).collect::<Vec<_>>(), "{start}..{end}");
            }
        }
    }
}
