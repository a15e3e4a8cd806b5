//! Points, dimensions and the small vector helpers every region kind and kernel shares, and
//! the one check of a coordinate ([`check_coordinates`]).

use crate::error::{problem_err, Result};

/// Largest absolute value of a coordinate, metres (1e6 m = 1000 km). Squares and products
/// of coordinates up to this size stay far from overflow in every index, measure and hull;
/// larger ones are refused where positions come in (regions, `evaluate`, the measures, the
/// emulator's grasp) with [`crate::GraspError::InvalidProblem`] naming the value and this
/// limit.
pub const MAX_COORDINATE: f64 = 1e6;

/// A point in the object frame, metres. Planar points have `z = 0`.
pub type Point = [f64; 3];

/// Whether a problem lives in the plane or in space.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Dim {
    /// Planar grasps: points `(x, y)`, object twist `(vx, vy, w)`.
    Planar,
    /// Spatial grasps: points `(x, y, z)`, object twist `(v, w)` in R^6.
    Spatial,
}

impl Dim {
    /// Number of coordinates of a point: 2 or 3.
    pub fn coords(self) -> usize {
        match self {
            Dim::Planar => 2,
            Dim::Spatial => 3,
        }
    }

    /// The dimension of a given coordinate count, if it is 2 or 3.
    pub fn from_coords(n: usize) -> Option<Dim> {
        match n {
            2 => Some(Dim::Planar),
            3 => Some(Dim::Spatial),
            _ => None,
        }
    }
}

pub(crate) fn sub(a: &Point, b: &Point) -> Point {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub(crate) fn add_scaled(a: &Point, b: &Point, t: f64) -> Point {
    [a[0] + b[0] * t, a[1] + b[1] * t, a[2] + b[2] * t]
}

/// `sum_k a_k b_k` over a compile-time length, in index order.
#[inline]
pub(crate) fn dot_n<const D: usize>(a: &[f64; D], b: &[f64; D]) -> f64 {
    let mut s = 0.0;
    for k in 0..D {
        s += a[k] * b[k];
    }
    s
}

pub(crate) fn dot(a: &Point, b: &Point) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(crate) fn cross(a: &Point, b: &Point) -> Point {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Euclidean norm of a 3-vector.
pub(crate) fn norm(a: &Point) -> f64 {
    dot(a, a).sqrt()
}

/// Distance between two points.
pub(crate) fn distance(a: &Point, b: &Point) -> f64 {
    norm(&sub(a, b))
}

pub(crate) fn unit(a: &Point) -> Point {
    let n = norm(a);
    [a[0] / n, a[1] / n, a[2] / n]
}

/// The largest distance from the origin of the points.
pub(crate) fn farthest(pts: &[Point]) -> f64 {
    pts.iter().map(norm).fold(0.0, f64::max)
}

/// The axis-aligned bounding box `(lower, upper)` of the points.
pub(crate) fn bounding_box(pts: &[Point]) -> (Point, Point) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in pts {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}

/// Checks that every coordinate of `p` is finite and at most [`MAX_COORDINATE`] in absolute
/// value: the one check of a position or a normal wherever one comes in.
///
/// # Errors
/// [`crate::GraspError::InvalidProblem`] naming `what`, the value and the limit.
pub fn check_coordinates(p: &Point, what: &str) -> Result<()> {
    if let Some(v) = p.iter().find(|v| !v.is_finite()) {
        return Err(problem_err!(
            "{what} has a non-finite coordinate {v}: {p:?}"
        ));
    }
    if let Some(v) = p.iter().find(|v| v.abs() > MAX_COORDINATE) {
        return Err(problem_err!(
            "{what} has the coordinate {v:e} m, beyond the limit MAX_COORDINATE = \
             {MAX_COORDINATE:e} m: express the problem in metres around the object"
        ));
    }
    Ok(())
}

/// Checks a unit normal: finite coordinates, not zero, length 1 within 1e-9.
pub(crate) fn check_normal(n: &Point, what: &str) -> Result<()> {
    check_coordinates(n, what)?;
    let len = norm(n);
    if len == 0.0 {
        return Err(problem_err!("{what} is the zero vector"));
    }
    if (len - 1.0).abs() > 1e-9 {
        return Err(problem_err!(
            "{what} must be a unit vector, got length {len}"
        ));
    }
    Ok(())
}

/// Orients the unit vector `n` (a face normal at point `at`) into the object, i.e. towards the
/// origin `O_o`; `None` when the face's plane or line passes through the origin.
pub(crate) fn towards_origin(n: Point, at: &Point) -> Option<Point> {
    let side = -dot(&n, at);
    let scale = norm(at).max(1.0);
    if side.abs() <= 1e-12 * scale {
        None
    } else if side > 0.0 {
        Some(n)
    } else {
        Some([-n[0], -n[1], -n[2]])
    }
}
