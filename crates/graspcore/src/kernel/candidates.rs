//! Candidate evaluation: the problem sampled once, and the kernels that turn a candidate's
//! per-finger sample indices into raw indices or a (pruned) composite score.
//!
//! [`Sampled`] holds what every sample contributes (position, uncertainty term). A
//! [`Kernel`] evaluates candidates from it: [`PlanarKernel`] is monomorphized on the finger
//! count and runs the exact closed forms of [`crate::kernel::planar`]; [`GenericKernel`] covers every
//! other case through the SVD reference. [`Kernel::score_above`] computes the cheap indices
//! first and stops as soon as the composite provably cannot beat a threshold, which is what
//! makes the scoring pass cheap; the score it does return is the same number
//! [`Scorer::score`] gives for the candidate's raw indices.

use crate::certify::spectrum::{
    grasp_intervals, ratio_interval, Decision, Mapping, SingularLimits, MARGIN,
};
use crate::kernel::blocks::{Blocks, RowLines};
use crate::kernel::planar;
use crate::kernel::rows;
use crate::kernel::sampled::each_digits;
use crate::kernel::sampled::RADIUS_MARGIN;
pub use crate::kernel::sampled::{Sampled, COINCIDENCE_TOLERANCE};
use crate::model::composite::{Bounds, Scorer};
use crate::model::contact::ContactModel;
use crate::model::geometry::{Dim, Point};
use crate::model::indices::idx;
use crate::model::indices::{
    approx_atan2, force_and_task, neighbours, ratio, reference_raw, singular_extremes, stability,
    stability_constants, stability_interval, vertex_terms, Raw, APPROX_ATAN2_ERROR, N_INDICES,
};
use crate::model::jacobian::{grasp_matrix_model, stiffness_matrix, stiffness_matrix_model};
use crate::model::problem::MAX_FINGERS;

/// The outcome of [`Kernel::score_above`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scored {
    /// Two contacts coincide: not a grasp.
    Excluded,
    /// Scored, and not above the threshold.
    Below,
    /// Scored above the threshold, with this composite.
    Above(f64),
}

/// Evaluates candidates given by their per-finger sample indices.
pub trait Kernel: Sync {
    /// Pass 1 of the pruned search stops splitting cells of this many candidates; each
    /// candidate then computes only the indices its cell leaves open. Small when a
    /// candidate costs much more than bounding a cell (a spatial candidate's tests cost
    /// about what a cell's bounds do, and smaller leaves settled too few indices to pay
    /// for their bounds: docs/performance.md, section 11).
    const PASS1_LEAF: u64 = 256;

    /// The sampled problem.
    fn sampled(&self) -> &Sampled;

    /// Raw indices, `None` for an excluded candidate (coinciding contacts).
    fn raw(&self, digits: &[usize]) -> Option<Raw>;

    /// Pass 1's step: takes the candidate into `bounds`, `false` when it is excluded.
    /// Equivalent to including [`Kernel::raw`]; kernels may skip exact work that provably
    /// cannot move the bounds.
    #[inline]
    fn include(&self, digits: &[usize], bounds: &mut Bounds) -> bool {
        self.include_some(digits, bounds, &[true; N_INDICES])
    }

    /// [`Kernel::include`] for the indices `wanted`; the caller knows that the others cannot
    /// move `bounds`. Kernels may compute more than asked.
    #[inline]
    fn include_some(
        &self,
        digits: &[usize],
        bounds: &mut Bounds,
        wanted: &[bool; N_INDICES],
    ) -> bool {
        let _ = wanted;
        match self.raw(digits) {
            Some(raw) => {
                bounds.include(&raw);
                true
            }
            None => false,
        }
    }

    /// [`Kernel::include_some`] for every candidate of a cell, whose finger `f` takes the
    /// samples `lo[f]..hi[f]` (all ranges non-empty), in index order; the number excluded.
    #[inline]
    fn include_cell(
        &self,
        lo: &[usize],
        hi: &[usize],
        bounds: &mut Bounds,
        wanted: &[bool; N_INDICES],
    ) -> u64 {
        include_each(self, lo, hi, bounds, wanted)
    }

    /// The composite score if it is above `threshold`. The score equals
    /// `scorer.score(&self.raw(digits)?)` exactly.
    #[inline]
    fn score_above(&self, digits: &[usize], scorer: &Scorer, threshold: f64) -> Scored {
        match self.raw(digits) {
            None => Scored::Excluded,
            Some(raw) => match scorer.score_above(&raw, threshold) {
                Some(s) => Scored::Above(s),
                None => Scored::Below,
            },
        }
    }
}

/// [`Kernel::include_some`] for every candidate of a cell in index order (what
/// [`Kernel::include_cell`] does unless a kernel has a faster way): the number excluded.
#[inline]
pub(crate) fn include_each<K: Kernel + ?Sized>(
    kern: &K,
    lo: &[usize],
    hi: &[usize],
    bounds: &mut Bounds,
    wanted: &[bool; N_INDICES],
) -> u64 {
    let mut excluded = 0;
    each_digits(lo, hi, |d| {
        if !kern.include_some(d, bounds, wanted) {
            excluded += 1;
        }
    });
    excluded
}

/// Raw indices of one contact set: the closed forms where they apply, the SVD reference
/// elsewhere. `uncertainty` is the averaged uncertainty index.
#[inline]
pub fn raw_indices(p: &[Point], dim: Dim, uncertainty: f64) -> Raw {
    if dim == Dim::Planar {
        let nf = p.len();
        let mut xs = [0.0; MAX_FINGERS];
        let mut ys = [0.0; MAX_FINGERS];
        for f in 0..nf {
            xs[f] = p[f][0];
            ys[f] = p[f][1];
        }
        let (x, y) = (&xs[..nf], &ys[..nf]);
        let (force, task) = planar::grasp_indices(x, y);
        return [
            planar_stability(x, y),
            uncertainty,
            force,
            task,
            planar_stiffness(x, y),
        ];
    }
    reference_raw(p, dim, uncertainty)
}

/// The planar stiffness isotropy: the closed form, or the SVD of `B` for the configurations
/// the closed form does not cover (two fingers, contacts on one axis-parallel line).
#[inline]
pub fn planar_stiffness(x: &[f64], y: &[f64]) -> f64 {
    planar::stiffness_isotropy(x, y).unwrap_or_else(|| {
        let p: Vec<Point> = x.iter().zip(y).map(|(&a, &b)| [a, b, 0.0]).collect();
        let (lo, hi) = singular_extremes(stiffness_matrix(&p, Dim::Planar));
        ratio(lo, hi)
    })
}

