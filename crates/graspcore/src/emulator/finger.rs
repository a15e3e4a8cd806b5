//! A planar finger with two revolute joints: kinematics, inverse kinematics and the rigid-body
//! dynamics of its links (uniform rods), plus the base placement for a grasp.
//!
//! Joint 1 sits at the finger's base and is measured from the world `x` axis; joint 2 is the
//! relative angle of link 2. The fingertip is a disc of radius `tip_radius` centred at the end
//! of link 2; links other than the tip disc do not collide with anything (not modelled).

use super::sim_err;
use crate::error::Result;
use nalgebra::{Matrix2, Vector2};

/// Most fingers the emulated hand has (and the fewest is 2): [`super::HandBuilder::build`]
/// refuses more.
pub const MAX_EMULATED_FINGERS: usize = 5;

/// Geometry and mass of one finger (every finger of the default hand is alike). [`Default`]:
/// links of 0.07 m and 20 g each, a 4 mm fingertip.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FingerParams {
    /// Length of link 1 (base to middle joint), m (0.07).
    pub link1: f64,
    /// Length of link 2 (middle joint to fingertip centre), m (0.07).
    pub link2: f64,
    /// Mass of link 1, kg (0.02).
    pub mass1: f64,
    /// Mass of link 2 with its fingertip, kg (0.02).
    pub mass2: f64,
    /// Radius of the fingertip disc, m (0.004).
    pub tip_radius: f64,
}

impl Default for FingerParams {
    fn default() -> Self {
        FingerParams {
            link1: 0.07,
            link2: 0.07,
            mass1: 0.02,
            mass2: 0.02,
            tip_radius: 0.004,
        }
    }
}

impl FingerParams {
    pub(crate) fn validate(&self) -> Result<()> {
        for (name, v, strict) in [
            ("link1", self.link1, true),
            ("link2", self.link2, true),
            ("mass1", self.mass1, false),
            ("mass2", self.mass2, false),
            ("tip_radius", self.tip_radius, false),
        ] {
            if !v.is_finite() || v < 0.0 || (strict && v == 0.0) {
                return Err(sim_err!("finger {name} must be finite and > 0, got {v}"));
            }
        }
        Ok(())
    }

    /// Reachable distances from the base, `[|l1 - l2|, l1 + l2]` shrunk by `margin` of the
    /// full reach at both ends.
    pub fn workspace(&self, margin: f64) -> (f64, f64) {
        let reach = self.link1 + self.link2;
        (
            (self.link1 - self.link2).abs() + margin * reach,
            reach * (1.0 - margin),
        )
    }

    /// Fingertip centre and Jacobian (`d tip / d q`) for joint angles `q`, relative to the
    /// base.
    #[inline]
    pub fn forward(&self, q: [f64; 2]) -> (Vector2<f64>, Matrix2<f64>) {
        let (s1, c1) = q[0].sin_cos();
        let (s12, c12) = (q[0] + q[1]).sin_cos();
        let (l1, l2) = (self.link1, self.link2);
        let tip = Vector2::new(l1 * c1 + l2 * c12, l1 * s1 + l2 * s12);
        let j = Matrix2::new(-l1 * s1 - l2 * s12, -l2 * s12, l1 * c1 + l2 * c12, l2 * c12);
        (tip, j)
    }

    /// Joint angles that put the fingertip centre at `target` (relative to the base), with
    /// the elbow on the side `elbow` (`+1`: `q2 > 0`, `-1`: `q2 < 0`); `None` out of reach.
    pub fn inverse(&self, target: Vector2<f64>, elbow: f64) -> Option<[f64; 2]> {
        let (l1, l2) = (self.link1, self.link2);
        let d2 = target.norm_squared();
        let c2 = (d2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
        if !(-1.0..=1.0).contains(&c2) {
            return None;
        }
        let q2 = elbow.signum() * c2.acos();
        let q1 = target[1].atan2(target[0]) - (l2 * q2.sin()).atan2(l1 + l2 * q2.cos());
        Some([q1, q2])
    }

    /// Link mass matrix (without rotor inertia) and the Coriolis/centrifugal torques at
    /// `(q, qd)`.
    #[inline]
    pub fn dynamics(&self, q2: f64, qd: [f64; 2]) -> (Matrix2<f64>, Vector2<f64>) {
        let (l1, lc1, lc2) = (self.link1, 0.5 * self.link1, 0.5 * self.link2);
        let (m1, m2) = (self.mass1, self.mass2);
        let i1 = m1 * self.link1 * self.link1 / 12.0;
        let i2 = m2 * self.link2 * self.link2 / 12.0;
        let (s2, c2) = q2.sin_cos();
        let m22 = i2 + m2 * lc2 * lc2;
        let m12 = m22 + m2 * l1 * lc2 * c2;
        let m11 = i1 + m1 * lc1 * lc1 + i2 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2);
        let h = m2 * l1 * lc2 * s2;
        let c = Vector2::new(
            -h * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]),
            h * qd[0] * qd[0],
        );
        (Matrix2::new(m11, m12, m12, m22), c)
    }
}
