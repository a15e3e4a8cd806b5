//! `simulate` and `default_block`: the hand emulator's entry points.
//!
//! `simulate` takes the grasp as an `(nf, 2)` (or `(nf, 3)` with `z = 0`) array, the task as
//! keyword arguments (each `None` keeps the core's default: the seed's experiment) and the
//! hand as a dict of overrides of [`Hand::default`] (keys listed in [`HAND_KEYS`]). It builds
//! the core values, runs [`graspcore::emulator::simulate`] with the GIL released and returns a
//! dict of numpy arrays, the metrics, the resolved setup and the hand it used.

use crate::convert::points_of_coords;
use crate::error::to_py;
use graspcore::emulator::{self, Block, Hand, HybridTask, Metrics, Setup, Trace};
use graspcore::{GraspError, Point};
use numpy::{IntoPyArray, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The keys the `hand` dict of [`simulate`] accepts.
pub const HAND_KEYS: [&str; 33] = [
    "fingers",
    "resistance",
    "inductance",
    "torque_constant",
    "back_emf_constant",
    "rotor_inertia",
    "viscous_friction",
    "coulomb_friction",
    "friction_speed",
    "gear_ratio",
    "gear_efficiency",
    "supply_voltage",
    "current_limit",
    "current_integral_time",
    "encoder_edges",
    "velocity_cutoff",
    "link1",
    "link2",
    "link1_mass",
    "link2_mass",
    "tip_radius",
    "finger_contact_stiffness",
    "finger_contact_damping",
    "wall_contact_stiffness",
    "wall_contact_damping",
    "bases",
    "finger_friction",
    "wall_friction",
    "control_period",
    "physics_step",
    "damping_ratio",
    "cone_safety",
    "min_normal_force",
];

/// The hand key that is a bool rather than a number (kept apart from [`HAND_KEYS`] so that
/// the number keys can be matched in one place).
const FEEDFORWARD_KEY: &str = "friction_feedforward";

fn sim_error(py: Python<'_>, msg: String) -> PyErr {
    to_py(py, GraspError::Simulation(msg))
}

fn number(py: Python<'_>, v: &Bound<'_, PyAny>, what: &str) -> PyResult<f64> {
    v.extract::<f64>()
        .map_err(|_| sim_error(py, format!("{what} must be a number, got {v}")))
}

/// Builds the hand from [`Hand::default`] and the overrides in `dict`.
fn hand_of(py: Python<'_>, dict: Option<&Bound<'_, PyDict>>) -> PyResult<Hand> {
    let base = Hand::default();
    let mut motor = *base.motor();
    let mut gear = *base.gear();
    let mut amp = *base.amplifier();
    let mut enc = *base.encoder();
    let mut finger = *base.finger();
    let mut contact = *base.contact();
    let mut fingers: Option<usize> = None;
    let mut bases: Option<Vec<[f64; 2]>> = None;
    let mut b = Hand::builder();
    if let Some(dict) = dict {
        for (k, v) in dict.iter() {
            let key: String = k
                .extract()
                .map_err(|_| sim_error(py, format!("hand keys must be strings, got {k}")))?;
            if v.is_none() {
                continue;
            }
            let what = format!("hand {key}");
            if key == FEEDFORWARD_KEY {
                let on: bool = v
                    .extract()
                    .map_err(|_| sim_error(py, format!("{what} must be a bool, got {v}")))?;
                b = b.friction_feedforward(on);
                continue;
            }
            if key == "fingers" {
                let n: usize = v.extract().map_err(|_| {
                    sim_error(
                        py,
                        format!(
                            "{what} must be an integer from 2 to {}, got {v}",
                            emulator::MAX_EMULATED_FINGERS
                        ),
                    )
                })?;
                fingers = Some(n);
                continue;
            }
            if key == "encoder_edges" {
                let n: u32 = v.extract().map_err(|_| {
                    sim_error(py, format!("{what} must be a positive integer, got {v}"))
                })?;
                enc.edges_per_rev = n;
                continue;
            }
            if key == "bases" {
                let rows: Vec<Vec<f64>> = v.extract().map_err(|_| {
                    sim_error(
                        py,
                        format!("{what} must be (x, y) points in metres, one per finger, got {v}"),
                    )
                })?;
                if rows.iter().any(|r| r.len() != 2) {
                    return Err(sim_error(
                        py,
                        format!("{what} must be (x, y) points in metres, one per finger, got {v}"),
                    ));
                }
                bases = Some(rows.iter().map(|r| [r[0], r[1]]).collect());
                continue;
            }
            let x = number(py, &v, &what)?;
            match key.as_str() {
                "resistance" => motor.resistance = x,
                "inductance" => motor.inductance = x,
                "torque_constant" => motor.torque_constant = x,
                "back_emf_constant" => motor.back_emf_constant = x,
                "rotor_inertia" => motor.rotor_inertia = x,
                "viscous_friction" => motor.viscous_friction = x,
                "coulomb_friction" => motor.coulomb_friction = x,
                "friction_speed" => motor.friction_speed = x,
                "gear_ratio" => gear.ratio = x,
                "gear_efficiency" => gear.efficiency = x,
                "supply_voltage" => amp.supply_voltage = x,
                "current_limit" => amp.current_limit = x,
                "current_integral_time" => amp.integral_time = x,
                "velocity_cutoff" => enc.velocity_cutoff = x,
                "link1" => finger.link1 = x,
                "link2" => finger.link2 = x,
                "link1_mass" => finger.mass1 = x,
                "link2_mass" => finger.mass2 = x,
                "tip_radius" => finger.tip_radius = x,
                "finger_contact_stiffness" => contact.finger_stiffness = x,
                "finger_contact_damping" => contact.finger_damping = x,
                "wall_contact_stiffness" => contact.wall_stiffness = x,
                "wall_contact_damping" => contact.wall_damping = x,
                "finger_friction" => b = b.finger_friction(x),
                "wall_friction" => b = b.wall_friction(x),
                "control_period" => b = b.control_period(x),
                "physics_step" => b = b.physics_step(x),
                "damping_ratio" => b = b.damping_ratio(x),
                "cone_safety" => b = b.cone_safety(x),
                "min_normal_force" => b = b.min_normal_force(x),
                other => {
                    return Err(sim_error(
                        py,
                        format!(
                            "unknown hand parameter {other:?} (known: {}, {FEEDFORWARD_KEY})",
                            HAND_KEYS.join(", ")
                        ),
                    ))
                }
            }
        }
    }
    b = b.finger(finger);
    if let Some(n) = fingers {
        b = b.fingers(n);
    }
    if let Some(p) = bases {
        b = b.bases(&p);
    }
    b.motor(motor)
        .gear(gear.ratio, gear.efficiency)
        .amplifier(amp)
        .encoder(enc)
        .contact(contact)
        .build()
        .map_err(|e| to_py(py, e))
}

/// The task's keyword arguments; `None` keeps the default of [`HybridTask::default`].
#[derive(Default)]
struct TaskArgs {
    speed: Option<f64>,
    force: Option<f64>,
    stiffness: Option<Vec<Vec<f64>>>,
    orientation: Option<f64>,
    duration: Option<f64>,
    start_x: Option<f64>,
    wall_y: Option<f64>,
    transient: Option<f64>,
    block: Option<(f64, f64, f64, f64)>,
}

fn task_of(py: Python<'_>, a: TaskArgs) -> PyResult<HybridTask> {
    let mut b = HybridTask::builder();
    if let Some(v) = a.speed {
        b = b.speed(v);
    }
    if let Some(v) = a.force {
        b = b.force(v);
    }
    if let Some(k) = a.stiffness {
        if k.len() != 3 || k.iter().any(|r| r.len() != 3) {
            return Err(sim_error(
                py,
                format!(
                    "K_o must be a 3 x 3 matrix (x, y, rotation), got {} rows of lengths {:?}",
                    k.len(),
                    k.iter().map(Vec::len).collect::<Vec<_>>()
                ),
            ));
        }
        b = b.stiffness(std::array::from_fn(|r| std::array::from_fn(|c| k[r][c])));
    }
    if let Some(v) = a.orientation {
        b = b.orientation(v);
    }
    if let Some(v) = a.duration {
        b = b.duration(v);
    }
    if let Some(v) = a.start_x {
        b = b.start_x(v);
    }
    if let Some(v) = a.wall_y {
        b = b.wall_y(v);
    }
    if let Some(v) = a.transient {
        b = b.transient(v);
    }
    if let Some((width, height, mass, inertia)) = a.block {
        b = b.object(Block {
            width,
            height,
            mass,
            inertia,
        });
    }
    b.build().map_err(|e| to_py(py, e))
}

fn grasp_of(py: Python<'_>, grasp: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<Point>> {
    let shape = grasp.shape();
    let (nf, d) = (shape[0], shape[1]);
    if d != 2 && d != 3 {
        return Err(sim_error(
            py,
            format!(
                "the grasp must be an (nf, 2) array of planar positions (metres), got shape \
                 ({nf}, {d})"
            ),
        ));
    }
    Ok(points_of_coords(grasp.as_array().iter(), d))
}

fn array<'py>(py: Python<'py>, data: Vec<f64>, shape: &[usize]) -> PyResult<Bound<'py, PyAny>> {
    let a = data.into_pyarray(py);
    Ok(match *shape {
        [n] => a.reshape([n])?.into_any(),
        [n, m] => a.reshape([n, m])?.into_any(),
        [n, m, k] => a.reshape([n, m, k])?.into_any(),
        _ => a.into_any(),
    })
}

