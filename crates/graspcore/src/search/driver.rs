//! Exhaustive optimal-grasp search (seed section 3, docs/architecture.md, "From a problem to a plan").
//!
//! Start at [`plan`]. The problem is sampled once into a [`Sampled`] table. Pass 1 reduces
//! the [`Bounds`] of every raw index over the flat candidate range `0..count` (finger 1
//! slowest, docs/model.md section 5), pass 2 normalizes, scores and keeps a top-k. With
//! [`Keep::Best`] both passes run over cells of candidates (`pass1.rs`, `pass2.rs`) and decide
//! whole cells, or single candidates, without exact work wherever certified bounds show it
//! cannot change the result; otherwise (or with [`SearchOptions::prune`] off) the range is
//! cut into fixed-size chunks that rayon spreads over the threads. Min, max and the top-k
//! merge are exact, so the plan is the same, bit for bit, for either way and any number of
//! threads. Memory is O(k) unless [`Keep::All`] asks for every candidate's values.

use crate::error::{problem_err, GraspError, Result};
use crate::kernel::candidates::{raw_indices, GenericKernel, Kernel, PlanarKernel, Scored};
use crate::kernel::sampled::Sampled;
use crate::measures::{Measure, MeasuredTask};
use crate::model::composite::{Bounds, Scorer};
use crate::model::geometry::{check_coordinates, Point};
use crate::model::indices::idx;
use crate::model::indices::{reference_raw_model, uncertainty_term, Raw, N_INDICES};
use crate::model::problem::MAX_FINGERS;
use crate::model::problem::{available_memory, Problem, Task};
use crate::progress::{Observer, Progress, Silent};
use crate::search::cells::range_cells;
use crate::search::pass1::pruned_bounds;
use crate::search::pass2::pruned_top;
use crate::search::terms::{measure_bounds, MeasuredBounds, Terms, WithTerms};
use crate::search::topk::{merge_top, TopK};
use crate::search::work::{chunk_range, chunks, CHUNK};
pub(crate) use crate::threads::with_threads;
use rayon::prelude::*;

/// Runs `$body` with `$k` bound to the fastest kernel for the sampled problem: one
/// monomorphized copy per planar finger count (unrolled code), the generic kernel otherwise.
macro_rules! with_kernel {
    ($sampled:expr, |$k:ident| $body:expr) => {{
        let sampled = $sampled;
        if let Some($k) = PlanarKernel::<3>::new(sampled) {
            $body
        } else if let Some($k) = PlanarKernel::<4>::new(sampled) {
            $body
        } else if let Some($k) = PlanarKernel::<5>::new(sampled) {
            $body
        } else if let Some($k) = PlanarKernel::<6>::new(sampled) {
            $body
        } else {
            let $k = GenericKernel::new(sampled);
            $body
        }
    }};
}
pub(crate) use with_kernel;

/// What a search keeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Keep {
    /// Only the top-k candidates: O(k) memory.
    #[default]
    Best,
    /// Also every candidate's raw, normalized and composite values.
    All,
}

/// Knobs of a search. Build with [`SearchOptions::default`] and the setters.
#[derive(Debug, Clone, PartialEq)]
pub struct SearchOptions {
    pub(crate) keep: Keep,
    pub(crate) top: usize,
    pub(crate) threads: Option<usize>,
    pub(crate) max_all_bytes: Option<u64>,
    pub(crate) prune: bool,
}

impl Default for SearchOptions {
    fn default() -> Self {
        SearchOptions {
            keep: Keep::Best,
            top: 10,
            threads: None,
            max_all_bytes: None,
            prune: true,
        }
    }
}

impl SearchOptions {
    /// What to keep (default [`Keep::Best`]).
    #[must_use]
    pub fn keep(mut self, keep: Keep) -> Self {
        self.keep = keep;
        self
    }

    /// How many of the best candidates to return (default 10, at least 1).
    #[must_use]
    pub fn top(mut self, top: usize) -> Self {
        self.top = top;
        self
    }

