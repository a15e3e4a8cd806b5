//! Feasible grasp regions and their sampling (docs/model.md, sections 1 and 5).
//!
//! A [`Region`] is the set of points one finger may touch, in metres, measured from the
//! object's operational frame. Every region knows three things: how to place `n` samples on
//! itself ([`Region::sample`]), its centre and its half-extent (both used by the uncertainty
//! index). Coordinates are stored as `[f64; 3]`; planar problems keep `z = 0`.

use crate::error::{problem_err, GraspError, Result};

/// Largest absolute value of a coordinate, metres (1e6 m = 1000 km). Squares and products
/// of coordinates up to this size stay far from overflow in every index, measure and hull;
/// larger ones are refused where positions come in (regions, `evaluate`, the measures, the
/// emulator's grasp) with [`GraspError::InvalidProblem`] naming the value and this limit.
pub const MAX_COORDINATE: f64 = 1e6;

/// Most samples one region may have for a sampling parameter (2^26 = 67,108,864; about
/// 5.4 GB of per-sample arrays at [`BYTES_PER_SAMPLE`]). A larger sampling parameter is
/// refused by [`Region::validate`] / [`Region::sample`] with [`GraspError::ResourceLimit`]
/// naming `samples`, before anything is allocated.
pub const MAX_REGION_SAMPLES: usize = 1 << 26;

/// Bytes the sampled problem holds per sample before the search's tables: the position (24),
/// the normal (24), the uncertainty term (8) and the sample array the normals are computed
/// from (24). `Problem::new` refuses sample counts whose total exceeds the memory available.
pub const BYTES_PER_SAMPLE: u64 = 80;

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

/// A straight segment from `start` to `end` (seed Table 1), with an optional inward normal.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// First end point (sample 0).
    pub start: Point,
    /// Second end point (sample `n - 1`).
    pub end: Point,
    /// The contact normal, pointing into the object. `None`: for a planar segment the
    /// perpendicular on the side of the origin `O_o`; a spatial segment has none.
    pub normal: Option<Point>,
}

/// The shape of a [`Patch`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PatchShape {
    /// The rectangle `centre + a u + b v`, `a, b` in `[-1, 1]`; `n` samples per side, `n^2`
    /// in all.
    Rectangle,
    /// The disc of radius `|u|` in the plane of `u, v` (`|v|` is ignored); `n` rings (the
    /// centre, then rings of `6 k` points at radius `k / (n - 1)`), `1 + 3 n (n - 1)` in all.
    Disc,
}

/// A flat patch of an object's face (spatial only).
#[derive(Debug, Clone, PartialEq)]
pub struct Patch {
    /// The patch centre.
    pub centre: Point,
    /// First half-axis (rectangle) or radius vector (disc).
    pub u: Point,
    /// Second half-axis; must be perpendicular to `u`.
    pub v: Point,
    /// Rectangle or disc.
    pub shape: PatchShape,
    /// The inward normal; `None`: the plane normal on the side of `O_o`.
    pub normal: Option<Point>,
}

/// One finger's feasible grasp region.
#[derive(Debug, Clone, PartialEq)]
pub enum Region {
    /// A straight segment.
    Segment(Segment),
    /// A polyline through its vertices, sampled evenly by arc length.
    Polyline(Vec<Point>),
    /// A rectangle or disc on a plane.
    Patch(Patch),
    /// An explicit set of candidate points (e.g. sampled from a mesh), with optional
    /// per-point inward normals. Every point is a sample, whatever the sample count.
    Points {
        /// The points.
        points: Vec<Point>,
        /// One unit normal per point, if given.
        normals: Option<Vec<Point>>,
        /// The centre and half-extent of the uncertainty index, if given (a mesh patch:
        /// the surface point it was grown from and its radius); else the centroid and the
        /// largest distance from it.
        reference: Option<Reference>,
    },
}

/// A point set's own centre `c_i` and half-extent `h_i` for the uncertainty index.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference {
    /// The centre `c_i`.
    pub centre: Point,
    /// The half-extent `h_i` (positive).
    pub half_extent: f64,
}

