//! Python values to core values: regions, problems and tasks.

use crate::error::{problem, to_py};
use graspcore::model::geometry::{kind_named, Shape, KINDS};
use graspcore::{ContactModel, Dim, Params, Point, Problem, Region, UncertaintyMode, Value};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// One region as the Python layer sends it: its kind's name and its parameters by name
/// (`graspidx._core.REGION_KINDS` lists both; `None` or absent: a parameter's default).
pub type RegionSpec<'py> = (String, Bound<'py, PyDict>);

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

/// One parameter's Python value as the core's, by the type the registry gives it.
fn value(
    py: Python<'_>,
    dim: Dim,
    shape: Shape,
    v: &Bound<'_, PyAny>,
    what: &str,
) -> PyResult<Value> {
    let bad = |want: &str| problem(py, format!("{what} must be {want}"));
    Ok(match shape {
        Shape::Point => {
            let c: Vec<f64> = v.extract().map_err(|_| bad("a list of numbers"))?;
            Value::Point(point(py, dim, &c, what)?)
        }
        Shape::Points => {
            let c: Vec<Vec<f64>> = v.extract().map_err(|_| bad("a list of points"))?;
            let pts = c
                .iter()
                .enumerate()
                .map(|(j, p)| point(py, dim, p, &format!("{what} {j}")))
                .collect::<PyResult<Vec<_>>>()?;
            Value::Points(pts)
        }
        Shape::Number | Shape::Positive => Value::Number(v.extract().map_err(|_| bad("a number"))?),
        Shape::Count => Value::Count(crate::args::count_arg(py, v, what)?),
        Shape::Choice(_) => Value::Choice(v.extract().map_err(|_| bad("a string"))?),
    })
}

/// Builds a core region from its Python form, by its kind's parameters in the registry.
pub fn region(py: Python<'_>, dim: Dim, i: usize, spec: &RegionSpec<'_>) -> PyResult<Region> {
    let (kind, given) = spec;
    let Some(info) = kind_named(kind) else {
        let known: Vec<&str> = KINDS.iter().map(|k| k.name).collect();
        return Err(problem(
            py,
            format!(
                "region {i}: unknown region kind {kind:?} (known: {})",
                known.join(", ")
            ),
        ));
    };
    if info.spatial_only && dim == Dim::Planar {
        return Err(problem(
            py,
            format!("region {i}: a {kind} is spatial (3-D) only"),
        ));
    }
    for key in given.keys() {
        let key: String = key.extract()?;
        if !info.params.iter().any(|p| p.name == key) {
            let names: Vec<&str> = info.params.iter().map(|p| p.name).collect();
            return Err(problem(
                py,
                format!(
                    "region {i}: a {kind} takes no parameter {key:?} (it takes {})",
                    names.join(", ")
                ),
            ));
        }
    }
    let mut params = Params::new();
    for p in info.params {
        match given.get_item(p.name)? {
            Some(v) if !v.is_none() => {
                let what = format!("region {i} {}", p.name);
                params.set(p.name, value(py, dim, p.shape, &v, &what)?);
            }
            _ if p.required => {
                return Err(problem(
                    py,
                    format!("region {i}: a {kind} needs {}", p.name),
                ))
            }
            _ => {}
        }
    }
    Region::from_params(kind, &params).map_err(|e| to_py(py, e))
}

/// The registry as the Python layer reads it (`_core.REGION_KINDS`): kind name -> `{"doc",
/// "spatial_only", "form", "parameters": [{"name", "shape", "required", "with", "doc", "choices"}]}`.
pub fn region_kinds(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let out = PyDict::new(py);
    for k in KINDS {
        let params = PyList::empty(py);
        for p in k.params {
            let d = PyDict::new(py);
            d.set_item("name", p.name)?;
            d.set_item("shape", p.shape.name())?;
            d.set_item("required", p.required)?;
            d.set_item("doc", p.doc)?;
            d.set_item("with", p.with)?;
            let choices: Option<Vec<&str>> = match p.shape {
                Shape::Choice(c) => Some(c.to_vec()),
                _ => None,
            };
            d.set_item("choices", choices)?;
            params.append(d)?;
        }
        let d = PyDict::new(py);
        d.set_item("doc", k.doc)?;
        d.set_item("spatial_only", k.spatial_only)?;
        d.set_item("form", k.form.name())?;
        d.set_item("parameters", params)?;
        out.set_item(k.name, d)?;
    }
    Ok(out)
}

/// The contact model named by the Python layer.
pub fn contact_of(py: Python<'_>, name: &str) -> PyResult<ContactModel> {
    match name {
        "point_friction" => Ok(ContactModel::PointFriction),
        "frictionless" => Ok(ContactModel::Frictionless),
        "soft_finger" => Ok(ContactModel::SoftFinger),
        other => Err(problem(
            py,
            format!(
                "contact must be \"point_friction\", \"frictionless\" or \"soft_finger\", got {other:?}"
            ),
        )),
    }
}