    /// Number of worker threads; `None` (the default) reads `GRASPIDX_THREADS`, else uses
    /// one per core.
    #[must_use]
    pub fn threads(mut self, threads: Option<usize>) -> Self {
        self.threads = threads;
        self
    }

    /// Whether [`Keep::Best`] skips cells of candidates that provably cannot change the
    /// result (`pass1.rs`, `pass2.rs`, the default) or evaluates every candidate. Both give the same
    /// plan, bit for bit; `false` is there to measure and check that.
    #[must_use]
    pub fn prune(mut self, prune: bool) -> Self {
        self.prune = prune;
        self
    }

    /// Largest allocation [`Keep::All`] may make, in bytes; `None` (the default) allows 80 %
    /// of the memory the system reports available.
    #[must_use]
    pub fn max_all_bytes(mut self, bytes: Option<u64>) -> Self {
        self.max_all_bytes = bytes;
        self
    }
}

/// One scored candidate.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Candidate {
    /// Flat candidate index (0-based).
    pub index: u64,
    /// Sample index of each finger.
    pub samples: Vec<usize>,
    /// Contact positions, one per finger (metres, `z = 0` planar).
    pub positions: Vec<Point>,
    /// Raw indices.
    pub raw: Raw,
    /// Normalized indices.
    pub normalized: Raw,
    /// The composite index `I_G`.
    pub composite: f64,
    /// Raw values of the task's measures ([`Plan::measures`]; empty for a task of indices
    /// alone).
    pub measures: Vec<f64>,
    /// Their normalized values.
    pub measures_normalized: Vec<f64>,
}

/// Every candidate's values, candidate-major (`Keep::All`). Excluded candidates hold NaN.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AllValues {
    /// `count x 5` raw indices.
    pub raw: Vec<f64>,
    /// `count x 5` normalized indices.
    pub normalized: Vec<f64>,
    /// `count` composites (NaN for candidates not kept).
    pub composite: Vec<f64>,
    /// `count x m` measures, `m` those of [`Plan::measures`] (NaN for excluded candidates).
    pub measures: Vec<f64>,
    /// `count x m` normalized measures (NaN for candidates not kept).
    pub measures_normalized: Vec<f64>,
}

/// The outcome of [`plan`].
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Candidates enumerated (the product of the sample counts).
    pub count: u64,
    /// Candidates excluded because two contacts coincide.
    pub excluded: u64,
    /// Bounds of the raw indices over the scored (and kept) candidates.
    pub bounds: Bounds,
    /// The measures the task weights or requires, in [`crate::measures::MEASURES`] order
    /// (empty for a task of indices alone).
    pub measures: Vec<Measure>,
    /// Pass 1's summary: the bounds of the indices and measures over the kept candidates,
    /// the excluded and not-force-closure counts.
    pub summary: MeasuredBounds,
    /// The best candidates, best first (ties: lowest index first).
    pub top: Vec<Candidate>,
    /// Every candidate's values with [`Keep::All`].
    pub all: Option<AllValues>,
}

impl Plan {
    /// The plan of `count` candidates whose pass 1 gave `summary`, with the task's `terms`,
    /// the best candidates `top` and, with [`Keep::All`], every candidate's values.
    pub(crate) fn of(
        count: u64,
        summary: MeasuredBounds,
        terms: Option<&Terms>,
        top: Vec<Candidate>,
        all: Option<AllValues>,
    ) -> Plan {
        Plan {
            count,
            excluded: summary.excluded,
            bounds: summary.bounds,
            measures: terms.map_or_else(Vec::new, |t| t.which.clone()),
            summary,
            top,
            all,
        }
    }
}

/// Pass 1 over one range: bounds and excluded count.
fn bounds_of_range<K: Kernel>(kern: &K, start: u64, end: u64) -> (Bounds, u64) {
    let s = kern.sampled();
    let mut digits = [0usize; MAX_FINGERS];
    let digits = &mut digits[..s.fingers()];
    s.decode(start, digits);
    let mut bounds = Bounds::default();
    let mut excluded = 0;
    for _ in start..end {
        if !kern.include(digits, &mut bounds) {
            excluded += 1;
        }
        s.advance(digits);
    }
    (bounds, excluded)
}