fn metrics_dict<'py>(py: Python<'py>, m: &Metrics) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in [
        ("transient", m.transient),
        ("wall_force_target", m.wall_force_target),
        ("wall_force_mean", m.wall_force_mean),
        ("wall_force_rms_error", m.wall_force_rms_error),
        ("x_rms_error", m.x_rms_error),
        ("max_penetration", m.max_penetration),
        ("virtual_depth", m.virtual_depth),
        ("max_orientation_error_deg", m.max_orientation_error_deg),
        ("max_friction_cone_use", m.max_friction_cone_use),
        ("max_motor_current", m.max_motor_current),
        ("current_limit", m.current_limit),
    ] {
        d.set_item(k, v)?;
    }
    Ok(d)
}

fn pairs(a: &[[f64; 2]]) -> Vec<f64> {
    a.iter().flatten().copied().collect()
}

fn setup_dict<'py>(py: Python<'py>, s: &Setup) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let nf = s.bases.len();
    for (name, value) in [
        ("fingertip_stiffness", &s.fingertip_stiffness),
        ("fingertip_damping", &s.fingertip_damping),
        ("internal_forces", &s.internal_forces),
        ("contact_points", &s.contact_points),
        ("contact_normals", &s.contact_normals),
        ("bases", &s.bases),
    ] {
        d.set_item(name, array(py, pairs(value), &[nf, 2])?)?;
    }
    d.set_item("elbows", array(py, s.elbows.clone(), &[nf])?)?;
    d.set_item(
        "initial_joint_angles",
        array(py, pairs(&s.initial_joint_angles), &[nf, 2])?,
    )?;
    let ko: Vec<f64> = s.achieved_stiffness.iter().flatten().copied().collect();
    d.set_item("achieved_stiffness", array(py, ko, &[3, 3])?)?;
    let k: Vec<f64> = s
        .joint_stiffness
        .iter()
        .flatten()
        .flatten()
        .copied()
        .collect();
    d.set_item("joint_stiffness", array(py, k, &[nf, 2, 2])?)?;
    Ok(d)
}

