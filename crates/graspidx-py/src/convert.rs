//! Python values to core values: regions, problems and tasks.

use crate::error::{problem, to_py};
use graspcore::{
    ContactModel, Dim, Patch, PatchShape, Point, Problem, Reference, Region, Segment,
    UncertaintyMode,
};
use pyo3::prelude::*;

/// One region as the Python layer sends it: a kind, its defining points, its normals and
/// the uncertainty reference `(centre, half_extent)` of a point set (none for the other
/// kinds). `segment`: `[start, end]`, normals `[n]` or none; `polyline`: its vertices;
/// `rectangle` / `disc`: `[centre, u, v]`, normals `[n]` or none; `points`: the points,
/// normals one per point or none.
pub type RegionSpec = (
    String,
    Vec<Vec<f64>>,
    Option<Vec<Vec<f64>>>,
    Option<(Vec<f64>, f64)>,
);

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

fn points(py: Python<'_>, dim: Dim, pts: &[Vec<f64>], what: &str) -> PyResult<Vec<Point>> {
    pts.iter()
        .enumerate()
        .map(|(j, v)| point(py, dim, v, &format!("{what} {j}")))
        .collect()
}

fn one_normal(
    py: Python<'_>,
    dim: Dim,
    normals: &Option<Vec<Vec<f64>>>,
    what: &str,
) -> PyResult<Option<Point>> {
    match normals {
        None => Ok(None),
        Some(ns) if ns.len() == 1 => Ok(Some(point(py, dim, &ns[0], what)?)),
        Some(ns) => Err(problem(
            py,
            format!("{what}: expected one normal, got {}", ns.len()),
        )),
    }
}

/// Builds a core region from its Python form.
pub fn region(py: Python<'_>, dim: Dim, i: usize, spec: &RegionSpec) -> PyResult<Region> {
    let (kind, pts, normals, reference) = spec;
    if reference.is_some() && kind != "points" {
        return Err(problem(
            py,
            format!("region {i}: only a point set takes a centre and half-extent"),
        ));
    }
    let what = |s: &str| format!("region {i} {s}");
    let need = |n: usize| -> PyResult<()> {
        if pts.len() == n {
            Ok(())
        } else {
            Err(problem(
                py,
                format!("region {i}: a {kind} takes {n} points, got {}", pts.len()),
            ))
        }
    };
    match kind.as_str() {
        "segment" => {
            need(2)?;
            let a = point(py, dim, &pts[0], &what("start"))?;
            let b = point(py, dim, &pts[1], &what("end"))?;
            let mut seg = Segment::new(a, b);
            seg.normal = one_normal(py, dim, normals, &what("normal"))?;
            Ok(Region::Segment(seg))
        }
        "polyline" => Ok(Region::Polyline(points(py, dim, pts, &what("point"))?)),
        "rectangle" | "disc" => {
            need(3)?;
            if dim == Dim::Planar {
                return Err(problem(
                    py,
                    format!("region {i}: a patch is spatial (3-D) only"),
                ));
            }
            Ok(Region::Patch(Patch {
                centre: point(py, dim, &pts[0], &what("centre"))?,
                u: point(py, dim, &pts[1], &what("u"))?,
                v: point(py, dim, &pts[2], &what("v"))?,
                shape: if kind == "disc" {
                    PatchShape::Disc
                } else {
                    PatchShape::Rectangle
                },
                normal: one_normal(py, dim, normals, &what("normal"))?,
            }))
        }
        "points" => Ok(Region::Points {
            points: points(py, dim, pts, &what("point"))?,
            normals: match normals {
                None => None,
                Some(ns) => Some(points(py, dim, ns, &what("normal"))?),
            },
            reference: match reference {
                None => None,
                Some((c, h)) => Some(Reference {
                    centre: point(py, dim, c, &what("centre"))?,
                    half_extent: *h,
                }),
            },
        }),
        other => Err(problem(
            py,
            format!("region {i}: unknown region kind {other:?}"),
        )),
    }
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
    regions: &[RegionSpec],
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
    spec: RegionSpec,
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
pub fn check_region(py: Python<'_>, dim: usize, spec: RegionSpec) -> PyResult<()> {
    let d = dim_of(py, dim)?;
    let r = region(py, d, 0, &spec)?;
    // One sample: what depends on the count is checked with the problem.
    r.validate(1).map_err(|e| to_py(py, e))
}
