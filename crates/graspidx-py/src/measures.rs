//! `measures`: the classical grasp quality measures of `graspcore::measures`.

use crate::args::{threads_arg, IntArg};
use crate::convert::contact_sets;
use crate::error::{self, to_py};
use crate::problem::NativeProblem;
use crate::search::run_interruptible;
use graspcore::measures::{self as core_measures, Measure, MeasureParams};
use numpy::{IntoPyArray, PyReadonlyArray3};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The measures named in `measures` of `M` contact sets `positions (M, nf, dim)` with
/// inward unit `normals` of the same shape (needed by the wrench-space measures), against
/// `problem` (a `_core.Problem`: its characteristic length gives the default
/// torque scale, its contact model the `G` of the singular-value measures). Returns
/// `({name: (M,) array}, torque_scale used)`.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (problem, positions, measures, *, normals=None, friction=0.5, cone_edges=IntArg::Default(8), torque_scale=None, centre=None, threads=None))]
#[pyo3(
    text_signature = "(problem, positions, measures, *, normals=None, friction=0.5, cone_edges=8, torque_scale=None, centre=None, threads=None)"
)]
pub fn evaluate_measures<'py>(
    py: Python<'py>,
    problem: &Bound<'py, NativeProblem>,
    positions: PyReadonlyArray3<'py, f64>,
    measures: Vec<String>,
    normals: Option<PyReadonlyArray3<'py, f64>>,
    friction: f64,
    cone_edges: IntArg<'py>,
    torque_scale: Option<f64>,
    centre: Option<Vec<f64>>,
    threads: Option<Bound<'py, PyAny>>,
) -> PyResult<(Bound<'py, PyDict>, f64)> {
    let cone_edges = cone_edges.count(py, "cone_edges")?;
    let threads = threads_arg(py, threads.as_ref())?;
    let (problem_, dim) = (&problem.get().problem, problem.get().dim);
    let which = measures
        .iter()
        .map(|n| Measure::from_name(n))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| to_py(py, e))?;
    let (points, normals, _) = contact_sets(py, problem_, dim, &positions, normals.as_ref())?;
    let (nf, d) = (problem_.fingers(), dim);
    let mut c = [0.0; 3];
    if let Some(v) = centre {
        if v.len() != d {
            return Err(error::problem(
                py,
                format!("centre must have {d} coordinates, got {}", v.len()),
            ));
        }
        c[..d].copy_from_slice(&v);
    }
    let scale = torque_scale.unwrap_or_else(|| core_measures::default_torque_scale(problem_));
    let params = MeasureParams::new(scale)
        .friction(friction)
        .cone_edges(cone_edges)
        .centre(c)
        .contact(problem_.contact());
    let dim_ = problem_.dim();
    let which_ = which.clone();
    let cols = run_interruptible(py, None, 0.05, move |relay| {
        core_measures::evaluate_observed(
            &points,
            normals.as_deref(),
            nf,
            dim_,
            &params,
            &which_,
            threads,
            relay,
        )
    })?;
    let out = PyDict::new(py);
    for (name, col) in measures.iter().zip(cols) {
        out.set_item(name, col.into_pyarray(py))?;
    }
    Ok((out, scale))
}
