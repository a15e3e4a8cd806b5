//! The search split into its two passes over explicit flat index ranges, for planning on
//! many machines (graspidx's Dask layer) or in pieces.
//!
//! Both passes are pure functions of (problem, task, range) with small results: pass 1
//! ([`bounds_in_range`]) gives the raw-index bounds and the excluded count of a range; the
//! caller merges them ([`Bounds::merge`], exact in any order); pass 2 ([`top_in_range`]) gives
//! the top-k of a range under the global bounds; [`assemble`] merges the lists and builds the
//! [`Plan`]. However the range `0..count` is cut, the plan is bit-identical to
//! [`crate::plan`]'s: min, max and the top-k merge (score, then lowest index) are exact.

use crate::error::{GraspError, Result};
use crate::kernel::candidates::{GenericKernel, Kernel, PlanarKernel};
use crate::kernel::sampled::Sampled;
use crate::measures::MeasuredTask;
use crate::model::composite::{Bounds, Scorer};
use crate::model::indices::Raw;
use crate::model::problem::{Problem, Task};
use crate::progress::{Observer, Progress};
use crate::search::driver::{
    candidate_of, finish_plan, range_bounds, range_summary, range_top, with_kernel, with_threads,
    Plan,
};
use crate::search::terms::{MeasuredBounds, Terms, WithTerms};
use crate::search::topk::merge_top;
use rayon::prelude::*;

/// Pass 1 of a range: the bounds of its scored candidates and how many it excluded.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RangeBounds {
    /// Raw-index bounds over the range's scored candidates.
    pub bounds: Bounds,
    /// Candidates of the range excluded for coinciding contacts.
    pub excluded: u64,
}

/// Pass 2 of a range: its best candidates and how many it scored.
#[derive(Debug, Clone, PartialEq)]
pub struct RangeTop {
    /// `(composite, flat index)`, best first (ties: lowest index first).
    pub top: Vec<(f64, u64)>,
    /// Candidates of the range that were scored (not excluded).
    pub scored: u64,
}

/// The problem's candidate count, after checking that `start..end` lies inside it.
///
/// # Errors
/// [`GraspError::InvalidArgument`] for a range outside `0..count`.
pub(crate) fn check_range(problem: &Problem, start: u64, end: u64) -> Result<u64> {
    let count = problem.candidate_count()?;
    if start > end || end > count {
        return Err(GraspError::InvalidArgument(format!(
            "range {start}..{end} is not inside 0..{count}"
        )));
    }
    Ok(count)
}

/// Pass 1 over the candidates `start..end`.
///
/// # Errors
/// [`GraspError::InvalidArgument`] for a range outside `0..count` or a bad thread count;
/// [`GraspError::Interrupted`] when the observer stops it.
pub fn bounds_in_range(
    problem: &Problem,
    start: u64,
    end: u64,
    threads: Option<usize>,
    observer: &dyn Observer,
) -> Result<RangeBounds> {
    bounds_in_range_from(problem, start, end, &Bounds::default(), threads, observer)
}

/// [`bounds_in_range`] starting from `seeds`, bounds that candidates of the problem are
/// known to reach (the [`seed_raw`] of [`seed_candidates`]): the range prunes against them
/// from its first cell, and its bounds are the union of theirs and the range's. Merged
/// over any cut of `0..count`, the exact global bounds (the seeds are candidates too).
///
/// # Errors
/// As [`bounds_in_range`].
pub fn bounds_in_range_from(
    problem: &Problem,
    start: u64,
    end: u64,
    seeds: &Bounds,
    threads: Option<usize>,
    observer: &dyn Observer,
) -> Result<RangeBounds> {
    check_range(problem, start, end)?;
    let sampled = Sampled::new(problem)?;
    let progress = Progress::new(observer, end - start);
    let (bounds, excluded) = with_kernel!(&sampled, |kern| with_threads(threads, || {
        range_bounds(&kern, start, end, seeds, true, &progress)
    })?);
    if progress.stopped() {
        return Err(GraspError::Interrupted);
    }
    Ok(RangeBounds { bounds, excluded })
}

