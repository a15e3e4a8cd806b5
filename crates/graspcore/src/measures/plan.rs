//! Classical measures in the streaming two-pass search: planning with a task that
//! weights measures beside the five indices, or requires force closure, in memory independent
//! of the candidate count.
//!
//! Start at [`plan_measured`]. Pass 1 evaluates, for every candidate, its raw indices
//! ([`Kernel::raw`], exactly as the index search's `keep = all` table) and the measures the
//! task wants ([`MeasuredTask::wanted`], by the per-grasp function of [`super::evaluate`]), and
//! reduces [`MeasuredBounds`]: the bounds of every index and measure over the kept candidates
//! (scored, and force closure when required), the excluded and not-force-closure counts. Pass
//! 2 evaluates again, normalizes against those bounds, scores with [`MeasuredScorer`] and
//! keeps a top-k. Min, max, counts and the top-k merge are exact, so the plan is the same, bit
//! for bit, for any number of threads and (through [`measured_bounds_in_range`],
//! [`measured_top_in_range`] and [`measured_assemble`]) any cut of `0..count` into ranges.
//!
//! The values are those graspidx's former Python composite computed (a `keep = all` search,
//! the measures of every scored candidate at its region samples' normals, NumPy
//! normalization and `min(norm ** w)`): the same normalization as [`crate::Scorer`] and the
//! same powers as NumPy's `**` ([`numpy_power`]).

use super::{default_torque_scale, one, Measure, MeasureParams, MEASURES};
use crate::error::{problem_err, GraspError, Result};
use crate::kernel::candidates::{GenericKernel, Kernel, PlanarKernel};
use crate::kernel::sampled::Sampled;
use crate::model::composite::{normalize_against, span_of, Bounds};
use crate::model::contact::ContactModel;
use crate::model::geometry::{norm, Dim, Point, Region};
use crate::model::indices::{Raw, DIRECTIONS, N_INDICES};
use crate::model::problem::{check_weights, Problem, MAX_FINGERS};
use crate::search::shards::{check_range, RangeTop};
use crate::search::{
    check_all_size, merge_top, with_kernel, with_threads, Candidate, Keep, Observer, Progress,
    SearchOptions, TopK, CHUNK,
};
use rayon::prelude::*;

/// Number of measures.
const NM: usize = MEASURES.len();

/// Whether measure `m` needs every contact's normal under contact model `contact`: the
/// wrench-space measures always ([`Measure::needs_normals`]), the singular-value measures
/// ([`Measure::MinSingular`], [`Measure::EllipsoidVolume`]) when the model's `G` uses normals.
pub fn measure_needs_normals(m: Measure, contact: ContactModel) -> bool {
    m.needs_normals()
        || (contact.needs_normals() && matches!(m, Measure::MinSingular | Measure::EllipsoidVolume))
}

/// Whether the measures `which` need contact normals under `contact`: the one rule of
/// [`super::evaluate`], the planner and the Python layer.
pub fn measures_need_normals(which: &[Measure], contact: ContactModel) -> bool {
    which.iter().any(|&m| measure_needs_normals(m, contact))
}

/// `v ^ w` as NumPy's `v ** w` computes it for a float64 array and a scalar weight: `v * v`
/// for `w = 2`, `sqrt(v)` for `w = 0.5` (NumPy's fast paths), else `powf`.
#[inline]
pub fn numpy_power(v: f64, w: f64) -> f64 {
    if w == 1.0 {
        v
    } else if w == 2.0 {
        v * v
    } else if w == 0.5 {
        v.sqrt()
    } else {
        v.powf(w)
    }
}

/// A task with classical measures: the five index weights (which may all be 0), measure
/// weights, the friction cones' parameters and whether force closure is required.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasuredTask {
    weights: [f64; N_INDICES],
    /// Weight of each measure in [`MEASURES`] order; `None` when not in the task.
    measures: [Option<f64>; NM],
    friction: f64,
    cone_edges: usize,
    torque_scale: Option<f64>,
    require_force_closure: bool,
}

impl MeasuredTask {
    /// A task of index `weights` (5, finite, `>= 0`) and `(measure, weight)` pairs (finite,
    /// `>= 0`; a weight of 0 evaluates and reports the measure without ranking by it), with
    /// friction 0.5, 8 cone edges, the default torque scale and no force-closure requirement.
    ///
    /// # Errors
    /// [`GraspError::InvalidTask`] for a wrong number of weights, a negative or non-finite
    /// weight, a measure listed twice, or no positive weight at all.
    pub fn new(weights: &[f64], measures: &[(Measure, f64)]) -> Result<Self> {
        let bad = |m: String| Err(GraspError::InvalidTask(m));
        let w = check_weights(weights)?;
        let mut m = [None; NM];
        for &(name, v) in measures {
            if !v.is_finite() || v < 0.0 {
                return bad(format!(
                    "the weight of measure {} must be finite and >= 0, got {v}",
                    name.name()
                ));
            }
            if m[name as usize].replace(v).is_some() {
                return bad(format!("measure {} is listed twice", name.name()));
            }
        }
        if !w.iter().chain(m.iter().flatten()).any(|&v| v > 0.0) {
            return bad("at least one weight must be positive".into());
        }
        Ok(MeasuredTask {
            weights: w,
            measures: m,
            friction: 0.5,
            cone_edges: 8,
            torque_scale: None,
            require_force_closure: false,
        })
    }

