//! Compliant contacts with Coulomb friction: fingertip disc against the block, block corners
//! against the wall, and the placement of grasp positions on the block's faces.
//!
//! Normal force: a spring-damper on the penetration, `f_n = max(0, k d + c d')`. Tangential
//! force: an elastic "bristle" (a tangential spring-damper on the relative displacement since
//! the contact stuck) limited by the Coulomb cone `|f_t| <= mu f_n`; when the limit is hit the
//! bristle slides, so `|f_t| / (mu f_n) = 1` exactly means slipping. Static and kinetic
//! friction are equal.

use super::sim_err;
use super::task::Block;
use crate::error::Result;
use nalgebra::Vector2;

/// Contact stiffness and damping. [`Default`]: fingertip 5e4 N/m and 40 N s/m (a firm rubber
/// tip), wall 1e5 N/m and 60 N s/m per block corner (wood on a rigid wall); the tangential
/// bristles use the same values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactParams {
    /// Fingertip-object stiffness, N/m.
    pub finger_stiffness: f64,
    /// Fingertip-object damping, N s/m.
    pub finger_damping: f64,
    /// Wall stiffness per corner, N/m.
    pub wall_stiffness: f64,
    /// Wall damping per corner, N s/m.
    pub wall_damping: f64,
}

impl Default for ContactParams {
    fn default() -> Self {
        ContactParams {
            finger_stiffness: 5e4,
            finger_damping: 40.0,
            wall_stiffness: 1e5,
            wall_damping: 60.0,
        }
    }
}

impl ContactParams {
    pub(crate) fn validate(&self) -> Result<()> {
        for (name, v, strict) in [
            ("finger_stiffness", self.finger_stiffness, true),
            ("wall_stiffness", self.wall_stiffness, true),
            ("finger_damping", self.finger_damping, false),
            ("wall_damping", self.wall_damping, false),
        ] {
            if !v.is_finite() || v < 0.0 || (strict && v == 0.0) {
                return Err(sim_err!("contact {name} must be finite and > 0, got {v}"));
            }
        }
        Ok(())
    }
}

/// A grasp position placed on a face of the block.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FacePoint {
    /// The contact point on the face (operational frame), m.
    pub point: [f64; 2],
    /// Outward unit normal of the face (operational axes).
    pub normal: [f64; 2],
}

/// Places a grasp position on the block: it must lie on the left, right or far face (within
/// 0.1 mm), not on the wall-side face and not on a corner.
///
/// # Errors
/// [`crate::GraspError::Simulation`] naming the finger and the problem.
pub fn place_on_block(block: &Block, finger: usize, p: [f64; 2]) -> Result<FacePoint> {
    let tol = 1e-4;
    let hw = 0.5 * block.width;
    let h = block.height;
    let in_x = p[0] >= -hw - tol && p[0] <= hw + tol;
    let in_y = p[1] >= -h - tol && p[1] <= tol;
    let faces = [
        ((p[0] + hw).abs() < tol && in_y, [-hw, p[1]], [-1.0, 0.0]),
        ((p[0] - hw).abs() < tol && in_y, [hw, p[1]], [1.0, 0.0]),
        ((p[1] + h).abs() < tol && in_x, [p[0], -h], [0.0, -1.0]),
        (p[1].abs() < tol && in_x, [p[0], 0.0], [0.0, 1.0]),
    ];
    let hits: Vec<usize> = (0..4).filter(|&k| faces[k].0).collect();
    match hits.as_slice() {
        [3] => Err(sim_err!(
            "finger {} contact ({:.4}, {:.4}) is on the wall-side face of the block (y = 0)",
            finger + 1,
            p[0],
            p[1]
        )),
        [k] => {
            let (_, mut point, normal) = faces[*k];
            point[0] = point[0].clamp(-hw, hw);
            point[1] = point[1].clamp(-h, 0.0);
            Ok(FacePoint { point, normal })
        }
        [] => Err(sim_err!(
            "finger {} contact ({:.4}, {:.4}) is not on the surface of the {} x {} m block \
             (x in [{:.4}, {:.4}], y in [{:.4}, 0])",
            finger + 1,
            p[0],
            p[1],
            block.width,
            block.height,
            -hw,
            hw,
            -h
        )),
        _ => Err(sim_err!(
            "finger {} contact ({:.4}, {:.4}) is on a corner of the block",
            finger + 1,
            p[0],
            p[1]
        )),
    }
}

/// Closest point of the rectangle `[-hw, hw] x [-h, 0]` to `p` (body frame), the outward
/// normal there and the signed distance of `p` (negative inside).
#[inline]
pub(crate) fn closest_on_rect(
    hw: f64,
    h: f64,
    p: Vector2<f64>,
) -> (Vector2<f64>, Vector2<f64>, f64) {
    let c = Vector2::new(p[0].clamp(-hw, hw), p[1].clamp(-h, 0.0));
    let d = p - c;
    let dn = d.norm();
    if dn > 0.0 {
        return (c, d / dn, dn);
    }
    let dists = [p[0] + hw, hw - p[0], p[1] + h, -p[1]];
    let mut k = 0;
    for j in 1..4 {
        if dists[j] < dists[k] {
            k = j;
        }
    }
    match k {
        0 => (Vector2::new(-hw, p[1]), Vector2::new(-1.0, 0.0), -dists[0]),
        1 => (Vector2::new(hw, p[1]), Vector2::new(1.0, 0.0), -dists[1]),
        2 => (Vector2::new(p[0], -h), Vector2::new(0.0, -1.0), -dists[2]),
        _ => (Vector2::new(p[0], 0.0), Vector2::new(0.0, 1.0), -dists[3]),
    }
}

/// The elastic-Coulomb tangential force of one contact: updates the bristle `s` (relative
/// tangential displacement, m) and returns the tangential force on the moving side
/// (opposing `vt`) and the friction-cone use `|f_t| / (mu f_n)`.
#[inline]
pub(crate) fn bristle(
    s: &mut f64,
    k: f64,
    c: f64,
    mu: f64,
    fn_: f64,
    vt: f64,
    dt: f64,
) -> (f64, f64) {
    let lim = mu * fn_;
    let smax = lim / k;
    *s = s.clamp(-smax, smax);
    let f = (-(k * *s + c * vt)).clamp(-lim, lim);
    *s += vt * dt;
    let used = if lim > 0.0 {
        f.abs() / lim
    } else {
        f64::INFINITY
    };
    (f, used)
}
