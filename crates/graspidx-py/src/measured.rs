//! The Python forms of plans with classical measures in the composite
//! (`graspcore::measures::plan`), and the core's rule for which measures need normals.

use crate::convert::contact_of;
use crate::error::to_py;
use crate::search::{array2, bounds_array};
use graspcore::measures::plan::{MeasuredBounds, MeasuredCandidate, MeasuredPlan};
use graspcore::measures::{measures_need_normals as core_need, Measure, MEASURES};
use graspcore::N_INDICES;
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyDict;

fn measure_of(py: Python<'_>, name: &str) -> PyResult<Measure> {
    Measure::from_name(name).map_err(|e| to_py(py, e))
}

/// Whether the named measures need contact normals under the named contact model (the
/// core's one rule).
#[pyfunction]
#[pyo3(signature = (measures, contact="point_friction"))]
pub fn measures_need_normals(
    py: Python<'_>,
    measures: Vec<String>,
    contact: &str,
) -> PyResult<bool> {
    let which = measures
        .iter()
        .map(|n| measure_of(py, n))
        .collect::<PyResult<Vec<_>>>()?;
    Ok(core_need(&which, contact_of(py, contact)?))
}

fn names_dict<'py>(
    py: Python<'py>,
    which: &[Measure],
    values: &[f64],
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (m, v) in which.iter().zip(values) {
        d.set_item(m.name(), *v)?;
    }
    Ok(d)
}

fn candidate_dict<'py>(
    py: Python<'py>,
    c: &MeasuredCandidate,
    which: &[Measure],
    dim: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let d = crate::search::candidate_dict(py, &c.candidate, dim)?;
    d.set_item("measures", names_dict(py, which, &c.measures)?)?;
    d.set_item(
        "measures_normalized",
        names_dict(py, which, &c.measures_normalized)?,
    )?;
    Ok(d)
}

/// `(2, 8)`: the measures' minima, then maxima, in `MEASURE_NAMES` order.
pub(crate) fn measure_bounds_array<'py>(
    py: Python<'py>,
    s: &MeasuredBounds,
) -> PyResult<Bound<'py, PyAny>> {
    let mut flat = s.measure_min.to_vec();
    flat.extend_from_slice(&s.measure_max);
    array2(py, flat, MEASURES.len())
}

fn columns<'py>(py: Python<'py>, which: &[Measure], table: &[f64]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let m = which.len();
    for (j, w) in which.iter().enumerate() {
        let col: Vec<f64> = table.iter().skip(j).step_by(m).copied().collect();
        d.set_item(w.name(), col.into_pyarray(py))?;
    }
    Ok(d)
}

/// The Python form of a measured plan: `count`, `excluded`, `not_force_closure`, `bounds`
/// (2, 5), `measure_bounds` (2, 8), `measure_names`, `top` (dicts with `index`, `samples`,
/// `positions`, `raw`, `normalized`, `composite`, `measures`, `measures_normalized`) and, with
/// `keep="all"`, `raw`, `normalized`, `composite` and the dicts `measures`,
/// `measures_normalized` of arrays.
pub(crate) fn measured_plan_dict<'py>(
    py: Python<'py>,
    plan: MeasuredPlan,
    dim: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("count", plan.count)?;
    d.set_item("excluded", plan.summary.excluded)?;
    d.set_item("not_force_closure", plan.summary.not_force_closure)?;
    d.set_item("bounds", bounds_array(py, &plan.summary.bounds)?)?;
    d.set_item("measure_bounds", measure_bounds_array(py, &plan.summary)?)?;
    let names: Vec<&str> = plan.measures.iter().map(|m| m.name()).collect();
    d.set_item("measure_names", names)?;
    let top = plan
        .top
        .iter()
        .map(|c| candidate_dict(py, c, &plan.measures, dim))
        .collect::<PyResult<Vec<_>>>()?;
    d.set_item("top", top)?;
    if let Some(all) = plan.all {
        d.set_item("raw", array2(py, all.raw, N_INDICES)?)?;
        d.set_item("normalized", array2(py, all.normalized, N_INDICES)?)?;
        d.set_item("composite", all.composite.into_pyarray(py))?;
        d.set_item("measures", columns(py, &plan.measures, &all.measures)?)?;
        d.set_item(
            "measures_normalized",
            columns(py, &plan.measures, &all.measures_normalized)?,
        )?;
    }
    Ok(d)
}