    /// The same with friction coefficient `mu`.
    #[must_use]
    pub fn friction(mut self, mu: f64) -> Self {
        self.friction = mu;
        self
    }

    /// The same with `k` cone edges (spatial contacts).
    #[must_use]
    pub fn cone_edges(mut self, k: usize) -> Self {
        self.cone_edges = k;
        self
    }

    /// The same with a torque scale (`None`: [`default_torque_scale`] of the problem).
    #[must_use]
    pub fn torque_scale(mut self, s: Option<f64>) -> Self {
        self.torque_scale = s;
        self
    }

    /// The same with or without the force-closure requirement.
    #[must_use]
    pub fn require_force_closure(mut self, on: bool) -> Self {
        self.require_force_closure = on;
        self
    }

    /// Checks the friction cones' parameters (as [`MeasureParams::validate`] does, with
    /// a default torque scale standing in for `None`).
    ///
    /// # Errors
    /// [`GraspError::InvalidTask`] for a negative or non-finite friction, fewer than 3 cone
    /// edges, or a torque scale that is not finite and positive.
    pub fn validate(&self) -> Result<()> {
        MeasureParams::new(self.torque_scale.unwrap_or(1.0))
            .friction(self.friction)
            .cone_edges(self.cone_edges)
            .validate()
            .map_err(|e| match e {
                GraspError::InvalidArgument(m) => GraspError::InvalidTask(m),
                other => other,
            })
    }

    /// Whether planning needs the classical measures: a measure in the task, or force
    /// closure required.
    pub fn uses_measures(&self) -> bool {
        self.require_force_closure || self.measures.iter().any(Option::is_some)
    }

    /// The index weights.
    pub fn weights(&self) -> &[f64; N_INDICES] {
        &self.weights
    }

    /// The measures evaluated and reported, in [`MEASURES`] order: those of the task and
    /// force closure when it is required.
    pub fn wanted(&self) -> Vec<Measure> {
        MEASURES
            .iter()
            .copied()
            .filter(|&m| {
                self.measures[m as usize].is_some()
                    || (self.require_force_closure && m == Measure::ForceClosure)
            })
            .collect()
    }

    /// The measure parameters for `problem`: the task's friction, cone edges and torque
    /// scale (default `1 / L`), the centre at the origin, the problem's contact model.
    ///
    /// # Errors
    /// [`GraspError::InvalidArgument`] for parameters [`MeasureParams::validate`] refuses.
    pub fn params(&self, problem: &Problem) -> Result<MeasureParams> {
        let scale = self
            .torque_scale
            .unwrap_or_else(|| default_torque_scale(problem));
        let p = MeasureParams::new(scale)
            .friction(self.friction)
            .cone_edges(self.cone_edges)
            .centre([0.0; 3])
            .contact(problem.contact());
        p.validate()?;
        super::check_hull_size(problem.fingers(), problem.dim(), &p, &self.wanted())?;
        Ok(p)
    }
}

/// Pass 1 of a set of candidates: bounds over the kept ones (scored, and force closure when
/// required) and the counts. Merges exactly, in any order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeasuredBounds {
    /// Raw-index bounds over the kept candidates' finite values.
    pub bounds: Bounds,
    /// Per-measure minimum over the kept candidates' finite values ([`MEASURES`] order;
    /// `+inf` when none, and for a measure not evaluated).
    pub measure_min: [f64; NM],
    /// Per-measure maximum (`-inf` when none).
    pub measure_max: [f64; NM],
    /// Candidates excluded for coinciding contacts.
    pub excluded: u64,
    /// Scored candidates left out because they are not force closure.
    pub not_force_closure: u64,
}

impl Default for MeasuredBounds {
    fn default() -> Self {
        MeasuredBounds {
            bounds: Bounds::default(),
            measure_min: [f64::INFINITY; NM],
            measure_max: [f64::NEG_INFINITY; NM],
            excluded: 0,
            not_force_closure: 0,
        }
    }
}

