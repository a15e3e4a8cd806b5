//! Exhaustive optimal-grasp search (seed section 3, ARCHITECTURE.md "How data flows").
//!
//! Start at [`plan`]. The problem is sampled once into a [`Sampled`] table; the flat
//! candidate range `0..count` (finger 1 slowest, MODEL.md section 4) is cut into fixed-size
//! chunks that rayon spreads over the threads. Pass 1 reduces the [`Bounds`] of every raw
//! index, pass 2 normalizes, scores and keeps a top-k per chunk; the chunk lists are merged in
//! chunk order. Chunk boundaries never depend on the thread count, and min, max and the
//! top-k merge are exact, so results are bit-identical for any number of threads.
//! Memory is O(k) unless [`Keep::All`] asks for every candidate's values.

use crate::composite::{Bounds, Scorer};
use crate::error::{problem_err, GraspError, Result};
use crate::geometry::{distance, Dim, Point};
use crate::indices::{reference_raw, stability, uncertainty_term, Raw, N_INDICES};
use crate::planar::{self, MAX_FINGERS};
use crate::problem::{Problem, Task};
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// Two contacts closer than this (metres) coincide: the candidate is excluded.
pub const COINCIDENCE_TOLERANCE: f64 = 1e-12;

/// Candidates per chunk: the unit of parallel work, progress and cancellation.
pub const CHUNK: u64 = 1 << 15;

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
    keep: Keep,
    top: usize,
    threads: Option<usize>,
    max_all_bytes: Option<u64>,
}

impl Default for SearchOptions {
    fn default() -> Self {
        SearchOptions {
            keep: Keep::Best,
            top: 10,
            threads: None,
            max_all_bytes: None,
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

    /// Largest allocation [`Keep::All`] may make, in bytes; `None` (the default) allows 80 %
    /// of the memory the system reports available.
    #[must_use]
    pub fn max_all_bytes(mut self, bytes: Option<u64>) -> Self {
        self.max_all_bytes = bytes;
        self
    }
}

/// Receives progress from a running search and may stop it.
pub trait Observer: Sync {
    /// Called after each chunk with the candidates finished so far. Return `false` to stop
    /// the search, which then fails with [`GraspError::Interrupted`].
    fn progress(&self, done: u64, total: u64) -> bool;
}

/// An observer that never stops anything.
#[derive(Debug, Default, Clone, Copy)]
pub struct Silent;

impl Observer for Silent {
    fn progress(&self, _done: u64, _total: u64) -> bool {
        true
    }
}

/// One scored candidate.
#[derive(Debug, Clone, PartialEq)]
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
}

/// Every candidate's values, candidate-major (`Keep::All`). Excluded candidates hold NaN.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AllValues {
    /// `count x 5` raw indices.
    pub raw: Vec<f64>,
    /// `count x 5` normalized indices.
    pub normalized: Vec<f64>,
    /// `count` composites.
    pub composite: Vec<f64>,
}

/// The outcome of [`plan`].
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Candidates enumerated (the product of the sample counts).
    pub count: u64,
    /// Candidates excluded because two contacts coincide.
    pub excluded: u64,
    /// Bounds of the raw indices over the scored candidates.
    pub bounds: Bounds,
    /// The best candidates, best first (ties: lowest index first).
    pub top: Vec<Candidate>,
    /// Every candidate's values with [`Keep::All`].
    pub all: Option<AllValues>,
}

/// The problem sampled once: what each sample contributes to every candidate.
#[derive(Debug, Clone)]
pub struct Sampled {
    dim: Dim,
    counts: Vec<usize>,
    points: Vec<Vec<Point>>,
    uncertainty: Vec<Vec<f64>>,
    close_pairs: Vec<(usize, usize)>,
}

fn boxes_near(a: &(Point, Point), b: &(Point, Point), tol: f64) -> bool {
    (0..3).all(|k| a.0[k] <= b.1[k] + tol && b.0[k] <= a.1[k] + tol)
}