/// The stability index of a planar polygon: the same definition as
/// [`crate::model::indices::stability`] (`atan2(|a x b|, a . b)` at each vertex) without the
/// spatial cross product's square root.
#[inline]
pub fn planar_stability(x: &[f64], y: &[f64]) -> f64 {
    let nf = x.len();
    if nf < 3 {
        return f64::NAN;
    }
    let (bar, max) = stability_constants(nf);
    let angle = |i: usize| {
        let (j, k) = neighbours(i, nf);
        let (ax, ay) = (x[j] - x[i], y[j] - y[i]);
        let (bx, by) = (x[k] - x[i], y[k] - y[i]);
        if (ax == 0.0 && ay == 0.0) || (bx == 0.0 && by == 0.0) {
            f64::NAN
        } else {
            (ax * by - ay * bx)
                .abs()
                .atan2(ax * bx + ay * by)
                .to_degrees()
        }
    };
    if nf == 3 {
        // The angles of a triangle (degenerate ones too) sum to 180 degrees.
        let (a, b) = (angle(0), angle(1));
        let c = 180.0 - a - b;
        return ((a - bar).abs() + (b - bar).abs() + (c - bar).abs()) / max;
    }
    let mut sum = 0.0;
    for i in 0..nf {
        sum += (angle(i) - bar).abs();
    }
    sum / max
}

/// The stability index of a planar triangle within `+- err`, cheaply.
#[inline]
fn approx_triangle_stability(x: &[f64], y: &[f64]) -> (f64, f64) {
    let angle = |i: usize| {
        let (j, k) = ((i + 2) % 3, (i + 1) % 3);
        let (ax, ay) = (x[j] - x[i], y[j] - y[i]);
        let (bx, by) = (x[k] - x[i], y[k] - y[i]);
        approx_atan2((ax * by - ay * bx).abs(), ax * bx + ay * by).to_degrees()
    };
    let (a, b) = (angle(0), angle(1));
    let c = 180.0 - a - b;
    let value = ((a - 60.0).abs() + (b - 60.0).abs() + (c - 60.0).abs()) / 240.0;
    // Each of a and b is off by at most E degrees, c by 2 E: 4 E in the sum; plus rounding.
    (value, 4.0 * APPROX_ATAN2_ERROR.to_degrees() / 240.0 + 1e-12)
}

/// The stability index of `p` (three contacts or more, [`crate::model::indices::stability`]) within
/// the returned error: the angles by [`approx_atan2`] from the same terms. `None` where an
/// angle is undefined (the exact index is then NaN).
#[inline]
fn approx_stability(p: &[Point]) -> Option<(f64, f64)> {
    let nf = p.len();
    let (bar, _) = stability_constants(nf);
    let mut sum = 0.0;
    for i in 0..nf {
        sum += approx_vertex_term(p, i, bar)?;
    }
    Some(approx_stability_of_sum(sum, nf))
}

/// Vertex `i`'s term `|theta_i - theta_bar|` of [`approx_stability`] (`bar` its
/// `theta_bar`).
#[inline(always)]
fn approx_vertex_term(p: &[Point], i: usize, bar: f64) -> Option<f64> {
    let nf = p.len();
    let (j, k) = neighbours(i, nf);
    let (cross, dot) = vertex_terms(&p[j], &p[i], &p[k])?;
    Some((approx_atan2(cross, dot).to_degrees() - bar).abs())
}

/// [`approx_stability`]'s `(value, err)` from the sum of its `nf` vertex terms.
#[inline(always)]
fn approx_stability_of_sum(sum: f64, nf: usize) -> (f64, f64) {
    let (_, max) = stability_constants(nf);
    // Each angle is off by at most E degrees; plus rounding (angles of at most 180
    // degrees, sums of nf terms).
    (
        sum / max,
        nf as f64 * APPROX_ATAN2_ERROR.to_degrees() / max + 1e-12,
    )
}

/// [`approx_stability`] for a candidate of a row (the fingers before the last fixed): the
/// terms of the vertices whose neighbours are all before the last finger (`1..nf - 2`)
/// are the row's, found at its first candidate (`row`); the same terms, summed in the
/// same order.
#[inline]
fn approx_stability_in_row(p: &[Point], row: &mut RowAngles) -> Option<(f64, f64)> {
    let nf = p.len();
    let (bar, _) = stability_constants(nf);
    let fixed = 1..nf.saturating_sub(2);
    if !row.ready {
        row.defined = true;
        for i in fixed.clone() {
            match approx_vertex_term(p, i, bar) {
                Some(t) => row.terms[i] = t,
                None => row.defined = false,
            }
        }
        row.ready = true;
    }
    if !row.defined {
        return None;
    }
    let mut sum = 0.0;
    for i in 0..nf {
        sum += if fixed.contains(&i) {
            row.terms[i]
        } else {
            approx_vertex_term(p, i, bar)?
        };
    }
    Some(approx_stability_of_sum(sum, nf))
}

/// A row's vertex terms of [`approx_stability_in_row`] (`ready` once found; `defined`
/// unless one of them is undefined).
struct RowAngles {
    terms: [f64; MAX_FINGERS],
    ready: bool,
    defined: bool,
}

impl Default for RowAngles {
    fn default() -> Self {
        RowAngles {
            terms: [0.0; MAX_FINGERS],
            ready: false,
            defined: true,
        }
    }
}

/// Any dimension, finger count and contact model: the reference definitions (SVDs of the
/// dense `G` and `B`) for every value it returns. Pass 1 and pass 2 first bracket the
/// singular values from the Gram matrices (`spectrum.rs`, a few hundred flops) and
/// run the SVDs only for candidates whose brackets could move the bounds or reach the
/// threshold.
pub struct GenericKernel<'a> {
    s: &'a Sampled,
    blocks: &'a Blocks,
}

impl<'a> GenericKernel<'a> {
    /// A kernel over `s`.
    pub fn new(s: &'a Sampled) -> Self {
        GenericKernel {
            s,
            blocks: s.blocks(),
        }
    }

    /// The positions into `p[..nf]` and the averaged uncertainty index, `None` when two
    /// contacts coincide. (Into the caller's array: returned by value, the array is a
    /// memcpy per candidate.)
    #[inline]
    fn gather(&self, digits: &[usize], p: &mut [Point; MAX_FINGERS]) -> Option<f64> {
        let nf = self.s.fingers();
        let mut unc = 0.0;
        for f in 0..nf {
            p[f] = self.s.points[f][digits[f]];
            unc += self.s.uncertainty[f][digits[f]];
        }
        if self.s.coincide(&p[..nf]) {
            return None;
        }
        Some(unc / nf as f64)
    }

    /// The candidate's normals (for the models that use them).
    #[inline]
    fn normals(&self, digits: &[usize]) -> Option<[Point; MAX_FINGERS]> {
        let all = self.s.normals.as_ref()?;
        let mut n = [[0.0; 3]; MAX_FINGERS];
        for (f, &j) in digits.iter().enumerate() {
            n[f] = all[f][j];
        }
        Some(n)
    }

    /// Planar point contacts with friction: the closed forms apply.
    #[inline]
    fn closed_form(&self) -> bool {
        self.s.normals.is_none() && self.s.dim == Dim::Planar
    }

