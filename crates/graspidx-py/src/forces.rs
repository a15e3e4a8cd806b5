//! `grasp_matrix` and `internal_forces`: the force side of an execution of a planned grasp
//! (`graspidx.execution.forces`), the core's
//! [`graspcore::model::jacobian::grasp_matrix`] and
//! [`graspcore::mechanics::size_internal_forces`].

use crate::args::int_arg;
use crate::convert::points_of_coords;
use crate::error::to_py;
use graspcore::mechanics::{size_internal_forces, InternalForceProblem, InternalForceSpec};
use graspcore::model::geometry::{check_coordinates, Dim};
use graspcore::model::jacobian;
use graspcore::{GraspError, Point};
use numpy::{
    IntoPyArray, PyArrayMethods, PyReadonlyArray2, PyReadonlyArray3, PyUntypedArrayMethods,
};
use pyo3::prelude::*;

fn argument(py: Python<'_>, msg: String) -> PyErr {
    to_py(py, GraspError::InvalidArgument(msg))
}

/// The rows of an `(n, 2)` or `(n, 3)` array as points (`z = 0` in the plane).
fn points_of(
    py: Python<'_>,
    name: &str,
    a: &PyReadonlyArray2<'_, f64>,
) -> PyResult<(Vec<Point>, Dim)> {
    let shape = a.shape();
    let Some(dim) = Dim::from_coords(shape[1]) else {
        return Err(argument(
            py,
            format!(
                "{name} must be an (n, 2) or (n, 3) array, got shape ({}, {})",
                shape[0], shape[1]
            ),
        ));
    };
    Ok((points_of_coords(a.as_array().iter(), dim.coords()), dim))
}

/// The point-contact grasp matrix `G` of contacts `positions` `(nf, 2)` or `(nf, 3)`:
/// `(2 nf, 3)` planar, `(3 nf, 6)` spatial (docs/model.md section 2).
#[pyfunction]
#[pyo3(signature = (positions))]
pub fn grasp_matrix<'py>(
    py: Python<'py>,
    positions: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let (contacts, dim) = points_of(py, "positions", &positions)?;
    for (i, p) in contacts.iter().enumerate() {
        check_coordinates(p, &format!("positions[{i}]")).map_err(|e| to_py(py, e))?;
    }
    let g = jacobian::grasp_matrix(&contacts, dim);
    let (r, c) = g.shape();
    let rows: Vec<f64> = (0..r)
        .flat_map(|i| (0..c).map(move |j| (i, j)))
        .map(|(i, j)| g[(i, j)])
        .collect();
    Ok(rows.into_pyarray(py).reshape([r, c])?.into_any())
}

/// Internal forces `(nf, dim)` (N) and how they were sized (`"cone"`, `"cone_full"`,
/// `"normal_only"` or `"none"`): [`graspcore::mechanics::size_internal_forces`] for contacts
/// `positions` with inward unit normals `inward` (both `(nf, dim)`) under the load cases
/// `loads` `(L, nf, dim)`. Bad arguments raise `InvalidArgumentError` naming them.
#[pyfunction]
#[pyo3(signature = (positions, inward, loads, mu, cone_safety, min_normal_force, cone_edges))]
#[allow(clippy::too_many_arguments)]
pub fn internal_forces<'py>(
    py: Python<'py>,
    positions: PyReadonlyArray2<'py, f64>,
    inward: PyReadonlyArray2<'py, f64>,
    loads: PyReadonlyArray3<'py, f64>,
    mu: f64,
    cone_safety: f64,
    min_normal_force: f64,
    cone_edges: Bound<'py, PyAny>,
) -> PyResult<(Bound<'py, PyAny>, &'static str)> {
    let cone_edges = int_arg(py, &cone_edges, "cone_edges", 0, 1 << 20)?;
    let (contacts, dim) = points_of(py, "positions", &positions)?;
    let (normals, ndim) = points_of(py, "inward", &inward)?;
    let d = dim.coords();
    let ls = loads.shape();
    if ndim != dim || ls[2] != d {
        return Err(argument(
            py,
            format!(
                "inward and loads must have the positions' {d} coordinates, got shapes {:?} \
                 and {ls:?}",
                inward.shape()
            ),
        ));
    }
    let cases: Vec<Vec<Point>> = loads
        .as_array()
        .outer_iter()
        .map(|case| points_of_coords(case.iter(), d))
        .collect();
    let problem = InternalForceProblem {
        dim,
        positions: &contacts,
        inward: &normals,
        loads: &cases,
        cone_edges,
    };
    let spec = InternalForceSpec {
        mu,
        cone_safety,
        min_normal_force,
    };
    let (forces, sizing) = py
        .detach(|| size_internal_forces(&problem, &spec))
        .map_err(|e| to_py(py, e))?;
    let nf = forces.len();
    let flat: Vec<f64> = forces.iter().flat_map(|f| f[..d].to_vec()).collect();
    Ok((
        flat.into_pyarray(py).reshape([nf, d])?.into_any(),
        sizing.name(),
    ))
}
