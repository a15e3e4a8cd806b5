//! The two search passes over explicit index ranges (`graspcore::search::shards`), for the Dask layer.

use crate::convert::task_of;
use crate::error::to_py;
use crate::problem::NativeProblem;
use crate::search::{bounds_array, plan_dict};
use graspcore::search::shards;
use graspcore::search::Silent;
use graspcore::{Bounds, N_INDICES};
use numpy::{IntoPyArray, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

fn bounds_of(py: Python<'_>, arr: &PyReadonlyArray2<'_, f64>) -> PyResult<Bounds> {
    let shape = arr.shape();
    if shape != [2, N_INDICES] {
        return Err(crate::error::problem(
            py,
            format!("bounds must have shape (2, {N_INDICES}), got {shape:?}"),
        ));
    }
    let a = arr.as_array();
    let mut b = Bounds::default();
    for k in 0..N_INDICES {
        b.min[k] = a[[0, k]];
        b.max[k] = a[[1, k]];
    }
    Ok(b)
}

/// Pass 1 over `start..end`: `{"bounds": (2, 5) array, "excluded": int}`.
#[pyfunction]
#[pyo3(signature = (problem, start, end, *, threads=None))]
pub fn bounds_range<'py>(
    py: Python<'py>,
    problem: &Bound<'py, NativeProblem>,
    start: u64,
    end: u64,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let problem = &problem.get().problem;
    let out = py
        .detach(|| shards::bounds_in_range(problem, start, end, threads, &Silent))
        .map_err(|e| to_py(py, e))?;
    let d = PyDict::new(py);
    d.set_item("bounds", bounds_array(py, &out.bounds)?)?;
    d.set_item("excluded", out.excluded)?;
    Ok(d)
}

/// Pass 2 over `start..end` under global `bounds`: `{"scores", "indices", "scored"}`.
#[pyfunction]
#[pyo3(signature = (problem, weights, bounds, start, end, top, *, threads=None))]
#[allow(clippy::too_many_arguments)]
pub fn top_range<'py>(
    py: Python<'py>,
    problem: &Bound<'py, NativeProblem>,
    weights: Vec<f64>,
    bounds: PyReadonlyArray2<'py, f64>,
    start: u64,
    end: u64,
    top: usize,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let problem = &problem.get().problem;
    let task = task_of(py, &weights)?;
    let b = bounds_of(py, &bounds)?;
    let out = py
        .detach(|| shards::top_in_range(problem, &task, &b, start, end, top, threads, &Silent))
        .map_err(|e| to_py(py, e))?;
    let d = PyDict::new(py);
    let scores: Vec<f64> = out.top.iter().map(|t| t.0).collect();
    let indices: Vec<u64> = out.top.iter().map(|t| t.1).collect();
    d.set_item("scores", scores.into_pyarray(py))?;
    d.set_item("indices", indices.into_pyarray(py))?;
    d.set_item("scored", out.scored)?;
    Ok(d)
}

/// Merges range results into the dict `plan` returns with `keep="best"`.
#[pyfunction]
#[pyo3(signature = (problem, weights, bounds, excluded, scores, indices, top))]
#[allow(clippy::too_many_arguments)]
pub fn assemble<'py>(
    py: Python<'py>,
    problem: &Bound<'py, NativeProblem>,
    weights: Vec<f64>,
    bounds: PyReadonlyArray2<'py, f64>,
    excluded: u64,
    scores: Vec<f64>,
    indices: Vec<u64>,
    top: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let (dim, problem) = (problem.get().dim, &problem.get().problem);
    let task = task_of(py, &weights)?;
    let b = bounds_of(py, &bounds)?;
    if scores.len() != indices.len() {
        return Err(crate::error::problem(
            py,
            format!("{} scores but {} indices", scores.len(), indices.len()),
        ));
    }
    let list: Vec<(f64, u64)> = scores.into_iter().zip(indices).collect();
    let plan = py
        .detach(|| shards::assemble(problem, &task, b, excluded, vec![list], top))
        .map_err(|e| to_py(py, e))?;
    plan_dict(py, plan, dim)
}