impl MeasuredBounds {
    /// The bounds and counts of the union of two disjoint sets.
    #[must_use]
    pub fn merge(mut self, other: &MeasuredBounds) -> MeasuredBounds {
        self.bounds = self.bounds.merge(&other.bounds);
        for j in 0..NM {
            self.measure_min[j] = self.measure_min[j].min(other.measure_min[j]);
            self.measure_max[j] = self.measure_max[j].max(other.measure_max[j]);
        }
        self.excluded += other.excluded;
        self.not_force_closure += other.not_force_closure;
        self
    }

    fn include(&mut self, raw: &Raw, which: &[Measure], values: &[f64]) {
        self.bounds.include(raw);
        for (&m, &v) in which.iter().zip(values) {
            if v.is_finite() {
                let j = m as usize;
                self.measure_min[j] = self.measure_min[j].min(v);
                self.measure_max[j] = self.measure_max[j].max(v);
            }
        }
    }
}

/// Normalizes indices and measures against a [`MeasuredBounds`] and combines them.
#[derive(Debug, Clone)]
pub struct MeasuredScorer {
    summary: MeasuredBounds,
    span: [f64; N_INDICES],
    measure_span: [f64; NM],
    which: Vec<Measure>,
    /// `(index, weight)` of the indices in the composite.
    index_terms: Vec<(usize, f64)>,
    /// `(slot in which, weight)` of the measures in the composite.
    measure_terms: Vec<(usize, f64)>,
}

impl MeasuredScorer {
    /// The scorer of `task` on a `fingers`-finger problem of `count` candidates whose pass 1
    /// gave `summary`.
    ///
    /// # Errors
    /// [`GraspError::InvalidProblem`] when every candidate was excluded;
    /// [`GraspError::InvalidTask`] when no candidate is kept (none force closure), or no
    /// index or measure with a positive weight is defined (stability is left out for fewer
    /// than 3 fingers), in that order.
    pub fn new(
        task: &MeasuredTask,
        fingers: usize,
        count: u64,
        summary: MeasuredBounds,
    ) -> Result<Self> {
        if summary.excluded >= count {
            return Err(problem_err!(
                "every one of the {count} candidates has coinciding contacts; no grasp to score"
            ));
        }
        let scored = count - summary.excluded;
        if summary.not_force_closure >= scored {
            return Err(GraspError::InvalidTask(format!(
                "no candidate is left to rank: {} of {scored} scored candidates are not force \
                 closure (friction {:?}); lower the requirement or raise the friction",
                summary.not_force_closure, task.friction
            )));
        }
        let which = task.wanted();
        let index_terms: Vec<(usize, f64)> = (0..N_INDICES)
            .filter(|&k| task.weights[k] > 0.0 && !(k == 0 && fingers < 3))
            .map(|k| (k, task.weights[k]))
            .collect();
        let measure_terms: Vec<(usize, f64)> = which
            .iter()
            .enumerate()
            .filter_map(|(j, &m)| {
                task.measures[m as usize]
                    .filter(|&w| w > 0.0)
                    .map(|w| (j, w))
            })
            .collect();
        if index_terms.is_empty() && measure_terms.is_empty() {
            return Err(GraspError::InvalidTask(
                "no index or measure with a positive weight is defined for this problem \
                 (stability is undefined for two fingers)"
                    .into(),
            ));
        }
        let b = &summary.bounds;
        let span = std::array::from_fn(|k| span_of(b.min[k], b.max[k]));
        let measure_span =
            std::array::from_fn(|j| span_of(summary.measure_min[j], summary.measure_max[j]));
        Ok(MeasuredScorer {
            summary,
            span,
            measure_span,
            which,
            index_terms,
            measure_terms,
        })
    }

    /// The pass-1 summary this scorer normalizes against.
    pub fn summary(&self) -> &MeasuredBounds {
        &self.summary
    }

    /// The five normalized indices.
    pub fn normalize(&self, raw: &Raw) -> Raw {
        let b = &self.summary.bounds;
        std::array::from_fn(|k| {
            normalize_against(raw[k], b.min[k], b.max[k], self.span[k], DIRECTIONS[k])
        })
    }

    /// The normalized value of the measure in slot `j` of [`MeasuredTask::wanted`].
    pub fn normalize_measure(&self, j: usize, v: f64) -> f64 {
        let m = self.which[j];
        let i = m as usize;
        normalize_against(
            v,
            self.summary.measure_min[i],
            self.summary.measure_max[i],
            self.measure_span[i],
            m.direction(),
        )
    }