    /// Coordinate arrays of planar positions.
    #[inline]
    fn xy(p: &[Point]) -> ([f64; MAX_FINGERS], [f64; MAX_FINGERS]) {
        let mut xs = [0.0; MAX_FINGERS];
        let mut ys = [0.0; MAX_FINGERS];
        for (f, q) in p.iter().enumerate() {
            (xs[f], ys[f]) = (q[0], q[1]);
        }
        (xs, ys)
    }

    /// The exact stability index ([`Kernel::raw`]'s).
    #[inline]
    fn stability_of(&self, p: &[Point]) -> f64 {
        if self.closed_form() {
            let (xs, ys) = Self::xy(p);
            planar_stability(&xs[..p.len()], &ys[..p.len()])
        } else {
            stability(p)
        }
    }

    /// The stability index within an error, `(value, err)`: the exact value (`err` 0)
    /// where no approximation applies.
    #[inline]
    fn stability_bracket(&self, p: &[Point], row: Option<&mut RowAngles>) -> (f64, f64) {
        if !self.closed_form() {
            let approx = match row {
                Some(row) => approx_stability_in_row(p, row),
                None => approx_stability(p),
            };
            if let Some(v) = approx {
                return v;
            }
        }
        (self.stability_of(p), 0.0)
    }

    /// Whether the candidate's matrix of this kind is singular for a reason that fixes its
    /// index exactly: structurally for every candidate (docs/performance.md, section 9), or
    /// by [`Blocks::repeated_lines`] for this one; the same rules as
    /// [`singular_extremes`], without its SVD.
    #[inline]
    fn singular_at(&self, kind: Mapping, digits: &[usize]) -> bool {
        self.blocks.structurally_singular(kind) || self.blocks.repeated_lines(kind, digits)
    }

    /// The exact `(force_ratio, task_isotropy)` ([`Kernel::raw`]'s).
    #[inline]
    fn exact_grasp(&self, digits: &[usize], p: &[Point], n: Option<&[Point]>) -> (f64, f64) {
        if self.closed_form() {
            let (xs, ys) = Self::xy(p);
            planar::grasp_indices(&xs[..p.len()], &ys[..p.len()])
        } else if self.singular_at(Mapping::Grasp, digits) {
            force_and_task(0.0, 1.0)
        } else {
            let g = grasp_matrix_model(p, n, self.s.dim, self.s.contact);
            let (lo, hi) = singular_extremes(g);
            force_and_task(lo, hi)
        }
    }

    /// The exact `stiffness_isotropy` ([`Kernel::raw`]'s).
    #[inline]
    fn exact_stiffness(&self, digits: &[usize], p: &[Point], n: Option<&[Point]>) -> f64 {
        if self.closed_form() {
            let (xs, ys) = Self::xy(p);
            planar_stiffness(&xs[..p.len()], &ys[..p.len()])
        } else if self.singular_at(Mapping::Stiffness, digits) {
            0.0
        } else {
            let b = stiffness_matrix_model(p, n, self.s.dim, self.s.contact);
            let (lo, hi) = singular_extremes(b);
            ratio(lo, hi)
        }
    }

    /// [`Blocks::decide`] for the candidate's matrix of this kind, from the row's `lead`
    /// sum where given ([`Blocks::decide_after`]: the same Gram matrix).
    #[inline]
    fn decide_kind(
        &self,
        kind: Mapping,
        digits: &[usize],
        need: Option<SingularLimits>,
        lead: Option<&mut LeadGram>,
    ) -> Option<(Decision, f64)> {
        match lead {
            Some(lead) => {
                if !lead.ready {
                    let last = digits.len() - 1;
                    self.blocks.lead_gram(kind, &digits[..last], &mut lead.sum);
                    lead.ready = true;
                }
                self.blocks.decide_after(kind, digits, &lead.sum, need)
            }
            None => self.blocks.decide(kind, digits, need),
        }
    }

    /// Whether `force_ratio` and `task_isotropy` certainly cannot move `bounds` ([`Bounds::cannot_move`]):
    /// one Gram matrix of `G`, a single-factorization test, then its brackets
    /// ([`Blocks::decide`]; with `lead`, from a row's sum of the Gram tables before the
    /// last finger).
    #[inline]
    fn grasp_inside(&self, digits: &[usize], bounds: &Bounds, lead: Option<&mut LeadGram>) -> bool {
        match self.decide_kind(Mapping::Grasp, digits, Self::grasp_need(bounds), lead) {
            Some((Decision::Certain, _)) => true,
            Some((Decision::Brackets(g), cut)) => {
                let [force, task] = grasp_intervals(g, cut);
                bounds.cannot_move(2, force.0, force.1) && bounds.cannot_move(3, task.0, task.1)
            }
            None => false,
        }
    }

    /// What the grasp matrix's singular values must satisfy for `force_ratio` and
    /// `task_isotropy` to certainly leave `bounds` unchanged (`None` before the bounds hold
    /// a finite force ratio).
    #[inline]
    fn grasp_need(bounds: &Bounds) -> Option<SingularLimits> {
        // force = 1 / sigma_min in (min, max); task = sigma_min / sigma_max in (min, max).
        let need = SingularLimits {
            lo_abs: (1.0 / bounds.max[idx::FORCE_RATIO]) * (1.0 + 1e-15),
            hi_abs: (1.0 / bounds.min[idx::FORCE_RATIO]) * (1.0 - 1e-15),
            lo_rel: bounds.min[idx::TASK_ISOTROPY],
            hi_rel: bounds.max[idx::TASK_ISOTROPY],
            any: false,
        };
        need.lo_abs.is_finite().then_some(need)
    }

    /// What the stiffness mapping's singular values must satisfy for `stiffness_isotropy`
    /// to certainly leave `bounds` unchanged (the test is strict: it implies [`Bounds::cannot_move`]).
    #[inline]
    fn stiffness_need(bounds: &Bounds) -> SingularLimits {
        SingularLimits {
            lo_abs: 0.0,
            hi_abs: f64::INFINITY,
            lo_rel: bounds.min[idx::STIFFNESS_ISOTROPY],
            hi_rel: bounds.max[idx::STIFFNESS_ISOTROPY],
            any: false,
        }
    }

    /// Whether `stiffness_isotropy` certainly cannot move `bounds`, as
    /// [`GenericKernel::grasp_inside`].
    #[inline]
    fn stiffness_inside(
        &self,
        digits: &[usize],
        bounds: &Bounds,
        lead: Option<&mut LeadGram>,
    ) -> bool {
        let need = Self::stiffness_need(bounds);
        match self.decide_kind(Mapping::Stiffness, digits, Some(need), lead) {
            Some((Decision::Certain, _)) => true,
            Some((Decision::Brackets(b), cut)) => {
                let si = ratio_interval(b, cut);
                bounds.cannot_move(4, si.0, si.1)
            }
            None => false,
        }
    }