/// The hand the run used, under the keys `simulate` accepts (those the core exposes).
fn hand_dict<'py>(py: Python<'py>, h: &Hand) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let (m, g, a, e, f, c) = (
        h.motor(),
        h.gear(),
        h.amplifier(),
        h.encoder(),
        h.finger(),
        h.contact(),
    );
    for (k, v) in [
        ("resistance", m.resistance),
        ("inductance", m.inductance),
        ("torque_constant", m.torque_constant),
        ("back_emf_constant", m.back_emf_constant),
        ("rotor_inertia", m.rotor_inertia),
        ("viscous_friction", m.viscous_friction),
        ("coulomb_friction", m.coulomb_friction),
        ("friction_speed", m.friction_speed),
        ("gear_ratio", g.ratio),
        ("gear_efficiency", g.efficiency),
        ("supply_voltage", a.supply_voltage),
        ("current_limit", a.current_limit),
        ("current_integral_time", a.integral_time),
        ("velocity_cutoff", e.velocity_cutoff),
        ("link1", f.link1),
        ("link2", f.link2),
        ("link1_mass", f.mass1),
        ("link2_mass", f.mass2),
        ("tip_radius", f.tip_radius),
        ("finger_contact_stiffness", c.finger_stiffness),
        ("finger_contact_damping", c.finger_damping),
        ("wall_contact_stiffness", c.wall_stiffness),
        ("wall_contact_damping", c.wall_damping),
        ("finger_friction", h.finger_friction()),
        ("wall_friction", h.wall_friction()),
        ("control_period", h.control_period()),
        ("physics_step", h.physics_step()),
    ] {
        d.set_item(k, v)?;
    }
    d.set_item("encoder_edges", e.edges_per_rev)?;
    d.set_item("fingers", h.finger_count())?;
    d.set_item(
        "bases",
        h.bases()
            .map(|b| b.iter().map(|p| p.to_vec()).collect::<Vec<_>>()),
    )?;
    d.set_item("substeps", h.substeps())?;
    Ok(d)
}