    /// The composite `min Itilde ^ w` over the weighted indices' normalized values
    /// `normalized` and the measures' normalized values `measures` (slots of
    /// [`MeasuredTask::wanted`]).
    pub fn composite(&self, normalized: &Raw, measures: &[f64]) -> f64 {
        let a = self
            .index_terms
            .iter()
            .map(|&(k, w)| numpy_power(normalized[k], w));
        let b = self
            .measure_terms
            .iter()
            .map(|&(j, w)| numpy_power(measures[j], w));
        a.chain(b).fold(f64::INFINITY, f64::min)
    }

    /// The composite of the raw values (indices and measures).
    pub fn score(&self, raw: &Raw, values: &[f64]) -> f64 {
        self.index_part(raw).min(self.measure_part(values))
    }

    /// The minimum over the index terms only (an upper bound of the composite).
    fn index_part(&self, raw: &Raw) -> f64 {
        let b = &self.summary.bounds;
        self.index_terms
            .iter()
            .map(|&(k, w)| {
                let v = normalize_against(raw[k], b.min[k], b.max[k], self.span[k], DIRECTIONS[k]);
                numpy_power(v, w)
            })
            .fold(f64::INFINITY, f64::min)
    }

    fn measure_part(&self, values: &[f64]) -> f64 {
        self.measure_terms
            .iter()
            .map(|&(j, w)| numpy_power(self.normalize_measure(j, values[j]), w))
            .fold(f64::INFINITY, f64::min)
    }
}

/// One ranked candidate with its measures.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasuredCandidate {
    /// Index, samples, positions, raw and normalized indices, composite.
    pub candidate: Candidate,
    /// Raw values of the measures of [`MeasuredPlan::measures`].
    pub measures: Vec<f64>,
    /// Their normalized values.
    pub measures_normalized: Vec<f64>,
}

/// Every candidate's values with [`Keep::All`], candidate-major.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MeasuredAll {
    /// `count x 5` raw indices (NaN rows for excluded candidates).
    pub raw: Vec<f64>,
    /// `count x 5` normalized indices (NaN for candidates not kept).
    pub normalized: Vec<f64>,
    /// `count` composites (NaN for candidates not kept).
    pub composite: Vec<f64>,
    /// `count x m` measures, `m` those of [`MeasuredPlan::measures`] (NaN for excluded).
    pub measures: Vec<f64>,
    /// `count x m` normalized measures (NaN for candidates not kept).
    pub measures_normalized: Vec<f64>,
}

/// The outcome of [`plan_measured`].
#[derive(Debug, Clone, PartialEq)]
pub struct MeasuredPlan {
    /// Candidates enumerated.
    pub count: u64,
    /// Bounds over the kept candidates and the excluded / not-force-closure counts.
    pub summary: MeasuredBounds,
    /// The measures evaluated ([`MeasuredTask::wanted`]).
    pub measures: Vec<Measure>,
    /// The best kept candidates, best first (ties: lowest index first).
    pub top: Vec<MeasuredCandidate>,
    /// Every candidate's values with [`Keep::All`].
    pub all: Option<MeasuredAll>,
}

/// What both passes need besides the kernel.
struct Setup {
    sampled: Sampled,
    normals: Option<Vec<Vec<Point>>>,
    params: MeasureParams,
    which: Vec<Measure>,
    fc: Option<usize>,
}

fn region_kind(r: &Region) -> &'static str {
    match r {
        Region::Segment(_) => "segment",
        Region::Polyline(_) => "polyline",
        Region::Patch(_) => "patch",
        Region::Points { .. } => "points",
    }
}

fn setup(problem: &Problem, task: &MeasuredTask) -> Result<Setup> {
    let sampled = Sampled::new(problem)?;
    let params = task.params(problem)?;
    let which = task.wanted();
    let planar = problem.dim() == Dim::Planar;
    let normals = if measures_need_normals(&which, problem.contact()) {
        let mut tables = Vec::with_capacity(problem.fingers());
        for (i, (r, &n)) in problem.regions().iter().zip(problem.samples()).enumerate() {
            let Some(t) = r.normals(n, planar)? else {
                let wrench: Vec<&str> = which
                    .iter()
                    .filter(|m| m.needs_normals())
                    .map(|m| m.name())
                    .collect();
                let wanted = if wrench.is_empty() {
                    "the contact model".to_string()
                } else {
                    wrench.join(", ")
                };
                return Err(problem_err!(
                    "region {i} ({}) has no contact normals, which {wanted} need: give the \
                     region an explicit normal, or pass normals=",
                    region_kind(r)
                ));
            };
            if let Some(j) = t.iter().position(|v| {
                let len = norm(v);
                (len - 1.0).abs().is_nan() || (len - 1.0).abs() > 1e-9 || (planar && v[2] != 0.0)
            }) {
                return Err(problem_err!(
                    "region {i}, sample {j}: the normal is not a unit vector{}",
                    if planar { " in the plane" } else { "" }
                ));
            }
            // In the search order of the samples, as every per-sample table of `sampled`.
            tables.push((0..t.len()).map(|j| t[sampled.order.user(i, j)]).collect());
        }
        Some(tables)
    } else {
        None
    };
    let fc = if task.require_force_closure {
        which.iter().position(|&m| m == Measure::ForceClosure)
    } else {
        None
    };
    Ok(Setup {
        sampled,
        normals,
        params,
        which,
        fc,
    })
}