    /// Whether the single-factorization test shows a composite term of the candidate's
    /// matrix of this kind certainly at most the threshold: `sigma_min < sigma` or
    /// `sigma_min < ratio sigma_max` (0: no such alternative; `false` for neither).
    #[inline]
    fn term_certain(&self, kind: Mapping, digits: &[usize], sigma: f64, ratio: f64) -> bool {
        let need = SingularLimits {
            lo_abs: 0.0,
            lo_rel: 0.0,
            hi_abs: sigma,
            hi_rel: ratio,
            any: true,
        };
        (sigma > 0.0 || ratio > 0.0) && self.blocks.certain(kind, digits, need) == Some(true)
    }

    /// The smallest upper bound of the composite's terms of the candidate's matrix of this
    /// kind, from its brackets (`None`: nothing known).
    #[inline]
    fn term_brackets(&self, kind: Mapping, digits: &[usize], scorer: &Scorer) -> Option<f64> {
        let upper = |k: usize, v: f64| {
            if scorer.used(k) {
                scorer.weighted(k, scorer.normalize_one(k, v)) * (1.0 + MARGIN) + MARGIN
            } else {
                f64::INFINITY
            }
        };
        let (m, cut) = self.blocks.brackets(kind, digits)?;
        Some(match kind {
            Mapping::Grasp => {
                let [force, task] = grasp_intervals(m, cut);
                upper(2, force.0).min(upper(3, task.1))
            }
            Mapping::Stiffness => upper(4, ratio_interval(m, cut).1),
        })
    }

    /// [`Kernel::include_some`], with `angles` the row's stability terms (if in a row),
    /// `grasp_singular()` [`GenericKernel::singular_at`] for the candidate's grasp matrix, and
    /// `grasp_settled(bounds)` and `stiffness_settled(bounds)` the tests that the grasp
    /// matrix's indices and the stiffness isotropy cannot move `bounds` (they may compute
    /// more than asked; the exact values otherwise).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn include_with(
        &self,
        digits: &[usize],
        bounds: &mut Bounds,
        wanted: &[bool; N_INDICES],
        angles: Option<&mut RowAngles>,
        grasp_singular: impl FnOnce() -> bool,
        grasp_settled: impl FnOnce(&Bounds) -> bool,
        stiffness_settled: impl FnOnce(&Bounds) -> bool,
    ) -> bool {
        let mut p = [[0.0; 3]; MAX_FINGERS];
        let Some(unc) = self.gather(digits, &mut p) else {
            return false;
        };
        let nf = self.s.fingers();
        if wanted[idx::STABILITY] {
            // The exact angles only when the bracket could move the bounds.
            let (v, err) = self.stability_bracket(&p[..nf], angles);
            if err == 0.0 {
                bounds.include_one(0, v);
            } else if !bounds.cannot_move(0, v - err, v + err) {
                bounds.include_one(0, self.stability_of(&p[..nf]));
            }
        }
        bounds.include_one(1, unc);
        // The exact values only where the tests and brackets cannot rule out a change of
        // the bounds (and the normals they need only then: a copy of `MAX_FINGERS`).
        let p = &p[..nf];
        if (wanted[idx::FORCE_RATIO] || wanted[idx::TASK_ISOTROPY])
            && (grasp_singular() || !grasp_settled(bounds))
        {
            let normals = self.normals(digits);
            let n = normals.as_ref().map(|n| &n[..nf]);
            let (force, task) = self.exact_grasp(digits, p, n);
            bounds.include_one(2, force);
            bounds.include_one(3, task);
        }
        // (The stiffness mapping's test first, its repeated lines only where that fails:
        // a matrix singular by them is settled by the test as any other whose isotropy
        // cannot move the bounds, and its exact value applies the rule.)
        if wanted[idx::STIFFNESS_ISOTROPY]
            && (self.blocks.structurally_singular(Mapping::Stiffness) || !stiffness_settled(bounds))
        {
            let normals = self.normals(digits);
            let n = normals.as_ref().map(|n| &n[..nf]);
            bounds.include_one(4, self.exact_stiffness(digits, p, n));
        }
        true
    }

    /// [`stability_interval`] over a row: the fingers before the last at the samples
    /// `prefix`, the last finger's samples `last` within their largest distance of the
    /// middle one.
    fn row_stability(&self, prefix: &[usize], last: std::ops::Range<usize>) -> (f64, f64) {
        let nf = prefix.len() + 1;
        let mut c = [[0.0; 3]; MAX_FINGERS];
        let mut rp = [0.0; MAX_FINGERS];
        for (f, &j) in prefix.iter().enumerate() {
            c[f] = self.s.points[f][j];
        }
        let (mid, r) = self.s.spread(nf - 1, last);
        c[nf - 1] = self.s.points[nf - 1][mid];
        rp[nf - 1] = r * (1.0 + RADIUS_MARGIN);
        stability_interval(&c[..nf], &rp[..nf])
    }

    /// [`Kernel::include_cell`] along rows of the cell (the last finger's samples): with the
    /// test of [`rows`] for the mappings whose Gram matrices have the column layout with `M`
    /// rows per contact (the stiffness mapping where `stiffness_rows`, the grasp matrix
    /// where `GRASP_ROWS`), and the row's sum of the Gram tables before the last finger
    /// ([`LeadGram`]) for those with the row layout.
    fn include_rows<const P: usize, const M: usize, const GRASP_ROWS: bool>(
        &self,
        lo: &[usize],
        hi: &[usize],
        bounds: &mut Bounds,
        wanted: &[bool; N_INDICES],
        stiffness_rows: bool,
    ) -> u64 {
        let nf = lo.len();
        let last = nf - 1;
        // The rows of each mapping whose Gram matrices have the column layout (the same
        // `P` and `M` for both: they depend only on `m` and the finger count); the
        // grasp matrix's with frictionless contacts (`m = 1`, `G` 6 x 4 per candidate).
        let mut row =
            stiffness_rows.then(|| rows::Row::<P, M>::new(self.blocks, Mapping::Stiffness, nf));
        // (A compile-time choice: the closure below stays as small as before where the
        // grasp matrix has no rows.)
        let mut grasp_row =
            GRASP_ROWS.then(|| rows::Row::<P, M>::new(self.blocks, Mapping::Grasp, nf));
        let lead_grasp = !GRASP_ROWS && self.blocks.row_layout(Mapping::Grasp);
        let lead_stiffness = !stiffness_rows && self.blocks.row_layout(Mapping::Stiffness);
        let mut shared = RowShared::default();
        let mut excluded = 0;
        each_digits(&lo[..last], &hi[..last], |prefix| {
            let mut digits = [0usize; MAX_FINGERS];
            digits[..last].copy_from_slice(prefix);
            let mut state = rows::RowStart::Untried;
            let mut grasp_state = rows::RowStart::Untried;
            shared.start_row();
            // Stability only where the row's interval (the last finger's samples within
            // their radius of the middle one, the others fixed) could move the bounds.
            let mut wanted = *wanted;
            if wanted[idx::STABILITY] {
                let (lo_s, hi_s) = self.row_stability(prefix, lo[last]..hi[last]);
                wanted[idx::STABILITY] = !bounds.cannot_move(idx::STABILITY, lo_s, hi_s);
            }
            let wanted = &wanted;
            for j in lo[last]..hi[last] {
                digits[last] = j;
                let d = &digits[..nf];
                let at = || (prefix, lo[last]..hi[last]);
                let grasp = |b: &Bounds| {
                    grasp_row.as_mut().filter(|_| GRASP_ROWS).is_some_and(|g| {
                        g.settles_started(&mut grasp_state, self.blocks, at(), j, || {
                            Self::grasp_need(b)
                        })
                    }) || self.grasp_inside(d, b, lead_grasp.then_some(&mut shared.grasp_sum))
                };
                let stiffness = |b: &Bounds| {
                    row.as_mut().is_some_and(|r| {
                        r.settles_started(&mut state, self.blocks, at(), j, || {
                            Some(Self::stiffness_need(b))
                        })
                    }) || self.stiffness_inside(
                        d,
                        b,
                        lead_stiffness.then_some(&mut shared.stiffness_sum),
                    )
                };
                let grasp_singular = || {
                    self.blocks.structurally_singular(Mapping::Grasp)
                        || self
                            .blocks
                            .repeated_lines_in_row(Mapping::Grasp, d, &mut shared.lines)
                };
                let included = self.include_with(
                    d,
                    bounds,
                    wanted,
                    Some(&mut shared.angles),
                    grasp_singular,
                    grasp,
                    stiffness,
                );
                if !included {
                    excluded += 1;
                }
            }
        });
        excluded
    }
}