/// About `n` flat indices spread evenly over `0..count` (all of them when `count <= n`):
/// the global seeds a cut of the range into chunks shares ([`seed_raw`],
/// [`seed_floor`]). Distinct when `n <= count` (they are at least `count / n` apart).
///
/// # Errors
/// [`GraspError::InvalidProblem`] when the candidate count overflows.
pub fn seed_candidates(problem: &Problem, n: u64) -> Result<Vec<u64>> {
    let count = problem.candidate_count()?;
    let n = n.min(count);
    Ok((0..n)
        .map(|i| ((2 * i as u128 + 1) * count as u128 / (2 * n as u128)) as u64)
        .collect())
}

/// The global seeds that are not excluded: their flat `indices` and exact raw indices
/// `raws` (row for row), as the plan computes them.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Seeds {
    /// Flat indices of the seeds that are not excluded, in the order given.
    pub indices: Vec<u64>,
    /// Their raw indices.
    pub raws: Vec<Raw>,
}

/// The exact raw indices of the candidates `indices` that are not excluded, as the plan
/// computes them (in parallel, on the current rayon pool): the global seeds' values, once.
/// Their [`Bounds::include`]s start every range's pass 1 ([`bounds_in_range_from`]), and
/// [`seed_floor`] or [`climbed_floor`] scores them for pass 2.
///
/// # Errors
/// [`GraspError::InvalidArgument`] for an index outside the problem.
pub fn seed_raw(problem: &Problem, indices: &[u64]) -> Result<Seeds> {
    let count = problem.candidate_count()?;
    check_indices(indices, count)?;
    let sampled = Sampled::new(problem)?;
    let raws: Vec<Option<Raw>> = with_kernel!(&sampled, |kern| indices
        .par_iter()
        .map(|&i| {
            let mut digits = vec![0usize; sampled.fingers()];
            sampled.decode(i, &mut digits);
            kern.raw(&digits)
        })
        .collect());
    let mut seeds = Seeds::default();
    for (&i, raw) in indices.iter().zip(raws) {
        if let Some(raw) = raw {
            seeds.indices.push(i);
            seeds.raws.push(raw);
        }
    }
    Ok(seeds)
}

/// The `k`-th best composite of the raw indices `raws` of distinct candidates ([`seed_raw`])
/// under the global `bounds` (`-inf` for fewer than `k` of them): `k` candidates reach it,
/// so every range may skip what is certainly below it ([`top_in_range_above`]).
///
/// # Errors
/// [`GraspError::InvalidArgument`] for `k` of 0; [`GraspError::InvalidTask`] for a task
/// that scores nothing.
pub fn seed_floor(
    problem: &Problem,
    task: &Task,
    bounds: &Bounds,
    raws: &[Raw],
    k: usize,
) -> Result<f64> {
    if k == 0 {
        return Err(GraspError::InvalidArgument("top must be at least 1".into()));
    }
    let scorer = Scorer::new(*bounds, task, problem.fingers())?;
    let mut scores: Vec<f64> = raws.iter().map(|raw| scorer.score(raw)).collect();
    if scores.len() < k {
        return Ok(f64::NEG_INFINITY);
    }
    scores.sort_by(|a, b| b.total_cmp(a));
    Ok(scores[k - 1])
}

/// Most candidates [`climbed_floor`] evaluates per seed it starts from, beyond the seeds ...
pub const CLIMB_PER_START: usize = 64;
/// ... and in all.
pub const CLIMB_MAX: usize = 4096;