/// One candidate's raw indices and measures.
struct Eval<'a, K: Kernel> {
    kern: &'a K,
    setup: &'a Setup,
}

impl<K: Kernel> Eval<'_, K> {
    fn m(&self) -> usize {
        self.setup.which.len()
    }

    /// The raw indices of candidate `digits` and its measures in `out`; `None` when
    /// excluded (then `out` is untouched).
    fn eval(&self, digits: &[usize], out: &mut [f64]) -> Result<Option<Raw>> {
        let Some(raw) = self.kern.raw(digits) else {
            return Ok(None);
        };
        self.measures_of(digits, out)?;
        Ok(Some(raw))
    }

    /// The measures of candidate `digits` in `out`.
    fn measures_of(&self, digits: &[usize], out: &mut [f64]) -> Result<()> {
        let s = self.kern.sampled();
        let nf = digits.len();
        let mut p = [[0.0; 3]; MAX_FINGERS];
        for (f, &d) in digits.iter().enumerate() {
            p[f] = s.points[f][d];
        }
        let n = self.setup.normals.as_ref().map(|t| {
            let mut n = [[0.0; 3]; MAX_FINGERS];
            for (f, &d) in digits.iter().enumerate() {
                n[f] = t[f][d];
            }
            n
        });
        let st = self.setup;
        one(
            &p[..nf],
            n.as_ref().map(|n| &n[..nf]),
            s.dim(),
            &st.params,
            &st.which,
            out,
        )
    }

    fn kept(&self, values: &[f64]) -> bool {
        self.setup.fc.is_none_or(|j| values[j] == 1.0)
    }

    /// Pass 1 over `start..end`, sequentially.
    fn bounds_of(&self, start: u64, end: u64) -> Result<MeasuredBounds> {
        let s = self.kern.sampled();
        let mut digits = [0usize; MAX_FINGERS];
        let digits = &mut digits[..s.fingers()];
        s.decode(start, digits);
        let mut vals = [0.0; NM];
        let vals = &mut vals[..self.m()];
        let mut out = MeasuredBounds::default();
        for _ in start..end {
            match self.eval(digits, vals)? {
                None => out.excluded += 1,
                Some(raw) if self.kept(vals) => out.include(&raw, &self.setup.which, vals),
                Some(_) => out.not_force_closure += 1,
            }
            s.advance(digits);
        }
        Ok(out)
    }

    /// Pass 2 over `start..end`, sequentially: the top `k` and the number scored.
    fn top_of(
        &self,
        scorer: &MeasuredScorer,
        start: u64,
        end: u64,
        k: usize,
    ) -> Result<(TopK, u64)> {
        let s = self.kern.sampled();
        let mut digits = [0usize; MAX_FINGERS];
        let digits = &mut digits[..s.fingers()];
        s.decode(start, digits);
        let mut vals = [0.0; NM];
        let vals = &mut vals[..self.m()];
        let mut top = TopK::new(k);
        let mut threshold = top.threshold();
        let mut excluded = 0;
        for index in start..end {
            // The index terms bound the composite from above: a candidate they already put
            // at or below the threshold cannot enter the list (ties go to lower indices,
            // which came first), so its measures are not needed.
            match self.kern.raw(digits) {
                None => excluded += 1,
                Some(raw) if scorer.index_part(&raw) <= threshold => {}
                Some(raw) => {
                    self.measures_of(digits, vals)?;
                    if self.kept(vals) {
                        top.push(scorer.score(&raw, vals), index);
                        threshold = top.threshold();
                    }
                }
            }
            s.advance(digits);
        }
        Ok((top, end - start - excluded))
    }

    /// The full record of kept candidate `index`.
    fn record(&self, scorer: &MeasuredScorer, index: u64) -> Result<MeasuredCandidate> {
        let s = self.kern.sampled();
        let mut digits = vec![0usize; s.fingers()];
        s.decode(index, &mut digits);
        let mut vals = vec![f64::NAN; self.m()];
        let raw = self
            .eval(&digits, &mut vals)?
            .unwrap_or([f64::NAN; N_INDICES]);
        let normalized = scorer.normalize(&raw);
        let mnorm: Vec<f64> = vals
            .iter()
            .enumerate()
            .map(|(j, &v)| scorer.normalize_measure(j, v))
            .collect();
        Ok(MeasuredCandidate {
            candidate: Candidate {
                index,
                composite: scorer.composite(&normalized, &mnorm),
                positions: s.positions(&digits),
                samples: s.user_samples(&digits),
                raw,
                normalized,
            },
            measures: vals,
            measures_normalized: mnorm,
        })
    }

    fn records(
        &self,
        scorer: &MeasuredScorer,
        top: &[(f64, u64)],
    ) -> Result<Vec<MeasuredCandidate>> {
        top.iter().map(|&(_, i)| self.record(scorer, i)).collect()
    }
}