impl Sampled {
    /// Samples every region and precomputes the per-sample uncertainty terms.
    ///
    /// # Errors
    /// As [`crate::geometry::Region::sample`].
    pub fn new(problem: &Problem) -> Result<Self> {
        let mut points = Vec::with_capacity(problem.fingers());
        let mut uncertainty = Vec::with_capacity(problem.fingers());
        for (region, &n) in problem.regions().iter().zip(problem.samples()) {
            let pts = region.sample(n)?;
            let (c, h) = (region.centre(), region.half_extent());
            uncertainty.push(
                pts.iter()
                    .map(|p| uncertainty_term(p, &c, h, problem.uncertainty()))
                    .collect(),
            );
            points.push(pts);
        }
        let boxes: Vec<_> = problem.regions().iter().map(|r| r.bounding_box()).collect();
        let mut close_pairs = Vec::new();
        for a in 0..boxes.len() {
            for b in a + 1..boxes.len() {
                if boxes_near(&boxes[a], &boxes[b], COINCIDENCE_TOLERANCE) {
                    close_pairs.push((a, b));
                }
            }
        }
        Ok(Sampled {
            dim: problem.dim(),
            counts: problem.samples().to_vec(),
            points,
            uncertainty,
            close_pairs,
        })
    }

    /// Number of fingers.
    pub fn fingers(&self) -> usize {
        self.counts.len()
    }

    /// Writes the per-finger sample indices of flat candidate `index` into `digits`.
    #[inline]
    pub fn decode(&self, mut index: u64, digits: &mut [usize]) {
        for f in (0..self.counts.len()).rev() {
            let n = self.counts[f] as u64;
            digits[f] = (index % n) as usize;
            index /= n;
        }
    }

    #[inline]
    fn advance(&self, digits: &mut [usize]) {
        for f in (0..self.counts.len()).rev() {
            digits[f] += 1;
            if digits[f] < self.counts[f] {
                return;
            }
            digits[f] = 0;
        }
    }

    /// Contact positions of the candidate with these sample indices.
    pub fn positions(&self, digits: &[usize]) -> Vec<Point> {
        digits
            .iter()
            .enumerate()
            .map(|(f, &d)| self.points[f][d])
            .collect()
    }

    /// Raw indices of the candidate with these sample indices, `None` when two contacts
    /// coincide.
    #[inline]
    pub fn raw(&self, digits: &[usize]) -> Option<Raw> {
        let nf = self.counts.len();
        let mut p = [[0.0; 3]; MAX_FINGERS];
        let mut unc = 0.0;
        for f in 0..nf {
            p[f] = self.points[f][digits[f]];
            unc += self.uncertainty[f][digits[f]];
        }
        for &(a, b) in &self.close_pairs {
            if distance(&p[a], &p[b]) < COINCIDENCE_TOLERANCE {
                return None;
            }
        }
        Some(raw_indices(&p[..nf], self.dim, unc / nf as f64))
    }
}

/// Raw indices of one contact set, by the fast exact kernel where it applies and by the SVD
/// reference elsewhere. `uncertainty` is the averaged uncertainty index.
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
        if let Some((force, task, stiff)) = planar::jacobian_indices(&xs[..nf], &ys[..nf]) {
            return [stability(p), uncertainty, force, task, stiff];
        }
    }
    reference_raw(p, dim, uncertainty)
}

/// Keeps the best `k` of the `(score, index)` pairs it is shown, best first.
#[derive(Debug, Clone)]
struct TopK {
    k: usize,
    items: Vec<(f64, u64)>,
}

#[inline]
fn better(a: (f64, u64), b: (f64, u64)) -> bool {
    a.0 > b.0 || (a.0 == b.0 && a.1 < b.1)
}

impl TopK {
    fn new(k: usize) -> Self {
        TopK {
            k,
            items: Vec::with_capacity(k.min(1024) + 1),
        }
    }

    #[inline]
    fn push(&mut self, score: f64, index: u64) {
        let item = (score, index);
        if self.items.len() == self.k {
            match self.items.last() {
                Some(&last) if better(item, last) => {}
                _ => return,
            }
        }
        let pos = self.items.partition_point(|&it| better(it, item));
        self.items.insert(pos, item);
        self.items.truncate(self.k);
    }

    fn merge(lists: Vec<TopK>, k: usize) -> Vec<(f64, u64)> {
        let mut all: Vec<(f64, u64)> = lists.into_iter().flat_map(|t| t.items).collect();
        all.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        all.truncate(k);
        all
    }
}

fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

fn thread_count(requested: Option<usize>) -> Result<Option<usize>> {
    if let Some(n) = requested {
        if n == 0 {
            return Err(GraspError::InvalidArgument(
                "threads must be at least 1".into(),
            ));
        }
        return Ok(Some(n));
    }
    match std::env::var("GRASPIDX_THREADS") {
        Err(_) => Ok(None),
        Ok(s) => match s.trim().parse::<usize>() {
            Ok(n) if n >= 1 => Ok(Some(n)),
            _ => Err(GraspError::InvalidArgument(format!(
                "GRASPIDX_THREADS must be a whole number >= 1, got {s:?}"
            ))),
        },
    }
}