/// A row's sum of a row-layout mapping's Gram tables over the fingers before the last
/// ([`Blocks::lead_gram`]), formed at the row's first test of that mapping (`ready`).
#[derive(Default)]
struct LeadGram {
    sum: Vec<f64>,
    ready: bool,
}

/// What the candidates of a row share and find at its first candidate that needs it: the
/// Gram sums of the row-layout mappings, the grasp matrix's line classes and the stability
/// bracket's terms of the fingers before the last. Each is found again after
/// [`RowShared::start_row`].
#[derive(Default)]
struct RowShared {
    grasp_sum: LeadGram,
    stiffness_sum: LeadGram,
    lines: RowLines,
    angles: RowAngles,
}

impl RowShared {
    /// A new row: nothing found yet (the buffers are kept).
    fn start_row(&mut self) {
        self.grasp_sum.ready = false;
        self.stiffness_sum.ready = false;
        self.lines.ready = false;
        self.angles.ready = false;
    }
}

impl Kernel for GenericKernel<'_> {
    fn sampled(&self) -> &Sampled {
        self.s
    }

    fn include_some(
        &self,
        digits: &[usize],
        bounds: &mut Bounds,
        wanted: &[bool; N_INDICES],
    ) -> bool {
        self.include_with(
            digits,
            bounds,
            wanted,
            None,
            || self.singular_at(Mapping::Grasp, digits),
            |b| self.grasp_inside(digits, b, None),
            |b| self.stiffness_inside(digits, b, None),
        )
    }

    fn include_cell(
        &self,
        lo: &[usize],
        hi: &[usize],
        bounds: &mut Bounds,
        wanted: &[bool; N_INDICES],
    ) -> u64 {
        let nf = lo.len();
        // The mappings whose tests run along rows: wanted, not structurally singular,
        // with the column layout. (Rows of one candidate share nothing.)
        let along = |kind: Mapping, want: bool| {
            want && !self.blocks.structurally_singular(kind) && rows::applies(self.blocks, kind, nf)
        };
        let want = [
            wanted[idx::FORCE_RATIO] || wanted[idx::TASK_ISOTROPY],
            wanted[idx::STIFFNESS_ISOTROPY],
        ];
        let kinds = [
            along(Mapping::Grasp, want[0]),
            along(Mapping::Stiffness, want[1]),
        ];
        // Or row-layout Gram matrices, whose sums over the fingers before the last the
        // rows share.
        let summed = |kind: Mapping, want: bool| {
            want && !self.blocks.structurally_singular(kind) && self.blocks.row_layout(kind)
        };
        if hi[nf - 1] - lo[nf - 1] < 2 {
            return include_each(self, lo, hi, bounds, wanted);
        }
        if !kinds.contains(&true) {
            if summed(Mapping::Grasp, want[0]) || summed(Mapping::Stiffness, want[1]) {
                // No row factorizations (`P` and `M` unused).
                return self.include_rows::<1, 1, false>(lo, hi, bounds, wanted, false);
            }
            return include_each(self, lo, hi, bounds, wanted);
        }
        let lead = self.blocks.m * (nf - 1);
        rows::with_row_sizes!(
            self.blocks.m,
            lead,
            |P, M| if kinds[0] {
                self.include_rows::<P, M, true>(lo, hi, bounds, wanted, kinds[1])
            } else {
                self.include_rows::<P, M, false>(lo, hi, bounds, wanted, kinds[1])
            },
            include_each(self, lo, hi, bounds, wanted)
        )
    }

    #[inline]
    fn raw(&self, digits: &[usize]) -> Option<Raw> {
        let nf = self.s.fingers();
        let mut p = [[0.0; 3]; MAX_FINGERS];
        let unc = self.gather(digits, &mut p)?;
        let normals = self.normals(digits);
        let (p, n) = (&p[..nf], normals.as_ref().map(|n| &n[..nf]));
        let (force, task) = self.exact_grasp(digits, p, n);
        Some([
            self.stability_of(p),
            unc,
            force,
            task,
            self.exact_stiffness(digits, p, n),
        ])
    }

    fn score_above(&self, digits: &[usize], scorer: &Scorer, threshold: f64) -> Scored {
        let mut p = [[0.0; 3]; MAX_FINGERS];
        let Some(unc) = self.gather(digits, &mut p) else {
            return Scored::Excluded;
        };
        let nf = self.s.fingers();
        // Each term bounds the composite (a minimum) from above: the exact cheap terms
        // first, then the upper bounds of the Jacobian ones.
        let mut best = f64::INFINITY;
        let mut take = |k: usize, v: f64| {
            if scorer.used(k) {
                best = best.min(scorer.weighted(k, scorer.normalize_one(k, v)));
            }
            best > threshold
        };
        // (Stability is minimized: its term is at most the one of its lower bound.)
        if !take(1, unc)
            || (nf >= 3 && {
                let (v, err) = self.stability_bracket(&p[..nf], None);
                !take(0, v - err)
            })
        {
            return Scored::Below;
        }
        // The Jacobian terms. A structurally singular mapping's terms are known exactly
        // (its indices are constant). Then each term certainly at most the threshold by a
        // single-factorization test, and only where neither test settles the candidate
        // the terms' upper bounds from the brackets (several factorizations each): a
        // candidate whose grasp terms are truly above the threshold is most often settled
        // by the test of its stiffness term (docs/performance.md, section 6).
        // So far `best` is the minimum of exact terms and upper bounds of terms, all at
        // least 0: where it is 0, some term is exactly 0 (a non-finite index normalizes to
        // 0), and so is the composite, their minimum; nothing else need be computed.
        let exact_zero = |best: f64| {
            if best <= threshold {
                Some(Scored::Below)
            } else if best == 0.0 {
                Some(Scored::Above(0.0))
            } else {
                None
            }
        };
        // (sigma, ratio) of the grasp terms' test and the stiffness term's ratio, for the
        // mappings whose terms are not known exactly.
        let mut grasp = None;
        if self.singular_at(Mapping::Grasp, digits) {
            let (force, task) = force_and_task(0.0, 1.0);
            for (k, v) in [(2, force), (3, task)] {
                if scorer.used(k) {
                    best = best.min(scorer.weighted(k, scorer.normalize_one(k, v)));
                }
            }
            if let Some(scored) = exact_zero(best) {
                return scored;
            }
        } else if scorer.used(2) || scorer.used(3) {
            let force_t = scorer.cutoff(2, threshold);
            let sigma = force_t.map_or(0.0, |f| (1.0 / f) * (1.0 - 1e-15));
            grasp = Some((sigma, scorer.cutoff(3, threshold).unwrap_or(0.0)));
        }
        let mut stiffness = None;
        if self.singular_at(Mapping::Stiffness, digits) {
            if scorer.used(4) {
                best = best.min(scorer.weighted(4, scorer.normalize_one(4, 0.0)));
            }
            if let Some(scored) = exact_zero(best) {
                return scored;
            }
        } else if scorer.used(4) {
            stiffness = Some((0.0, scorer.cutoff(4, threshold).unwrap_or(0.0)));
        }
        let open = [(Mapping::Grasp, grasp), (Mapping::Stiffness, stiffness)];
        for (kind, limits) in open {
            if limits.is_some_and(|(sigma, ratio)| self.term_certain(kind, digits, sigma, ratio)) {
                // The term is at most the threshold (as an upper bound of 0 would show).
                best = best.min(0.0);
                if best <= threshold {
                    return Scored::Below;
                }
            }
        }
        for (kind, limits) in open {
            if limits.is_some() {
                if let Some(ub) = self.term_brackets(kind, digits, scorer) {
                    best = best.min(ub);
                    if best <= threshold {
                        return Scored::Below;
                    }
                }
            }
        }
        match self.raw(digits) {
            None => Scored::Excluded,
            Some(raw) => match scorer.score_above(&raw, threshold) {
                Some(s) => Scored::Above(s),
                None => Scored::Below,
            },
        }
    }
}