fn sub(a: &Point, b: &Point) -> Point {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn add_scaled(a: &Point, b: &Point, t: f64) -> Point {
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

fn unit(a: &Point) -> Point {
    let n = norm(a);
    [a[0] / n, a[1] / n, a[2] / n]
}

/// Checks that every coordinate of `p` is finite and at most [`MAX_COORDINATE`] in absolute
/// value: the one check of a position or a normal wherever one comes in.
///
/// # Errors
/// [`GraspError::InvalidProblem`] naming `what`, the value and the limit.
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

fn check_point(p: &Point, what: &str) -> Result<()> {
    check_coordinates(p, what)
}

fn check_normal(n: &Point, what: &str) -> Result<()> {
    check_point(n, what)?;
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
fn towards_origin(n: Point, at: &Point) -> Option<Point> {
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

impl Segment {
    /// A segment between two points, its normal defaulted.
    pub fn new(start: Point, end: Point) -> Self {
        Segment {
            start,
            end,
            normal: None,
        }
    }

    /// The same segment with an explicit inward unit normal.
    #[must_use]
    pub fn with_normal(mut self, normal: Point) -> Self {
        self.normal = Some(normal);
        self
    }
}

impl Patch {
    /// The number of samples a patch with sampling parameter `n` has.
    pub fn sample_count(&self, n: usize) -> usize {
        match self.shape {
            PatchShape::Rectangle => n.saturating_mul(n),
            PatchShape::Disc => n
                .saturating_mul(n.saturating_sub(1))
                .saturating_mul(3)
                .saturating_add(1),
        }
    }
}

impl Region {
    /// Checks that the region is usable with sampling parameter `n`.
    ///
    /// # Errors
    /// [`crate::GraspError::InvalidProblem`] for non-finite coordinates, `n == 0`, a
    /// zero-length segment sampled more than once, a polyline with fewer than two points or a
    /// repeated point, a patch with a zero axis, non-perpendicular axes or a non-unit normal, a
    /// point set that is empty or whose normals do not match its points, a coordinate beyond
    /// [`MAX_COORDINATE`]; [`GraspError::ResourceLimit`] for more than
    /// [`MAX_REGION_SAMPLES`] samples.
    pub fn validate(&self, n: usize) -> Result<()> {
        if n == 0 {
            return Err(problem_err!("samples must be at least 1, got 0"));
        }
        let count = self.sample_count(n);
        if count > MAX_REGION_SAMPLES {
            return Err(GraspError::ResourceLimit(format!(
                "samples = {n} gives {count} samples on this region, more than the limit \
                 MAX_REGION_SAMPLES = {MAX_REGION_SAMPLES}"
            )));
        }
        match self {
            Region::Segment(s) => {
                check_point(&s.start, "segment start")?;
                check_point(&s.end, "segment end")?;
                if n > 1 && distance(&s.start, &s.end) == 0.0 {
                    return Err(problem_err!(
                        "zero-length segment at {:?} cannot hold {n} distinct samples",
                        s.start
                    ));
                }
                if let Some(nrm) = &s.normal {
                    check_normal(nrm, "segment normal")?;
                }
            }
            Region::Polyline(pts) => {
                if pts.len() < 2 {
                    return Err(problem_err!(
                        "a polyline needs at least 2 points, got {}",
                        pts.len()
                    ));
                }
                for (i, p) in pts.iter().enumerate() {
                    check_point(p, &format!("polyline point {i}"))?;
                }
                for (i, w) in pts.windows(2).enumerate() {
                    if distance(&w[0], &w[1]) == 0.0 {
                        return Err(problem_err!(
                            "polyline points {i} and {} repeat {:?}: every edge needs a length",
                            i + 1,
                            w[0]
                        ));
                    }
                }
            }
            Region::Patch(p) => {
                check_point(&p.centre, "patch centre")?;
                check_point(&p.u, "patch axis u")?;
                check_point(&p.v, "patch axis v")?;
                let (lu, lv) = (norm(&p.u), norm(&p.v));
                if lu == 0.0 || (p.shape == PatchShape::Rectangle && lv == 0.0) {
                    return Err(problem_err!(
                        "a patch needs non-zero axes (size), got |u| = {lu}, |v| = {lv}"
                    ));
                }
                if lv == 0.0 {
                    return Err(problem_err!(
                        "a disc patch needs a non-zero v to span its plane"
                    ));
                }
                if dot(&p.u, &p.v).abs() > 1e-9 * lu * lv {
                    return Err(problem_err!("patch axes u and v must be perpendicular"));
                }
                if let Some(nrm) = &p.normal {
                    check_normal(nrm, "patch normal")?;
                    let plane = unit(&cross(&p.u, &p.v));
                    if (dot(nrm, &plane).abs() - 1.0).abs() > 1e-9 {
                        return Err(problem_err!(
                            "the patch normal must be perpendicular to the patch"
                        ));
                    }
                }
            }
            Region::Points {
                points,
                normals,
                reference,
            } => {
                if points.is_empty() {
                    return Err(problem_err!("a point set needs at least one point"));
                }
                if let Some(r) = reference {
                    check_point(&r.centre, "point set centre")?;
                    if !(r.half_extent.is_finite() && r.half_extent > 0.0) {
                        return Err(problem_err!(
                            "a point set's half-extent must be finite and positive, got {}",
                            r.half_extent
                        ));
                    }
                }
                for (i, p) in points.iter().enumerate() {
                    check_point(p, &format!("point {i}"))?;
                }
                if let Some(ns) = normals {
                    if ns.len() != points.len() {
                        return Err(problem_err!(
                            "a point set has {} points but {} normals",
                            points.len(),
                            ns.len()
                        ));
                    }
                    for (i, nrm) in ns.iter().enumerate() {
                        check_normal(nrm, &format!("normal {i}"))?;
                    }
                }
            }
        }
        Ok(())
    }

    /// How many samples the region has with sampling parameter `n` (docs/model.md, section 5):
    /// `n` on a segment or polyline, `n^2` on a rectangle, `1 + 3 n (n - 1)` on a disc, and
    /// every point of a point set.
    pub fn sample_count(&self, n: usize) -> usize {
        match self {
            Region::Segment(_) | Region::Polyline(_) => n,
            Region::Patch(p) => p.sample_count(n),
            Region::Points { points, .. } => points.len(),
        }
    }

    /// The sample points (docs/model.md, section 5): for a segment
    /// `start + (end - start) * j / (n - 1)`, both ends included, `n = 1` giving the centre;
    /// a polyline likewise by arc length; a rectangle on an `n x n` grid over its extent
    /// (row-major in `u`, then `v`); a disc at its centre and on `n - 1` rings of `6 k`
    /// points; a point set as given.
    ///
    /// # Errors
    /// As [`Region::validate`].
    pub fn sample(&self, n: usize) -> Result<Vec<Point>> {
        self.validate(n)?;
        Ok(match self {
            Region::Segment(s) => {
                if n == 1 {
                    vec![self.centre()]
                } else {
                    let d = sub(&s.end, &s.start);
                    let last = (n - 1) as f64;
                    (0..n)
                        .map(|j| add_scaled(&s.start, &d, j as f64 / last))
                        .collect()
                }
            }
            Region::Polyline(pts) => {
                if n == 1 {
                    vec![self.centre()]
                } else {
                    let total = polyline_length(pts);
                    let last = (n - 1) as f64;
                    (0..n)
                        .map(|j| polyline_at(pts, total * j as f64 / last))
                        .collect()
                }
            }
            Region::Patch(p) => match p.shape {
                PatchShape::Rectangle => {
                    let t = |j: usize| {
                        if n == 1 {
                            0.0
                        } else {
                            -1.0 + 2.0 * j as f64 / (n - 1) as f64
                        }
                    };
                    let mut out = Vec::with_capacity(n * n);
                    for a in 0..n {
                        for b in 0..n {
                            out.push(add_scaled(&add_scaled(&p.centre, &p.u, t(a)), &p.v, t(b)));
                        }
                    }
                    out
                }
                PatchShape::Disc => {
                    let radius = norm(&p.u);
                    let e1 = unit(&p.u);
                    let e2 = unit(&cross(&cross(&p.u, &p.v), &p.u));
                    let mut out = vec![p.centre];
                    for k in 1..n {
                        let r = radius * k as f64 / (n - 1) as f64;
                        for j in 0..6 * k {
                            let phi = 2.0 * std::f64::consts::PI * j as f64 / (6 * k) as f64;
                            let q = add_scaled(&p.centre, &e1, r * phi.cos());
                            out.push(add_scaled(&q, &e2, r * phi.sin()));
                        }
                    }
                    out
                }
            },
            Region::Points { points, .. } => points.clone(),
        })
    }

    /// The inward unit normal at each of the `n` samples, or `None` where the region has no
    /// normal (a spatial segment or polyline, a point set without normals, a planar segment
    /// or patch whose line or plane passes through the origin).
    ///
    /// # Errors
    /// As [`Region::validate`].
    pub fn normals(&self, n: usize, planar: bool) -> Result<Option<Vec<Point>>> {
        let count = self.sample_count(n);
        let samples = self.sample(n)?;
        Ok(match self {
            Region::Segment(s) => match (s.normal, planar) {
                (Some(nrm), _) => Some(vec![nrm; count]),
                (None, true) => {
                    let d = sub(&s.end, &s.start);
                    let len = norm(&d);
                    if len == 0.0 {
                        None
                    } else {
                        towards_origin([-d[1] / len, d[0] / len, 0.0], &s.start)
                            .map(|nrm| vec![nrm; count])
                    }
                }
                (None, false) => None,
            },
            Region::Polyline(pts) => {
                if !planar {
                    return Ok(None);
                }
                // Each sample takes the perpendicular of the edge it lies on.
                let mut out = Vec::with_capacity(count);
                for p in &samples {
                    let edge = polyline_edge_of(pts, p);
                    let d = sub(&pts[edge + 1], &pts[edge]);
                    let len = norm(&d);
                    match towards_origin([-d[1] / len, d[0] / len, 0.0], &pts[edge]) {
                        Some(nrm) => out.push(nrm),
                        None => return Ok(None),
                    }
                }
                Some(out)
            }
            Region::Patch(p) => {
                let nrm = match p.normal {
                    Some(nrm) => Some(nrm),
                    None => towards_origin(unit(&cross(&p.u, &p.v)), &p.centre),
                };
                nrm.map(|nrm| vec![nrm; count])
            }
            Region::Points { normals, .. } => normals.clone(),
        })
    }

    /// The centre `c_i` of the region: the midpoint of a segment, the arc-length midpoint of a
    /// polyline, the centre of a patch, a point set's [`Reference`] centre or else its
    /// centroid.
    pub fn centre(&self) -> Point {
        match self {
            Region::Segment(s) => add_scaled(&s.start, &sub(&s.end, &s.start), 0.5),
            Region::Polyline(pts) => polyline_at(pts, 0.5 * polyline_length(pts)),
            Region::Patch(p) => p.centre,
            Region::Points {
                reference: Some(r), ..
            } => r.centre,
            Region::Points { points, .. } => {
                let mut c = [0.0; 3];
                for p in points {
                    for k in 0..3 {
                        c[k] += p[k];
                    }
                }
                let n = points.len().max(1) as f64;
                [c[0] / n, c[1] / n, c[2] / n]
            }
        }
    }

    /// The half-extent `h_i`: the largest distance from the centre to a point of the region
    /// (a point set's [`Reference`] half-extent where it has one).
    pub fn half_extent(&self) -> f64 {
        let c = self.centre();
        match self {
            Region::Points {
                reference: Some(r), ..
            } => r.half_extent,
            Region::Segment(s) => 0.5 * distance(&s.start, &s.end),
            Region::Polyline(pts) => pts.iter().map(|p| distance(p, &c)).fold(0.0, f64::max),
            Region::Patch(p) => match p.shape {
                PatchShape::Rectangle => (dot(&p.u, &p.u) + dot(&p.v, &p.v)).sqrt(),
                PatchShape::Disc => norm(&p.u),
            },
            Region::Points { points, .. } => {
                points.iter().map(|p| distance(p, &c)).fold(0.0, f64::max)
            }
        }
    }

    /// An axis-aligned bounding box `(lower, upper)` of the region.
    pub fn bounding_box(&self) -> (Point, Point) {
        let corners: Vec<Point> = match self {
            Region::Segment(s) => vec![s.start, s.end],
            Region::Polyline(pts) => pts.clone(),
            Region::Patch(p) => {
                let (u, v) = match p.shape {
                    PatchShape::Rectangle => (p.u, p.v),
                    PatchShape::Disc => {
                        let r = norm(&p.u);
                        let e2 = unit(&cross(&cross(&p.u, &p.v), &p.u));
                        (p.u, [e2[0] * r, e2[1] * r, e2[2] * r])
                    }
                };
                let mut c = Vec::new();
                for a in [-1.0, 1.0] {
                    for b in [-1.0, 1.0] {
                        c.push(add_scaled(&add_scaled(&p.centre, &u, a), &v, b));
                    }
                }
                c
            }
            Region::Points { points, .. } => points.clone(),
        };
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in &corners {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        (lo, hi)
    }
}

fn polyline_length(pts: &[Point]) -> f64 {
    pts.windows(2).map(|w| distance(&w[0], &w[1])).sum()
}

/// The point at arc length `s` along the polyline.
fn polyline_at(pts: &[Point], s: f64) -> Point {
    let mut left = s;
    for w in pts.windows(2) {
        let len = distance(&w[0], &w[1]);
        if left <= len {
            return add_scaled(&w[0], &sub(&w[1], &w[0]), left / len);
        }
        left -= len;
    }
    // The last point; an empty polyline (invalid, refused by `validate`) gives NaN.
    pts.last().copied().unwrap_or([f64::NAN; 3])
}

/// The index of the edge a sample of the polyline lies on (the nearest edge).
fn polyline_edge_of(pts: &[Point], p: &Point) -> usize {
    let mut best = (f64::INFINITY, 0);
    for (i, w) in pts.windows(2).enumerate() {
        let d = sub(&w[1], &w[0]);
        let t = (dot(&sub(p, &w[0]), &d) / dot(&d, &d)).clamp(0.0, 1.0);
        let dist = distance(p, &add_scaled(&w[0], &d, t));
        if dist < best.0 {
            best = (dist, i);
        }
    }
    best.1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_samples_include_both_ends() {
        let r = Region::Segment(Segment::new([-0.03, -0.07, 0.0], [-0.03, -0.03, 0.0]));
        let s = r.sample(11).unwrap();
        assert_eq!(s.len(), 11);
        assert_eq!(s[0], [-0.03, -0.07, 0.0]);
        assert_eq!(s[10], [-0.03, -0.03, 0.0]);
        assert!((s[9][1] - -0.034).abs() < 1e-15);
        assert_eq!(r.sample(1).unwrap(), vec![[-0.03, -0.05, 0.0]]);
        assert!((r.half_extent() - 0.02).abs() < 1e-15);
    }

    #[test]
    fn zero_length_segment_is_rejected_only_when_sampled_twice() {
        let r = Region::Segment(Segment::new([0.1, 0.0, 0.0], [0.1, 0.0, 0.0]));
        assert!(r.sample(1).is_ok());
        assert!(matches!(
            r.sample(2),
            Err(crate::GraspError::InvalidProblem(_))
        ));
        assert!(r.sample(0).is_err());
    }

    #[test]
    fn non_finite_coordinates_are_rejected() {
        let r = Region::Segment(Segment::new([f64::NAN, 0.0, 0.0], [0.1, 0.0, 0.0]));
        assert!(r.validate(3).is_err());
        let r = Region::Segment(Segment::new([0.0, 0.0, 0.0], [f64::INFINITY, 0.0, 0.0]));
        assert!(r.validate(3).is_err());
    }
}
