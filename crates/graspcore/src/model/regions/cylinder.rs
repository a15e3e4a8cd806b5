//! The cylinder patch (cans, bottles, handles; spatial only): part of a cylinder's side,
//! sampled on a grid of `along` rings along the axis and `around` points around it, its
//! normals pointing to the axis (into the object).

use super::{Form, Kind, KindInfo, Param, Params, Region, Shape, Surface};
use crate::error::{problem_err, Result};
use crate::model::space::{
    add_scaled, bounding_box, check_coordinates, cross, dot, norm, Point, MAX_COORDINATE,
};
use std::f64::consts::PI;

/// Part of the side of a cylinder: the points `centre + t axis + radius (cos phi e1 + sin phi
/// e2)`, `|t| <= height / 2`, `|phi| <= span / 2`, with `e1` the unit `facing` direction
/// perpendicular to the axis and `e2 = axis x e1`.
#[derive(Debug, Clone, PartialEq)]
pub struct CylinderPatch {
    /// The point on the axis at mid-height, m.
    pub centre: Point,
    /// The axis direction (any non-zero length).
    pub axis: Point,
    /// The radius, m.
    pub radius: f64,
    /// The height along the axis, m.
    pub height: f64,
    /// The angular span around the axis, degrees, in `(0, 360]`.
    pub span: f64,
    /// The direction from the axis to the middle of the span; `None`: the x axis (the y axis
    /// when the cylinder's axis is within about 25 degrees of x) made perpendicular.
    pub facing: Option<Point>,
    /// Rings along the axis; `None`: the sampling parameter `n`.
    pub along: Option<usize>,
    /// Points around the axis per ring; `None`: the sampling parameter `n`.
    pub around: Option<usize>,
}

/// The cylinder patch's registry entry.
pub static KIND: KindInfo = KindInfo {
    name: "cylinder_patch",
    doc: "Part of a cylinder's side (a can, a bottle, a handle): along x around samples, \
          rings evenly spaced along the axis (ends included) and points evenly spaced around \
          it (a partial span: its edges included; the whole turn: no repeated seam), \
          row-major along, then around; normals point to the axis.",
    spatial_only: true,
    form: Form::Surface,
    params: &[
        Param {
            name: "centre",
            shape: Shape::Point,
            required: true,
            with: None,
            doc: "the point on the axis at mid-height, m",
        },
        Param {
            name: "axis",
            shape: Shape::Point,
            required: true,
            with: None,
            doc: "the axis direction (any non-zero length)",
        },
        Param {
            name: "radius",
            shape: Shape::Positive,
            required: true,
            with: None,
            doc: "the radius, m",
        },
        Param {
            name: "height",
            shape: Shape::Positive,
            required: true,
            with: None,
            doc: "the height along the axis, m",
        },
        Param {
            name: "span",
            shape: Shape::Number,
            required: false,
            with: None,
            doc: "the angular span around the axis, degrees, in (0, 360]; default 360",
        },
        Param {
            name: "facing",
            shape: Shape::Point,
            required: false,
            with: None,
            doc: "the direction from the axis to the middle of the span (made perpendicular \
                  to the axis); default: x, or y for an axis near x",
        },
        Param {
            name: "along",
            shape: Shape::Count,
            required: false,
            with: None,
            doc: "rings along the axis; default: the sampling parameter n",
        },
        Param {
            name: "around",
            shape: Shape::Count,
            required: false,
            with: None,
            doc: "points around the axis per ring; default: the sampling parameter n",
        },
    ],
    build,
};

fn build(p: &Params) -> Result<Region> {
    Ok(Region::Patch(Surface::Cylinder(CylinderPatch {
        centre: p.point("centre")?,
        axis: p.point("axis")?,
        radius: p.number("radius")?,
        height: p.number("height")?,
        span: p.opt_number("span")?.unwrap_or(360.0),
        facing: p.opt_point("facing")?,
        along: p.opt_count("along")?,
        around: p.opt_count("around")?,
    })))
}

fn scaled(a: &Point, t: f64) -> Point {
    [a[0] * t, a[1] * t, a[2] * t]
}

fn unit(a: &Point) -> Point {
    scaled(a, 1.0 / norm(a))
}

impl CylinderPatch {
    /// The unit axis `a`, and `e1` (towards the middle of the span), `e2 = a x e1`.
    fn frame(&self) -> (Point, Point, Point) {
        let a = unit(&self.axis);
        let f = self.facing.unwrap_or(if a[0].abs() < 0.9 {
            [1.0, 0.0, 0.0]
        } else {
            [0.0, 1.0, 0.0]
        });
        let e1 = unit(&add_scaled(&f, &a, -dot(&f, &a)));
        (a, e1, cross(&a, &e1))
    }

    /// Half the span, radians.
    fn half_angle(&self) -> f64 {
        0.5 * self.span.to_radians()
    }

    fn full(&self) -> bool {
        self.span >= 360.0
    }

    /// The angles of `k` points around: evenly over the span, its edges included (the whole
    /// turn: `k` steps of `2 pi / k` from `-pi`); one point: the middle.
    fn angles(&self, k: usize) -> Vec<f64> {
        let half = self.half_angle();
        (0..k)
            .map(|j| {
                if self.full() {
                    -PI + 2.0 * PI * j as f64 / k as f64
                } else if k == 1 {
                    0.0
                } else {
                    -half + 2.0 * half * j as f64 / (k - 1) as f64
                }
            })
            .collect()
    }

