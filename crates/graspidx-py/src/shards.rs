//! The two search passes over explicit index ranges (`graspcore::search::shards`, one path
//! for every task), for the Dask layer.
//!
//! Pass 1 of a range returns its *summary*, a dict: `bounds` (2, 5) and `excluded`, plus
//! `measure_bounds` (2, 8) and `not_force_closure` for a task with measures. Summaries merge
//! exactly (min of the minima, max of the maxima, sums of the counts); pass 2 and `assemble`
//! take the merged one.

use crate::args::{count_arg, threads_arg};
use crate::error::{self, to_py};
use crate::measured::measure_bounds_array;
use crate::problem::NativeProblem;
use crate::search::{bounds_array, plan_dict, run_interruptible};
use crate::task::NativeTask;
use graspcore::measures::MEASURES;
use graspcore::search::shards;
use graspcore::search::MeasuredBounds;
use graspcore::{Bounds, GraspError, N_INDICES};
use numpy::{
    IntoPyArray, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// A `(2, n)` array of minima and maxima from the summary's `key`.
fn pairs_of(
    py: Python<'_>,
    summary: &Bound<'_, PyDict>,
    key: &str,
    n: usize,
) -> PyResult<(Vec<f64>, Vec<f64>)> {
    let item = summary
        .get_item(key)?
        .ok_or_else(|| error::problem(py, format!("the pass-1 summary has no {key:?}")))?;
    let arr: PyReadonlyArray2<'_, f64> = item.extract().map_err(|_| {
        error::problem(
            py,
            format!("the summary's {key} must be a (2, {n}) float array"),
        )
    })?;
    if arr.shape() != [2, n] {
        return Err(error::problem(
            py,
            format!(
                "the summary's {key} must have shape (2, {n}), got {:?}",
                arr.shape()
            ),
        ));
    }
    let a = arr.as_array();
    Ok((
        (0..n).map(|k| a[[0, k]]).collect(),
        (0..n).map(|k| a[[1, k]]).collect(),
    ))
}

fn count_of(py: Python<'_>, summary: &Bound<'_, PyDict>, key: &str) -> PyResult<u64> {
    summary
        .get_item(key)?
        .ok_or_else(|| error::problem(py, format!("the pass-1 summary has no {key:?}")))?
        .extract()
        .map_err(|_| error::problem(py, format!("the summary's {key} must be a count")))
}

/// The merged pass-1 summary as the passes take it (for a task of indices only
/// `bounds` and `excluded` are read).
fn summary_of(
    py: Python<'_>,
    summary: &Bound<'_, PyDict>,
    measured: bool,
) -> PyResult<MeasuredBounds> {
    let (lo, hi) = pairs_of(py, summary, "bounds", N_INDICES)?;
    let mut s = MeasuredBounds {
        excluded: count_of(py, summary, "excluded")?,
        ..MeasuredBounds::default()
    };
    let mut b = Bounds::default();
    b.min.copy_from_slice(&lo);
    b.max.copy_from_slice(&hi);
    s.bounds = b;
    if measured {
        let (mlo, mhi) = pairs_of(py, summary, "measure_bounds", MEASURES.len())?;
        s.measure_min.copy_from_slice(&mlo);
        s.measure_max.copy_from_slice(&mhi);
        s.not_force_closure = count_of(py, summary, "not_force_closure")?;
    }
    Ok(s)
}

/// The `bounds` of a summary-like dict as core bounds.
fn bounds_of(py: Python<'_>, summary: &Bound<'_, PyDict>) -> PyResult<Bounds> {
    let (lo, hi) = pairs_of(py, summary, "bounds", N_INDICES)?;
    let mut b = Bounds::default();
    b.min.copy_from_slice(&lo);
    b.max.copy_from_slice(&hi);
    Ok(b)
}