fn trace_dict<'py>(py: Python<'py>, tr: Trace, hand: &Hand) -> PyResult<Bound<'py, PyDict>> {
    let n = tr.len();
    let (nf, joints) = (tr.fingers, 2 * tr.fingers);
    let d = PyDict::new(py);
    d.set_item("control_period", tr.control_period)?;
    d.set_item("metrics", metrics_dict(py, &tr.metrics)?)?;
    d.set_item("setup", setup_dict(py, &tr.setup)?)?;
    d.set_item("hand", hand_dict(py, hand)?)?;
    d.set_item("t", array(py, tr.t, &[n])?)?;
    d.set_item("object_pose", array(py, tr.object_pose, &[n, 3])?)?;
    d.set_item("virtual_pose", array(py, tr.virtual_pose, &[n, 3])?)?;
    d.set_item("wall_force", array(py, tr.wall_force, &[n, 2])?)?;
    d.set_item("contact_forces", array(py, tr.contact_forces, &[n, nf, 2])?)?;
    d.set_item("joint_angles", array(py, tr.joint_angles, &[n, joints])?)?;
    d.set_item(
        "encoder_counts",
        tr.encoder_counts.into_pyarray(py).reshape([n, joints])?,
    )?;
    d.set_item("motor_current", array(py, tr.motor_current, &[n, joints])?)?;
    d.set_item("motor_voltage", array(py, tr.motor_voltage, &[n, joints])?)?;
    Ok(d)
}

/// Runs the hybrid task (seed Section 5) with `grasp` on the emulated hand.
///
/// `grasp`: `(nf, 2)` positions in the block's operational frame, metres, one per finger of
/// the hand (`hand["fingers"]`, default 3). Task keywords in SI units (`stiffness` a 3 x 3
/// `K_o`, `orientation` in radians, `block` a `(width, height, mass, inertia)` tuple); `None`
/// keeps the seed's experiment. `hand`: overrides of the default hand by key. Returns a dict:
/// `t` (T,), `object_pose`, `virtual_pose` (T, 3), `wall_force` (T, 2), `contact_forces`
/// (T, nf, 2), `joint_angles`, `encoder_counts` (int64), `motor_current`, `motor_voltage`
/// (T, 2 nf), `control_period`, `metrics`, `setup` and `hand` dicts. Every error is a `SimulationError`.
#[pyfunction]
#[pyo3(signature = (grasp, *, speed=None, force=None, stiffness=None, orientation=None, duration=None, start_x=None, wall_y=None, transient=None, block=None, hand=None))]
#[allow(clippy::too_many_arguments)]
pub fn simulate<'py>(
    py: Python<'py>,
    grasp: PyReadonlyArray2<'py, f64>,
    speed: Option<f64>,
    force: Option<f64>,
    stiffness: Option<Vec<Vec<f64>>>,
    orientation: Option<f64>,
    duration: Option<f64>,
    start_x: Option<f64>,
    wall_y: Option<f64>,
    transient: Option<f64>,
    block: Option<(f64, f64, f64, f64)>,
    hand: Option<Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let points = grasp_of(py, &grasp)?;
    let task = task_of(
        py,
        TaskArgs {
            speed,
            force,
            stiffness,
            orientation,
            duration,
            start_x,
            wall_y,
            transient,
            block,
        },
    )?;
    let hand = hand_of(py, hand.as_ref())?;
    let hand_ = hand.clone();
    let trace = crate::search::run_interruptible(py, None, 0.05, move |relay| {
        emulator::simulate_observed(&points, &task, &hand_, relay)
    })?;
    trace_dict(py, trace, &hand)
}

