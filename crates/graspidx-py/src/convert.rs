//! Python values to core values: regions, problems and tasks.

use crate::error::{problem, to_py};
use graspcore::{Dim, Point, Problem, Region, Segment, Task, UncertaintyMode};
use pyo3::prelude::*;

/// One region as the Python layer sends it: a kind and its defining points.
pub type RegionSpec = (String, Vec<Vec<f64>>);

fn point(py: Python<'_>, dim: Dim, v: &[f64], what: &str) -> PyResult<Point> {
    if v.len() != dim.coords() {
        return Err(problem(
            py,
            format!(
                "{what} has {} coordinates, expected {}",
                v.len(),
                dim.coords()
            ),
        ));
    }
    let mut p = [0.0; 3];
    p[..v.len()].copy_from_slice(v);
    Ok(p)
}

/// The dimension named by the Python layer (2 or 3).
pub fn dim_of(py: Python<'_>, dim: usize) -> PyResult<Dim> {
    Dim::from_coords(dim).ok_or_else(|| problem(py, format!("dim must be 2 or 3, got {dim}")))
}

/// Builds a core region from its Python form.
pub fn region(py: Python<'_>, dim: Dim, i: usize, spec: &RegionSpec) -> PyResult<Region> {
    let (kind, pts) = spec;
    match kind.as_str() {
        "segment" => {
            if pts.len() != 2 {
                return Err(problem(
                    py,
                    format!("region {i}: a segment has 2 end points"),
                ));
            }
            let a = point(py, dim, &pts[0], &format!("region {i} start"))?;
            let b = point(py, dim, &pts[1], &format!("region {i} end"))?;
            Ok(Region::Segment(Segment::new(a, b)))
        }
        other => Err(problem(
            py,
            format!("region {i}: unknown region kind {other:?}"),
        )),
    }
}

/// Builds and validates a core problem.
pub fn problem_of(
    py: Python<'_>,
    dim: usize,
    regions: &[RegionSpec],
    samples: Vec<usize>,
    uncertainty: &str,
) -> PyResult<Problem> {
    let dim = dim_of(py, dim)?;
    let regions = regions
        .iter()
        .enumerate()
        .map(|(i, r)| region(py, dim, i, r))
        .collect::<PyResult<Vec<_>>>()?;
    let mode = match uncertainty {
        "relative" => UncertaintyMode::Relative,
        "absolute" => UncertaintyMode::Absolute,
        other => {
            return Err(problem(
                py,
                format!("uncertainty must be \"relative\" or \"absolute\", got {other:?}"),
            ))
        }
    };
    Problem::new(dim, regions, samples)
        .map(|p| p.with_uncertainty(mode))
        .map_err(|e| to_py(py, e))
}

/// Builds and validates a core task.
pub fn task_of(py: Python<'_>, weights: &[f64]) -> PyResult<Task> {
    Task::new(weights).map_err(|e| to_py(py, e))
}