/// Pass 1 over `start..end`: the range's summary (see the module docs). `seeds` (a dict
/// with the `bounds` of [`seed_summary`], index tasks only) start the range's pruning
/// from them; its bounds are then the union of theirs and the range's.
#[pyfunction]
#[pyo3(signature = (problem, task, start, end, *, threads=None, seeds=None))]
#[allow(clippy::too_many_arguments)]
pub fn bounds_range<'py>(
    py: Python<'py>,
    problem: &Bound<'py, NativeProblem>,
    task: &Bound<'py, NativeTask>,
    start: u64,
    end: u64,
    threads: Option<Bound<'py, PyAny>>,
    seeds: Option<Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let threads = threads_arg(py, threads.as_ref())?;
    let (problem, task) = (problem.get().problem.clone(), task.get().task.clone());
    let seeds = seeds.map(|d| bounds_of(py, &d)).transpose()?;
    if seeds.is_some() && task.uses_measures() {
        return Err(to_py(
            py,
            GraspError::InvalidArgument(
                "seeds apply to a task of indices only, not to one with measures".into(),
            ),
        ));
    }
    let seeds = seeds.unwrap_or_default();
    let measured_task = task.uses_measures();
    let out = run_interruptible(py, None, 0.05, move |relay| {
        shards::summary_in_range(&problem, &task, &seeds, start, end, threads, relay)
    })?;
    let d = PyDict::new(py);
    d.set_item("bounds", bounds_array(py, &out.bounds)?)?;
    d.set_item("excluded", out.excluded)?;
    if measured_task {
        d.set_item("measure_bounds", measure_bounds_array(py, &out)?)?;
        d.set_item("not_force_closure", out.not_force_closure)?;
    }
    Ok(d)
}

/// Pass 2 over `start..end` under the merged `summary` of every range: `{"scores",
/// "indices", "scored"}`. `floor` ([`seed_floor`], index tasks only) skips what is
/// certainly below it: the list may hold fewer than `top`, the merged one is the same.
#[pyfunction]
#[pyo3(signature = (problem, task, summary, start, end, top, *, threads=None, floor=None))]
#[allow(clippy::too_many_arguments)]
pub fn top_range<'py>(
    py: Python<'py>,
    problem: &Bound<'py, NativeProblem>,
    task: &Bound<'py, NativeTask>,
    summary: Bound<'py, PyDict>,
    start: u64,
    end: u64,
    top: &Bound<'py, PyAny>,
    threads: Option<Bound<'py, PyAny>>,
    floor: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let top = count_arg(py, top, "top")?;
    if floor.is_some() && task.get().task.uses_measures() {
        return Err(to_py(
            py,
            GraspError::InvalidArgument(
                "floor applies to a task of indices only, not to one with measures".into(),
            ),
        ));
    }
    let floor = floor.unwrap_or(f64::NEG_INFINITY);
    let threads = threads_arg(py, threads.as_ref())?;
    let task = task.get().task.clone();
    let problem = problem.get().problem.clone();
    let s = summary_of(py, &summary, task.uses_measures())?;
    let out = run_interruptible(py, None, 0.05, move |relay| {
        shards::top_in_range_with(&problem, &task, &s, start, end, top, floor, threads, relay)
    })?;
    let d = PyDict::new(py);
    let scores: Vec<f64> = out.top.iter().map(|t| t.0).collect();
    let indices: Vec<u64> = out.top.iter().map(|t| t.1).collect();
    d.set_item("scores", scores.into_pyarray(py))?;
    d.set_item("indices", indices.into_pyarray(py))?;
    d.set_item("scored", out.scored)?;
    Ok(d)
}

/// Merges the ranges' top lists under the merged `summary` into the dict `plan` returns
/// with `keep="best"`.
#[pyfunction]
#[pyo3(signature = (problem, task, summary, scores, indices, top))]
pub fn assemble<'py>(
    py: Python<'py>,
    problem: &Bound<'py, NativeProblem>,
    task: &Bound<'py, NativeTask>,
    summary: Bound<'py, PyDict>,
    scores: Vec<f64>,
    indices: Vec<u64>,
    top: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    let top = count_arg(py, top, "top")?;
    let (dim, problem) = (problem.get().dim, &problem.get().problem);
    let native = task.get();
    let measured = native.task.uses_measures();
    let s = summary_of(py, &summary, measured)?;
    if scores.len() != indices.len() {
        return Err(error::problem(
            py,
            format!("{} scores but {} indices", scores.len(), indices.len()),
        ));
    }
    let list: Vec<(f64, u64)> = scores.into_iter().zip(indices).collect();
    let plan = py
        .detach(|| shards::assemble_with(problem, &native.task, s, vec![list], top))
        .map_err(|e| to_py(py, e))?;
    plan_dict(py, plan, dim)
}

