//! Feasible grasp regions and their sampling (MODEL.md sections 1, 3 and 4).
//!
//! A [`Region`] is the set of points one finger may touch, in metres, measured from the
//! object's operational frame. Every region knows three things: how to place `n` samples on
//! itself ([`Region::sample`]), its centre and its half-extent (both used by the uncertainty
//! index). Coordinates are stored as `[f64; 3]`; planar problems keep `z = 0`.

use crate::error::{problem_err, Result};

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

/// A straight segment from `start` to `end` (seed Table 1).
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// First end point (sample 0).
    pub start: Point,
    /// Second end point (sample `n - 1`).
    pub end: Point,
}

/// One finger's feasible grasp region.
#[derive(Debug, Clone, PartialEq)]
pub enum Region {
    /// A straight segment.
    Segment(Segment),
}

fn sub(a: &Point, b: &Point) -> Point {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// Euclidean norm of a 3-vector.
pub(crate) fn norm(a: &Point) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

/// Distance between two points.
pub(crate) fn distance(a: &Point, b: &Point) -> f64 {
    norm(&sub(a, b))
}

fn check_point(p: &Point, what: &str) -> Result<()> {
    if p.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(problem_err!("{what} has a non-finite coordinate: {p:?}"))
    }
}

impl Segment {
    /// A segment between two points.
    pub fn new(start: Point, end: Point) -> Self {
        Segment { start, end }
    }
}

impl Region {
    /// Checks that the region is usable with `n` samples.
    ///
    /// # Errors
    /// [`crate::GraspError::InvalidProblem`] for non-finite coordinates, `n == 0`, or a
    /// zero-length segment sampled more than once.
    pub fn validate(&self, n: usize) -> Result<()> {
        if n == 0 {
            return Err(problem_err!("samples must be at least 1, got 0"));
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
            }
        }
        Ok(())
    }

    /// `n` sample points (MODEL.md section 4): for a segment
    /// `start + (end - start) * j / (n - 1)`, both ends included; `n = 1` gives the centre.
    ///
    /// # Errors
    /// As [`Region::validate`].
    pub fn sample(&self, n: usize) -> Result<Vec<Point>> {
        self.validate(n)?;
        match self {
            Region::Segment(s) => {
                if n == 1 {
                    return Ok(vec![self.centre()]);
                }
                let d = sub(&s.end, &s.start);
                let last = (n - 1) as f64;
                Ok((0..n)
                    .map(|j| {
                        let t = j as f64 / last;
                        [
                            s.start[0] + d[0] * t,
                            s.start[1] + d[1] * t,
                            s.start[2] + d[2] * t,
                        ]
                    })
                    .collect())
            }
        }
    }

    /// The centre `c_i` of the region.
    pub fn centre(&self) -> Point {
        match self {
            Region::Segment(s) => [
                0.5 * (s.start[0] + s.end[0]),
                0.5 * (s.start[1] + s.end[1]),
                0.5 * (s.start[2] + s.end[2]),
            ],
        }
    }

    /// The half-extent `h_i`: the largest distance from the centre to a point of the region.
    pub fn half_extent(&self) -> f64 {
        match self {
            Region::Segment(s) => 0.5 * distance(&s.start, &s.end),
        }
    }

    /// An axis-aligned bounding box `(lower, upper)` of the region.
    pub fn bounding_box(&self) -> (Point, Point) {
        match self {
            Region::Segment(s) => {
                let mut lo = s.start;
                let mut hi = s.start;
                for k in 0..3 {
                    lo[k] = lo[k].min(s.end[k]);
                    hi[k] = hi[k].max(s.end[k]);
                }
                (lo, hi)
            }
        }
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