/// Pass 2 over one range: the top-k of the range.
fn top_of_range<K: Kernel>(
    kern: &K,
    scorer: &Scorer,
    start: u64,
    end: u64,
    k: usize,
) -> (TopK, u64) {
    let s = kern.sampled();
    let mut digits = [0usize; MAX_FINGERS];
    let digits = &mut digits[..s.fingers()];
    s.decode(start, digits);
    let mut top = TopK::new(k);
    let mut threshold = top.threshold();
    let mut excluded = 0;
    for index in start..end {
        match kern.score_above(digits, scorer, threshold) {
            Scored::Above(score) => {
                top.push(score, index);
                threshold = top.threshold();
            }
            Scored::Below => {}
            Scored::Excluded => excluded += 1,
        }
        s.advance(digits);
    }
    (top, end - start - excluded)
}

/// The full record of one candidate under `scorer`, with its measures when the task has
/// `terms`.
pub(crate) fn candidate_of<K: Kernel>(
    kern: &K,
    scorer: &Scorer,
    terms: Option<&Terms>,
    index: u64,
) -> Candidate {
    let s = kern.sampled();
    let mut digits = vec![0usize; s.fingers()];
    s.decode(index, &mut digits);
    let positions = s.positions(&digits);
    let raw = kern.raw(&digits).unwrap_or([f64::NAN; N_INDICES]);
    let normalized = scorer.normalize(&raw);
    let (measures, measures_normalized) = match terms {
        Some(t) => t.record(s, scorer, &digits),
        None => (Vec::new(), Vec::new()),
    };
    Candidate {
        index,
        composite: scorer.composite_with(&normalized, &measures_normalized),
        samples: s.user_samples(&digits),
        positions,
        raw,
        normalized,
        measures,
        measures_normalized,
    }
}

/// Plans the optimal grasp: ranks every candidate of `problem` by the composite index of
/// `task` (exactly as if each were evaluated; see the module docs for what is skipped).
///
/// # Errors
/// [`GraspError::InvalidArgument`] for `top == 0` or a bad thread count,
/// [`GraspError::InvalidProblem`] when every candidate is excluded,
/// [`GraspError::ResultTooLarge`] when [`Keep::All`] would not fit, and
/// [`GraspError::Interrupted`] when the observer stops the search.
///
/// # Example
/// ```
/// use graspcore::{plan, Dim, Problem, Region, SearchOptions, Segment, Silent, Task};
/// let seg = |a: [f64; 2], b: [f64; 2]| Region::Segment(Segment::new([a[0], a[1], 0.0], [b[0], b[1], 0.0]));
/// let problem = Problem::new(
///     Dim::Planar,
///     vec![seg([-0.03, -0.07], [-0.03, -0.03]), seg([0.03, -0.07], [0.03, -0.04]), seg([-0.02, -0.1], [0.02, -0.1])],
///     vec![11; 3],
/// )?;
/// let task = Task::new(&[1.0, 1.5, 1.0, 1.0, 1.0])?;
/// let result = plan(&problem, &task, &SearchOptions::default(), &Silent)?;
/// assert_eq!(result.top[0].index, 1149); // the seed's "1149th grasp sample"
/// # Ok::<(), graspcore::GraspError>(())
/// ```
pub fn plan(
    problem: &Problem,
    task: &Task,
    options: &SearchOptions,
    observer: &dyn Observer,
) -> Result<Plan> {
    plan_with_measures(problem, &MeasuredTask::from(task), options, observer)
}