/// The global seeds of a cut of the range into chunks: about `n` candidates spread evenly
/// over it, the flat indices of those not excluded (`indices`, `(m,)`), their exact raw
/// indices (`raw`, `(m, 5)`) and their bounds, `{"indices", "raw", "bounds"}` (pass
/// `{"bounds": ...}` to every chunk's [`bounds_range`] as `seeds`, and `indices` and `raw`
/// to [`climbed_floor`] or `raw` to [`seed_floor`]).
#[pyfunction]
#[pyo3(signature = (problem, n))]
pub fn seed_summary<'py>(
    py: Python<'py>,
    problem: &Bound<'py, NativeProblem>,
    n: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    let n = count_arg(py, n, "n")? as u64;
    let problem = problem.get().problem.clone();
    let indices = shards::seed_candidates(&problem, n).map_err(|e| to_py(py, e))?;
    let seeds = shards::seed_raw(&problem, &indices).map_err(|e| to_py(py, e))?;
    let mut bounds = Bounds::default();
    seeds.raws.iter().for_each(|raw| bounds.include(raw));
    let flat: Vec<f64> = seeds.raws.iter().flatten().copied().collect();
    let rows = seeds.raws.len();
    let d = PyDict::new(py);
    d.set_item("indices", seeds.indices.into_pyarray(py))?;
    d.set_item("raw", flat.into_pyarray(py).reshape([rows, N_INDICES])?)?;
    d.set_item("bounds", bounds_array(py, &bounds)?)?;
    Ok(d)
}

/// The `top`-th best composite of the seeds' raw indices `raw` (`(m, 5)`, from
/// [`seed_summary`]) under the merged `summary` (`-inf` for fewer than `top` seeds): the
/// `floor` of every chunk's [`top_range`].
#[pyfunction]
#[pyo3(signature = (problem, task, summary, raw, top))]
pub fn seed_floor(
    py: Python<'_>,
    problem: &Bound<'_, NativeProblem>,
    task: &Bound<'_, NativeTask>,
    summary: Bound<'_, PyDict>,
    raw: PyReadonlyArray2<'_, f64>,
    top: &Bound<'_, PyAny>,
) -> PyResult<f64> {
    let f = FloorInputs::new(py, problem, task, &summary, &raw, top)?;
    shards::seed_floor(&f.problem, &f.task, &f.bounds, &f.raws, f.top).map_err(|e| to_py(py, e))
}

/// [`seed_floor`] raised by a local search from the best seeds (`indices` and `raw` of
/// [`seed_summary`]; `graspcore::search::shards::climbed_floor`), on `threads` threads:
/// never below [`seed_floor`]'s, and still reached by `top` candidates.
#[pyfunction]
#[pyo3(signature = (problem, task, summary, indices, raw, top, *, threads=None))]
#[allow(clippy::too_many_arguments)]
pub fn climbed_floor(
    py: Python<'_>,
    problem: &Bound<'_, NativeProblem>,
    task: &Bound<'_, NativeTask>,
    summary: Bound<'_, PyDict>,
    indices: PyReadonlyArray1<'_, u64>,
    raw: PyReadonlyArray2<'_, f64>,
    top: &Bound<'_, PyAny>,
    threads: Option<&Bound<'_, PyAny>>,
) -> PyResult<f64> {
    let f = FloorInputs::new(py, problem, task, &summary, &raw, top)?;
    let threads = threads_arg(py, threads)?;
    let indices = indices.as_array().to_vec();
    py.detach(|| {
        shards::climbed_floor(
            &f.problem, &f.task, &f.bounds, &indices, &f.raws, f.top, threads,
        )
    })
    .map_err(|e| to_py(py, e))
}

/// The arguments [`seed_floor`] and [`climbed_floor`] share, checked and converted.
struct FloorInputs {
    problem: std::sync::Arc<graspcore::Problem>,
    task: graspcore::Task,
    bounds: Bounds,
    /// The rows of the `(m, 5)` array of raw indices.
    raws: Vec<[f64; N_INDICES]>,
    top: usize,
}

impl FloorInputs {
    fn new(
        py: Python<'_>,
        problem: &Bound<'_, NativeProblem>,
        task: &Bound<'_, NativeTask>,
        summary: &Bound<'_, PyDict>,
        raw: &PyReadonlyArray2<'_, f64>,
        top: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let top = count_arg(py, top, "top")?;
        let bounds = bounds_of(py, summary)?;
        if raw.shape()[1] != N_INDICES {
            return Err(to_py(
                py,
                GraspError::InvalidArgument(format!(
                    "raw must have shape (m, {N_INDICES}), got {:?}",
                    raw.shape()
                )),
            ));
        }
        let raws = raw
            .as_array()
            .rows()
            .into_iter()
            .map(|r| std::array::from_fn(|k| r[k]))
            .collect();
        Ok(FloorInputs {
            problem: problem.get().problem.clone(),
            task: task.get().index_task(py)?,
            bounds,
            raws,
            top,
        })
    }
}
