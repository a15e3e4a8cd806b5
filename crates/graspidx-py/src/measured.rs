//! The measures' parts of a plan's Python form (by name, the bounds, the `keep="all"`
//! columns), and the core's rule for which measures need normals.

use crate::convert::contact_of;
use crate::error::to_py;
use crate::search::array2;
use graspcore::measures::{measures_need_normals as core_need, Measure, MEASURES};
use graspcore::search::MeasuredBounds;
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

/// `{name: value}` of the measures `which`.
pub(crate) fn names_dict<'py>(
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

/// `(2, 8)`: the measures' minima, then maxima, in `MEASURE_NAMES` order.
pub(crate) fn measure_bounds_array<'py>(
    py: Python<'py>,
    s: &MeasuredBounds,
) -> PyResult<Bound<'py, PyAny>> {
    let mut flat = s.measure_min.to_vec();
    flat.extend_from_slice(&s.measure_max);
    array2(py, flat, MEASURES.len())
}

/// `{name: column}` of a candidate-major `count x m` table of the measures `which`.
pub(crate) fn columns<'py>(
    py: Python<'py>,
    which: &[Measure],
    table: &[f64],
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let m = which.len();
    for (j, w) in which.iter().enumerate() {
        let col: Vec<f64> = table.iter().skip(j).step_by(m).copied().collect();
        d.set_item(w.name(), col.into_pyarray(py))?;
    }
    Ok(d)
}
