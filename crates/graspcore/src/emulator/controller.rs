//! The compliance controller, run every control period with zero-order hold of its current
//! commands.
//!
//! Per finger `i`, from the encoder counts alone:
//! `q^` = joint angles read from the counts, `qd^` = their filtered differences,
//! `p^` the finger's material contact point (the point of the fingertip disc, rigid with
//! link 2, that touched the object at `t = 0`: fingertip centre `FK(q^)` plus its offset
//! `-r n_i` turned with link 2), `J_c` its Jacobian (`J(q^)` plus the disc's rotation);
//! the virtual contact point `p_d = X_v(t) + R_v c_i` (contact point `c_i`, outward normal
//! `n_i` in the operational frame, fingertip radius `r`) moves with the virtual object;
//! `f_i = K_i (p_d - p^) + D_i (v_d - J_c qd^) + f_int,i` with the RIFDS fingertip stiffness
//! `K_i` and the internal force `f_int,i` (seed eqs. 22-25, written there as `K_i d_i` with
//! the displacement `d_i = K_i^-1 f_int,i` added to `p_d`);
//! joint torques `tau_i = J_c^T f_i`, whose joint stiffness is the RIJDS `J_c^T K_i J_c` to
//! first order; plus, optionally, the motors' friction at the desired joint rates `J_c^-1 v_d`.
//! Currents `tau / (eta N k_t)`, limited to the amplifier's current limit.

use super::encoder::{EncoderParams, VelocityFilter};
use super::finger::FingerParams;
use super::motor::MotorParams;
use nalgebra::{Matrix2, Vector2};

/// Everything the controller needs, fixed over a run.
#[derive(Debug, Clone)]
pub(crate) struct ControllerParams {
    pub period: f64,
    pub encoder: EncoderParams,
    pub ratio: f64,
    pub efficiency: f64,
    pub motor: MotorParams,
    /// Per finger, as every `Vec` below.
    pub fingers: Vec<FingerParams>,
    pub bases: Vec<Vector2<f64>>,
    /// Fingertip stiffness, world axes.
    pub stiffness: Vec<Matrix2<f64>>,
    /// Fingertip damping, world axes.
    pub damping: Vec<Matrix2<f64>>,
    /// Internal forces, world axes.
    pub internal: Vec<Vector2<f64>>,
    /// Contact points relative to the operational origin, world axes (at the virtual angle).
    pub contact_local: Vec<Vector2<f64>>,
    /// Contact point relative to the fingertip centre at `t = 0`, `-r n_i`, world axes.
    pub contact_offset: Vec<Vector2<f64>>,
    pub start: Vector2<f64>,
    pub speed: f64,
    pub current_limit: f64,
    pub friction_feedforward: bool,
}

/// The controller and its memory (velocity filters).
#[derive(Debug, Clone)]
pub(crate) struct Controller {
    pub c: ControllerParams,
    /// One per joint, finger-major.
    filters: Vec<VelocityFilter>,
    /// Absolute angle of link 2 read at `t = 0`, per finger.
    link2_start: Vec<f64>,
}

impl Controller {
    /// A controller whose filters start at rest at the angles of `counts`.
    pub fn new(c: ControllerParams, counts: &[i64]) -> Controller {
        let filters = counts
            .iter()
            .map(|&n| {
                VelocityFilter::new(
                    c.encoder.velocity_cutoff,
                    c.period,
                    c.encoder.angle(n) / c.ratio,
                )
            })
            .collect();
        let link2_start = counts
            .chunks_exact(2)
            .map(|q| (c.encoder.angle(q[0]) + c.encoder.angle(q[1])) / c.ratio)
            .collect();
        Controller {
            c,
            filters,
            link2_start,
        }
    }

    /// The virtual operational origin at time `t`.
    pub fn virtual_origin(&self, t: f64) -> Vector2<f64> {
        self.c.start + Vector2::new(self.c.speed * t, 0.0)
    }

    /// Current commands for the counts read at time `t` (two per finger, finger-major), into
    /// `out` (as long as `counts`).
    pub fn command(&mut self, t: f64, counts: &[i64], out: &mut [f64]) {
        let c = &self.c;
        let origin = self.virtual_origin(t);
        let v_d = Vector2::new(c.speed, 0.0);
        let per_amp = 1.0 / (c.efficiency * c.ratio * c.motor.torque_constant);
        for j in 0..c.fingers.len() {
            let (a, b) = (2 * j, 2 * j + 1);
            let q = [
                c.encoder.angle(counts[a]) / c.ratio,
                c.encoder.angle(counts[b]) / c.ratio,
            ];
            let qd = Vector2::new(self.filters[a].update(q[0]), self.filters[b].update(q[1]));
            let (tip, jac) = c.fingers[j].forward(q);
            // The controlled point is the finger's material point at the contact: the point
            // of the fingertip disc (rigid with link 2) that touched the object at t = 0.
            let (sn, cs) = (q[0] + q[1] - self.link2_start[j]).sin_cos();
            let r0 = c.contact_offset[j];
            let rho = Vector2::new(cs * r0[0] - sn * r0[1], sn * r0[0] + cs * r0[1]);
            let jcp = Matrix2::new(
                jac[(0, 0)] - rho[1],
                jac[(0, 1)] - rho[1],
                jac[(1, 0)] + rho[0],
                jac[(1, 1)] + rho[0],
            );
            let p = c.bases[j] + tip + rho;
            let p_d = origin + c.contact_local[j];
            let f = c.stiffness[j] * (p_d - p) + c.damping[j] * (v_d - jcp * qd) + c.internal[j];
            let tau = jcp.transpose() * f;
            let mut i = [tau[0] * per_amp, tau[1] * per_amp];
            if c.friction_feedforward {
                if let Some(inv) = jcp.try_inverse() {
                    let qd_d = inv * v_d;
                    for k in 0..2 {
                        i[k] += c.motor.friction(c.ratio * qd_d[k]) / c.motor.torque_constant;
                    }
                }
            }
            out[a] = i[0].clamp(-c.current_limit, c.current_limit);
            out[b] = i[1].clamp(-c.current_limit, c.current_limit);
        }
    }
}
