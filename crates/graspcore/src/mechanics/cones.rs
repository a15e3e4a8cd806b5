//! Linearized friction cones: the tangent basis of a contact normal and the limits every
//! user of a cone (the measures, the internal forces) checks against. The cone-edge forces
//! and wrenches built on them are the measures' (`crate::measures::wrench`).
//!
//! A contact with inward unit normal `n` has tangents `t1 = normalize(n x e)`, for `e` the
//! coordinate axis least aligned with `n` (the first such axis on ties), and `t2 = n x t1`.

use crate::model::geometry::{cross, Point};

/// Largest friction coefficient a friction cone takes (the measures' `friction`, the internal
/// forces' `mu`); a larger one is refused (the cone's wrenches would swamp the wrench hull's
/// tolerances).
pub const MAX_FRICTION: f64 = 1e3;

/// Most edges of a linearized friction cone (`cone_edges`); more is refused. The spatial wrench hull's workspace grows with the cube of
/// the number of wrench points (contacts x edges).
pub const MAX_CONE_EDGES: usize = 64;

/// The tangent basis `(t1, t2)` of a unit normal `n` (see the module docs).
pub fn tangents(n: &Point) -> (Point, Point) {
    let mut axis = 0;
    for k in 1..3 {
        if n[k].abs() < n[axis].abs() {
            axis = k;
        }
    }
    let mut e = [0.0; 3];
    e[axis] = 1.0;
    let c = cross(n, &e);
    let len = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
    let t1 = [c[0] / len, c[1] / len, c[2] / len];
    let t2 = cross(n, &t1);
    (t1, t2)
}