/// RIFDS, the emulator's resolution of an operational stiffness `K_o` (3 x 3: N/m, N/rad,
/// N m/rad) into fingertip stiffnesses at 2 to 5 planar contacts `grasp` (nf, 2) (operational
/// frame, m): an `(nf, 2)` array of `(kx, ky)` per finger, N/m
/// ([`graspcore::emulator::rifds`]). Every error (a bad `K_o`, a degenerate grasp, a `K_o`
/// that needs a negative stiffness) is a `SimulationError`.
#[pyfunction]
#[pyo3(signature = (grasp, k_o))]
pub fn rifds<'py>(
    py: Python<'py>,
    grasp: PyReadonlyArray2<'py, f64>,
    k_o: [[f64; 3]; 3],
) -> PyResult<Bound<'py, PyAny>> {
    let points = grasp_of(py, &grasp)?;
    let k = emulator::rifds(&points, &k_o).map_err(|e| to_py(py, e))?;
    array(py, pairs(&k), &[k.len(), 2])
}

/// The default object of the hybrid experiment (seed Fig. 11): a dict with `width`,
/// `height` (m), `mass` (kg), `inertia` (kg m^2) and `regions`, a `(fingers, 2, 3)` array of
/// the suggested grasp segments (start, end) per finger in the operational frame, for a hand
/// of `fingers` fingers (3, the seed's hand, or 4, its Fig. 14 hand;
/// [`graspcore::emulator::default_regions`]). Other counts raise `SimulationError`.
#[pyfunction]
#[pyo3(signature = (fingers=3))]
pub fn default_block(py: Python<'_>, fingers: usize) -> PyResult<Bound<'_, PyDict>> {
    let db = emulator::default_block();
    let Some(regions) = emulator::default_regions(fingers) else {
        return Err(sim_error(
            py,
            format!("the default block has suggested regions for 3 or 4 fingers, got fingers = {fingers}"),
        ));
    };
    let d = PyDict::new(py);
    d.set_item("width", db.block.width)?;
    d.set_item("height", db.block.height)?;
    d.set_item("mass", db.block.mass)?;
    d.set_item("inertia", db.block.inertia)?;
    let n = regions.len();
    let regions: Vec<f64> = regions.iter().flatten().flatten().copied().collect();
    d.set_item("regions", array(py, regions, &[n, 2, 3])?)?;
    Ok(d)
}

/// Checks a hand (the overrides `hand` of [`Hand::default`], as [`simulate`] takes them) with
/// the emulator's own rules, so that `graspidx.Hand` fails where it is built. Raises
/// `SimulationError` naming the value.
#[pyfunction]
#[pyo3(signature = (hand))]
pub fn check_hand(py: Python<'_>, hand: Bound<'_, PyDict>) -> PyResult<()> {
    hand_of(py, Some(&hand)).map(|_| ())
}

/// Checks a hybrid task, given as the dict of [`simulate`]'s task keyword arguments (a
/// missing or `None` value keeps the default), with the emulator's own rules, so that
/// `graspidx.HybridTask` fails where it is built. Raises `SimulationError` naming the value.
#[pyfunction]
#[pyo3(signature = (task))]
pub fn check_hybrid_task(py: Python<'_>, task: Bound<'_, PyDict>) -> PyResult<()> {
    let mut a = TaskArgs::default();
    for (k, v) in task.iter() {
        let key: String = k
            .extract()
            .map_err(|_| sim_error(py, format!("task keys must be strings, got {k}")))?;
        if v.is_none() {
            continue;
        }
        let number = || number(py, &v, &format!("task {key}"));
        match key.as_str() {
            "speed" => a.speed = Some(number()?),
            "force" => a.force = Some(number()?),
            "orientation" => a.orientation = Some(number()?),
            "duration" => a.duration = Some(number()?),
            "start_x" => a.start_x = Some(number()?),
            "wall_y" => a.wall_y = Some(number()?),
            "transient" => a.transient = Some(number()?),
            "stiffness" => {
                a.stiffness = Some(v.extract().map_err(|_| {
                    sim_error(
                        py,
                        format!("K_o must be a 3 x 3 matrix of numbers, got {v}"),
                    )
                })?)
            }
            "block" => {
                a.block = Some(v.extract().map_err(|_| {
                    sim_error(
                        py,
                        format!("the block must be (width, height, mass, inertia), got {v}"),
                    )
                })?)
            }
            other => return Err(sim_error(py, format!("unknown task key {other:?}"))),
        }
    }
    task_of(py, a).map(|_| ())
}
