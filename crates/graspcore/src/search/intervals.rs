//! Certified intervals of every raw index over a cell ([`CellBounds`]), as the kernels
//! compute them: perturbation bounds on the singular values (Weyl, and the relative bounds
//! of [`crate::kernel::relative_bounds`]) around brackets at the cell's middle candidate
//! ([`crate::certify::spectrum`]), vertex-angle turns, uncertainty sums and coincidence
//! distances, each widened by a margin above the kernels' rounding. [`wanted`] and
//! [`best_possible`] turn them into the passes' decisions. Why they hold:
//! docs/performance.md, section 1.

use crate::certify::spectrum::{
    grasp_intervals, ratio_interval, Mapping, SingularBrackets, MARGIN,
};
use crate::kernel::blocks::Blocks;
use crate::kernel::relative_bounds;
use crate::kernel::sampled::{each_digits, Sampled, COINCIDENCE_TOLERANCE, RADIUS_MARGIN};
use crate::model::composite::{Bounds, Scorer};
use crate::model::geometry::distance;
use crate::model::indices::idx;
use crate::model::indices::{
    force_and_task, stability_interval, Direction, Raw, DIRECTIONS, N_INDICES,
};
use crate::model::problem::MAX_FINGERS;
use crate::search::cells::Cell;

/// What [`CellBounds::bound_with`] knows of a cell.
#[derive(Debug, Clone, Copy)]
pub(crate) struct CellInfo {
    /// Lower ends of the raw-index intervals.
    pub(crate) lo: Raw,
    /// Upper ends.
    pub(crate) hi: Raw,
    /// Whether two contacts of some candidate may coincide (then the cell is never skipped,
    /// so that the excluded count stays exact).
    pub(crate) coincide: bool,
    /// The finger to split next, `None` for a single candidate.
    pub(crate) split: Option<usize>,
    /// Whether some Jacobian's intervals were computed (brackets at the middle candidate of
    /// a mapping not structurally singular).
    pub(crate) bracketed: bool,
    /// Whether the grasp matrix's intervals (force ratio, task isotropy) came from
    /// brackets of `G` (not structural constants, nor left unknown).
    pub(crate) grasp_bracketed: bool,
    /// Whether the stiffness isotropy's interval came from brackets of `B` (not a
    /// structural constant, nor left unknown).
    pub(crate) stiffness_bracketed: bool,
}

/// Which intervals [`CellBounds::bound_with`] may leave out.
#[derive(Clone, Copy)]
pub(crate) enum Omit<'s> {
    /// All but the split where the cell is split anyway ([`CellBounds::bound_or_split`]);
    /// `true`: also where the brackets do not pay.
    WhenSplit(bool),
    /// At a leaf of pass 1 ([`CellBounds::bound_leaf`]): the brackets of `G` unless
    /// `grasp`, those of `B` unless `stiffness` (their intervals unknown).
    Leaf { grasp: bool, stiffness: bool },
    /// All but the cheap ones where those prune the cell, or where the brackets are not
    /// wanted (`false`) ([`CellBounds::bound_below`]).
    WhenBelow(&'s Scorer, f64, bool),
}

/// Per-sample blocks of `G` and `B` and the constants the cell bounds need.
pub(crate) struct CellBounds<'a> {
    pub(crate) s: &'a Sampled,
    pub(crate) nf: usize,
    pub(crate) blocks: &'a Blocks,
    /// Whether the relative bounds apply to `B` ([`relative`]); if not, Weyl's alone.
    pub(crate) b_relative: bool,
    /// A stiffness isotropy no cell interval with a larger upper end can help with (the
    /// pass's bounds' maximum), infinity when unknown; see [`CellBounds::bound_with`].
    pub(crate) stiffness_cap: f64,
    /// Whether cells are split along the last finger only once it has more than [`ROW`]
    /// samples or no other finger can be split (see [`CellBounds::keep_rows`]).
    pub(crate) long_rows: bool,
}

/// The last finger's samples a cell keeps together under [`CellBounds::keep_rows`].
pub(crate) const ROW: usize = 16;

pub(crate) fn sq_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

