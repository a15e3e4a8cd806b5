//! Planning with classical measures in the composite (`graspcore::measures::plan`): the local
//! streaming plan and its two passes over explicit ranges, for the Dask layer.

use crate::convert::{contact_of, problem_of, RegionSpec};
use crate::error::{problem, to_py};
use crate::search::{array2, bounds_array, run_interruptible};
use graspcore::measures::plan::{
    measured_assemble, measured_bounds_in_range, measured_top_in_range, MeasuredBounds,
    MeasuredCandidate, MeasuredPlan,
};
use graspcore::measures::{measures_need_normals as core_need, Measure, MeasuredTask, MEASURES};
use graspcore::search::{Keep, SearchOptions, Silent};
use graspcore::{Bounds, GraspError, Problem, N_INDICES};
use numpy::{IntoPyArray, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The measures' weights as the Python layer sends them: `(name, weight)` pairs.
type MeasureSpec = Vec<(String, f64)>;

fn measure_of(py: Python<'_>, name: &str) -> PyResult<Measure> {
    Measure::from_name(name).map_err(|e| to_py(py, e))
}

fn task_of(
    py: Python<'_>,
    weights: &[f64],
    measures: &MeasureSpec,
    friction: f64,
    cone_edges: usize,
    torque_scale: Option<f64>,
    require_force_closure: bool,
) -> PyResult<MeasuredTask> {
    let pairs = measures
        .iter()
        .map(|(n, w)| Ok((measure_of(py, n)?, *w)))
        .collect::<PyResult<Vec<_>>>()?;
    Ok(MeasuredTask::new(weights, &pairs)
        .map_err(|e| to_py(py, e))?
        .friction(friction)
        .cone_edges(cone_edges)
        .torque_scale(torque_scale)
        .require_force_closure(require_force_closure))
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
    let g = &c.candidate;
    let d = PyDict::new(py);
    d.set_item("index", g.index)?;
    d.set_item("samples", g.samples.clone())?;
    let pos: Vec<f64> = g.positions.iter().flat_map(|p| p[..dim].to_vec()).collect();
    d.set_item("positions", array2(py, pos, dim)?)?;
    d.set_item("raw", g.raw.to_vec().into_pyarray(py))?;
    d.set_item("normalized", g.normalized.to_vec().into_pyarray(py))?;
    d.set_item("composite", g.composite)?;
    d.set_item("measures", names_dict(py, which, &c.measures)?)?;
    d.set_item(
        "measures_normalized",
        names_dict(py, which, &c.measures_normalized)?,
    )?;
    Ok(d)
}

/// `(2, 8)`: the measures' minima, then maxima, in `MEASURE_NAMES` order.
fn measure_bounds_array<'py>(py: Python<'py>, s: &MeasuredBounds) -> PyResult<Bound<'py, PyAny>> {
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

fn plan_out<'py>(py: Python<'py>, plan: MeasuredPlan, dim: usize) -> PyResult<Bound<'py, PyDict>> {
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

/// Plans with a task of index `weights` and `measures` (`(name, weight)` pairs). Returns a
/// dict: `count`, `excluded`, `not_force_closure`, `bounds` (2, 5), `measure_bounds` (2, 8),
/// `measure_names`, `top` (dicts with `index`, `samples`, `positions`, `raw`, `normalized`,
/// `composite`, `measures`, `measures_normalized`) and, with `keep="all"`, `raw`,
/// `normalized`, `composite` and the dicts `measures`, `measures_normalized` of arrays.
#[pyfunction]
#[pyo3(signature = (dim, regions, samples, weights, measures, *, friction=0.5, cone_edges=8, torque_scale=None, require_force_closure=false, uncertainty="relative", contact="point_friction", keep="best", top=10, threads=None, progress=None, poll=0.05, max_all_bytes=None))]
#[allow(clippy::too_many_arguments)]
pub fn plan_measured<'py>(
    py: Python<'py>,
    dim: usize,
    regions: Vec<RegionSpec>,
    samples: Vec<usize>,
    weights: Vec<f64>,
    measures: MeasureSpec,
    friction: f64,
    cone_edges: usize,
    torque_scale: Option<f64>,
    require_force_closure: bool,
    uncertainty: &str,
    contact: &str,
    keep: &str,
    top: usize,
    threads: Option<usize>,
    progress: Option<Bound<'py, PyAny>>,
    poll: f64,
    max_all_bytes: Option<u64>,
) -> PyResult<Bound<'py, PyDict>> {
    let problem_ = problem_of(py, dim, &regions, samples, uncertainty, contact)?;
    let task = task_of(
        py,
        &weights,
        &measures,
        friction,
        cone_edges,
        torque_scale,
        require_force_closure,
    )?;
    let keep = match keep {
        "best" => Keep::Best,
        "all" => Keep::All,
        other => {
            return Err(to_py(
                py,
                GraspError::InvalidArgument(format!(
                    "keep must be \"best\" or \"all\", got {other:?}"
                )),
            ))
        }
    };
    let options = SearchOptions::default()
        .keep(keep)
        .top(top)
        .threads(threads)
        .max_all_bytes(max_all_bytes);
    let result = run_interruptible(py, progress.as_ref(), poll, move |relay| {
        graspcore::measures::plan_measured(&problem_, &task, &options, relay)
    })?;
    plan_out(py, result, dim)
}