/// Planar point contacts with friction and `NF` fingers: per-finger coordinate tables and
/// the closed forms, fully unrolled.
pub struct PlanarKernel<'a, const NF: usize> {
    s: &'a Sampled,
    /// Per finger, per sample: `(x, y, uncertainty term)`, one lookup per contact.
    table: Vec<Vec<[f64; 3]>>,
}

impl<'a, const NF: usize> PlanarKernel<'a, NF> {
    /// A kernel over `s`, which must be planar with `NF` fingers (else `None`).
    pub fn new(s: &'a Sampled) -> Option<Self> {
        if s.dim != Dim::Planar || s.fingers() != NF || s.contact != ContactModel::PointFriction {
            return None;
        }
        let table = s
            .points
            .iter()
            .zip(&s.uncertainty)
            .map(|(pts, unc)| pts.iter().zip(unc).map(|(p, &u)| [p[0], p[1], u]).collect())
            .collect();
        Some(PlanarKernel { s, table })
    }

    #[inline]
    fn gather(&self, digits: &[usize]) -> Option<([f64; NF], [f64; NF], f64)> {
        let mut x = [0.0; NF];
        let mut y = [0.0; NF];
        let mut unc = 0.0;
        for f in 0..NF {
            let [px, py, u] = self.table[f][digits[f]];
            x[f] = px;
            y[f] = py;
            unc += u;
        }
        for &(a, b) in &self.s.close_pairs {
            let (dx, dy) = (x[a] - x[b], y[a] - y[b]);
            if (dx * dx + dy * dy).sqrt() < COINCIDENCE_TOLERANCE {
                return None;
            }
        }
        Some((x, y, unc / NF as f64))
    }
}

