//! The straight segment (seed Table 1): `n` samples from `start` to `end`, both included.

use super::{along_curve, Form, Kind, KindInfo, Param, Params, Region, Shape};
use crate::error::{problem_err, Result};
use crate::model::space::{
    add_scaled, bounding_box, check_coordinates, check_normal, distance, farthest, norm, sub,
    towards_origin, Point,
};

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

/// The segment's registry entry.
pub static KIND: KindInfo = KindInfo {
    name: "segment",
    doc: "A straight segment from start to end, sampled at n evenly spaced points, both ends \
          included (one sample: the midpoint).",
    spatial_only: false,
    form: Form::Curve,
    params: &[
        Param {
            name: "start",
            shape: Shape::Point,
            required: true,
            with: None,
            doc: "the first end point (sample 0), m",
        },
        Param {
            name: "end",
            shape: Shape::Point,
            required: true,
            with: None,
            doc: "the second end point (sample n - 1), m",
        },
        Param {
            name: "normal",
            shape: Shape::Point,
            required: false,
            with: None,
            doc: "the inward unit contact normal; default: in the plane, the perpendicular \
                  on the side of the origin, in space none",
        },
    ],
    build,
};

fn build(p: &Params) -> Result<Region> {
    Ok(Region::Segment(Segment {
        start: p.point("start")?,
        end: p.point("end")?,
        normal: p.opt_point("normal")?,
    }))
}

impl Kind for Segment {
    fn info(&self) -> &'static KindInfo {
        &KIND
    }

    fn check(&self, n: usize) -> Result<()> {
        check_coordinates(&self.start, "segment start")?;
        check_coordinates(&self.end, "segment end")?;
        if n > 1 && distance(&self.start, &self.end) == 0.0 {
            return Err(problem_err!(
                "zero-length segment at {:?} cannot hold {n} distinct samples",
                self.start
            ));
        }
        if let Some(nrm) = &self.normal {
            check_normal(nrm, "segment normal")?;
        }
        Ok(())
    }

    fn sample(&self, n: usize) -> Vec<Point> {
        let d = sub(&self.end, &self.start);
        along_curve(self, n, |j, last| add_scaled(&self.start, &d, j / last))
    }

    fn normals(&self, _n: usize, samples: &[Point], planar: bool) -> Option<Vec<Point>> {
        let count = samples.len();
        match (self.normal, planar) {
            (Some(nrm), _) => Some(vec![nrm; count]),
            (None, true) => {
                let d = sub(&self.end, &self.start);
                let len = norm(&d);
                if len == 0.0 {
                    None
                } else {
                    towards_origin([-d[1] / len, d[0] / len, 0.0], &self.start)
                        .map(|nrm| vec![nrm; count])
                }
            }
            (None, false) => None,
        }
    }

    fn centre(&self) -> Point {
        add_scaled(&self.start, &sub(&self.end, &self.start), 0.5)
    }

    fn half_extent(&self) -> f64 {
        0.5 * distance(&self.start, &self.end)
    }

    fn bounding_box(&self) -> (Point, Point) {
        bounding_box(&[self.start, self.end])
    }

    fn farthest(&self) -> f64 {
        farthest(&[self.start, self.end])
    }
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
