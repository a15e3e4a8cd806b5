//! The fixed-step run: [`simulate`] and what it returns, [`Trace`] and [`Metrics`].

use super::controller::Controller;
use super::hand::Hand;
use super::plant::{Plant, PlantParams, StepOutput};
use super::setup::{prepare_full, Setup};
use super::sim_err;
use super::task::HybridTask;
use crate::error::Result;
use crate::model::geometry::Point;
use crate::progress::{Observer, Silent};

/// Most samples a [`Trace`] holds (about 3.5 GB of series): 10^7, i.e. 10^4 s at 1 ms.
pub const MAX_SAMPLES: usize = 10_000_000;

/// The figures of the acceptance list, from one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Metrics {
    /// Start-up time left out of the wall-force figures, s.
    pub transient: f64,
    /// The task's force, N.
    pub wall_force_target: f64,
    /// Mean normal wall force over the samples at `t >= transient` (all samples if none), N.
    pub wall_force_mean: f64,
    /// RMS of `wall normal force - target` over the same samples, N.
    pub wall_force_rms_error: f64,
    /// RMS of `x - x_virtual` of the operational origin over all samples, m.
    pub x_rms_error: f64,
    /// Largest penetration of the block into the wall over every physics step, m.
    pub max_penetration: f64,
    /// How far the virtual trajectory sits inside the wall, `F / Kyy`, m.
    pub virtual_depth: f64,
    /// Largest `|angle - orientation|` over every physics step, degrees.
    pub max_orientation_error_deg: f64,
    /// Largest fingertip friction-cone use `|f_t| / (mu f_n)` over every physics step and
    /// finger: 1 means a contact slipped, infinity that one opened.
    pub max_friction_cone_use: f64,
    /// Largest `|motor current|` over every physics step, A.
    pub max_motor_current: f64,
    /// The amplifiers' current limit, A.
    pub current_limit: f64,
}

/// Time series sampled at the control period, flat row-major `Vec`s, plus the run's
/// [`Metrics`] and the resolved [`Setup`]. `T` is the number of samples, `t[k] = k *
/// control_period`; forces and voltages are those of the first physics step of each period.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// Control period, s.
    pub control_period: f64,
    /// Sample times, s, shape `(T,)`.
    pub t: Vec<f64>,
    /// Operational-frame pose of the block `(x, y, angle)`, m, m, rad, shape `(T, 3)`.
    pub object_pose: Vec<f64>,
    /// Virtual pose `(x, y, angle)`, shape `(T, 3)`.
    pub virtual_pose: Vec<f64>,
    /// Force of the block on the wall `(normal +y, tangential +x)`, N, shape `(T, 2)`.
    pub wall_force: Vec<f64>,
    /// Number of fingers `nf`.
    pub fingers: usize,
    /// Per finger `(normal, tangential)` contact force on the block, N, shape `(T, nf, 2)`;
    /// the tangential force is along `(-n_y, n_x)` of the face's outward normal `n`.
    pub contact_forces: Vec<f64>,
    /// Joint angles, rad, finger-major `(f1 q1, f1 q2, f2 q1, ...)`, shape `(T, 2 nf)`.
    pub joint_angles: Vec<f64>,
    /// Encoder counts the controller read (motor shaft, edges from the homing position),
    /// shape `(T, 2 nf)`.
    pub encoder_counts: Vec<i64>,
    /// Winding currents, A, shape `(T, 2 nf)`.
    pub motor_current: Vec<f64>,
    /// Amplifier output voltages, V, shape `(T, 2 nf)`.
    pub motor_voltage: Vec<f64>,
    /// The run's figures.
    pub metrics: Metrics,
    /// The resolved grasp (stiffnesses, internal forces, bases).
    pub setup: Setup,
}

impl Trace {
    /// Number of samples `T`.
    pub fn len(&self) -> usize {
        self.t.len()
    }
    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
}