/// Runs `f` on a rayon pool of the requested size (or the global pool).
pub(crate) fn with_threads<T: Send>(
    threads: Option<usize>,
    f: impl FnOnce() -> T + Send,
) -> Result<T> {
    match thread_count(threads)? {
        None => Ok(f()),
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| {
                    GraspError::InvalidArgument(format!("cannot start {n} threads: {e}"))
                })?;
            Ok(pool.install(f))
        }
    }
}

/// Shared progress accounting of one pass.
struct Progress<'a> {
    observer: &'a dyn Observer,
    done: AtomicU64,
    total: u64,
    stop: AtomicBool,
}

impl<'a> Progress<'a> {
    fn new(observer: &'a dyn Observer, total: u64) -> Self {
        Progress {
            observer,
            done: AtomicU64::new(0),
            total,
            stop: AtomicBool::new(false),
        }
    }

    fn stopped(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }

    fn finish(&self, n: u64) {
        let done = self.done.fetch_add(n, Ordering::Relaxed) + n;
        if !self.observer.progress(done, self.total) {
            self.stop.store(true, Ordering::Relaxed);
        }
    }
}

fn chunk_range(c: usize, count: u64) -> (u64, u64) {
    let start = c as u64 * CHUNK;
    (start, (start + CHUNK).min(count))
}

fn chunks(count: u64) -> usize {
    count.div_ceil(CHUNK) as usize
}

/// Pass 1 over one range: bounds and excluded count.
fn bounds_of_range(s: &Sampled, start: u64, end: u64) -> (Bounds, u64) {
    let mut digits = [0usize; MAX_FINGERS];
    let digits = &mut digits[..s.fingers()];
    s.decode(start, digits);
    let mut bounds = Bounds::default();
    let mut excluded = 0;
    for _ in start..end {
        match s.raw(digits) {
            Some(raw) => bounds.include(&raw),
            None => excluded += 1,
        }
        s.advance(digits);
    }
    (bounds, excluded)
}

/// Pass 2 over one range: the top-k of the range.
fn top_of_range(s: &Sampled, scorer: &Scorer, start: u64, end: u64, k: usize) -> TopK {
    let mut digits = [0usize; MAX_FINGERS];
    let digits = &mut digits[..s.fingers()];
    s.decode(start, digits);
    let mut top = TopK::new(k);
    for index in start..end {
        if let Some(raw) = s.raw(digits) {
            top.push(scorer.score(&raw), index);
        }
        s.advance(digits);
    }
    top
}

fn candidate(s: &Sampled, scorer: &Scorer, index: u64) -> Candidate {
    let mut digits = vec![0usize; s.fingers()];
    s.decode(index, &mut digits);
    let positions = s.positions(&digits);
    let raw = s.raw(&digits).unwrap_or([f64::NAN; N_INDICES]);
    let normalized = scorer.normalize(&raw);
    Candidate {
        index,
        composite: scorer.composite(&normalized),
        samples: digits,
        positions,
        raw,
        normalized,
    }
}

/// Plans the optimal grasp: evaluates every candidate of `problem` and ranks them by the
/// composite index of `task`.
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
    if options.top == 0 {
        return Err(GraspError::InvalidArgument("top must be at least 1".into()));
    }
    let count = problem.candidate_count()?;
    let sampled = Sampled::new(problem)?;
    // Reject a task that scores nothing before doing any work.
    Scorer::new(Bounds::default(), task, problem.fingers())?;
    let k = options.top.min(count as usize);
    match options.keep {
        Keep::Best => with_threads(options.threads, || {
            plan_best(&sampled, task, count, k, observer)
        })?,
        Keep::All => {
            let bytes = (count as u128) * (2 * N_INDICES as u128 + 1) * 8;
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
            with_threads(options.threads, || {
                plan_all(&sampled, task, count, k, observer)
            })?
        }
    }
}

fn finish_plan(
    s: &Sampled,
    task: &Task,
    count: u64,
    bounds: Bounds,
    excluded: u64,
) -> Result<Scorer> {
    if excluded == count {
        return Err(problem_err!(
            "every one of the {count} candidates has coinciding contacts; no grasp to score"
        ));
    }
    Scorer::new(bounds, task, s.fingers())
}