/// Plans the optimal grasp under a task whose composite weights classical measures beside
/// the indices, or requires force closure ([`MeasuredTask`]): the one engine of [`plan`],
/// exact in the same sense (`terms.rs` says how the measures enter the passes). The
/// measures are normalized over the kept candidates; [`Plan::measures`] lists them, each
/// [`Candidate`] carries their values.
///
/// # Errors
/// As [`plan`]; [`GraspError::InvalidArgument`] for bad measure parameters (and an
/// L-infinity epsilon with too many candidate normals); [`GraspError::InvalidProblem`] for a
/// region without the normals the measures need; [`GraspError::InvalidTask`] when no
/// candidate is force closure where that is required, or nothing is weighted.
pub fn plan_with_measures(
    problem: &Problem,
    task: &MeasuredTask,
    options: &SearchOptions,
    observer: &dyn Observer,
) -> Result<Plan> {
    if options.top == 0 {
        return Err(GraspError::InvalidArgument("top must be at least 1".into()));
    }
    let count = problem.candidate_count()?;
    let sampled = Sampled::new(problem)?;
    let terms = Terms::new(problem, &sampled, task)?;
    // Reject a task that scores nothing before doing any work.
    scorer_of(
        task,
        terms.as_ref(),
        problem.fingers(),
        &MeasuredBounds::default(),
    )?;
    let k = options.top.min(count as usize);
    if options.keep == Keep::All {
        check_all_size(count, terms.as_ref().map_or(0, Terms::len), options)?;
    }
    let (keep, prune) = (options.keep, options.prune);
    with_kernel!(&sampled, |kern| with_threads(options.threads, || {
        match &terms {
            None => plan_on(&kern, task, None, count, k, keep, prune, observer),
            Some(t) => {
                let wk = WithTerms {
                    kern: &kern,
                    terms: t,
                };
                plan_on(&wk, task, Some(t), count, k, keep, prune, observer)
            }
        }
    })?)
}

/// The scorer of `task` against pass 1's `summary`.
pub(crate) fn scorer_of(
    task: &MeasuredTask,
    terms: Option<&Terms>,
    fingers: usize,
    summary: &MeasuredBounds,
) -> Result<Scorer> {
    let extra = terms.map_or_else(Vec::new, |t| t.scorer_terms(summary));
    Scorer::with_terms(summary.bounds, task.weights(), fingers, extra)
}

#[allow(clippy::too_many_arguments)]
fn plan_on<K: Kernel>(
    kern: &K,
    task: &MeasuredTask,
    terms: Option<&Terms>,
    count: u64,
    k: usize,
    keep: Keep,
    prune: bool,
    observer: &dyn Observer,
) -> Result<Plan> {
    match keep {
        Keep::Best => plan_best(kern, task, terms, count, k, prune, observer),
        Keep::All => plan_all(kern, task, terms, count, k, observer),
    }
}

/// Refuses a [`Keep::All`] table of `count` candidates with `measures` measures each that
/// would not fit.
pub(crate) fn check_all_size(count: u64, measures: usize, options: &SearchOptions) -> Result<()> {
    let per = 2 * N_INDICES as u128 + 1 + 2 * measures as u128;
    let bytes = (count as u128) * per * 8 + if measures > 0 { count as u128 } else { 0 };
    let limit = options
        .max_all_bytes
        .or_else(|| available_memory().map(|m| m / 10 * 8))
        .unwrap_or(u64::MAX);
    if bytes > limit as u128 {
        return Err(GraspError::ResultTooLarge(format!(
            "keep=all for {count} candidates needs {:.3} GB, more than the {:.3} GB allowed; \
             use keep=best",
            bytes as f64 / 1e9,
            limit as f64 / 1e9
        )));
    }
    Ok(())
}

/// The scorer of a plan whose pass 1 gave `summary` over `count` candidates.
///
/// # Errors
/// [`GraspError::InvalidProblem`] when every candidate was excluded,
/// [`GraspError::InvalidTask`] when no candidate is kept or nothing is weighted.
pub(crate) fn finish_plan(
    task: &MeasuredTask,
    terms: Option<&Terms>,
    fingers: usize,
    count: u64,
    summary: &MeasuredBounds,
) -> Result<Scorer> {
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
            summary.not_force_closure,
            task.friction_coefficient()
        )));
    }
    scorer_of(task, terms, fingers, summary)
}