fn chunk_range(c: usize, count: u64) -> (u64, u64) {
    let start = c as u64 * CHUNK;
    (start, (start + CHUNK).min(count))
}

fn chunks(count: u64) -> usize {
    count.div_ceil(CHUNK) as usize
}

/// Pass 1 over `start..end` in parallel chunks. The first failing chunk's error is the
/// answer, whatever the thread count.
fn pass1<K: Kernel>(
    ev: &Eval<K>,
    start: u64,
    end: u64,
    progress: &Progress,
) -> Result<MeasuredBounds> {
    // An ordered reduce (memory independent of the chunk count): the left operand holds
    // the earlier chunks, so the first failing chunk's error wins.
    (0..chunks(end - start))
        .into_par_iter()
        .map(|c| {
            if progress.stopped() {
                return Ok(MeasuredBounds::default());
            }
            let (a, b) = chunk_range(c, end - start);
            let out = ev.bounds_of(start + a, start + b);
            progress.finish(b - a);
            out
        })
        .reduce(
            || Ok(MeasuredBounds::default()),
            |x, y| match (x, y) {
                (Ok(x), Ok(y)) => Ok(x.merge(&y)),
                (Err(e), _) | (Ok(_), Err(e)) => Err(e),
            },
        )
}

/// Pass 2 over `start..end` in parallel chunks: the merged top `k` and the number scored.
fn pass2<K: Kernel>(
    ev: &Eval<K>,
    scorer: &MeasuredScorer,
    start: u64,
    end: u64,
    k: usize,
    progress: &Progress,
) -> Result<(Vec<(f64, u64)>, u64)> {
    // An ordered reduce of exact top-k merges (memory independent of the chunk count); the
    // first failing chunk's error wins.
    (0..chunks(end - start))
        .into_par_iter()
        .map(|c| {
            if progress.stopped() {
                return Ok((Vec::new(), 0));
            }
            let (a, b) = chunk_range(c, end - start);
            let out = ev
                .top_of(scorer, start + a, start + b, k)
                .map(|(t, n)| (TopK::merge(vec![t], k), n));
            progress.finish(b - a);
            out
        })
        .reduce(
            || Ok((Vec::new(), 0)),
            |x, y| match (x, y) {
                (Ok((mut a, n)), Ok((b, m))) => {
                    a.extend(b);
                    Ok((merge_top(a, k), n + m))
                }
                (Err(e), _) | (Ok(_), Err(e)) => Err(e),
            },
        )
}

fn interrupted(progress: &Progress) -> Result<()> {
    if progress.stopped() {
        Err(GraspError::Interrupted)
    } else {
        Ok(())
    }
}

/// Plans the optimal grasp of `problem` under a task with measures: the candidates ranked by
/// the composite of the weighted indices and measures, normalized over the kept candidates.
/// `options` gives keep, top, threads and the `keep = all` size limit (pruning does not
/// apply). With [`Keep::Best`] memory is independent of the candidate count.
///
/// # Errors
/// [`GraspError::InvalidArgument`] for `top == 0`, a bad thread count or bad measure
/// parameters (and an L-infinity epsilon with too many candidate normals);
/// [`GraspError::InvalidProblem`] for a region without the normals the measures need or
/// every candidate excluded; [`GraspError::InvalidTask`] when no candidate is kept or nothing
/// is weighted ([`MeasuredScorer::new`]); [`GraspError::ResultTooLarge`] when [`Keep::All`]
/// would not fit; [`GraspError::Interrupted`] when the observer stops the search.
pub fn plan_measured(
    problem: &Problem,
    task: &MeasuredTask,
    options: &SearchOptions,
    observer: &dyn Observer,
) -> Result<MeasuredPlan> {
    if options.top == 0 {
        return Err(GraspError::InvalidArgument("top must be at least 1".into()));
    }
    let count = problem.candidate_count()?;
    let k = options.top.min(count as usize);
    if options.keep == Keep::All {
        check_all_size(count, options)?;
    }
    let st = setup(problem, task)?;
    let progress = Progress::two_pass(observer, count);
    with_kernel!(&st.sampled, |kern| {
        let ev = Eval {
            kern: &kern,
            setup: &st,
        };
        with_threads(options.threads, || match options.keep {
            Keep::Best => plan_best(&ev, task, count, k, &progress),
            Keep::All => plan_all(&ev, task, count, k, &progress),
        })?
    })
}

