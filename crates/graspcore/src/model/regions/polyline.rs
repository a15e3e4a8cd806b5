//! The polyline: `n` samples evenly by arc length through its vertices, both ends included.

use super::{along_curve, Form, Kind, KindInfo, Param, Params, Region, Shape};
use crate::error::{problem_err, Result};
use crate::model::space::{
    add_scaled, bounding_box, check_coordinates, distance, dot, farthest, norm, sub,
    towards_origin, Point,
};

/// A polyline's vertices, as [`Region::Polyline`] holds them: the kind's view of them.
#[derive(Debug, Clone, Copy)]
pub struct Polyline<'a>(pub &'a [Point]);

/// The polyline's registry entry.
pub static KIND: KindInfo = KindInfo {
    name: "polyline",
    doc: "A polyline through its vertices (at least 2, no repeats), sampled at n points evenly \
          by arc length, both ends included; in the plane each sample's normal is its edge's \
          perpendicular on the side of the origin.",
    spatial_only: false,
    form: Form::Curve,
    params: &[Param {
        name: "points",
        shape: Shape::Points,
        required: true,
        with: None,
        doc: "the vertices, in order, m",
    }],
    build,
};

fn build(p: &Params) -> Result<Region> {
    Ok(Region::Polyline(p.points("points")?))
}

impl Kind for Polyline<'_> {
    fn info(&self) -> &'static KindInfo {
        &KIND
    }

    fn check(&self, _n: usize) -> Result<()> {
        let pts = self.0;
        if pts.len() < 2 {
            return Err(problem_err!(
                "a polyline needs at least 2 points, got {}",
                pts.len()
            ));
        }
        for (i, p) in pts.iter().enumerate() {
            check_coordinates(p, &format!("polyline point {i}"))?;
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
        Ok(())
    }

    fn sample(&self, n: usize) -> Vec<Point> {
        let total = polyline_length(self.0);
        along_curve(self, n, |j, last| polyline_at(self.0, total * j / last))
    }

    fn normals(&self, _n: usize, samples: &[Point], planar: bool) -> Option<Vec<Point>> {
        if !planar {
            return None;
        }
        let pts = self.0;
        // Each sample takes the perpendicular of the edge it lies on.
        let mut out = Vec::with_capacity(samples.len());
        for p in samples {
            let edge = polyline_edge_of(pts, p);
            let d = sub(&pts[edge + 1], &pts[edge]);
            let len = norm(&d);
            out.push(towards_origin([-d[1] / len, d[0] / len, 0.0], &pts[edge])?);
        }
        Some(out)
    }

    fn centre(&self) -> Point {
        polyline_at(self.0, 0.5 * polyline_length(self.0))
    }

    fn half_extent(&self) -> f64 {
        let c = self.centre();
        self.0.iter().map(|p| distance(p, &c)).fold(0.0, f64::max)
    }

    fn bounding_box(&self) -> (Point, Point) {
        bounding_box(self.0)
    }

    fn farthest(&self) -> f64 {
        farthest(self.0)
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