/// [`seed_floor`] raised by a local search: from the best `k` of the seeds (`indices`, the
/// flat indices of `raws`, distinct), the `k` best candidates found so far each try moving
/// one finger's sample by `+-step` in the search order (where neighbouring samples lie
/// close in space, docs/performance.md section 10), the step starting at an eighth of the
/// finger's samples and halving whenever a round finds nothing better, until it is below 1
/// or `min(k * CLIMB_PER_START, CLIMB_MAX)` candidates are evaluated. The result is the
/// `k`-th best composite of the distinct candidates evaluated (the seeds included; excluded
/// candidates count as `-inf`): `k` candidates reach it, so it is a floor for
/// [`top_in_range_above`] like [`seed_floor`]'s, and never below it. `raws` must be the
/// exact raw indices of `indices` ([`seed_raw`]). Deterministic for any thread count (each
/// round's candidates are evaluated in parallel, merged in order).
///
/// # Errors
/// As [`seed_floor`]; [`GraspError::InvalidArgument`] for `indices` and `raws` of different
/// lengths or an index outside the problem.
#[allow(clippy::too_many_arguments)]
pub fn climbed_floor(
    problem: &Problem,
    task: &Task,
    bounds: &Bounds,
    indices: &[u64],
    raws: &[Raw],
    k: usize,
    threads: Option<usize>,
) -> Result<f64> {
    if k == 0 {
        return Err(GraspError::InvalidArgument("top must be at least 1".into()));
    }
    if indices.len() != raws.len() {
        return Err(GraspError::InvalidArgument(format!(
            "{} seed indices for {} raw rows",
            indices.len(),
            raws.len()
        )));
    }
    let count = problem.candidate_count()?;
    check_indices(indices, count)?;
    let scorer = Scorer::new(*bounds, task, problem.fingers())?;
    let score = |raw: &Raw| {
        let s = scorer.score(raw);
        if s.is_nan() {
            f64::NEG_INFINITY
        } else {
            s
        }
    };
    let mut seen: std::collections::HashMap<u64, f64> = indices
        .iter()
        .zip(raws)
        .map(|(&i, raw)| (i, score(raw)))
        .collect();
    if seen.len() < k {
        return Ok(f64::NEG_INFINITY);
    }
    let best_of = |seen: &std::collections::HashMap<u64, f64>| {
        merge_top(seen.iter().map(|(&i, &s)| (s, i)).collect(), k)
    };
    let sampled = Sampled::new(problem)?;
    let nf = sampled.fingers();
    let counts = sampled.counts().to_vec();
    let mut steps: Vec<usize> = counts.iter().map(|&n| (n / 8).max(1)).collect();
    let budget = k.saturating_mul(CLIMB_PER_START).min(CLIMB_MAX);
    let mut spent = 0usize;
    let mut top = best_of(&seen);
    with_kernel!(&sampled, |kern| with_threads(threads, || {
        while spent < budget && steps.iter().any(|&s| s > 0) {
            // This round's new neighbours of the current top list, in a fixed order.
            let mut batch: Vec<(u64, Vec<usize>)> = Vec::new();
            let mut queued = std::collections::HashSet::new();
            let mut digits = vec![0usize; nf];
            for &(_, index) in &top {
                sampled.decode(index, &mut digits);
                for f in 0..nf {
                    let (d, step) = (digits[f], steps[f]);
                    for moved in [d.checked_add(step), d.checked_sub(step)] {
                        let Some(m) = moved.filter(|&m| step > 0 && m < counts[f]) else {
                            continue;
                        };
                        let mut nd = digits.clone();
                        nd[f] = m;
                        let i = sampled.user_index(&nd);
                        if !seen.contains_key(&i) && queued.insert(i) {
                            batch.push((i, nd));
                        }
                    }
                }
            }
            batch.truncate(budget - spent);
            spent += batch.len();
            let scores: Vec<f64> = batch
                .par_iter()
                .map(|(_, d)| kern.raw(d).map_or(f64::NEG_INFINITY, |raw| score(&raw)))
                .collect();
            let kth = top.last().map_or(f64::NEG_INFINITY, |t| t.0);
            let better = scores.iter().any(|&s| s > kth);
            for ((i, _), s) in batch.iter().zip(scores) {
                seen.insert(*i, s);
            }
            top = best_of(&seen);
            if !better {
                steps.iter_mut().for_each(|s| *s /= 2);
            }
        }
    }))?;
    Ok(top.get(k - 1).map_or(f64::NEG_INFINITY, |t| t.0))
}