fn plan_best<K: Kernel>(
    ev: &Eval<K>,
    task: &MeasuredTask,
    count: u64,
    k: usize,
    progress: &Progress,
) -> Result<MeasuredPlan> {
    let summary = pass1(ev, 0, count, progress)?;
    interrupted(progress)?;
    let scorer = MeasuredScorer::new(task, ev.kern.sampled().fingers(), count, summary)?;
    let (top, _) = pass2(ev, &scorer, 0, count, k, progress)?;
    interrupted(progress)?;
    Ok(MeasuredPlan {
        count,
        summary,
        measures: ev.setup.which.clone(),
        top: ev.records(&scorer, &top)?,
        all: None,
    })
}

fn alloc(len: usize) -> Result<Vec<f64>> {
    let mut v = Vec::new();
    v.try_reserve_exact(len).map_err(|_| {
        GraspError::ResultTooLarge(format!("cannot allocate {len} values for keep=all"))
    })?;
    v.resize(len, f64::NAN);
    Ok(v)
}

/// Candidate states of the `keep = all` table.
const EXCLUDED: u8 = 0;
const NOT_KEPT: u8 = 1;
const KEPT: u8 = 2;

fn plan_all<K: Kernel>(
    ev: &Eval<K>,
    task: &MeasuredTask,
    count: u64,
    k: usize,
    progress: &Progress,
) -> Result<MeasuredPlan> {
    let s = ev.kern.sampled();
    let len = usize::try_from(count)
        .map_err(|_| GraspError::ResultTooLarge(format!("{count} candidates do not fit memory")))?;
    let m = ev.m();
    let stride = m.max(1);
    let step = CHUNK as usize;
    let mut raw = alloc(len * N_INDICES)?;
    let mut vals = alloc(len * stride)?;
    let mut state = vec![EXCLUDED; len];
    let parts: Vec<Result<MeasuredBounds>> = raw
        .par_chunks_mut(step * N_INDICES)
        .zip(vals.par_chunks_mut(step * stride))
        .zip(state.par_chunks_mut(step))
        .enumerate()
        .map(|(c, ((r, v), st))| {
            let mut out = MeasuredBounds::default();
            if progress.stopped() {
                return Ok(out);
            }
            let (a, b) = chunk_range(c, count);
            let mut digits = [0usize; MAX_FINGERS];
            let digits = &mut digits[..s.fingers()];
            s.decode(a, digits);
            for ((row, vv), flag) in r
                .chunks_exact_mut(N_INDICES)
                .zip(v.chunks_exact_mut(stride))
                .zip(st.iter_mut())
            {
                let vv = &mut vv[..m];
                match ev.eval(digits, vv)? {
                    None => out.excluded += 1,
                    Some(rr) => {
                        row.copy_from_slice(&rr);
                        if ev.kept(vv) {
                            *flag = KEPT;
                            out.include(&rr, &ev.setup.which, vv);
                        } else {
                            *flag = NOT_KEPT;
                            out.not_force_closure += 1;
                        }
                    }
                }
                s.advance(digits);
            }
            progress.finish(b - a);
            Ok(out)
        })
        .collect();
    let mut summary = MeasuredBounds::default();
    for p in parts {
        summary = summary.merge(&p?);
    }
    interrupted(progress)?;
    let scorer = MeasuredScorer::new(task, s.fingers(), count, summary)?;
    let mut normalized = alloc(len * N_INDICES)?;
    let mut composite = alloc(len)?;
    let mut mnorm = alloc(len * stride)?;
    let lists: Vec<TopK> = raw
        .par_chunks(step * N_INDICES)
        .zip(vals.par_chunks(step * stride))
        .zip(state.par_chunks(step))
        .zip(normalized.par_chunks_mut(step * N_INDICES))
        .zip(composite.par_chunks_mut(step))
        .zip(mnorm.par_chunks_mut(step * stride))
        .enumerate()
        .map(|(c, (((((r, v), st), nrm), comp), mn))| {
            let (a, _) = chunk_range(c, count);
            let mut top = TopK::new(k);
            if progress.stopped() {
                return top;
            }
            let rows = r
                .chunks_exact(N_INDICES)
                .zip(v.chunks_exact(stride))
                .zip(st)
                .zip(nrm.chunks_exact_mut(N_INDICES))
                .zip(comp.iter_mut())
                .zip(mn.chunks_exact_mut(stride));
            for (j, (((((rr, vv), &flag), nn), cc), mm)) in rows.enumerate() {
                if flag != KEPT {
                    continue;
                }
                let mut row = [0.0; N_INDICES];
                row.copy_from_slice(rr);
                let normed = scorer.normalize(&row);
                nn.copy_from_slice(&normed);
                for (i, (&x, y)) in vv[..m].iter().zip(&mut mm[..m]).enumerate() {
                    *y = scorer.normalize_measure(i, x);
                }
                *cc = scorer.composite(&normed, &mm[..m]);
                top.push(*cc, a + j as u64);
            }
            progress.finish(comp.len() as u64);
            top
        })
        .collect();
    interrupted(progress)?;
    let top = TopK::merge(lists, k);
    let compact = |v: Vec<f64>| -> Vec<f64> {
        if stride == m {
            v
        } else {
            Vec::new()
        }
    };
    Ok(MeasuredPlan {
        count,
        summary,
        measures: ev.setup.which.clone(),
        top: ev.records(&scorer, &top)?,
        all: Some(MeasuredAll {
            raw,
            normalized,
            composite,
            measures: compact(vals),
            measures_normalized: compact(mnorm),
        }),
    })
}

