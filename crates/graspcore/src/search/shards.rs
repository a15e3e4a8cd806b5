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
use crate::kernel::candidates::{GenericKernel, PlanarKernel};
use crate::kernel::sampled::Sampled;
use crate::model::composite::{Bounds, Scorer};
use crate::model::problem::{Problem, Task};
use crate::search::driver::{
    candidate_of, range_bounds, range_top, with_kernel, with_threads, Plan,
};
use crate::search::progress::{Observer, Progress};
use crate::search::topk::merge_top;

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
    check_range(problem, start, end)?;
    let sampled = Sampled::new(problem)?;
    let progress = Progress::new(observer, end - start);
    let (bounds, excluded) = with_kernel!(&sampled, |kern| with_threads(threads, || {
        range_bounds(&kern, start, end, true, &progress)
    })?);
    if progress.stopped() {
        return Err(GraspError::Interrupted);
    }
    Ok(RangeBounds { bounds, excluded })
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
    check_range(problem, start, end)?;
    if k == 0 {
        return Err(GraspError::InvalidArgument("top must be at least 1".into()));
    }
    let sampled = Sampled::new(problem)?;
    let scorer = Scorer::new(*bounds, task, problem.fingers())?;
    let progress = Progress::new(observer, end - start);
    let (top, scored) = with_kernel!(&sampled, |kern| with_threads(threads, || {
        range_top(&kern, &scorer, start, end, k, true, &progress)
    })?);
    if progress.stopped() {
        return Err(GraspError::Interrupted);
    }
    Ok(RangeTop { top, scored })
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
    let count = problem.candidate_count()?;
    if excluded >= count {
        return Err(GraspError::InvalidProblem(format!(
            "every one of the {count} candidates has coinciding contacts; no grasp to score"
        )));
    }
    let sampled = Sampled::new(problem)?;
    let scorer = Scorer::new(bounds, task, problem.fingers())?;
    let all: Vec<(f64, u64)> = tops.into_iter().flatten().collect();
    if let Some(&(_, bad)) = all.iter().find(|it| it.1 >= count) {
        return Err(GraspError::InvalidArgument(format!(
            "candidate index {bad} is outside 0..{count}"
        )));
    }
    let all = merge_top(all, k);
    let top = with_kernel!(&sampled, |kern| all
        .iter()
        .map(|&(_, i)| candidate_of(&kern, &scorer, i))
        .collect());
    Ok(Plan {
        count,
        excluded,
        bounds,
        top,
        all: None,
    })
}