fn summary_of(
    py: Python<'_>,
    bounds: &PyReadonlyArray2<'_, f64>,
    measure_bounds: &PyReadonlyArray2<'_, f64>,
    excluded: u64,
    not_force_closure: u64,
) -> PyResult<MeasuredBounds> {
    let nm = MEASURES.len();
    if bounds.shape() != [2, N_INDICES] || measure_bounds.shape() != [2, nm] {
        return Err(problem(
            py,
            format!(
                "bounds must have shape (2, {N_INDICES}) and measure_bounds (2, {nm}), got \
                 {:?} and {:?}",
                bounds.shape(),
                measure_bounds.shape()
            ),
        ));
    }
    let (a, m) = (bounds.as_array(), measure_bounds.as_array());
    let mut b = Bounds::default();
    for k in 0..N_INDICES {
        b.min[k] = a[[0, k]];
        b.max[k] = a[[1, k]];
    }
    let mut s = MeasuredBounds {
        bounds: b,
        excluded,
        not_force_closure,
        ..MeasuredBounds::default()
    };
    for j in 0..nm {
        s.measure_min[j] = m[[0, j]];
        s.measure_max[j] = m[[1, j]];
    }
    Ok(s)
}

fn problem_and_task(
    py: Python<'_>,
    dim: usize,
    regions: &[RegionSpec],
    samples: Vec<usize>,
    uncertainty: &str,
    contact: &str,
    task: (&[f64], &MeasureSpec, f64, usize, Option<f64>, bool),
) -> PyResult<(Problem, MeasuredTask)> {
    let problem_ = problem_of(py, dim, regions, samples, uncertainty, contact)?;
    let (w, m, f, c, s, r) = task;
    Ok((problem_, task_of(py, w, m, f, c, s, r)?))
}

/// Pass 1 over `start..end`: `{"bounds": (2, 5), "measure_bounds": (2, 8), "excluded",
/// "not_force_closure"}`; merge ranges by min of minima, max of maxima, sums of counts.
#[pyfunction]
#[pyo3(signature = (dim, regions, samples, weights, measures, start, end, *, friction=0.5, cone_edges=8, torque_scale=None, require_force_closure=false, uncertainty="relative", contact="point_friction", threads=None))]
#[allow(clippy::too_many_arguments)]
pub fn measured_bounds_range<'py>(
    py: Python<'py>,
    dim: usize,
    regions: Vec<RegionSpec>,
    samples: Vec<usize>,
    weights: Vec<f64>,
    measures: MeasureSpec,
    start: u64,
    end: u64,
    friction: f64,
    cone_edges: usize,
    torque_scale: Option<f64>,
    require_force_closure: bool,
    uncertainty: &str,
    contact: &str,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let spec = (
        weights.as_slice(),
        &measures,
        friction,
        cone_edges,
        torque_scale,
        require_force_closure,
    );
    let (problem_, task) =
        problem_and_task(py, dim, &regions, samples, uncertainty, contact, spec)?;
    let out = py
        .detach(|| measured_bounds_in_range(&problem_, &task, start, end, threads, &Silent))
        .map_err(|e| to_py(py, e))?;
    let d = PyDict::new(py);
    d.set_item("bounds", bounds_array(py, &out.bounds)?)?;
    d.set_item("measure_bounds", measure_bounds_array(py, &out)?)?;
    d.set_item("excluded", out.excluded)?;
    d.set_item("not_force_closure", out.not_force_closure)?;
    Ok(d)
}

