//! Everything decided before the first step: contacts placed on the block, fingertip
//! stiffnesses (RIFDS), internal forces, finger bases and elbows, the reachability check, the
//! damping, and the initial state in static equilibrium. [`prepare`] returns it as a
//! [`Setup`].

use super::contact::{place_on_block, FacePoint};
use super::controller::ControllerParams;
use super::hand::Hand;
use super::plant::axes;
use super::sim_err;
use super::stiffness::{check_grasp, operational_stiffness, rifds, rijds};
use super::task::HybridTask;
use crate::error::Result;
use crate::mechanics::internal::{internal_forces, ContactFrame, InternalForceSpec};
use crate::model::geometry::Point;
use nalgebra::{Matrix2, Vector2};

/// The resolved grasp: what the controller will use and where the hand is. Every `Vec` has
/// one entry per finger, finger 1 first.
#[derive(Debug, Clone, PartialEq)]
pub struct Setup {
    /// RIFDS fingertip stiffnesses `(kx, ky)` per finger, N/m, operational axes.
    pub fingertip_stiffness: Vec<[f64; 2]>,
    /// The operational stiffness those fingertip stiffnesses achieve, `G^T K_f G` (rows and
    /// columns `x, y, rotation`): the task's `K_o` with three fingers or more, its closest fit
    /// with two.
    pub achieved_stiffness: [[f64; 3]; 3],
    /// Fingertip damping `(dx, dy)` per finger, N s/m, operational axes.
    pub fingertip_damping: Vec<[f64; 2]>,
    /// Internal forces per finger (force on the object), N, operational axes; they sum to
    /// zero in `x`, `y` and moment.
    pub internal_forces: Vec<[f64; 2]>,
    /// Contact points on the block, operational frame, m.
    pub contact_points: Vec<[f64; 2]>,
    /// Outward normals of the touched faces, operational axes.
    pub contact_normals: Vec<[f64; 2]>,
    /// Finger bases, world frame, m.
    pub bases: Vec<[f64; 2]>,
    /// Elbow side per finger (`+1`: `q2 > 0`).
    pub elbows: Vec<f64>,
    /// Joint angles at `t = 0`, rad.
    pub initial_joint_angles: Vec<[f64; 2]>,
    /// RIJDS joint stiffness `J_c^T K_tip J_c` per finger at `t = 0` (`J_c` the Jacobian of
    /// the contact point), N m/rad, row-major 2x2.
    pub joint_stiffness: Vec<[[f64; 2]; 2]>,
}

/// The initial state found by [`prepare`].
#[derive(Debug, Clone)]
pub(crate) struct Initial {
    pub origin: Vector2<f64>,
    /// Joint angles, finger-major.
    pub q: Vec<f64>,
    pub tip_slip: Vec<f64>,
}

pub(crate) struct Prepared {
    pub setup: Setup,
    pub controller: ControllerParams,
    pub initial: Initial,
}

fn v2(a: [f64; 2]) -> Vector2<f64> {
    Vector2::new(a[0], a[1])
}

/// Resolves a grasp for a task and a hand without simulating it.
///
/// # Errors
/// [`crate::GraspError::Simulation`] for a bad task or hand, a grasp that is not one point per
/// finger on the block's left, right or far faces, a `K_o` not achievable at the grasp, internal
/// forces that cannot keep the contacts in their cones, or a contact the fingers cannot reach
/// over the whole trajectory.
pub fn prepare(grasp: &[Point], task: &HybridTask, hand: &Hand) -> Result<Setup> {
    Ok(prepare_full(grasp, task, hand)?.setup)
}