/// Runs the hybrid task with the given grasp (one position per finger of `hand` in the
/// block's operational frame, `z = 0`) on the emulated hand.
///
/// The plant advances in fixed physics steps (semi-implicit Euler, exact RL windings); the
/// controller runs every control period and its currents are held in between. The block
/// starts on the wall at the start of the virtual trajectory, the fingers in static
/// equilibrium on it.
///
/// # Errors
/// [`crate::GraspError::Simulation`]: everything [`super::prepare`] rejects, and a run that
/// goes unstable (non-finite or runaway state), stopped at the control period it happened,
/// a duration of more than [`MAX_SAMPLES`] control periods or [`MAX_PHYSICS_STEPS`] physics
/// steps.
pub fn simulate(grasp: &[Point], task: &HybridTask, hand: &Hand) -> Result<Trace> {
    simulate_observed(grasp, task, hand, &Silent)
}

/// Most physics steps one run may take (samples x physics steps per control period): 10^8,
/// the [`MAX_SAMPLES`] control periods at the default 10 steps each. More is refused by
/// [`simulate`] before the run.
pub const MAX_PHYSICS_STEPS: u64 = 100_000_000;

/// Control periods between two calls of the observer of [`simulate_observed`].
const OBSERVE_EVERY: usize = 64;