    /// The heights `t` of `k` rings: evenly over `[-height / 2, height / 2]`; one: 0.
    fn heights(&self, k: usize) -> Vec<f64> {
        (0..k)
            .map(|j| {
                if k == 1 {
                    0.0
                } else {
                    0.5 * self.height * (-1.0 + 2.0 * j as f64 / (k - 1) as f64)
                }
            })
            .collect()
    }

    /// The distance from the axis of the patch's centroid, `r sin(alpha) / alpha`.
    fn centroid_offset(&self) -> f64 {
        let alpha = self.half_angle();
        self.radius * alpha.sin() / alpha
    }
}

impl Kind for CylinderPatch {
    fn info(&self) -> &'static KindInfo {
        &KIND
    }

    fn check(&self, _n: usize) -> Result<()> {
        check_coordinates(&self.centre, "cylinder patch centre")?;
        check_coordinates(&self.axis, "cylinder patch axis")?;
        if norm(&self.axis) == 0.0 {
            return Err(problem_err!("a cylinder patch's axis is the zero vector"));
        }
        for (what, v) in [("radius", self.radius), ("height", self.height)] {
            if !(v.is_finite() && v > 0.0 && v <= MAX_COORDINATE) {
                return Err(problem_err!(
                    "a cylinder patch's {what} must be > 0 and at most MAX_COORDINATE = \
                     {MAX_COORDINATE:e} m, got {v}"
                ));
            }
        }
        if !(self.span > 0.0 && self.span <= 360.0) {
            return Err(problem_err!(
                "a cylinder patch's span must be in (0, 360] degrees, got {}",
                self.span
            ));
        }
        if let Some(f) = &self.facing {
            check_coordinates(f, "cylinder patch facing")?;
            let a = unit(&self.axis);
            let off = norm(&add_scaled(f, &a, -dot(f, &a)));
            if off <= 1e-9 * norm(f) {
                return Err(problem_err!(
                    "a cylinder patch's facing {f:?} must not be parallel to its axis"
                ));
            }
        }
        for (what, k) in [("along", self.along), ("around", self.around)] {
            if k == Some(0) {
                return Err(problem_err!(
                    "a cylinder patch's {what} must be at least 1, got 0"
                ));
            }
        }
        Ok(())
    }

    fn sample_count(&self, n: usize) -> usize {
        self.along
            .unwrap_or(n)
            .saturating_mul(self.around.unwrap_or(n))
    }

    fn sample(&self, n: usize) -> Vec<Point> {
        let (a, e1, e2) = self.frame();
        let angles = self.angles(self.around.unwrap_or(n));
        let mut out = Vec::with_capacity(self.sample_count(n));
        for t in self.heights(self.along.unwrap_or(n)) {
            let ring = add_scaled(&self.centre, &a, t);
            for phi in &angles {
                let q = add_scaled(&ring, &e1, self.radius * phi.cos());
                out.push(add_scaled(&q, &e2, self.radius * phi.sin()));
            }
        }
        out
    }

    fn normals(&self, n: usize, samples: &[Point], _planar: bool) -> Option<Vec<Point>> {
        let (_, e1, e2) = self.frame();
        let ring: Vec<Point> = self
            .angles(self.around.unwrap_or(n))
            .iter()
            .map(|phi| {
                let (c, s) = (phi.cos(), phi.sin());
                [
                    -(e1[0] * c + e2[0] * s),
                    -(e1[1] * c + e2[1] * s),
                    -(e1[2] * c + e2[2] * s),
                ]
            })
            .collect();
        Some(ring.iter().cycle().take(samples.len()).copied().collect())
    }

    fn centre(&self) -> Point {
        let (_, e1, _) = self.frame();
        add_scaled(&self.centre, &e1, self.centroid_offset())
    }

    fn half_extent(&self) -> f64 {
        // From the centroid (offset d along e1) the farthest points are the span's edges on
        // the end rings: (h / 2)^2 + r^2 + d^2 - 2 r d cos(alpha).
        let (r, d, h) = (self.radius, self.centroid_offset(), 0.5 * self.height);
        (h * h + r * r + d * d - 2.0 * r * d * self.half_angle().cos())
            .max(0.0)
            .sqrt()
    }

    fn bounding_box(&self) -> (Point, Point) {
        // The whole cylinder's box: per axis k, |h/2 a_k| + r sqrt(1 - a_k^2).
        let a = unit(&self.axis);
        let mut lo = self.centre;
        let mut hi = self.centre;
        for k in 0..3 {
            let e = (0.5 * self.height * a[k]).abs()
                + self.radius * (1.0 - a[k] * a[k]).max(0.0).sqrt();
            lo[k] -= e;
            hi[k] += e;
        }
        bounding_box(&[lo, hi])
    }

    fn farthest(&self) -> f64 {
        // On each end ring q = centre +- (h / 2) a, |q + r u(phi)|^2 = |q|^2 + r^2 +
        // 2 r (A cos phi + B sin phi), A = q.e1, B = q.e2: its largest over the span is at
        // an edge or, if inside, at phi = atan2(B, A).
        let (a, e1, e2) = self.frame();
        let half = self.half_angle();
        let mut best = 0.0f64;
        for s in [-0.5, 0.5] {
            let q = add_scaled(&self.centre, &a, s * self.height);
            let (ca, cb) = (dot(&q, &e1), dot(&q, &e2));
            let mut m = (ca * half.cos() + cb * half.sin()).max(ca * half.cos() - cb * half.sin());
            let at = cb.atan2(ca);
            if self.full() || at.abs() <= half {
                m = m.max(ca.hypot(cb));
            }
            let r = self.radius;
            best = best.max((dot(&q, &q) + r * r + 2.0 * r * m).max(0.0).sqrt());
        }
        best
    }
}