impl<'a> CellBounds<'a> {
    pub(crate) fn new(s: &'a Sampled) -> Self {
        let nf = s.fingers();
        let blocks = s.blocks();
        CellBounds {
            s,
            nf,
            b_relative: relative_bounds::applies(blocks, Mapping::Stiffness, nf),
            long_rows: false,
            blocks,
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
        self.long_rows = crate::kernel::rows::applies(self.blocks, Mapping::Stiffness, self.nf);
    }

    /// Certified intervals of every raw index over the cell (the tests' reference: the
    /// passes ask for those they use).
    #[cfg(test)]
    pub(crate) fn bound(&self, cell: &Cell) -> CellInfo {
        self.bound_leaf(cell, true, true)
    }

    /// [`CellBounds::bound_with`] for pass 2 at the running `threshold`: where the cheap
    /// intervals (stability, uncertainty, structurally constant indices) already put every
    /// composite of the cell below it (and no contacts can coincide) or at exactly 0
    /// ([`certainly_zero`]), or where `brackets` is false, only those; the
    /// others are NaN (unknown, which [`best_possible`] leaves out). The threshold only
    /// rises: such a cell stays pruned.
    pub(crate) fn bound_below(
        &self,
        cell: &Cell,
        scorer: &Scorer,
        threshold: f64,
        brackets: bool,
    ) -> CellInfo {
        self.bound_with(cell, Omit::WhenBelow(scorer, threshold, brackets))
    }

    /// [`CellBounds::bound_with`] for a cell that pass 1 splits unless every interval settles
    /// its index: where the stiffness isotropy's interval is certainly unknown (Weyl's
    /// useless, see [`CellBounds::cap_stiffness`], and no relative bound), or where
    /// `brackets` is false (they do not pay, [`crate::search::policy::BracketPolicy`]) and
    /// some mapping would need them (one of `G` and `B` is not structurally singular), the
    /// cell is open and the other intervals (brackets and relative bounds at the middle
    /// candidate, angles) are not computed: left unknown.
    pub(crate) fn bound_or_split(&self, cell: &Cell, brackets: bool) -> CellInfo {
        self.bound_with(cell, Omit::WhenSplit(!brackets))
    }

    /// [`CellBounds::bound_with`] for a leaf of pass 1, whose indices the intervals settle one
    /// by one: with `grasp` false the brackets of `G` are not computed (the force ratio's
    /// and the task isotropy's intervals are unknown), with `stiffness` false those of `B`
    /// (the stiffness isotropy's): where they do not pay,
    /// [`crate::search::policy::BracketPolicy`].
    pub(crate) fn bound_leaf(&self, cell: &Cell, grasp: bool, stiffness: bool) -> CellInfo {
        self.bound_with(cell, Omit::Leaf { grasp, stiffness })
    }

    pub(crate) fn bound_with(&self, cell: &Cell, omit: Omit) -> CellInfo {
        let nf = self.nf;
        let mut mid = [0usize; MAX_FINGERS];
        let mut rp = [0.0f64; MAX_FINGERS];
        let (mut rg2, mut rb2) = (0.0, 0.0);
        let (mut ulo, mut uhi) = (0.0, 0.0);
        let mut b_mid2 = 0.0; // ||B(mid)||_F^2
        let mut split: Option<(usize, f64, usize)> = None;
        // The Jacobians' perturbation radii only for their brackets (without them the
        // split goes by the positions' radii alone).
        let (g_radius, b_radius) = match omit {
            Omit::WhenBelow(_, _, brackets) => (brackets, brackets),
            Omit::Leaf { grasp, stiffness } => (grasp, stiffness),
            Omit::WhenSplit(_) => (true, true),
        };
        for f in 0..nf {
            let (a, z) = (cell.lo[f], cell.hi[f]);
            let (c, p2) = self.s.spread(f, a..z);
            mid[f] = c;
            let unc = &self.s.uncertainty[f];
            let (mut g2, mut b2) = (0.0f64, 0.0f64);
            let (mut umin, mut umax) = (f64::INFINITY, f64::NEG_INFINITY);
            for &u in &unc[a..z] {
                umin = umin.min(u);
                umax = umax.max(u);
            }
            if g_radius {
                let gc = self.blocks.g(f, c);
                for j in a..z {
                    g2 = g2.max(sq_diff(self.blocks.g(f, j), gc));
                }
            }
            if b_radius {
                let bc = self.blocks.b(f, c);
                b_mid2 += bc.iter().map(|v| v * v).sum::<f64>();
                for j in a..z {
                    b2 = b2.max(sq_diff(self.blocks.b(f, j), bc));
                }
            }
            rp[f] = p2 * (1.0 + RADIUS_MARGIN);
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
        let singular = |kind| self.blocks.structurally_singular(kind);
        let b_unknown = !singular(Mapping::Stiffness)
            && (matches!(
                omit,
                Omit::WhenSplit(true)
                    | Omit::Leaf {
                        stiffness: false,
                        ..
                    }
            ) || (!self.b_relative && rb >= self.stiffness_cap * (b_mid2.sqrt() + rb)));
        let g_unknown =
            !singular(Mapping::Grasp) && matches!(omit, Omit::Leaf { grasp: false, .. });
        let split = split.map(|s| s.0);
        // (With `B` structurally singular, the brackets not paying are those of `G`.)
        let g_skipped = matches!(omit, Omit::WhenSplit(true)) && !singular(Mapping::Grasp);
        if matches!(omit, Omit::WhenSplit(_)) && (b_unknown || g_skipped) {
            return CellInfo {
                lo: [f64::NEG_INFINITY; N_INDICES],
                hi: [f64::INFINITY; N_INDICES],
                coincide,
                split,
                bracketed: false,
                grasp_bracketed: false,
                stiffness_bracketed: false,
            };
        }
        // The cheap intervals first.
        let mut lo = [f64::NAN; N_INDICES];
        let mut hi = [f64::NAN; N_INDICES];
        (lo[idx::STABILITY], hi[idx::STABILITY]) = stability_interval(positions, &rp);
        let n = nf as f64;
        lo[idx::UNCERTAINTY] = (ulo / n) * (1.0 - 1e-15);
        hi[idx::UNCERTAINTY] = (uhi / n) * (1.0 + 1e-15);
        // A structurally singular mapping's indices are the same exact constants for every
        // candidate (the kernels' too): as cheap as the others.
        if singular(Mapping::Grasp) {
            let (force, task) = force_and_task(0.0, 1.0);
            (lo[idx::FORCE_RATIO], hi[idx::FORCE_RATIO]) = (force, force);
            (lo[idx::TASK_ISOTROPY], hi[idx::TASK_ISOTROPY]) = (task, task);
        }
        if singular(Mapping::Stiffness) {
            (lo[idx::STIFFNESS_ISOTROPY], hi[idx::STIFFNESS_ISOTROPY]) = (0.0, 0.0);
        }
        if let Omit::WhenBelow(scorer, threshold, brackets) = omit {
            let cheap = CellInfo {
                lo,
                hi,
                coincide,
                split,
                bracketed: false,
                grasp_bracketed: false,
                stiffness_bracketed: false,
            };
            // (Nor where every composite is exactly 0: no bracket can lower it further.)
            if !brackets
                || (!coincide && best_possible(&cheap, scorer) < threshold)
                || certainly_zero(&cheap, scorer)
            {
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
        if !singular(Mapping::Grasp) {
            let (g, cut_g) = if g_unknown {
                (SingularBrackets::UNKNOWN, 0.0)
            } else {
                widened(Mapping::Grasp, rg2.sqrt())
            };
            [
                (lo[idx::FORCE_RATIO], hi[idx::FORCE_RATIO]),
                (lo[idx::TASK_ISOTROPY], hi[idx::TASK_ISOTROPY]),
            ] = grasp_intervals(g, cut_g);
        }
        if !singular(Mapping::Stiffness) {
            (lo[idx::STIFFNESS_ISOTROPY], hi[idx::STIFFNESS_ISOTROPY]) = if b_unknown {
                ratio_interval(SingularBrackets::UNKNOWN, 0.0)
            } else {
                let (b, cut_b) = widened(Mapping::Stiffness, rb);
                ratio_interval(b, cut_b)
            };
        }
        let grasp_bracketed = !singular(Mapping::Grasp) && !g_unknown;
        let stiffness_bracketed = !singular(Mapping::Stiffness) && !b_unknown;
        CellInfo {
            lo,
            hi,
            coincide,
            split,
            bracketed: grasp_bracketed || stiffness_bracketed,
            grasp_bracketed,
            stiffness_bracketed,
        }
    }

    /// The user's flat index of the candidate with these digits ([`Sampled::user_index`]).
    #[inline]
    pub(crate) fn index(&self, digits: &[usize]) -> u64 {
        self.s.user_index(digits)
    }

    /// Calls `f(digits)` for every candidate of the cell in index order.
    pub(crate) fn each(&self, cell: &Cell, f: impl FnMut(&[usize])) {
        each_digits(&cell.lo[..self.nf], &cell.hi[..self.nf], f);
    }
}

/// The indices for which some candidate of a cell with these intervals might move
/// `bounds` (stability is never wanted for fewer than three fingers: it is undefined).
pub(crate) fn wanted(info: &CellInfo, bounds: &Bounds, nf: usize) -> [bool; N_INDICES] {
    std::array::from_fn(|k| {
        !((k == idx::STABILITY && nf < 3) || bounds.cannot_move(k, info.lo[k], info.hi[k]))
    })
}

/// Whether every candidate of the cell has a composite of exactly 0: some index in use is
/// certainly non-finite there (a structurally singular `G`'s infinite force ratio), and a
/// non-finite value normalizes to exactly 0, the weighted minimum's floor. No margin: the
/// composite's own arithmetic gives 0 ([`Scorer::normalize_one`]).
pub(crate) fn certainly_zero(info: &CellInfo, scorer: &Scorer) -> bool {
    (0..N_INDICES).any(|k| scorer.used(k) && info.lo[k] == f64::INFINITY)
}

/// The user's flat index ([`Sampled::user_index`]) of the cell's candidate that comes
/// first in the user's order: each finger's lowest user sample in its range.
pub(crate) fn first_index(s: &Sampled, cell: &Cell) -> u64 {
    let nf = s.fingers();
    let mut digits = [0usize; MAX_FINGERS];
    for (f, d) in digits[..nf].iter_mut().enumerate() {
        *d = (cell.lo[f]..cell.hi[f])
            .min_by_key(|&j| s.order.user(f, j))
            .unwrap_or(cell.lo[f]);
    }
    s.user_index(&digits[..nf])
}

/// The largest composite any candidate of the cell can have.
pub(crate) fn best_possible(info: &CellInfo, scorer: &Scorer) -> f64 {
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

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::needless_range_loop)]
mod tests {
    use super::*;
    use crate::kernel::candidates::{GenericKernel, Kernel};
    use crate::model::geometry::{Dim, Region, Segment};
    use crate::model::problem::Problem;
    use crate::search::cells::range_cells;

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
                    reference: None,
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
                // Pass 1's split cells where their brackets do not pay: nothing computed
                // (unless both mappings are structurally singular: then the cheap
                // intervals settle the cell or nothing does); where they do, the intervals
                // of `bound`.
                let skipped = cb.bound_or_split(&cell, false);
                assert_eq!(skipped.split, info.split);
                assert!(
                    !skipped.bracketed && !skipped.grasp_bracketed && !skipped.stiffness_bracketed
                );
                let singular = |kind| cb.blocks.structurally_singular(kind);
                if singular(Mapping::Grasp) && singular(Mapping::Stiffness) {
                    assert_eq!(skipped.lo[..2], info.lo[..2]);
                } else {
                    assert!(skipped.lo.iter().all(|v| *v == f64::NEG_INFINITY));
                }
                // (The brackets' warm vectors differ from call to call: so may the ends.)
                let paying = cb.bound_or_split(&cell, true);
                assert_eq!(
                    (
                        paying.bracketed,
                        paying.grasp_bracketed,
                        paying.stiffness_bracketed
                    ),
                    (
                        info.bracketed,
                        info.grasp_bracketed,
                        info.stiffness_bracketed
                    )
                );
                // Pass 1's leaves without the stiffness brackets: that interval unknown
                // (unless structural), the others computed.
                let leaf = cb.bound_leaf(&cell, true, false);
                assert!(leaf.bracketed && !leaf.stiffness_bracketed);
                assert_eq!(leaf.grasp_bracketed, info.grasp_bracketed);
                assert_eq!(
                    (&leaf.lo[..2], &leaf.hi[..2]),
                    (&info.lo[..2], &info.hi[..2])
                );
                let si = idx::STIFFNESS_ISOTROPY;
                if cb.blocks.structurally_singular(Mapping::Stiffness) {
                    assert_eq!((leaf.lo[si], leaf.hi[si]), (0.0, 0.0));
                } else {
                    assert!(leaf.lo[si] <= 0.0 && leaf.hi[si] >= 1.0, "{:?}", leaf);
                }
                // And without those of `G`: the force ratio and task isotropy unknown
                // (unless structural), the cheap intervals the same.
                let (fi, ti) = (idx::FORCE_RATIO, idx::TASK_ISOTROPY);
                for stiffness in [false, true] {
                    let open = cb.bound_leaf(&cell, false, stiffness);
                    assert!(!open.grasp_bracketed);
                    assert_eq!(
                        open.stiffness_bracketed,
                        stiffness && info.stiffness_bracketed
                    );
                    assert_eq!(
                        (&open.lo[..2], &open.hi[..2]),
                        (&info.lo[..2], &info.hi[..2])
                    );
                    if cb.blocks.structurally_singular(Mapping::Grasp) {
                        assert_eq!((open.lo[fi], open.hi[ti]), (info.lo[fi], info.hi[ti]));
                    } else {
                        assert!(open.lo[fi] <= 0.0 && open.hi[fi] == f64::INFINITY);
                        assert!(open.lo[ti] <= 0.0 && open.hi[ti] >= 1.0, "{:?}", open);
                    }
                }
                // Without brackets (pass 2's choice where they do not pay): the cheap
                // intervals, the same, and nothing else.
                let cheap = cb.bound_below(&cell, &scorer, f64::NEG_INFINITY, false);
                assert!(!cheap.bracketed && info.bracketed);
                assert_eq!(
                    (&cheap.lo[..2], &cheap.hi[..2]),
                    (&info.lo[..2], &info.hi[..2])
                );
                assert!(cheap.lo[idx::FORCE_RATIO..]
                    .iter()
                    .chain(&cheap.hi[idx::FORCE_RATIO..])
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
                    order: crate::kernel::order::SearchOrder::identity(3),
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