fn check_indices(indices: &[u64], count: u64) -> Result<()> {
    match indices.iter().find(|&&i| i >= count) {
        Some(bad) => Err(GraspError::InvalidArgument(format!(
            "candidate index {bad} is outside 0..{count}"
        ))),
        None => Ok(()),
    }
}

/// Pass 2 over the candidates `start..end`: the top `k` under the global `bounds`.
///
/// # Errors
/// As [`bounds_in_range`], and [`GraspError::InvalidTask`] for a task that scores nothing.
#[allow(clippy::too_many_arguments)]
pub fn top_in_range(
    problem: &Problem,
    task: &Task,
    bounds: &Bounds,
    start: u64,
    end: u64,
    k: usize,
    threads: Option<usize>,
    observer: &dyn Observer,
) -> Result<RangeTop> {
    top_in_range_above(
        problem,
        task,
        bounds,
        start,
        end,
        k,
        f64::NEG_INFINITY,
        threads,
        observer,
    )
}

/// [`top_in_range`] skipping every candidate certainly below `floor`, a composite that `k`
/// candidates of the problem are known to reach ([`seed_floor`]; `-inf` for none). The
/// range's list may then hold fewer than `k` candidates, but every candidate of the global
/// top `k` is in its range's list: merged over any cut of `0..count`, the same top `k`.
/// `scored` still counts every candidate of the range that is not excluded.
///
/// # Errors
/// As [`top_in_range`]; [`GraspError::InvalidArgument`] for a NaN `floor`.
#[allow(clippy::too_many_arguments)]
pub fn top_in_range_above(
    problem: &Problem,
    task: &Task,
    bounds: &Bounds,
    start: u64,
    end: u64,
    k: usize,
    floor: f64,
    threads: Option<usize>,
    observer: &dyn Observer,
) -> Result<RangeTop> {
    let summary = MeasuredBounds {
        bounds: *bounds,
        ..MeasuredBounds::default()
    };
    top_in_range_with(
        problem,
        &MeasuredTask::from(task),
        &summary,
        start,
        end,
        k,
        floor,
        threads,
        observer,
    )
}

/// Merges the ranges' top lists into the [`Plan`] [`crate::plan`] would return with
/// [`crate::Keep::Best`], given the merged bounds and excluded count of every range.
///
/// # Errors
/// [`GraspError::InvalidProblem`] when every candidate was excluded; an index outside the
/// problem is [`GraspError::InvalidArgument`].
pub fn assemble(
    problem: &Problem,
    task: &Task,
    bounds: Bounds,
    excluded: u64,
    tops: Vec<Vec<(f64, u64)>>,
    k: usize,
) -> Result<Plan> {
    let summary = MeasuredBounds {
        bounds,
        excluded,
        ..MeasuredBounds::default()
    };
    assemble_with(problem, &MeasuredTask::from(task), summary, tops, k)
}

/// Pass 1 of any task over the candidates `start..end`: its summary (the indices' and the
/// measures' bounds over the kept candidates, the excluded and not-force-closure counts),
/// starting from `seeds` as [`bounds_in_range_from`]; merge the ranges' with
/// [`MeasuredBounds::merge`]. The same pass as [`crate::plan_with_measures`]'s.
///
/// # Errors
/// As [`bounds_in_range`]; [`GraspError::InvalidArgument`] for seeds given to a task that
/// requires force closure (the seeds' bounds need not be those of kept candidates), and as
/// [`crate::plan_with_measures`] for its measures.
pub fn summary_in_range(
    problem: &Problem,
    task: &MeasuredTask,
    seeds: &Bounds,
    start: u64,
    end: u64,
    threads: Option<usize>,
    observer: &dyn Observer,
) -> Result<MeasuredBounds> {
    check_range(problem, start, end)?;
    if task.requires_force_closure() && *seeds != Bounds::default() {
        return Err(GraspError::InvalidArgument(
            "seeds apply to tasks without a force-closure requirement".into(),
        ));
    }
    let sampled = Sampled::new(problem)?;
    let terms = Terms::new(problem, &sampled, task)?;
    let passes = if terms.is_some() { 2 } else { 1 };
    let progress = Progress::passes(observer, end - start, passes);
    let summary = with_kernel!(&sampled, |kern| with_threads(threads, || match &terms {
        None => range_summary(&kern, None, start, end, seeds, true, &progress),
        Some(t) => {
            let wk = WithTerms {
                kern: &kern,
                terms: t,
            };
            range_summary(&wk, Some(t), start, end, seeds, true, &progress)
        }
    })?)?;
    if progress.stopped() {
        return Err(GraspError::Interrupted);
    }
    Ok(summary)
}

