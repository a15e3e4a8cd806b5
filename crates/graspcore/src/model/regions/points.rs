//! The explicit point set (e.g. sampled from a mesh): every point a sample, whatever the
//! sampling parameter.

use super::{Form, Kind, KindInfo, Param, Params, Region, Shape};
use crate::error::{problem_err, Result};
use crate::model::space::{
    bounding_box, check_coordinates, check_normal, distance, farthest, Point,
};

/// A point set's own centre `c_i` and half-extent `h_i` for the uncertainty index.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference {
    /// The centre `c_i`.
    pub centre: Point,
    /// The half-extent `h_i` (positive).
    pub half_extent: f64,
}

/// The fields of [`Region::Points`]: the kind's view of them.
#[derive(Debug, Clone, Copy)]
pub struct PointSet<'a> {
    /// The points.
    pub points: &'a [Point],
    /// One unit normal per point, if given.
    pub normals: Option<&'a [Point]>,
    /// The uncertainty index's centre and half-extent, if given.
    pub reference: Option<&'a Reference>,
}

/// The point set's registry entry.
pub static KIND: KindInfo = KindInfo {
    name: "points",
    doc: "An explicit set of candidate contact points (e.g. sampled from a mesh), with \
          optional inward normals; every point is a sample, whatever the sampling parameter.",
    spatial_only: false,
    form: Form::Set,
    params: &[
        Param {
            name: "points",
            shape: Shape::Points,
            required: true,
            with: None,
            doc: "the points, m",
        },
        Param {
            name: "normals",
            shape: Shape::Points,
            required: false,
            with: None,
            doc: "one inward unit normal per point; default: none",
        },
        Param {
            name: "centre",
            shape: Shape::Point,
            required: false,
            with: Some("half_extent"),
            doc: "the uncertainty index's centre c_i, with half_extent; default: the centroid",
        },
        Param {
            name: "half_extent",
            shape: Shape::Positive,
            required: false,
            with: Some("centre"),
            doc: "the uncertainty index's half-extent h_i > 0, m, with centre; default: the \
                  largest distance from the centroid",
        },
    ],
    build,
};

fn build(p: &Params) -> Result<Region> {
    let reference = match (p.opt_point("centre")?, p.opt_number("half_extent")?) {
        (None, None) => None,
        (Some(centre), Some(half_extent)) => Some(Reference {
            centre,
            half_extent,
        }),
        _ => {
            return Err(problem_err!(
                "a point set takes centre and half_extent together (or neither)"
            ))
        }
    };
    Ok(Region::Points {
        points: p.points("points")?,
        normals: p.opt_points("normals")?,
        reference,
    })
}

impl PointSet<'_> {
    fn centroid(&self) -> Point {
        let mut c = [0.0; 3];
        for p in self.points {
            for k in 0..3 {
                c[k] += p[k];
            }
        }
        let n = self.points.len().max(1) as f64;
        [c[0] / n, c[1] / n, c[2] / n]
    }
}

impl Kind for PointSet<'_> {
    fn info(&self) -> &'static KindInfo {
        &KIND
    }

    fn check(&self, _n: usize) -> Result<()> {
        if self.points.is_empty() {
            return Err(problem_err!("a point set needs at least one point"));
        }
        if let Some(r) = self.reference {
            check_coordinates(&r.centre, "point set centre")?;
            if !(r.half_extent.is_finite() && r.half_extent > 0.0) {
                return Err(problem_err!(
                    "a point set's half-extent must be finite and positive, got {}",
                    r.half_extent
                ));
            }
        }
        for (i, p) in self.points.iter().enumerate() {
            check_coordinates(p, &format!("point {i}"))?;
        }
        if let Some(ns) = self.normals {
            if ns.len() != self.points.len() {
                return Err(problem_err!(
                    "a point set has {} points but {} normals",
                    self.points.len(),
                    ns.len()
                ));
            }
            for (i, nrm) in ns.iter().enumerate() {
                check_normal(nrm, &format!("normal {i}"))?;
            }
        }
        Ok(())
    }

    fn sample_count(&self, _n: usize) -> usize {
        self.points.len()
    }

    fn sample(&self, _n: usize) -> Vec<Point> {
        self.points.to_vec()
    }

    fn normals(&self, _n: usize, _samples: &[Point], _planar: bool) -> Option<Vec<Point>> {
        self.normals.map(<[Point]>::to_vec)
    }

    fn centre(&self) -> Point {
        match self.reference {
            Some(r) => r.centre,
            None => self.centroid(),
        }
    }

    fn half_extent(&self) -> f64 {
        match self.reference {
            Some(r) => r.half_extent,
            None => {
                let c = self.centroid();
                self.points
                    .iter()
                    .map(|p| distance(p, &c))
                    .fold(0.0, f64::max)
            }
        }
    }

    fn bounding_box(&self) -> (Point, Point) {
        bounding_box(self.points)
    }

    fn farthest(&self) -> f64 {
        farthest(self.points)
    }
}
