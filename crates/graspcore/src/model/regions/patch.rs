//! The flat patch of a face (spatial only): a rectangle on an `n x n` grid or a disc on
//! `n - 1` rings around its centre.

use super::{Form, Kind, KindInfo, Param, Params, Region, Shape};
use crate::error::{problem_err, Result};
use crate::model::space::{
    add_scaled, bounding_box, check_coordinates, check_normal, cross, dot, farthest, norm,
    towards_origin, unit, Point,
};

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

const SHAPES: &[&str] = &["rectangle", "disc"];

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

/// The flat patch's registry entry.
pub static KIND: KindInfo = KindInfo {
    name: "patch",
    doc: "A flat patch of a face: the rectangle centre + a u + b v (a, b in [-1, 1]) on an \
          n x n grid, or the disc of radius |u| in the plane of u and v at its centre and on \
          n - 1 rings of 6 k points.",
    spatial_only: true,
    form: Form::Surface,
    params: &[
        Param {
            name: "shape",
            shape: Shape::Choice(SHAPES),
            required: false,
            with: None,
            doc: "\"rectangle\" (default) or \"disc\"",
        },
        Param {
            name: "centre",
            shape: Shape::Point,
            required: true,
            with: None,
            doc: "the patch centre, m",
        },
        Param {
            name: "u",
            shape: Shape::Point,
            required: true,
            with: None,
            doc: "the first half-axis (rectangle) or radius vector (disc), m",
        },
        Param {
            name: "v",
            shape: Shape::Point,
            required: true,
            with: None,
            doc: "the second half-axis, perpendicular to u (a disc: spans its plane), m",
        },
        Param {
            name: "normal",
            shape: Shape::Point,
            required: false,
            with: None,
            doc: "the inward unit normal, perpendicular to the patch; default: the plane \
                  normal on the side of the origin",
        },
    ],
    build,
};

fn build(p: &Params) -> Result<Region> {
    let shape = match p.choice("shape", SHAPES, "rectangle")? {
        "disc" => PatchShape::Disc,
        _ => PatchShape::Rectangle,
    };
    Ok(Region::from(Patch {
        centre: p.point("centre")?,
        u: p.point("u")?,
        v: p.point("v")?,
        shape,
        normal: p.opt_point("normal")?,
    }))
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

    /// The disc's second in-plane unit vector, perpendicular to `u`.
    fn disc_e2(&self) -> Point {
        unit(&cross(&cross(&self.u, &self.v), &self.u))
    }
}

impl Kind for Patch {
    fn info(&self) -> &'static KindInfo {
        &KIND
    }

    fn check(&self, _n: usize) -> Result<()> {
        check_coordinates(&self.centre, "patch centre")?;
        check_coordinates(&self.u, "patch axis u")?;
        check_coordinates(&self.v, "patch axis v")?;
        let (lu, lv) = (norm(&self.u), norm(&self.v));
        if lu == 0.0 || (self.shape == PatchShape::Rectangle && lv == 0.0) {
            return Err(problem_err!(
                "a patch needs non-zero axes (size), got |u| = {lu}, |v| = {lv}"
            ));
        }
        if lv == 0.0 {
            return Err(problem_err!(
                "a disc patch needs a non-zero v to span its plane"
            ));
        }
        if dot(&self.u, &self.v).abs() > 1e-9 * lu * lv {
            return Err(problem_err!("patch axes u and v must be perpendicular"));
        }
        if let Some(nrm) = &self.normal {
            check_normal(nrm, "patch normal")?;
            let plane = unit(&cross(&self.u, &self.v));
            if (dot(nrm, &plane).abs() - 1.0).abs() > 1e-9 {
                return Err(problem_err!(
                    "the patch normal must be perpendicular to the patch"
                ));
            }
        }
        Ok(())
    }

    fn sample_count(&self, n: usize) -> usize {
        Patch::sample_count(self, n)
    }

    fn sample(&self, n: usize) -> Vec<Point> {
        match self.shape {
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
                        out.push(add_scaled(
                            &add_scaled(&self.centre, &self.u, t(a)),
                            &self.v,
                            t(b),
                        ));
                    }
                }
                out
            }
            PatchShape::Disc => {
                let radius = norm(&self.u);
                let e1 = unit(&self.u);
                let e2 = self.disc_e2();
                let mut out = vec![self.centre];
                for k in 1..n {
                    let r = radius * k as f64 / (n - 1) as f64;
                    for j in 0..6 * k {
                        let phi = 2.0 * std::f64::consts::PI * j as f64 / (6 * k) as f64;
                        let q = add_scaled(&self.centre, &e1, r * phi.cos());
                        out.push(add_scaled(&q, &e2, r * phi.sin()));
                    }
                }
                out
            }
        }
    }

    fn normals(&self, _n: usize, samples: &[Point], _planar: bool) -> Option<Vec<Point>> {
        let nrm = match self.normal {
            Some(nrm) => Some(nrm),
            None => towards_origin(unit(&cross(&self.u, &self.v)), &self.centre),
        };
        nrm.map(|nrm| vec![nrm; samples.len()])
    }

    fn centre(&self) -> Point {
        self.centre
    }

    fn half_extent(&self) -> f64 {
        match self.shape {
            PatchShape::Rectangle => (dot(&self.u, &self.u) + dot(&self.v, &self.v)).sqrt(),
            PatchShape::Disc => norm(&self.u),
        }
    }

    fn bounding_box(&self) -> (Point, Point) {
        let (u, v) = match self.shape {
            PatchShape::Rectangle => (self.u, self.v),
            PatchShape::Disc => {
                let r = norm(&self.u);
                let e2 = self.disc_e2();
                (self.u, [e2[0] * r, e2[1] * r, e2[2] * r])
            }
        };
        bounding_box(&corners(&self.centre, &u, &v))
    }

    fn farthest(&self) -> f64 {
        match self.shape {
            PatchShape::Rectangle => farthest(&corners(&self.centre, &self.u, &self.v)),
            PatchShape::Disc => {
                // |c|^2 + r^2 + 2 r |c_plane|, c_plane the centre's component in the plane.
                let r = norm(&self.u);
                let w = cross(&self.u, &self.v);
                let wl = norm(&w);
                let c2 = dot(&self.centre, &self.centre);
                let along = if wl > 0.0 {
                    dot(&self.centre, &w) / wl
                } else {
                    0.0
                };
                let in_plane = (c2 - along * along).max(0.0).sqrt();
                (c2 + r * r + 2.0 * r * in_plane).sqrt()
            }
        }
    }
}

/// The four corners `centre +- u +- v`.
fn corners(centre: &Point, u: &Point, v: &Point) -> Vec<Point> {
    let mut c = Vec::with_capacity(4);
    for a in [-1.0, 1.0] {
        for b in [-1.0, 1.0] {
            c.push(add_scaled(&add_scaled(centre, u, a), v, b));
        }
    }
    c
}