/// [`simulate`] with an observer, told every 64 control periods (a few milliseconds of work)
/// and able to stop the run.
///
/// # Errors
/// As [`simulate`]; [`crate::GraspError::Interrupted`] when the observer stops it.
pub fn simulate_observed(
    grasp: &[Point],
    task: &HybridTask,
    hand: &Hand,
    observer: &dyn Observer,
) -> Result<Trace> {
    let prep = prepare_full(grasp, task, hand)?;
    let block = task.object();
    let params = PlantParams {
        dt: hand.physics_step,
        half_width: 0.5 * block.width,
        height: block.height,
        mass: block.mass,
        inertia: block.inertia,
        fingers: hand.fingers.clone(),
        bases: prep.controller.bases.clone(),
        motor: hand.motor,
        ratio: hand.gear.ratio,
        efficiency: hand.gear.efficiency,
        amplifier: hand.amplifier,
        contact: hand.contact,
        finger_friction: hand.finger_friction,
        wall_friction: hand.wall_friction,
        wall_y: task.wall_y(),
    };
    let mut plant = Plant::new(params);
    plant.set_pose(prep.initial.origin, task.orientation());
    plant.q = prep.initial.q;
    plant.tip_slip = prep.initial.tip_slip;
    let enc = hand.encoder;
    let ratio = hand.gear.ratio;
    let nf = hand.finger_count();
    let read = |q: &[f64], counts: &mut Vec<i64>| {
        counts.clear();
        counts.extend(q.iter().map(|&a| enc.count(ratio * a)));
    };
    let mut counts = Vec::with_capacity(2 * nf);
    read(&plant.q, &mut counts);
    let mut ctrl = Controller::new(prep.controller, &counts);
    let mut cmd = vec![0.0; 2 * nf];
    let mut out = StepOutput::new(nf);

    let period = hand.control_period;
    let substeps = hand.substeps();
    let samples = (task.duration() / period).round().max(1.0);
    if samples > MAX_SAMPLES as f64 {
        return Err(sim_err!(
            "duration {} s at a {} s control period gives {samples:.0} samples, more than the \
             {MAX_SAMPLES} a trace holds",
            task.duration(),
            period
        ));
    }
    let steps = samples * substeps as f64;
    if steps > MAX_PHYSICS_STEPS as f64 {
        return Err(sim_err!(
            "duration {} s at a {} s physics step takes {steps:.0} physics steps, more than \
             the limit MAX_PHYSICS_STEPS = {MAX_PHYSICS_STEPS}; shorten duration or raise \
             physics_step",
            task.duration(),
            hand.physics_step
        ));
    }
    let n = samples as usize;
    let mut tr = Trace {
        control_period: period,
        t: Vec::with_capacity(n),
        object_pose: Vec::with_capacity(3 * n),
        virtual_pose: Vec::with_capacity(3 * n),
        wall_force: Vec::with_capacity(2 * n),
        fingers: nf,
        contact_forces: Vec::with_capacity(2 * nf * n),
        joint_angles: Vec::with_capacity(2 * nf * n),
        encoder_counts: Vec::with_capacity(2 * nf * n),
        motor_current: Vec::with_capacity(2 * nf * n),
        motor_voltage: Vec::with_capacity(2 * nf * n),
        metrics: Metrics {
            transient: task.transient(),
            wall_force_target: task.force(),
            wall_force_mean: 0.0,
            wall_force_rms_error: 0.0,
            x_rms_error: 0.0,
            max_penetration: 0.0,
            virtual_depth: task.virtual_depth(),
            max_orientation_error_deg: 0.0,
            max_friction_cone_use: 0.0,
            max_motor_current: 0.0,
            current_limit: hand.amplifier.current_limit,
        },
        setup: prep.setup,
    };
    let phi_v = task.orientation();
    let (mut pen, mut ang, mut cone, mut imax) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for k in 0..n {
        if k % OBSERVE_EVERY == 0 && !observer.progress(k as u64, n as u64) {
            return Err(crate::GraspError::Interrupted);
        }
        let t = k as f64 * period;
        read(&plant.q, &mut counts);
        ctrl.command(t, &counts, &mut cmd);
        if k == 0 {
            // Start in equilibrium: the windings already carry the first command.
            plant.current.copy_from_slice(&cmd);
        }
        let (o, phi) = plant.pose();
        let ov = ctrl.virtual_origin(t);
        tr.t.push(t);
        tr.object_pose.extend_from_slice(&[o[0], o[1], phi]);
        tr.virtual_pose.extend_from_slice(&[ov[0], ov[1], phi_v]);
        tr.joint_angles.extend_from_slice(&plant.q);
        tr.encoder_counts.extend_from_slice(&counts);
        tr.motor_current.extend_from_slice(&plant.current);
        for s in 0..substeps {
            plant.step(&cmd, &mut out);
            if s == 0 {
                tr.wall_force.extend_from_slice(&out.wall);
                for c in &out.contact {
                    tr.contact_forces.extend_from_slice(c);
                }
                tr.motor_voltage.extend_from_slice(&out.voltage);
            }
            pen = pen.max(out.penetration);
            cone = cone.max(out.max_cone_use);
            ang = ang.max((plant.phi - phi_v).abs());
            for i in &plant.current {
                imax = imax.max(i.abs());
            }
        }
        if let Some(why) = plant.check() {
            return Err(sim_err!(
                "the simulation went unstable at t = {:.4} s: {why}; try a smaller physics \
                 step",
                t + period
            ));
        }
    }
    let m = &mut tr.metrics;
    m.max_penetration = pen;
    m.max_orientation_error_deg = ang.to_degrees();
    m.max_friction_cone_use = cone;
    m.max_motor_current = imax;
    let mut idx: Vec<usize> = (0..n).filter(|&k| tr.t[k] >= task.transient()).collect();
    if idx.is_empty() {
        idx = (0..n).collect();
    }
    let target = task.force();
    let count = idx.len() as f64;
    m.wall_force_mean = idx.iter().map(|&k| tr.wall_force[2 * k]).sum::<f64>() / count;
    m.wall_force_rms_error = (idx
        .iter()
        .map(|&k| (tr.wall_force[2 * k] - target).powi(2))
        .sum::<f64>()
        / count)
        .sqrt();
    m.x_rms_error = ((0..n)
        .map(|k| (tr.object_pose[3 * k] - tr.virtual_pose[3 * k]).powi(2))
        .sum::<f64>()
        / n as f64)
        .sqrt();
    Ok(tr)
}