/// Pass 1 over `0..count` (or `start..end`): the indices' bounds by [`range_bounds`], and
/// with terms their measures' part ([`measure_bounds`]), merged into one summary.
#[allow(clippy::too_many_arguments)]
pub(crate) fn range_summary<K: Kernel>(
    kern: &K,
    terms: Option<&Terms>,
    start: u64,
    end: u64,
    seeds: &Bounds,
    prune: bool,
    progress: &Progress,
) -> Result<MeasuredBounds> {
    let (bounds, excluded) = range_bounds(kern, start, end, seeds, prune, progress);
    let Some(t) = terms else {
        return Ok(MeasuredBounds {
            bounds,
            excluded,
            ..MeasuredBounds::default()
        });
    };
    let mut summary = measure_bounds(kern, t, start, end, progress);
    t.failure()?;
    summary.bounds = bounds;
    Ok(summary)
}

/// Pass 1 over `start..end`: pruned (`pass1.rs`) or every candidate in parallel
/// chunks; both give the same result, merged with `seeds` (bounds that candidates of the
/// problem are known to reach: [`crate::search::shards::seed_bounds`]).
pub(crate) fn range_bounds<K: Kernel>(
    kern: &K,
    start: u64,
    end: u64,
    seeds: &Bounds,
    prune: bool,
    progress: &Progress,
) -> (Bounds, u64) {
    if prune {
        let cells = range_cells(&kern.sampled().counts, start, end);
        return pruned_bounds(kern, cells, seeds, progress);
    }
    (0..chunks(end - start))
        .into_par_iter()
        .map(|c| {
            if progress.stopped() {
                return (Bounds::default(), 0);
            }
            let (a, b) = chunk_range(c, end - start);
            let out = bounds_of_range(kern, start + a, start + b);
            progress.finish(b - a);
            out
        })
        .reduce(|| (*seeds, 0), |x, y| (x.0.merge(&y.0), x.1 + y.1))
}

/// Pass 2 over `start..end`, pruned or in parallel chunks: the merged top-k and the number
/// scored. The pruned pass skips what is certainly below `floor` (a composite `k`
/// candidates are known to reach, `-inf` for none); the chunks ignore it.
#[allow(clippy::too_many_arguments)]
pub(crate) fn range_top<K: Kernel>(
    kern: &K,
    scorer: &Scorer,
    start: u64,
    end: u64,
    k: usize,
    floor: f64,
    prune: bool,
    progress: &Progress,
) -> (Vec<(f64, u64)>, u64) {
    if prune {
        let cells = range_cells(&kern.sampled().counts, start, end);
        return pruned_top(kern, scorer, cells, k, floor, progress);
    }
    // A reduce of exact top-k merges: memory independent of the chunk count.
    (0..chunks(end - start))
        .into_par_iter()
        .map(|c| {
            if progress.stopped() {
                return (Vec::new(), 0);
            }
            let (a, b) = chunk_range(c, end - start);
            let (top, scored) = top_of_range(kern, scorer, start + a, start + b, k);
            progress.finish(b - a);
            (TopK::merge(vec![top], k), scored)
        })
        .reduce(
            || (Vec::new(), 0),
            |(mut a, n), (b, m)| {
                a.extend(b);
                (merge_top(a, k), n + m)
            },
        )
}

fn plan_best<K: Kernel>(
    kern: &K,
    task: &MeasuredTask,
    terms: Option<&Terms>,
    count: u64,
    k: usize,
    prune: bool,
    obs: &dyn Observer,
) -> Result<Plan> {
    let s = kern.sampled();
    let progress = Progress::passes(obs, count, if terms.is_some() { 3 } else { 2 });
    let summary = range_summary(kern, terms, 0, count, &Bounds::default(), prune, &progress)?;
    if progress.stopped() {
        return Err(GraspError::Interrupted);
    }
    let scorer = finish_plan(task, terms, s.fingers(), count, &summary)?;
    let (top, _) = range_top(
        kern,
        &scorer,
        0,
        count,
        k,
        f64::NEG_INFINITY,
        prune,
        &progress,
    );
    if progress.stopped() {
        return Err(GraspError::Interrupted);
    }
    if let Some(t) = terms {
        t.failure()?;
    }
    let top = top
        .into_iter()
        .map(|(_, i)| candidate_of(kern, &scorer, terms, i))
        .collect();
    Ok(Plan::of(count, summary, terms, top, None))
}