fn plan_best(s: &Sampled, task: &Task, count: u64, k: usize, obs: &dyn Observer) -> Result<Plan> {
    let n = chunks(count);
    let progress = Progress::new(obs, 2 * count);
    let (bounds, excluded) = (0..n)
        .into_par_iter()
        .map(|c| {
            if progress.stopped() {
                return (Bounds::default(), 0);
            }
            let (a, b) = chunk_range(c, count);
            let out = bounds_of_range(s, a, b);
            progress.finish(b - a);
            out
        })
        .reduce(
            || (Bounds::default(), 0),
            |x, y| (x.0.merge(&y.0), x.1 + y.1),
        );
    if progress.stopped() {
        return Err(GraspError::Interrupted);
    }
    let scorer = finish_plan(s, task, count, bounds, excluded)?;
    let lists: Vec<TopK> = (0..n)
        .into_par_iter()
        .map(|c| {
            if progress.stopped() {
                return TopK::new(k);
            }
            let (a, b) = chunk_range(c, count);
            let out = top_of_range(s, &scorer, a, b, k);
            progress.finish(b - a);
            out
        })
        .collect();
    if progress.stopped() {
        return Err(GraspError::Interrupted);
    }
    let top = TopK::merge(lists, k)
        .into_iter()
        .map(|(_, i)| candidate(s, &scorer, i))
        .collect();
    Ok(Plan {
        count,
        excluded,
        bounds,
        top,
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

fn plan_all(s: &Sampled, task: &Task, count: u64, k: usize, obs: &dyn Observer) -> Result<Plan> {
    let len = usize::try_from(count)
        .map_err(|_| GraspError::ResultTooLarge(format!("{count} candidates do not fit memory")))?;
    let mut raw = alloc(len * N_INDICES)?;
    let mut normalized = alloc(len * N_INDICES)?;
    let mut composite = alloc(len)?;
    let progress = Progress::new(obs, 2 * count);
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
                match s.raw(digits) {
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
    let scorer = finish_plan(s, task, count, bounds, excluded)?;
    let lists: Vec<TopK> = raw
        .par_chunks(step * N_INDICES)
        .zip(normalized.par_chunks_mut(step * N_INDICES))
        .zip(composite.par_chunks_mut(step))
        .enumerate()
        .map(|(c, ((r, nrm), comp))| {
            let (a, _) = chunk_range(c, count);
            let mut top = TopK::new(k);
            for (j, ((rr, nn), cc)) in r
                .chunks_exact(N_INDICES)
                .zip(nrm.chunks_exact_mut(N_INDICES))
                .zip(comp.iter_mut())
                .enumerate()
            {
                if rr.iter().all(|v| v.is_nan()) {
                    continue; // excluded candidate stays NaN
                }
                let mut row = [0.0; N_INDICES];
                row.copy_from_slice(rr);
                let normed = scorer.normalize(&row);
                nn.copy_from_slice(&normed);
                *cc = scorer.composite(&normed);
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
        .map(|(_, i)| candidate(s, &scorer, i))
        .collect();
    Ok(Plan {
        count,
        excluded,
        bounds,
        top,
        all: Some(AllValues {
            raw,
            normalized,
            composite,
        }),
    })
}

/// Raw indices of arbitrary contact sets, `positions.len() / fingers` grasps of `fingers`
/// contacts each, against the regions of `problem` (their centres and extents give the
/// uncertainty index). Runs in parallel.
///
/// # Errors
/// [`GraspError::InvalidProblem`] when the positions do not split into grasps of the
/// problem's finger count, or hold a non-finite coordinate.
pub fn evaluate(
    problem: &Problem,
    positions: &[Point],
    threads: Option<usize>,
) -> Result<Vec<Raw>> {
    let nf = problem.fingers();
    if !positions.len().is_multiple_of(nf) {
        return Err(problem_err!(
            "{} contact positions do not split into grasps of {nf} fingers",
            positions.len()
        ));
    }
    if let Some(i) = positions
        .iter()
        .position(|p| !p.iter().all(|v| v.is_finite()))
    {
        return Err(problem_err!(
            "grasp {}, finger {}: non-finite position",
            i / nf,
            i % nf
        ));
    }
    let geo: Vec<(Point, f64)> = problem
        .regions()
        .iter()
        .map(|r| (r.centre(), r.half_extent()))
        .collect();
    let mode = problem.uncertainty();
    let dim = problem.dim();
    with_threads(threads, || {
        positions
            .par_chunks(nf)
            .map(|g| {
                let unc = g
                    .iter()
                    .zip(&geo)
                    .map(|(p, (c, h))| uncertainty_term(p, c, *h, mode))
                    .sum::<f64>()
                    / nf as f64;
                raw_indices(g, dim, unc)
            })
            .collect()
    })
}