/// Pass 1 over the candidates `start..end`: their [`MeasuredBounds`]; merge the ranges'
/// with [`MeasuredBounds::merge`].
///
/// # Errors
/// As [`plan_measured`] for a range outside `0..count`, a bad thread count, bad
/// parameters, missing normals; [`GraspError::Interrupted`] when the observer stops it.
pub fn measured_bounds_in_range(
    problem: &Problem,
    task: &MeasuredTask,
    start: u64,
    end: u64,
    threads: Option<usize>,
    observer: &dyn Observer,
) -> Result<MeasuredBounds> {
    check_range(problem, start, end)?;
    let st = setup(problem, task)?;
    let progress = Progress::new(observer, end - start);
    let out = with_kernel!(&st.sampled, |kern| {
        let ev = Eval {
            kern: &kern,
            setup: &st,
        };
        with_threads(threads, || pass1(&ev, start, end, &progress))?
    })?;
    interrupted(&progress)?;
    Ok(out)
}

/// Pass 2 over the candidates `start..end`: the top `k` under the merged pass-1 `summary`
/// of every range, and how many the range scored (not excluded).
///
/// # Errors
/// As [`measured_bounds_in_range`], and those of [`MeasuredScorer::new`].
#[allow(clippy::too_many_arguments)]
pub fn measured_top_in_range(
    problem: &Problem,
    task: &MeasuredTask,
    summary: &MeasuredBounds,
    start: u64,
    end: u64,
    k: usize,
    threads: Option<usize>,
    observer: &dyn Observer,
) -> Result<RangeTop> {
    let count = check_range(problem, start, end)?;
    if k == 0 {
        return Err(GraspError::InvalidArgument("top must be at least 1".into()));
    }
    let st = setup(problem, task)?;
    let scorer = MeasuredScorer::new(task, problem.fingers(), count, *summary)?;
    let progress = Progress::new(observer, end - start);
    let (top, scored) = with_kernel!(&st.sampled, |kern| {
        let ev = Eval {
            kern: &kern,
            setup: &st,
        };
        with_threads(threads, || pass2(&ev, &scorer, start, end, k, &progress))?
    })?;
    interrupted(&progress)?;
    Ok(RangeTop { top, scored })
}

/// Merges the ranges' top lists into the [`MeasuredPlan`] [`plan_measured`] returns with
/// [`Keep::Best`], given the merged `summary` of every range.
///
/// # Errors
/// Those of [`MeasuredScorer::new`]; an index outside the problem is
/// [`GraspError::InvalidArgument`].
pub fn measured_assemble(
    problem: &Problem,
    task: &MeasuredTask,
    summary: MeasuredBounds,
    tops: Vec<Vec<(f64, u64)>>,
    k: usize,
) -> Result<MeasuredPlan> {
    let count = problem.candidate_count()?;
    let st = setup(problem, task)?;
    let scorer = MeasuredScorer::new(task, problem.fingers(), count, summary)?;
    let all: Vec<(f64, u64)> = tops.into_iter().flatten().collect();
    if let Some(&(_, bad)) = all.iter().find(|it| it.1 >= count) {
        return Err(GraspError::InvalidArgument(format!(
            "candidate index {bad} is outside 0..{count}"
        )));
    }
    let top = merge_top(all, k);
    let top = with_kernel!(&st.sampled, |kern| {
        Eval {
            kern: &kern,
            setup: &st,
        }
        .records(&scorer, &top)
    })?;
    Ok(MeasuredPlan {
        count,
        summary,
        measures: st.which.clone(),
        top,
        all: None,
    })
}