fn alloc(len: usize) -> Result<Vec<f64>> {
    let mut v = Vec::new();
    v.try_reserve_exact(len).map_err(|_| {
        GraspError::ResultTooLarge(format!("cannot allocate {len} values for keep=all"))
    })?;
    v.resize(len, f64::NAN);
    Ok(v)
}

/// Pass 1 with every candidate's raw indices kept: a `count x 5` table, NaN rows for
/// excluded candidates.
fn raw_table<K: Kernel>(
    kern: &K,
    count: u64,
    progress: &Progress,
) -> Result<(Vec<f64>, Bounds, u64)> {
    let s = kern.sampled();
    let len = usize::try_from(count)
        .map_err(|_| GraspError::ResultTooLarge(format!("{count} candidates do not fit memory")))?;
    let mut raw = alloc(len * N_INDICES)?;
    let step = CHUNK as usize;
    let (bounds, excluded) = raw
        .par_chunks_mut(step * N_INDICES)
        .enumerate()
        .map(|(c, out)| {
            if progress.stopped() {
                return (Bounds::default(), 0);
            }
            let (a, b) = chunk_range(c, count);
            let mut digits = [0usize; MAX_FINGERS];
            let digits = &mut digits[..s.fingers()];
            s.decode(a, digits);
            let mut bounds = Bounds::default();
            let mut excluded = 0;
            for row in out.chunks_exact_mut(N_INDICES) {
                match kern.raw(digits) {
                    Some(r) => {
                        bounds.include(&r);
                        row.copy_from_slice(&r);
                    }
                    None => excluded += 1,
                }
                s.advance(digits);
            }
            progress.finish(b - a);
            (bounds, excluded)
        })
        .reduce(
            || (Bounds::default(), 0),
            |x, y| (x.0.merge(&y.0), x.1 + y.1),
        );
    if progress.stopped() {
        return Err(GraspError::Interrupted);
    }
    Ok((raw, bounds, excluded))
}

/// With terms: every candidate's measures (`count x m`, NaN rows for excluded candidates),
/// whether it is kept, and the summary over the kept ones (the indices' bounds included).
fn measure_table<K: Kernel>(
    kern: &K,
    terms: &Terms,
    raw: &[f64],
    count: u64,
    progress: &Progress,
) -> Result<(Vec<f64>, Vec<bool>, MeasuredBounds)> {
    let s = kern.sampled();
    let m = terms.len();
    let len = count as usize;
    let mut table = alloc(len * m)?;
    let mut kept = Vec::new();
    kept.try_reserve_exact(len).map_err(|_| {
        GraspError::ResultTooLarge(format!("cannot allocate {len} flags for keep=all"))
    })?;
    kept.resize(len, false);
    let step = CHUNK as usize;
    let summary = table
        .par_chunks_mut((step * m).max(1))
        .zip(kept.par_chunks_mut(step))
        .zip(raw.par_chunks(step * N_INDICES))
        .enumerate()
        .map(|(c, ((vals, keep), rows))| {
            let mut out = MeasuredBounds::default();
            if progress.stopped() {
                return out;
            }
            let (a, b) = chunk_range(c, count);
            let mut digits = [0usize; MAX_FINGERS];
            let digits = &mut digits[..s.fingers()];
            s.decode(a, digits);
            for (j, row) in rows.chunks_exact(N_INDICES).enumerate() {
                if row[idx::UNCERTAINTY].is_nan() {
                    out.excluded += 1;
                } else {
                    let v = &mut vals[j * m..(j + 1) * m];
                    match terms.kept_values(s, digits, v) {
                        Some(true) => {
                            let mut r = [0.0; N_INDICES];
                            r.copy_from_slice(row);
                            out.bounds.include(&r);
                            out.include_measures(&terms.which, v);
                            keep[j] = true;
                        }
                        Some(false) => out.not_force_closure += 1,
                        None => {}
                    }
                }
                s.advance(digits);
            }
            progress.finish(b - a);
            out
        })
        .reduce(MeasuredBounds::default, |x, y| x.merge(&y));
    terms.failure()?;
    if progress.stopped() {
        return Err(GraspError::Interrupted);
    }
    Ok((table, kept, summary))
}