/// Builds and validates a core problem.
pub fn problem_of(
    py: Python<'_>,
    dim: usize,
    regions: &[RegionSpec<'_>],
    samples: Vec<usize>,
    uncertainty: &str,
    contact: &str,
) -> PyResult<Problem> {
    let contact = contact_of(py, contact)?;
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
        .and_then(|p| p.with_uncertainty(mode).with_contact(contact))
        .map_err(|e| to_py(py, e))
}

/// The samples of one region, and their inward normals where the region has them:
/// `(points (k, dim), normals (k, dim) or None)`.
#[pyfunction]
#[pyo3(signature = (dim, spec, n))]
pub fn sample_region<'py>(
    py: Python<'py>,
    dim: usize,
    spec: RegionSpec<'py>,
    n: &Bound<'py, PyAny>,
) -> PyResult<(Bound<'py, PyAny>, Option<Bound<'py, PyAny>>)> {
    use numpy::{IntoPyArray, PyArrayMethods};
    let n = crate::args::count_arg(py, n, "n")?;
    let d = dim_of(py, dim)?;
    let r = region(py, d, 0, &spec)?;
    let pts = r.sample(n).map_err(|e| to_py(py, e))?;
    let nrm = r.normals(n, d == Dim::Planar).map_err(|e| to_py(py, e))?;
    let to_array = |v: &[Point]| -> PyResult<Bound<'py, PyAny>> {
        let flat: Vec<f64> = v.iter().flat_map(|p| p[..dim].to_vec()).collect();
        Ok(flat.into_pyarray(py).reshape([v.len(), dim])?.into_any())
    };
    Ok((to_array(&pts)?, nrm.as_deref().map(to_array).transpose()?))
}

/// Consecutive runs of `d` (2 or 3) coordinates as core points (`z = 0` in the plane): the
/// one conversion of the bindings' position, normal and force arrays.
pub fn points_of_coords<'a>(coords: impl IntoIterator<Item = &'a f64>, d: usize) -> Vec<Point> {
    let flat: Vec<f64> = coords.into_iter().copied().collect();
    flat.chunks_exact(d)
        .map(|c| {
            let mut p = [0.0; 3];
            p[..d].copy_from_slice(c);
            p
        })
        .collect()
}

/// `M` contact sets `positions (M, nf, dim)` and their optional `normals` (same shape) as
/// core points, checked against the problem's finger count and dimension: `(positions,
/// normals, M)`.
pub fn contact_sets(
    py: Python<'_>,
    problem_: &Problem,
    dim: usize,
    positions: &numpy::PyReadonlyArray3<'_, f64>,
    normals: Option<&numpy::PyReadonlyArray3<'_, f64>>,
) -> PyResult<(Vec<Point>, Option<Vec<Point>>, usize)> {
    use numpy::PyUntypedArrayMethods;
    let shape = positions.shape().to_vec();
    let (m, nf, d) = (shape[0], shape[1], shape[2]);
    if nf != problem_.fingers() || d != dim {
        return Err(problem(
            py,
            format!(
                "positions must have shape (M, {}, {dim}), got ({m}, {nf}, {d})",
                problem_.fingers()
            ),
        ));
    }
    let points_of = |a: &numpy::PyReadonlyArray3<'_, f64>| points_of_coords(a.as_array().iter(), d);
    let normals = match normals {
        None => None,
        Some(n) if n.shape() != shape.as_slice() => {
            return Err(problem(
                py,
                format!(
                    "normals must have the shape of positions {shape:?}, got {:?}",
                    n.shape()
                ),
            ))
        }
        Some(n) => Some(points_of(n)),
    };
    Ok((points_of(positions), normals, m))
}

/// Checks one region with the core's rules (finite coordinates, unit normals, non-zero and
/// perpendicular patch axes, ...), so that `graspidx.Segment` and the other region kinds fail
/// where they are built. Raises `InvalidProblemError` naming the value.
#[pyfunction]
#[pyo3(signature = (dim, spec))]
pub fn check_region(py: Python<'_>, dim: usize, spec: RegionSpec<'_>) -> PyResult<()> {
    let d = dim_of(py, dim)?;
    let r = region(py, d, 0, &spec)?;
    // One sample: what depends on the count is checked with the problem.
    r.validate(1).map_err(|e| to_py(py, e))
}

/// How many samples one region has with sampling parameter `n` (a rectangle `n^2`, a point
/// set its points, ...), as the core counts them.
#[pyfunction]
#[pyo3(signature = (dim, spec, n))]
pub fn region_sample_count(
    py: Python<'_>,
    dim: usize,
    spec: RegionSpec<'_>,
    n: &Bound<'_, PyAny>,
) -> PyResult<usize> {
    let n = crate::args::count_arg(py, n, "n")?;
    let r = region(py, dim_of(py, dim)?, 0, &spec)?;
    Ok(r.sample_count(n))
}