impl<const NF: usize> Kernel for PlanarKernel<'_, NF> {
    fn sampled(&self) -> &Sampled {
        self.s
    }

    #[inline]
    fn raw(&self, digits: &[usize]) -> Option<Raw> {
        let (x, y, unc) = self.gather(digits)?;
        let (force, task) = planar::grasp_indices(&x, &y);
        Some([
            planar_stability(&x, &y),
            unc,
            force,
            task,
            planar_stiffness(&x, &y),
        ])
    }

    #[inline]
    fn include_some(
        &self,
        digits: &[usize],
        bounds: &mut Bounds,
        wanted: &[bool; N_INDICES],
    ) -> bool {
        let Some((x, y, unc)) = self.gather(digits) else {
            return false;
        };
        if wanted[idx::FORCE_RATIO] || wanted[idx::TASK_ISOTROPY] {
            let (force, task) = planar::grasp_indices(&x, &y);
            bounds.include_one(2, force);
            bounds.include_one(3, task);
        }
        // Stability: skip the exact angles when a cheap bracket cannot move the bounds.
        let skip = !wanted[idx::STABILITY]
            || (NF == 3 && {
                let (v, err) = approx_triangle_stability(&x, &y);
                bounds.cannot_move(0, v - err, v + err)
            });
        if !skip {
            bounds.include_one(0, planar_stability(&x, &y));
        }
        bounds.include_one(1, unc);
        if wanted[idx::STIFFNESS_ISOTROPY] {
            match planar::stiffness_secular(&x, &y) {
                Some(sec) => {
                    let (lo, hi) = sec.bounds();
                    if !bounds.cannot_move(4, lo, hi) {
                        bounds.include_one(4, sec.solve());
                    }
                }
                None => bounds.include_one(4, planar_stiffness(&x, &y)),
            }
        }
        true
    }

    #[inline]
    fn score_above(&self, digits: &[usize], scorer: &Scorer, threshold: f64) -> Scored {
        let Some((x, y, unc)) = self.gather(digits) else {
            return Scored::Excluded;
        };
        // Cheapest first; each term is the exact term of the composite's minimum, so the
        // running minimum only falls and stopping at `<= threshold` is exact.
        let mut best = f64::INFINITY;
        let mut take = |k: usize, v: f64| {
            if scorer.used(k) {
                best = best.min(scorer.weighted(k, scorer.normalize_one(k, v)));
            }
            best > threshold
        };
        let (force, task) = planar::grasp_indices(&x, &y);
        let cheap = [(1, unc), (2, force), (3, task)];
        // Weight-1 terms need no powf: take them first.
        for unit in [true, false] {
            for &(k, v) in &cheap {
                if scorer.unit_weight(k) == unit && !take(k, v) {
                    return Scored::Below;
                }
            }
        }
        if !take(0, planar_stability(&x, &y)) {
            return Scored::Below;
        }
        if !take(4, planar_stiffness(&x, &y)) {
            return Scored::Below;
        }
        Scored::Above(best)
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::model::composite::{Bounds, Scorer};
    use crate::model::geometry::{Region, Segment};
    use crate::model::problem::{Problem, Task};

    /// Uniform numbers in `[-0.5, 0.5)` from an xorshift generator seeded with `state`.
    fn uniform(mut state: u64) -> impl FnMut() -> f64 {
        move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        }
    }

    /// Caps of five random points on a sphere of 4 cm about `dirs`, their normals inward
    /// (`tilt` 0: radial; else tilted off the radial direction by about that much, lines of
    /// action that do not meet at one point).
    fn point_caps(next: &mut impl FnMut() -> f64, tilt: f64) -> Vec<Region> {
        let dirs = [
            [1.0, 0.2, 0.1],
            [-1.0, -0.1, 0.2],
            [0.1, 1.0, -0.2],
            [-0.2, -0.3, -1.0],
        ];
        dirs.iter()
            .map(|d| {
                let (mut points, mut normals) = (Vec::new(), Vec::new());
                for _ in 0..5 {
                    let u: Vec<f64> = d.iter().map(|a| a + 0.6 * next()).collect();
                    let l = u.iter().map(|a| a * a).sum::<f64>().sqrt();
                    points.push([0.04 * u[0] / l, 0.04 * u[1] / l, 0.04 * u[2] / l]);
                    if tilt == 0.0 {
                        normals.push([-u[0] / l, -u[1] / l, -u[2] / l]);
                    } else {
                        let v: Vec<f64> = u.iter().map(|a| a + tilt * next()).collect();
                        let m = v.iter().map(|a| a * a).sum::<f64>().sqrt();
                        normals.push([-v[0] / m, -v[1] / m, -v[2] / m]);
                    }
                }
                Region::Points {
                    points,
                    normals: Some(normals),
                    reference: None,
                }
            })
            .collect()
    }

    /// Segments with normals, one per face of a box.
    fn faces(ends: [([f64; 3], [f64; 3], [f64; 3]); 4]) -> Vec<Region> {
        ends.iter()
            .map(|&(a, b, n)| Region::Segment(Segment::new(a, b).with_normal(n)))
            .collect()
    }

    /// The samples of candidate `i` of four fingers of five samples each.
    fn digits_of(i: u64) -> [usize; MAX_FINGERS] {
        let mut d = [0usize; MAX_FINGERS];
        let mut r = i;
        for f in (0..4).rev() {
            d[f] = (r % 5) as usize;
            r /= 5;
        }
        d
    }

    /// The scorer of `task` over every candidate's exact raw values (four fingers of five
    /// samples), and each candidate's exact composite (`None`: excluded).
    fn exact_scores(kern: &GenericKernel, task: &Task) -> (Scorer, Vec<Option<f64>>) {
        let count = kern.sampled().counts.iter().product::<usize>() as u64;
        let mut bounds = Bounds::default();
        for i in 0..count {
            if let Some(raw) = kern.raw(&digits_of(i)[..4]) {
                bounds.include(&raw);
            }
        }
        let scorer = Scorer::new(bounds, task, 4).unwrap();
        let exact = (0..count)
            .map(|i| kern.raw(&digits_of(i)[..4]).map(|raw| scorer.score(&raw)))
            .collect();
        (scorer, exact)
    }

    /// Asserts that [`GenericKernel::score_above`] at threshold `t` gives for candidate `i`
    /// what its exact composite `exact` does, bit for bit.
    fn assert_scored_exactly(
        kern: &GenericKernel,
        scorer: &Scorer,
        i: u64,
        exact: Option<f64>,
        t: f64,
    ) {
        let want = match exact {
            None => Scored::Excluded,
            Some(c) if c > t => Scored::Above(c),
            Some(_) => Scored::Below,
        };
        let got = kern.score_above(&digits_of(i)[..4], scorer, t);
        let same = match (got, want) {
            (Scored::Above(a), Scored::Above(b)) => a.to_bits() == b.to_bits(),
            (a, b) => a == b,
        };
        assert!(same, "candidate {i} at {t:e}: {got:?}, exactly {want:?}");
    }

    /// [`GenericKernel::score_above`] gives the exact path's answer, bit for bit, where a
    /// term is exactly 0 and it stops early: frictionless contacts with radial normals on
    /// a sphere (`G` singular by its pattern, every composite 0) and point contacts on
    /// opposite faces of a box (`B` singular by repeated lines for some candidates), at
    /// thresholds below, at and above 0.
    #[test]
    fn early_zero_scores_are_exact() {
        let mut next = uniform(0x2545_f491_4f6c_dd1d);
        let radial = Problem::new(Dim::Spatial, point_caps(&mut next, 0.0), vec![5; 4])
            .unwrap()
            .with_contact(ContactModel::Frictionless)
            .unwrap();
        let boxed = faces([
            ([-0.05, -0.03, 0.0], [-0.05, 0.03, 0.0], [1.0, 0.0, 0.0]),
            ([0.05, -0.03, 0.0], [0.05, 0.03, 0.0], [-1.0, 0.0, 0.0]),
            ([-0.03, 0.05, 0.01], [0.03, 0.05, 0.01], [0.0, -1.0, 0.0]),
            ([-0.03, -0.05, 0.01], [0.03, -0.05, 0.01], [0.0, 1.0, 0.0]),
        ]);
        let boxed = Problem::new(Dim::Spatial, boxed, vec![5; 4]).unwrap();
        let task = Task::new(&[1.0; N_INDICES]).unwrap();
        let mut zeros = 0;
        for problem in [radial, boxed] {
            let s = Sampled::new(&problem).unwrap();
            let kern = GenericKernel::new(&s);
            let (scorer, exact) = exact_scores(&kern, &task);
            for (i, &c) in exact.iter().enumerate() {
                zeros += (c == Some(0.0)) as usize;
                for t in [f64::NEG_INFINITY, -1e-300, 0.0, 0.5] {
                    assert_scored_exactly(&kern, &scorer, i as u64, c, t);
                }
            }
        }
        assert!(zeros > 625, "{zeros} composites of exactly 0");
    }

    /// [`GenericKernel::score_above`] gives the exact path's answer, bit for bit, at
    /// thresholds at and just below the candidates' own composites (where the term tests
    /// of `G` and `B` and their brackets decide the closest calls): point contacts and soft
    /// fingers on box faces and on random point caps, every index weighted.
    #[test]
    fn scores_at_the_candidates_own_composites_are_exact() {
        let mut next = uniform(0x9e37_79b9_7f4a_7c15);
        let boxed = faces([
            ([-0.05, -0.03, 0.0], [-0.05, 0.03, 0.02], [1.0, 0.0, 0.0]),
            ([0.05, -0.03, 0.01], [0.05, 0.03, 0.0], [-1.0, 0.0, 0.0]),
            ([-0.03, 0.05, 0.01], [0.03, 0.05, -0.01], [0.0, -1.0, 0.0]),
            ([-0.03, -0.05, 0.0], [0.03, -0.05, 0.01], [0.0, 1.0, 0.0]),
        ]);
        let caps = point_caps(&mut next, 0.2);
        let mut problems = Vec::new();
        for regions in [boxed, caps] {
            for contact in [ContactModel::PointFriction, ContactModel::SoftFinger] {
                let p = Problem::new(Dim::Spatial, regions.clone(), vec![5; 4]).unwrap();
                problems.push(p.with_contact(contact).unwrap());
            }
        }
        let task = Task::new(&[1.0, 0.7, 1.3, 0.9, 1.1][..N_INDICES]).unwrap();
        let mut decided = 0;
        for problem in problems {
            let s = Sampled::new(&problem).unwrap();
            let kern = GenericKernel::new(&s);
            let (scorer, exact) = exact_scores(&kern, &task);
            let mut levels: Vec<f64> = exact.iter().flatten().copied().collect();
            levels.sort_by(f64::total_cmp);
            let picks: Vec<f64> = [0.5, 0.9, 0.97, 0.995, 1.0]
                .iter()
                .map(|q| levels[((levels.len() - 1) as f64 * q) as usize])
                .collect();
            for (i, &c) in exact.iter().enumerate().step_by(3) {
                let own = c.into_iter().flat_map(|c| [c, c.next_down()]);
                for t in picks.iter().copied().chain(own) {
                    assert_scored_exactly(&kern, &scorer, i as u64, c, t);
                    decided += 1;
                }
            }
        }
        assert!(decided > 4 * 200 * 5, "{decided} decisions");
    }

    /// The approximate stability index is within its stated error of the exact one on
    /// random polygons of three to six contacts, planar and spatial, and undefined where
    /// the exact one is.
    #[test]
    fn approximate_stability_is_within_its_error() {
        let mut next = uniform(0x9e37_79b9_7f4a_7c15);
        let mut worst = 0.0f64;
        for t in 0..20_000 {
            let nf = 3 + t % 4;
            let z = (t % 2) as f64;
            let p: Vec<Point> = (0..nf)
                .map(|_| [0.1 * next(), 0.1 * next(), 0.1 * z * next()])
                .collect();
            let exact = stability(&p);
            let (v, err) = approx_stability(&p).unwrap();
            assert!(
                (v - exact).abs() <= err,
                "{p:?}: {v} vs {exact} (err {err:e})"
            );
            worst = worst.max((v - exact).abs() / err);
        }
        // Not the exact value under another name.
        assert!(worst > 1e-3, "worst {worst:e} of the error");
        let repeated = [[0.0; 3], [0.0; 3], [1.0, 0.0, 0.0]];
        assert!(approx_stability(&repeated).is_none() && stability(&repeated).is_nan());
    }

    /// A row's stability interval ([`GenericKernel::row_stability`]) holds the stability
    /// index of every candidate of the row as the kernel computes it, for every range of
    /// the last finger's samples, on random point clouds of 3 to 5 fingers.
    #[test]
    fn row_stability_holds_the_rows_candidates() {
        use crate::model::geometry::Region;
        use crate::model::problem::Problem;
        let mut next = uniform(0x7a3c_19e2_5d40_b6f1);
        let mut checked = 0;
        for t in 0..9 {
            let nf = 3 + t % 3;
            let n = 5;
            let regions = (0..nf)
                .map(|f| {
                    let angle = f as f64 * std::f64::consts::TAU / nf as f64;
                    let (cx, cy) = (0.05 * angle.cos(), 0.05 * angle.sin());
                    let spread = if t % 2 == 0 { 0.01 } else { 0.04 };
                    Region::Points {
                        points: (0..n)
                            .map(|_| [cx + spread * next(), cy + spread * next(), spread * next()])
                            .collect(),
                        normals: Some(vec![[-angle.cos(), -angle.sin(), 0.0]; n]),
                        reference: None,
                    }
                })
                .collect();
            let problem = Problem::new(Dim::Spatial, regions, vec![n; nf]).unwrap();
            let s = Sampled::new(&problem).unwrap();
            let kern = GenericKernel::new(&s);
            let lo = vec![0; nf - 1];
            let hi = vec![n; nf - 1];
            each_digits(&lo, &hi, |prefix| {
                for a in 0..n {
                    for z in a + 1..=n {
                        let (i_lo, i_hi) = kern.row_stability(prefix, a..z);
                        for j in a..z {
                            let mut d = prefix.to_vec();
                            d.push(j);
                            let v = kern.raw(&d).unwrap()[idx::STABILITY];
                            assert!(
                                v.is_nan() || (i_lo <= v && v <= i_hi),
                                "{v} not in [{i_lo}, {i_hi}] for {d:?} in {a}..{z}"
                            );
                            checked += 1;
                        }
                    }
                }
            });
        }
        assert!(checked > 30_000, "{checked}");
    }

    /// Along a row (the fingers before the last fixed), the row's cached vertex terms give
    /// [`approx_stability`]'s value to the bit, undefined rows included.
    #[test]
    fn row_stability_is_the_candidates() {
        let mut next = uniform(0x51ab_1e5e_ed00_0001);
        let mut rows = 0;
        for t in 0..3_000 {
            let nf = 3 + t % 4;
            let mut p: Vec<Point> = (0..nf)
                .map(|_| [0.1 * next(), 0.1 * next(), 0.1 * next()])
                .collect();
            if t % 50 == 0 {
                // An undefined vertex among the row's own (two fixed contacts coincide).
                p[1] = p[0];
            }
            let mut row = RowAngles::default();
            for _ in 0..5 {
                p[nf - 1] = [0.1 * next(), 0.1 * next(), 0.1 * next()];
                let whole = approx_stability(&p).map(|(v, e)| (v.to_bits(), e.to_bits()));
                let in_row =
                    approx_stability_in_row(&p, &mut row).map(|(v, e)| (v.to_bits(), e.to_bits()));
                assert_eq!(whole, in_row, "{p:?}");
            }
            rows += usize::from(row.ready);
        }
        assert_eq!(rows, 3_000);
    }
}