/// [`Keep::All`]: pass 1 keeps every candidate's raw indices (and measures), pass 2
/// normalizes and scores each kept one into the returned arrays.
fn plan_all<K: Kernel>(
    kern: &K,
    task: &MeasuredTask,
    terms: Option<&Terms>,
    count: u64,
    k: usize,
    obs: &dyn Observer,
) -> Result<Plan> {
    let s = kern.sampled();
    let progress = Progress::passes(obs, count, if terms.is_some() { 3 } else { 2 });
    let (raw, bounds, excluded) = raw_table(kern, count, &progress)?;
    let (table, kept, summary) = match terms {
        None => (
            Vec::new(),
            Vec::new(),
            MeasuredBounds {
                bounds,
                excluded,
                ..MeasuredBounds::default()
            },
        ),
        Some(t) => measure_table(kern, t, &raw, count, &progress)?,
    };
    let scorer = finish_plan(task, terms, s.fingers(), count, &summary)?;
    let m = terms.map_or(0, Terms::len);
    let step = CHUNK as usize;
    let len = count as usize;
    let mut normalized = alloc(len * N_INDICES)?;
    let mut composite = alloc(len)?;
    let mut measures_normalized = alloc(len * m)?;
    // One (possibly empty) slice of the normalized measures per chunk of candidates.
    let measure_parts: Vec<&mut [f64]> = if m > 0 {
        measures_normalized.chunks_mut(step * m).collect()
    } else {
        (0..chunks(count)).map(|_| Default::default()).collect()
    };
    let lists: Vec<TopK> = raw
        .par_chunks(step * N_INDICES)
        .zip(normalized.par_chunks_mut(step * N_INDICES))
        .zip(composite.par_chunks_mut(step))
        .zip(measure_parts.into_par_iter())
        .enumerate()
        .map(|(c, (((r, nrm), comp), mnrm))| {
            let (a, _) = chunk_range(c, count);
            let mut top = TopK::new(k);
            if progress.stopped() {
                return top;
            }
            for (j, ((rr, nn), cc)) in r
                .chunks_exact(N_INDICES)
                .zip(nrm.chunks_exact_mut(N_INDICES))
                .zip(comp.iter_mut())
                .enumerate()
            {
                let i = c * step + j;
                if rr[idx::UNCERTAINTY].is_nan() || (m > 0 && !kept[i]) {
                    continue; // excluded or not kept: the row stays NaN
                }
                let mut row = [0.0; N_INDICES];
                row.copy_from_slice(rr);
                let normed = scorer.normalize(&row);
                nn.copy_from_slice(&normed);
                let mn = &mut mnrm[j * m..(j + 1) * m];
                for (q, v) in mn.iter_mut().enumerate() {
                    *v = scorer.normalize_term(q, table[i * m + q]);
                }
                *cc = scorer.composite_with(&normed, mn);
                top.push(*cc, a + j as u64);
            }
            progress.finish(comp.len() as u64);
            top
        })
        .collect();
    if progress.stopped() {
        return Err(GraspError::Interrupted);
    }
    let top = TopK::merge(lists, k)
        .into_iter()
        .map(|(_, i)| candidate_of(kern, &scorer, terms, i))
        .collect();
    let all = AllValues {
        raw,
        normalized,
        composite,
        measures: table,
        measures_normalized,
    };
    Ok(Plan::of(count, summary, terms, top, Some(all)))
}