/// Pass 2 over `start..end` under the merged pass-1 values of every range: `{"scores",
/// "indices", "scored"}`.
#[pyfunction]
#[pyo3(signature = (dim, regions, samples, weights, measures, bounds, measure_bounds, excluded, not_force_closure, start, end, top, *, friction=0.5, cone_edges=8, torque_scale=None, require_force_closure=false, uncertainty="relative", contact="point_friction", threads=None))]
#[allow(clippy::too_many_arguments)]
pub fn measured_top_range<'py>(
    py: Python<'py>,
    dim: usize,
    regions: Vec<RegionSpec>,
    samples: Vec<usize>,
    weights: Vec<f64>,
    measures: MeasureSpec,
    bounds: PyReadonlyArray2<'py, f64>,
    measure_bounds: PyReadonlyArray2<'py, f64>,
    excluded: u64,
    not_force_closure: u64,
    start: u64,
    end: u64,
    top: usize,
    friction: f64,
    cone_edges: usize,
    torque_scale: Option<f64>,
    require_force_closure: bool,
    uncertainty: &str,
    contact: &str,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let spec = (
        weights.as_slice(),
        &measures,
        friction,
        cone_edges,
        torque_scale,
        require_force_closure,
    );
    let (problem_, task) =
        problem_and_task(py, dim, &regions, samples, uncertainty, contact, spec)?;
    let s = summary_of(py, &bounds, &measure_bounds, excluded, not_force_closure)?;
    let out = py
        .detach(|| measured_top_in_range(&problem_, &task, &s, start, end, top, threads, &Silent))
        .map_err(|e| to_py(py, e))?;
    let d = PyDict::new(py);
    let scores: Vec<f64> = out.top.iter().map(|t| t.0).collect();
    let indices: Vec<u64> = out.top.iter().map(|t| t.1).collect();
    d.set_item("scores", scores.into_pyarray(py))?;
    d.set_item("indices", indices.into_pyarray(py))?;
    d.set_item("scored", out.scored)?;
    Ok(d)
}

/// Merges range results into the dict `plan_measured` returns with `keep="best"`.
#[pyfunction]
#[pyo3(signature = (dim, regions, samples, weights, measures, bounds, measure_bounds, excluded, not_force_closure, scores, indices, top, *, friction=0.5, cone_edges=8, torque_scale=None, require_force_closure=false, uncertainty="relative", contact="point_friction"))]
#[pyo3(name = "measured_assemble")]
#[allow(clippy::too_many_arguments)]
pub fn measured_assemble_range<'py>(
    py: Python<'py>,
    dim: usize,
    regions: Vec<RegionSpec>,
    samples: Vec<usize>,
    weights: Vec<f64>,
    measures: MeasureSpec,
    bounds: PyReadonlyArray2<'py, f64>,
    measure_bounds: PyReadonlyArray2<'py, f64>,
    excluded: u64,
    not_force_closure: u64,
    scores: Vec<f64>,
    indices: Vec<u64>,
    top: usize,
    friction: f64,
    cone_edges: usize,
    torque_scale: Option<f64>,
    require_force_closure: bool,
    uncertainty: &str,
    contact: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let spec = (
        weights.as_slice(),
        &measures,
        friction,
        cone_edges,
        torque_scale,
        require_force_closure,
    );
    let (problem_, task) =
        problem_and_task(py, dim, &regions, samples, uncertainty, contact, spec)?;
    let s = summary_of(py, &bounds, &measure_bounds, excluded, not_force_closure)?;
    if scores.len() != indices.len() {
        return Err(problem(
            py,
            format!("{} scores but {} indices", scores.len(), indices.len()),
        ));
    }
    let list: Vec<(f64, u64)> = scores.into_iter().zip(indices).collect();
    let plan = py
        .detach(|| measured_assemble(&problem_, &task, s, vec![list], top))
        .map_err(|e| to_py(py, e))?;
    plan_out(py, plan, dim)
}