/// Pass 2 of any task over the candidates `start..end`: the top `k` under the merged pass-1
/// `summary` of every range, skipping what is certainly below `floor` as
/// [`top_in_range_above`] (a task with measures takes `-inf`: the seeds' floors score the
/// indices alone). The same pass as [`crate::plan_with_measures`]'s.
///
/// # Errors
/// As [`top_in_range_above`]; [`GraspError::InvalidArgument`] for a finite floor with a
/// task with measures; [`GraspError::InvalidTask`] as [`crate::plan_with_measures`].
#[allow(clippy::too_many_arguments)]
pub fn top_in_range_with(
    problem: &Problem,
    task: &MeasuredTask,
    summary: &MeasuredBounds,
    start: u64,
    end: u64,
    k: usize,
    floor: f64,
    threads: Option<usize>,
    observer: &dyn Observer,
) -> Result<RangeTop> {
    let count = check_range(problem, start, end)?;
    if k == 0 {
        return Err(GraspError::InvalidArgument("top must be at least 1".into()));
    }
    if floor.is_nan() || (task.uses_measures() && floor != f64::NEG_INFINITY) {
        return Err(GraspError::InvalidArgument(format!(
            "floor must not be NaN, and -inf for a task with measures; got {floor}"
        )));
    }
    let sampled = Sampled::new(problem)?;
    let terms = Terms::new(problem, &sampled, task)?;
    let scorer = finish_plan(task, terms.as_ref(), problem.fingers(), count, summary)?;
    let progress = Progress::new(observer, end - start);
    let (top, scored) = with_kernel!(&sampled, |kern| with_threads(threads, || match &terms {
        None => range_top(&kern, &scorer, start, end, k, floor, true, &progress),
        Some(t) => {
            let wk = WithTerms {
                kern: &kern,
                terms: t,
            };
            range_top(&wk, &scorer, start, end, k, floor, true, &progress)
        }
    })?);
    if progress.stopped() {
        return Err(GraspError::Interrupted);
    }
    if let Some(t) = &terms {
        t.failure()?;
    }
    Ok(RangeTop { top, scored })
}

/// Merges the ranges' top lists of any task into the [`Plan`]
/// [`crate::plan_with_measures`] would return with [`crate::Keep::Best`], given the merged
/// pass-1 `summary` of every range.
///
/// # Errors
/// As [`assemble`]; [`GraspError::InvalidTask`] as [`crate::plan_with_measures`].
pub fn assemble_with(
    problem: &Problem,
    task: &MeasuredTask,
    summary: MeasuredBounds,
    tops: Vec<Vec<(f64, u64)>>,
    k: usize,
) -> Result<Plan> {
    let count = problem.candidate_count()?;
    let sampled = Sampled::new(problem)?;
    let terms = Terms::new(problem, &sampled, task)?;
    let scorer = finish_plan(task, terms.as_ref(), problem.fingers(), count, &summary)?;
    let all: Vec<(f64, u64)> = tops.into_iter().flatten().collect();
    if let Some(&(_, bad)) = all.iter().find(|it| it.1 >= count) {
        return Err(GraspError::InvalidArgument(format!(
            "candidate index {bad} is outside 0..{count}"
        )));
    }
    let all = merge_top(all, k);
    let top = with_kernel!(&sampled, |kern| all
        .iter()
        .map(|&(_, i)| candidate_of(&kern, &scorer, terms.as_ref(), i))
        .collect());
    if let Some(t) = &terms {
        t.failure()?;
    }
    Ok(Plan::of(count, summary, terms.as_ref(), top, None))
}