/// Raw indices of arbitrary contact sets, `positions.len() / fingers` grasps of `fingers`
/// contacts each, against the regions of `problem` (their centres and extents give the
/// uncertainty index) under its contact model. Models that need normals take them from
/// `normals`, one per position. Runs in parallel.
///
/// # Errors
/// [`GraspError::InvalidProblem`] when the positions do not split into grasps of the
/// problem's finger count, hold a non-finite coordinate, or the model needs normals that are
/// missing, misshapen or not unit vectors.
pub fn evaluate(
    problem: &Problem,
    positions: &[Point],
    normals: Option<&[Point]>,
    threads: Option<usize>,
) -> Result<Vec<Raw>> {
    evaluate_observed(problem, positions, normals, threads, &Silent)
}

/// Grasps per unit of [`evaluate_observed`]'s parallel work: the observer is asked after each.
pub const EVALUATE_CHUNK: usize = 1024;

/// [`evaluate`] with an observer, told after every [`EVALUATE_CHUNK`] grasps and able to
/// stop the call.
///
/// # Errors
/// As [`evaluate`]; [`GraspError::Interrupted`] when the observer stops it.
pub fn evaluate_observed(
    problem: &Problem,
    positions: &[Point],
    normals: Option<&[Point]>,
    threads: Option<usize>,
    observer: &dyn Observer,
) -> Result<Vec<Raw>> {
    let nf = problem.fingers();
    if !positions.len().is_multiple_of(nf) {
        return Err(problem_err!(
            "{} contact positions do not split into grasps of {nf} fingers",
            positions.len()
        ));
    }
    for (i, p) in positions.iter().enumerate() {
        check_coordinates(
            p,
            &format!("grasp {}, finger {}: the position", i / nf, i % nf),
        )?;
    }
    let model = problem.contact();
    let normals = if model.needs_normals() {
        let n = normals.ok_or_else(|| {
            problem_err!(
                "the {} contact model needs a normal for every contact",
                model.name()
            )
        })?;
        if n.len() != positions.len() {
            return Err(problem_err!(
                "{} normals for {} contacts",
                n.len(),
                positions.len()
            ));
        }
        if let Some(i) = n.iter().position(|v| {
            let len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            (len - 1.0).abs() > 1e-9 || len.is_nan()
        }) {
            return Err(problem_err!(
                "grasp {}, finger {}: the normal is not a unit vector",
                i / nf,
                i % nf
            ));
        }
        Some(n)
    } else {
        None
    };
    let geo: Vec<(Point, f64)> = problem
        .regions()
        .iter()
        .map(|r| (r.centre(), r.half_extent()))
        .collect();
    let mode = problem.uncertainty();
    let dim = problem.dim();
    let grasps = positions.len() / nf;
    let progress = Progress::new(observer, grasps as u64);
    let parts: Vec<Vec<Raw>> = with_threads(threads, || {
        positions
            .par_chunks(nf * EVALUATE_CHUNK)
            .enumerate()
            .map(|(c, chunk)| {
                if progress.stopped() {
                    return Vec::new();
                }
                let out: Vec<Raw> = chunk
                    .chunks_exact(nf)
                    .enumerate()
                    .map(|(j, pts)| {
                        let g = c * EVALUATE_CHUNK + j;
                        let unc = pts
                            .iter()
                            .zip(&geo)
                            .map(|(p, (c, h))| uncertainty_term(p, c, *h, mode))
                            .sum::<f64>()
                            / nf as f64;
                        match normals {
                            Some(n) => reference_raw_model(
                                pts,
                                Some(&n[g * nf..(g + 1) * nf]),
                                dim,
                                model,
                                unc,
                            ),
                            None => raw_indices(pts, dim, unc),
                        }
                    })
                    .collect();
                progress.finish(out.len() as u64);
                out
            })
            .collect()
    })?;
    if progress.stopped() {
        return Err(GraspError::Interrupted);
    }
    Ok(parts.into_iter().flatten().collect())
}