pub(crate) fn prepare_full(grasp: &[Point], task: &HybridTask, hand: &Hand) -> Result<Prepared> {
    task.validate()?;
    hand.validate()?;
    let nf = hand.finger_count();
    check_grasp(grasp, nf)?;
    let block = task.object();
    let faces: Vec<FacePoint> = grasp
        .iter()
        .enumerate()
        .map(|(j, p)| place_on_block(&block, j, [p[0], p[1]]))
        .collect::<Result<_>>()?;
    let positions: Vec<Point> = faces
        .iter()
        .map(|f| [f.point[0], f.point[1], 0.0])
        .collect();
    let k_tip = rifds(&positions, &task.stiffness())?;
    let ko = task.stiffness();
    let phi = task.orientation();
    let rot = axes(phi);
    // World-frame stiffness of the whole grasp, for the virtual depth and the loads.
    let kw = rot * Matrix2::new(ko[0][0], ko[0][1], ko[1][0], ko[1][1]) * rot.transpose();
    let depth = task.force() / kw[(1, 1)];
    let friction_shift = hand.wall_friction * task.force() / kw[(0, 0)];
    let loads: Vec<Vec<[f64; 2]>> = [-1.0, 0.0, 1.0]
        .iter()
        .map(|&s| {
            let d = rot.transpose() * Vector2::new(s * friction_shift, depth);
            // K_i G_i dX with dX = (d, 0): no rotation (the wall holds it).
            k_tip.iter().map(|k| [k[0] * d[0], k[1] * d[1]]).collect()
        })
        .collect();
    let frames: Vec<ContactFrame> = faces
        .iter()
        .map(|f| ContactFrame {
            position: f.point,
            normal: [-f.normal[0], -f.normal[1]],
        })
        .collect();
    let spec = InternalForceSpec {
        mu: hand.finger_friction,
        cone_safety: hand.cone_safety,
        min_normal_force: hand.min_normal_force,
    };
    let f_int = internal_forces(&frames, &loads, &spec)?;

    let fingers = hand.fingers();
    let tip_local: Vec<Vector2<f64>> = faces
        .iter()
        .zip(fingers)
        .map(|(f, fp)| v2(f.point) + v2(f.normal) * fp.tip_radius)
        .collect();
    let normals_w: Vec<Vector2<f64>> = faces.iter().map(|f| rot * v2(f.normal)).collect();
    let start_v = Vector2::new(task.start_x(), task.wall_y() + depth);
    let end_v = start_v + Vector2::new(task.speed() * task.duration(), 0.0);

    // Initial object pose: on the wall, its corners loaded by the fingers' push.
    let hw = 0.5 * block.width;
    let corners = [
        [-hw, 0.0],
        [hw, 0.0],
        [hw, -block.height],
        [-hw, -block.height],
    ];
    let ys: Vec<f64> = corners.iter().map(|c| (rot * v2(*c))[1]).collect();
    let top = ys.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let n_top = ys.iter().filter(|&&y| y > top - 1e-9).count() as f64;
    let pen0 = task.force() / (n_top * hand.contact.wall_stiffness + kw[(1, 1)]);
    let origin0 = Vector2::new(task.start_x(), task.wall_y() - top + pen0);

    // Bases: given, or placed for the middle of the trajectory.
    let mid = Vector2::new(
        task.start_x() + 0.5 * task.speed() * task.duration(),
        origin0[1],
    );
    let bases: Vec<Vector2<f64>> = match hand.bases() {
        Some(b) => b.iter().map(|p| v2(*p)).collect(),
        None => (0..nf)
            .map(|j| {
                let fp = &fingers[j];
                let reach = (fp.link1 * fp.link1 + fp.link2 * fp.link2).sqrt();
                let n = normals_w[j];
                let u = n + Vector2::new(0.0, -1.0);
                let u = if u.norm() > 0.5 { u.normalize() } else { n };
                mid + rot * tip_local[j] + u * reach
            })
            .collect(),
    };
    let com_body = v2(block.center_of_mass());
    let mut elbows = vec![1.0; nf];
    for j in 0..nf {
        let fp = &fingers[j];
        let tip_mid = mid + rot * tip_local[j];
        let centre = mid + rot * com_body;
        let mut best = f64::NEG_INFINITY;
        for e in [1.0, -1.0] {
            if let Some(q) = fp.inverse(tip_mid - bases[j], e) {
                let elbow = bases[j] + Vector2::new(q[0].cos(), q[0].sin()) * fp.link1;
                let d = (elbow - centre).norm();
                if d > best {
                    best = d;
                    elbows[j] = e;
                }
            }
        }
    }
    // Reachability along the virtual trajectory and at the start. A straight path inside
    // the annulus [lo, hi] is at most its longest chord, 2 sqrt(hi^2 - lo^2), long.
    let path = task.speed().abs() * task.duration();
    for j in 0..nf {
        let fp = &fingers[j];
        let (lo, hi) = fp.workspace(0.02);
        let chord = 2.0 * (hi * hi - lo * lo).max(0.0).sqrt();
        if path > chord {
            return Err(sim_err!(
                "the path speed x duration = {} m/s x {} s = {path:.4} m is longer than the \
             {chord:.4} m a fingertip can travel in a straight line inside its reachable \
             workspace ([{lo:.4}, {hi:.4}] m from its base): lower duration or speed",
                task.speed(),
                task.duration()
            ));
        }
        let a = start_v + rot * tip_local[j] - bases[j];
        let b = end_v + rot * tip_local[j] - bases[j];
        let s = origin0 + rot * tip_local[j] - bases[j];
        let ab = b - a;
        let t = if ab.norm_squared() > 0.0 {
            (-a.dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let dmin = (a + ab * t).norm().min(s.norm());
        let dmax = a.norm().max(b.norm()).max(s.norm());
        let start_ok = (lo..=hi).contains(&s.norm()) && (lo..=hi).contains(&a.norm());
        if (dmin < lo || dmax > hi) && start_ok {
            return Err(sim_err!(
                "unreachable grasp: the path speed x duration = {} m/s x {} s = {path:.4} m \
                 takes finger {} \
                 outside its reachable workspace ([{lo:.4}, {hi:.4}] m from its base at \
                 ({:.4}, {:.4})) before the run ends: lower duration or speed, or move the bases",
                task.speed(),
                task.duration(),
                j + 1,
                bases[j][0],
                bases[j][1]
            ));
        }
        if dmin < lo || dmax > hi {
            let bad = if dmax > hi { dmax } else { dmin };
            let pos = bases[j]
                + if dmax > hi {
                    if a.norm() > b.norm() {
                        a
                    } else {
                        b
                    }
                } else {
                    s
                };
            return Err(sim_err!(
                "unreachable grasp: finger {} cannot reach its contact at ({:.4}, {:.4}) \
                 (object frame): the fingertip must reach ({:.4}, {:.4}) m, {:.4} m from its \
                 base at ({:.4}, {:.4}), outside the reachable [{:.4}, {:.4}] m of its {} + {} m \
                 links",
                j + 1,
                faces[j].point[0],
                faces[j].point[1],
                pos[0],
                pos[1],
                bad,
                bases[j][0],
                bases[j][1],
                lo,
                hi,
                fp.link1,
                fp.link2
            ));
        }
    }

    // Controller constants.
    let m_obj = block.mass;
    let zeta = hand.damping_ratio;
    let kc = hand.contact.finger_stiffness;
    let mut stiffness = vec![Matrix2::zeros(); nf];
    let mut damping = vec![Matrix2::zeros(); nf];
    let mut damping_o = vec![[0.0; 2]; nf];
    let mut internal = vec![Vector2::zeros(); nf];
    let mut q0 = vec![0.0; 2 * nf];
    let mut slip = vec![0.0; nf];
    let mut joint_k = vec![[[0.0; 2]; 2]; nf];
    let mut q_init = vec![[0.0; 2]; nf];
    let k_axes = [ko[0][0], ko[1][1]];
    let share = nf as f64;
    let reflected = hand.gear.ratio * hand.gear.ratio * hand.motor.rotor_inertia;
    for j in 0..nf {
        let fp = &fingers[j];
        let r = fp.tip_radius;
        let kd = Matrix2::new(k_tip[j][0], 0.0, 0.0, k_tip[j][1]);
        stiffness[j] = rot * kd * rot.transpose();
        internal[j] = rot * v2(f_int[j]);
        // Static equilibrium of the fingertip on the block at t = 0.
        let n = normals_w[j];
        let t = Vector2::new(-n[1], n[0]);
        let p_d = start_v + rot * tip_local[j];
        let mut pen = 0.0;
        let mut p = origin0 + rot * tip_local[j];
        let mut f = Vector2::zeros();
        for _ in 0..50 {
            p = origin0 + rot * (v2(faces[j].point) + v2(faces[j].normal) * (r - pen));
            f = stiffness[j] * (p_d - p) + internal[j];
            pen = -n.dot(&f) / kc;
        }
        if pen <= 0.0 {
            return Err(sim_err!(
                "finger {} would not press on the object at t = 0 (normal force {:.3} N)",
                j + 1,
                -n.dot(&f)
            ));
        }
        slip[j] = t.dot(&f) / kc;
        let Some(q) = fp.inverse(p - bases[j], elbows[j]) else {
            return Err(sim_err!(
                "unreachable grasp: finger {} cannot reach its contact",
                j + 1
            ));
        };
        q0[2 * j] = q[0];
        q0[2 * j + 1] = q[1];
        q_init[j] = q;
        let (_, jt) = fp.forward(q);
        // Jacobian of the contact point on the fingertip disc.
        let rho = -n * r;
        let jac = Matrix2::new(
            jt[(0, 0)] - rho[1],
            jt[(0, 1)] - rho[1],
            jt[(1, 0)] + rho[0],
            jt[(1, 1)] + rho[0],
        );
        let kj = rijds(&jac, &stiffness[j]);
        joint_k[j] = [[kj[(0, 0)], kj[(0, 1)]], [kj[(1, 0)], kj[(1, 1)]]];
        // Damping from the apparent mass (finger at the tip plus the object's share).
        let (ml, _) = fp.dynamics(q[1], [0.0, 0.0]);
        let m = ml + Matrix2::identity() * reflected;
        let lambda = m
            .try_inverse()
            .map(|mi| jac * mi * jac.transpose())
            .and_then(|x| x.try_inverse())
            .unwrap_or_else(Matrix2::zeros);
        let lam_o = rot.transpose() * lambda * rot;
        let mut d = [0.0; 2];
        for (ax, dv) in d.iter_mut().enumerate() {
            let k_eff = k_tip[j][ax].max(0.1 * k_axes[ax] / share);
            *dv = 2.0 * zeta * (k_eff * (lam_o[(ax, ax)] + m_obj / share)).sqrt();
        }
        damping_o[j] = d;
        damping[j] = rot * Matrix2::new(d[0], 0.0, 0.0, d[1]) * rot.transpose();
    }

    let achieved_stiffness = operational_stiffness(&positions, &k_tip);
    let setup = Setup {
        fingertip_damping: damping_o,
        internal_forces: f_int,
        contact_points: faces.iter().map(|f| f.point).collect(),
        contact_normals: faces.iter().map(|f| f.normal).collect(),
        bases: bases.iter().map(|b| [b[0], b[1]]).collect(),
        elbows,
        initial_joint_angles: q_init,
        joint_stiffness: joint_k,
        fingertip_stiffness: k_tip,
        achieved_stiffness,
    };
    let controller = ControllerParams {
        period: hand.control_period,
        encoder: hand.encoder,
        ratio: hand.gear.ratio,
        efficiency: hand.gear.efficiency,
        motor: hand.motor,
        fingers: fingers.to_vec(),
        stiffness,
        damping,
        internal,
        contact_local: faces.iter().map(|f| rot * v2(f.point)).collect(),
        contact_offset: normals_w
            .iter()
            .zip(fingers)
            .map(|(n, fp)| -n * fp.tip_radius)
            .collect(),
        bases,
        start: start_v,
        speed: task.speed(),
        current_limit: hand.amplifier.current_limit,
        friction_feedforward: hand.friction_feedforward,
    };
    Ok(Prepared {
        setup,
        controller,
        initial: Initial {
            origin: origin0,
            q: q0,
            tip_slip: slip,
        },
    })
}
