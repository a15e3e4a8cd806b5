//! The plant: the block, the hand's two-joint fingers driven through gearheads by DC motors and
//! current amplifiers, the wall, and their contacts, advanced by one fixed physics step.
//!
//! Integration: semi-implicit (symplectic) Euler for the mechanics — all forces from the state
//! at the start of the step, then velocities, then positions with the new velocities — and the
//! exact solution of each winding's RL circuit over the step ([`super::motor::RlStep`]), its
//! step-average current producing the rotor torque. The amplifiers' current loops are sampled
//! at the physics step.

use super::contact::{bristle, closest_on_rect, ContactParams};
use super::finger::FingerParams;
use super::motor::{AmplifierParams, MotorParams, RlStep};
use nalgebra::{Matrix2, Vector2};

/// Rotation of the operational axes for object angle `phi` (axes = world at 90 degrees).
#[inline]
pub(crate) fn axes(phi: f64) -> Matrix2<f64> {
    let (s, c) = (phi - std::f64::consts::FRAC_PI_2).sin_cos();
    Matrix2::new(c, -s, s, c)
}

#[inline]
fn cross(a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

/// Constants of the plant.
#[derive(Debug, Clone)]
pub(crate) struct PlantParams {
    pub dt: f64,
    pub half_width: f64,
    pub height: f64,
    pub mass: f64,
    pub inertia: f64,
    /// Per finger, as `bases`.
    pub fingers: Vec<FingerParams>,
    pub bases: Vec<Vector2<f64>>,
    pub motor: MotorParams,
    pub ratio: f64,
    pub efficiency: f64,
    pub amplifier: AmplifierParams,
    pub contact: ContactParams,
    pub finger_friction: f64,
    pub wall_friction: f64,
    pub wall_y: f64,
}

/// What one step measured (forces from the state at the start of the step); made once for
/// a hand ([`StepOutput::new`]) and written by every [`Plant::step`].
#[derive(Debug, Clone, Default)]
pub(crate) struct StepOutput {
    /// Per finger: normal force (>= 0) and tangential force on the object along the face
    /// tangent `t = (-n_y, n_x)` of the outward normal `n`, N.
    pub contact: Vec<[f64; 2]>,
    /// Force of the object on the wall: normal (+y) and tangential (+x), N.
    pub wall: [f64; 2],
    /// Amplifier output voltages, V, per joint.
    pub voltage: Vec<f64>,
    /// Largest fingertip friction-cone use (infinite if a contact is open).
    pub max_cone_use: f64,
    /// Deepest corner penetration into the wall, m (0 if none).
    pub penetration: f64,
}

impl StepOutput {
    /// The output of a step of a hand of `fingers` fingers.
    pub fn new(fingers: usize) -> StepOutput {
        StepOutput {
            contact: vec![[0.0; 2]; fingers],
            voltage: vec![0.0; 2 * fingers],
            ..StepOutput::default()
        }
    }
}

/// The state of the plant.
#[derive(Debug, Clone)]
pub(crate) struct Plant {
    pub p: PlantParams,
    rl: RlStep,
    amp_kp: f64,
    amp_gain_i: f64,
    reflected: f64,
    /// Centre of mass (world), m.
    pub com: Vector2<f64>,
    /// Angle, rad.
    pub phi: f64,
    /// COM velocity, m/s.
    pub vel: Vector2<f64>,
    /// Angular velocity, rad/s.
    pub omega: f64,
    /// Joint angles, rad, finger-major.
    pub q: Vec<f64>,
    /// Joint rates, rad/s.
    pub qd: Vec<f64>,
    /// Winding currents, A.
    pub current: Vec<f64>,
    integ: Vec<f64>,
    /// Fingertip bristles, m.
    pub tip_slip: Vec<f64>,
    wall_slip: [f64; 4],
}

impl Plant {
    pub fn new(p: PlantParams) -> Plant {
        let rl = RlStep::new(&p.motor, p.dt);
        let r = p.motor.resistance;
        // Deadbeat proportional gain for the exact discrete RL plant, integral for back-EMF.
        let amp_kp = r * rl.decay / (1.0 - rl.decay);
        let amp_gain_i = r * p.dt / p.amplifier.integral_time.max(p.dt);
        let reflected = p.ratio * p.ratio * p.motor.rotor_inertia;
        let nf = p.fingers.len();
        Plant {
            p,
            rl,
            amp_kp,
            amp_gain_i,
            reflected,
            com: Vector2::zeros(),
            phi: std::f64::consts::FRAC_PI_2,
            vel: Vector2::zeros(),
            omega: 0.0,
            q: vec![0.0; 2 * nf],
            qd: vec![0.0; 2 * nf],
            current: vec![0.0; 2 * nf],
            integ: vec![0.0; 2 * nf],
            tip_slip: vec![0.0; nf],
            wall_slip: [0.0; 4],
        }
    }

    /// The centre of mass in the operational frame.
    fn com_body(&self) -> Vector2<f64> {
        Vector2::new(0.0, -0.5 * self.p.height)
    }

    /// Pose of the operational frame: origin (world) and angle.
    pub fn pose(&self) -> (Vector2<f64>, f64) {
        (self.com - axes(self.phi) * self.com_body(), self.phi)
    }

    /// Places the block with its operational frame at `origin` and angle `phi`, at rest.
    pub fn set_pose(&mut self, origin: Vector2<f64>, phi: f64) {
        self.phi = phi;
        self.com = origin + axes(phi) * self.com_body();
        self.vel = Vector2::zeros();
        self.omega = 0.0;
    }

    /// One physics step with the amplifiers commanded to currents `i_cmd` (one per joint),
    /// what it measured written into `out` (made by [`StepOutput::new`] for this hand).
    pub fn step(&mut self, i_cmd: &[f64], out: &mut StepOutput) {
        let p = &self.p;
        let dt = p.dt;
        out.wall = [0.0; 2];
        out.max_cone_use = 0.0;
        out.penetration = 0.0;
        let rot = axes(self.phi);
        let origin = self.com - rot * self.com_body();
        let (hw, h) = (p.half_width, p.height);
        let cp = &p.contact;
        let mut force = Vector2::zeros();
        let mut moment = 0.0;
        let (kt, ke) = (p.motor.torque_constant, p.motor.back_emf_constant);
        let vmax = p.amplifier.supply_voltage;
        let gear = p.efficiency * p.ratio;
        for (j, finger) in p.fingers.iter().enumerate() {
            let (a, b) = (2 * j, 2 * j + 1);
            let (tip_rel, jac) = finger.forward([self.q[a], self.q[b]]);
            let qd = Vector2::new(self.qd[a], self.qd[b]);
            let tip = p.bases[j] + tip_rel;
            let tip_vel = jac * qd;
            let pb = rot.transpose() * (tip - origin);
            let (cb, nb, dist) = closest_on_rect(hw, h, pb);
            let depth = finger.tip_radius - dist;
            let mut f_tip = Vector2::zeros();
            let mut rho = Vector2::zeros();
            if depth > 0.0 {
                let cpw = origin + rot * cb;
                let n = rot * nb;
                let t = Vector2::new(-n[1], n[0]);
                rho = cpw - tip;
                let w2 = qd[0] + qd[1];
                let vf = tip_vel + Vector2::new(-w2 * rho[1], w2 * rho[0]);
                let r_obj = cpw - self.com;
                let vo = self.vel + Vector2::new(-self.omega * r_obj[1], self.omega * r_obj[0]);
                let vrel = vf - vo;
                let fnorm =
                    (cp.finger_stiffness * depth - cp.finger_damping * n.dot(&vrel)).max(0.0);
                let (ft, used) = bristle(
                    &mut self.tip_slip[j],
                    cp.finger_stiffness,
                    cp.finger_damping,
                    p.finger_friction,
                    fnorm,
                    t.dot(&vrel),
                    dt,
                );
                f_tip = n * fnorm + t * ft;
                force -= f_tip;
                moment -= cross(r_obj, f_tip);
                out.contact[j] = [fnorm, -ft];
                out.max_cone_use = out.max_cone_use.max(used);
            } else {
                self.tip_slip[j] = 0.0;
                out.contact[j] = [0.0; 2];
                out.max_cone_use = f64::INFINITY;
            }
            // Torque of the fingertip force at the contact point (on the disc of link 2).
            let jcp = Matrix2::new(
                jac[(0, 0)] - rho[1],
                jac[(0, 1)] - rho[1],
                jac[(1, 0)] + rho[0],
                jac[(1, 1)] + rho[0],
            );
            let tau_ext = jcp.transpose() * f_tip;
            let mut tau = Vector2::zeros();
            for (k, idx) in [a, b].into_iter().enumerate() {
                let wm = p.ratio * self.qd[idx];
                let err = i_cmd[idx] - self.current[idx];
                let v_un = p.motor.resistance * i_cmd[idx] + self.amp_kp * err + self.integ[idx];
                let v = v_un.clamp(-vmax, vmax);
                if v_un.abs() <= vmax {
                    self.integ[idx] += self.amp_gain_i * err;
                }
                out.voltage[idx] = v;
                let (i_next, i_mean) = self.rl.advance(self.current[idx], v, ke * wm);
                self.current[idx] = i_next;
                tau[k] = gear * (kt * i_mean - p.motor.friction(wm));
            }
            let (ml, corio) = finger.dynamics(self.q[b], [qd[0], qd[1]]);
            let m = ml + Matrix2::identity() * self.reflected;
            let rhs = tau + tau_ext - corio;
            let det = m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)];
            let qdd0 = (m[(1, 1)] * rhs[0] - m[(0, 1)] * rhs[1]) / det;
            let qdd1 = (m[(0, 0)] * rhs[1] - m[(1, 0)] * rhs[0]) / det;
            self.qd[a] += dt * qdd0;
            self.qd[b] += dt * qdd1;
            self.q[a] += dt * self.qd[a];
            self.q[b] += dt * self.qd[b];
        }
        let corners = [[-hw, 0.0], [hw, 0.0], [hw, -h], [-hw, -h]];
        for (k, c) in corners.iter().enumerate() {
            let pw = origin + rot * Vector2::new(c[0], c[1]);
            let pen = pw[1] - p.wall_y;
            if pen > 0.0 {
                let r_obj = pw - self.com;
                let v = self.vel + Vector2::new(-self.omega * r_obj[1], self.omega * r_obj[0]);
                let fnorm = (cp.wall_stiffness * pen + cp.wall_damping * v[1]).max(0.0);
                let (ft, _) = bristle(
                    &mut self.wall_slip[k],
                    cp.wall_stiffness,
                    cp.wall_damping,
                    p.wall_friction,
                    fnorm,
                    v[0],
                    dt,
                );
                let f = Vector2::new(ft, -fnorm);
                force += f;
                moment += cross(r_obj, f);
                out.wall[0] += fnorm;
                out.wall[1] -= ft;
                out.penetration = out.penetration.max(pen);
            } else {
                self.wall_slip[k] = 0.0;
            }
        }
        self.vel += force * (dt / p.mass);
        self.omega += moment * (dt / p.inertia);
        self.com += self.vel * dt;
        self.phi += self.omega * dt;
    }

    /// Whether the state is finite and within sane bounds; otherwise what went wrong.
    pub fn check(&self) -> Option<String> {
        let finite = self
            .com
            .iter()
            .chain(self.vel.iter())
            .all(|v| v.is_finite())
            && self.phi.is_finite()
            && self.omega.is_finite()
            && self
                .q
                .iter()
                .chain(&self.qd)
                .chain(&self.current)
                .all(|v| v.is_finite());
        if !finite {
            return Some("the state is no longer finite".into());
        }
        let speed = self.vel.norm();
        if speed > 10.0 {
            return Some(format!("the object moves at {speed:.3e} m/s"));
        }
        if self.omega.abs() > 1e3 {
            return Some(format!("the object spins at {:.3e} rad/s", self.omega));
        }
        if let Some(w) = self.qd.iter().find(|w| w.abs() > 1e3) {
            return Some(format!("a joint turns at {w:.3e} rad/s"));
        }
        let (o, _) = self.pose();
        if o[1] - self.p.wall_y > 0.02 {
            return Some(format!(
                "the object is {:.3e} m inside the wall",
                o[1] - self.p.wall_y
            ));
        }
        None
    }
}
