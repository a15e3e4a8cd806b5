//! Tests of the hand emulator: the acceptance figures of the default experiment,
//! the motor physics against closed forms, the stiffness resolution against an independent
//! rebuild of `G^T K_f G`, determinism, step convergence, and every bad input.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use graspcore::emulator::*;
use graspcore::model::jacobian::stiffness_matrix;
use graspcore::{Dim, GraspError};
use nalgebra::{DMatrix, Matrix2, Vector2};
use std::sync::OnceLock;

/// A sensible grasp of the default block: left finger 10 mm and right finger 30 mm below the
/// wall-side face, the third finger at the middle of the far face.
const GRASP: [[f64; 3]; 3] = [[-0.02, -0.01, 0.0], [0.02, -0.03, 0.0], [0.0, -0.24, 0.0]];

/// The default experiment (43 s), run once for all the acceptance tests.
fn default_run() -> &'static Trace {
    static RUN: OnceLock<Trace> = OnceLock::new();
    RUN.get_or_init(|| simulate(&GRASP, &HybridTask::default(), &Hand::default()).unwrap())
}

fn sim_message(r: Result<impl std::fmt::Debug, GraspError>) -> String {
    match r {
        Err(GraspError::Simulation(m)) => m,
        other => panic!("expected a simulation error, got {other:?}"),
    }
}

// ---------------------------------------------------------------- the default experiment

#[test]
fn default_trace_has_documented_shapes() {
    let tr = default_run();
    let n = 43_000;
    assert_eq!(tr.len(), n);
    assert_eq!(tr.t[1] - tr.t[0], 1e-3);
    for (len, w) in [
        (tr.object_pose.len(), 3),
        (tr.virtual_pose.len(), 3),
        (tr.wall_force.len(), 2),
        (tr.contact_forces.len(), 6),
        (tr.joint_angles.len(), 6),
        (tr.encoder_counts.len(), 6),
        (tr.motor_current.len(), 6),
        (tr.motor_voltage.len(), 6),
    ] {
        assert_eq!(len, w * n);
    }
    // The virtual x runs at 0.000417 m/s from 0.088 m: Fig. 18 spans 0.088 ... 0.106 m.
    let last = 3 * (n - 1);
    let xv_end = 0.088 + 0.000417 * 42.999;
    assert!((tr.virtual_pose[last] - xv_end).abs() < 1e-12);
    assert!((tr.object_pose[last] - xv_end).abs() < 1e-3);
}

#[test]
fn wall_force_tracks_three_newtons() {
    let m = default_run().metrics;
    println!(
        "wall force mean {:.4} N, RMS error {:.4} N",
        m.wall_force_mean, m.wall_force_rms_error
    );
    assert!((m.wall_force_mean - 3.0).abs() <= 0.05 * 3.0, "{m:?}");
    assert!(m.wall_force_rms_error <= 0.15, "{m:?}");
    // Independently from the samples: the mean after 2 s.
    let tr = default_run();
    let after: Vec<f64> = (0..tr.len())
        .filter(|&k| tr.t[k] >= 2.0)
        .map(|k| tr.wall_force[2 * k])
        .collect();
    let mean = after.iter().sum::<f64>() / after.len() as f64;
    assert!((mean - m.wall_force_mean).abs() < 1e-12);
}

#[test]
fn x_follows_the_virtual_trajectory() {
    let m = default_run().metrics;
    println!("x RMS error {:.3e} m", m.x_rms_error);
    assert!(m.x_rms_error <= 1e-3, "{m:?}");
}

#[test]
fn object_stays_on_the_wall_while_the_virtual_y_is_inside() {
    let tr = default_run();
    let m = tr.metrics;
    let wall = HybridTask::default().wall_y();
    for k in 0..tr.len() {
        assert!((tr.virtual_pose[3 * k + 1] - wall - 0.005).abs() < 1e-12);
    }
    assert!((m.virtual_depth - 0.005).abs() < 1e-15);
    println!("max penetration {:.3e} m", m.max_penetration);
    assert!(m.max_penetration < 0.5e-3, "{m:?}");
    // On the wall, not off it: the block touches it at every sample after start-up.
    assert!((0..tr.len()).all(|k| tr.wall_force[2 * k] > 0.0));
}

#[test]
fn orientation_is_held() {
    let m = default_run().metrics;
    println!(
        "max orientation error {:.4} deg",
        m.max_orientation_error_deg
    );
    assert!(m.max_orientation_error_deg < 1.0, "{m:?}");
}

#[test]
fn no_contact_slips_or_separates() {
    let tr = default_run();
    let m = tr.metrics;
    println!("max friction-cone use {:.4}", m.max_friction_cone_use);
    assert!(m.max_friction_cone_use < 1.0, "{m:?}");
    // The sampled contact forces agree: every normal force positive, inside the cone.
    let mu = Hand::default().finger_friction();
    for c in tr.contact_forces.chunks_exact(2) {
        assert!(c[0] > 0.0 && c[1].abs() < mu * c[0]);
    }
}

#[test]
fn motor_currents_stay_within_their_limit() {
    let tr = default_run();
    let m = tr.metrics;
    println!(
        "max |current| {:.4} A of {:.2} A",
        m.max_motor_current, m.current_limit
    );
    assert!(m.max_motor_current < m.current_limit, "{m:?}");
    assert!(tr
        .motor_current
        .iter()
        .all(|i| i.abs() <= m.max_motor_current));
    assert!(tr.motor_voltage.iter().all(|v| v.abs() <= 24.0));
}

#[test]
fn encoder_counts_quantize_the_motor_angles() {
    let tr = default_run();
    let step = std::f64::consts::TAU / 4000.0;
    for (q, &c) in tr.joint_angles.iter().zip(&tr.encoder_counts) {
        let motor = 66.0 * q;
        assert!(c as f64 * step <= motor + 1e-9 && motor < (c + 1) as f64 * step + 1e-9);
    }
}

// ---------------------------------------------------------------- motor physics

#[test]
fn free_motor_reaches_the_no_load_speed_of_its_constants() {
    let p = MotorParams::default();
    let mut m = Motor::new(p, 1e-4).unwrap();
    for _ in 0..5000 {
        m.step(24.0, 0.0); // 0.5 s, about 80 mechanical time constants
    }
    // k_t (V - k_e w) / R = b w + tau_c, solved by hand from the datasheet figures.
    let (r, kt, ke, b, tc) = (7.1, 0.0261, 0.0261, 5e-7, 0.6e-3);
    let w0 = (kt * 24.0 / r - tc) / (kt * ke / r + b);
    assert!((m.speed() - w0).abs() < 1e-6 * w0, "{} vs {w0}", m.speed());
    assert!((p.no_load_speed(24.0) - w0).abs() < 1e-9 * w0);
    // About 920 rad/s before friction (V / k_e), "about 8500 rpm" on the datasheet.
    assert!(m.speed() < 24.0 / ke);
    let rpm = m.speed() * 60.0 / std::f64::consts::TAU;
    assert!((rpm - 8500.0).abs() < 0.03 * 8500.0, "{rpm} rpm");
    // No-load current: friction torque over k_t.
    assert!((m.current() - (b * w0 + tc) / kt).abs() < 1e-6);
}

#[test]
fn stall_current_is_v_over_r() {
    let p = MotorParams::default();
    let mut m = Motor::new(p, 1e-4).unwrap();
    let mut peak: f64 = 0.0;
    for _ in 0..20 {
        m.step_locked(24.0);
        peak = peak.max(m.current());
    }
    assert!((m.current() - 24.0 / 7.1).abs() < 1e-9);
    // Exact integration never overshoots (explicit Euler would jump to dt V / L = 9 A).
    assert!(peak <= 24.0 / 7.1 + 1e-12);
    assert!((p.stall_current(24.0) - 3.380).abs() < 1e-3);
}

#[test]
fn locked_rotor_step_has_time_constant_l_over_r() {
    let p = MotorParams::default();
    let tau = 265e-6 / 7.1;
    // Fine sampling: the time the current crosses 1 - 1/e of V/R.
    let dt = 1e-8;
    let mut m = Motor::new(p, dt).unwrap();
    let target = (1.0 - (-1.0f64).exp()) * 24.0 / 7.1;
    let mut k = 0u32;
    while m.current() < target {
        m.step_locked(24.0);
        k += 1;
    }
    let t = f64::from(k) * dt;
    assert!((t - tau).abs() < 2.0 * dt, "{t} vs {tau}");
    // At the 0.1 ms physics step the samples lie on the same exponential.
    let mut m = Motor::new(p, 1e-4).unwrap();
    for j in 1..=3 {
        m.step_locked(24.0);
        let want = 24.0 / 7.1 * (1.0 - (-(j as f64) * 1e-4 / tau).exp());
        assert!((m.current() - want).abs() < 1e-12);
    }
    assert!((p.electrical_time_constant() - tau).abs() < 1e-15);
    assert!((p.mechanical_time_constant() - 6.05e-3).abs() < 0.05e-3);
}

// ---------------------------------------------------------------- stiffness resolution

#[test]
fn rifds_rebuilds_the_requested_stiffness() {
    let k = rifds(&GRASP, &SEED_STIFFNESS).unwrap();
    let floor = STIFFNESS_FLOOR * 600.0;
    assert!(k.iter().flatten().all(|&v| v >= floor - 1e-9), "{k:?}");
    // G^T K_f G from the grasp matrix of crate::jacobian, every element.
    let ko = operational_stiffness(&GRASP, &k);
    for r in 0..3 {
        for c in 0..3 {
            let want = SEED_STIFFNESS[r][c];
            assert!(
                (ko[r][c] - want).abs() < 1e-9 * 3000.0,
                "K[{r}][{c}] {} vs {want}",
                ko[r][c]
            );
        }
    }
}

#[test]
fn rifds_is_least_norm_on_the_positive_segment() {
    let k = rifds(&GRASP, &SEED_STIFFNESS).unwrap();
    let kv: Vec<f64> = k.iter().flatten().copied().collect();
    // Null vector of B from its 6x6 Gram matrix, independent of the implementation.
    let b = stiffness_matrix(&GRASP, Dim::Planar);
    let eig = (b.transpose() * &b).symmetric_eigen();
    let (imin, _) = eig
        .eigenvalues
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
        .unwrap();
    let n: Vec<f64> = eig.eigenvectors.column(imin).iter().copied().collect();
    let bn = &b * DMatrix::from_column_slice(6, 1, &n);
    assert!(bn.amax() < 1e-9);
    let floor = STIFFNESS_FLOOR * 600.0;
    for eps in [1e-3, 1.0, 50.0] {
        for sign in [-1.0, 1.0] {
            let moved: Vec<f64> = kv.iter().zip(&n).map(|(a, d)| a + sign * eps * d).collect();
            let feasible = moved.iter().all(|&v| v >= floor);
            let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>();
            assert!(!feasible || norm(&moved) >= norm(&kv) - 1e-9);
        }
    }
}

#[test]
fn default_regions_all_admit_the_seed_stiffness() {
    let db = default_block();
    let lerp = |r: &[[f64; 3]; 2], t: f64| {
        [
            r[0][0] + (r[1][0] - r[0][0]) * t,
            r[0][1] + (r[1][1] - r[0][1]) * t,
            0.0,
        ]
    };
    for a in 0..=10 {
        for b in 0..=10 {
            for c in 0..=10 {
                let g = [
                    lerp(&db.regions[0], a as f64 / 10.0),
                    lerp(&db.regions[1], b as f64 / 10.0),
                    lerp(&db.regions[2], c as f64 / 10.0),
                ];
                let k = rifds(&g, &SEED_STIFFNESS).unwrap();
                let ko = operational_stiffness(&g, &k);
                assert!((ko[2][2] - 18.0).abs() < 1e-6 && (ko[0][2] - 120.0).abs() < 1e-6);
            }
        }
    }
    assert!((db.block.mass - 0.1728).abs() < 1e-12);
}

#[test]
fn kxy_is_not_achievable_and_says_so() {
    let mut k = SEED_STIFFNESS;
    k[0][1] = 50.0;
    k[1][0] = 50.0;
    let msg = sim_message(rifds(&GRASP, &k));
    assert!(
        msg.contains("Kxy") && msg.contains("not achievable"),
        "{msg}"
    );
    let msg = sim_message(HybridTask::builder().stiffness(k).build());
    assert!(msg.contains("Kxy"), "{msg}");
}

#[test]
fn stiffness_out_of_reach_of_a_small_grasp_is_an_error() {
    // The seed's peg grasp (Fig. 6a): its contacts do not spread enough for eq. (26).
    let peg = [[-0.03, -0.034, 0.0], [0.03, -0.055, 0.0], [0.0, -0.1, 0.0]];
    let msg = sim_message(rifds(&peg, &SEED_STIFFNESS));
    assert!(msg.contains("not achievable with positive"), "{msg}");
}

#[test]
fn internal_forces_cancel_and_respect_the_cones() {
    let s = prepare(&GRASP, &HybridTask::default(), &Hand::default()).unwrap();
    let f = s.internal_forces;
    let (mut fx, mut fy, mut mz) = (0.0, 0.0, 0.0);
    for (p, fi) in s.contact_points.iter().zip(&f) {
        fx += fi[0];
        fy += fi[1];
        mz += p[0] * fi[1] - p[1] * fi[0];
    }
    assert!(
        fx.abs() < 1e-9 && fy.abs() < 1e-9 && mz.abs() < 1e-9,
        "{f:?}"
    );
    assert!(
        f.iter().flatten().any(|v| v.abs() > 0.1),
        "a squeeze is needed: {f:?}"
    );
    // Under the expected steady load (virtual y 5 mm inside, wall friction either way), each
    // contact uses at most half of its cone (the default safety factor 2).
    for sgn in [-1.0, 1.0] {
        let d = [sgn * 0.3 * 3.0 / 3000.0, 0.005];
        for ((k, fj), n) in s.fingertip_stiffness.iter().zip(&f).zip(&s.contact_normals) {
            let total = [k[0] * d[0] + fj[0], k[1] * d[1] + fj[1]];
            let normal = -(n[0] * total[0] + n[1] * total[1]);
            let tangential = -n[1] * total[0] + n[0] * total[1];
            assert!(normal >= 0.5 - 1e-9 && tangential.abs() <= 0.25 * normal + 1e-9);
        }
    }
}

#[test]
fn rijds_is_the_joint_stiffness_of_the_fingertip_spring() {
    let fp = FingerParams::default();
    let q0 = [0.9, 1.3];
    let k_tip = Matrix2::new(1500.0, 0.0, 0.0, 200.0);
    let (p0, j0) = fp.forward(q0);
    // tau(q) = J(q)^T K (p0 - FK(q)); its derivative at q0 is -J^T K J.
    let tau = |q: [f64; 2]| {
        let (p, j) = fp.forward(q);
        j.transpose() * (k_tip * (p0 - p))
    };
    let h = 1e-6;
    let kj = rijds(&j0, &k_tip);
    for c in 0..2 {
        let mut qp = q0;
        let mut qm = q0;
        qp[c] += h;
        qm[c] -= h;
        let col: Vector2<f64> = (tau(qm) - tau(qp)) / (2.0 * h);
        assert!(
            (col - kj.column(c)).amax() < 1e-5 * kj.amax(),
            "{col} vs {kj}"
        );
    }
}

// ---------------------------------------------------------------- numerics

#[test]
fn halving_both_steps_changes_the_mean_wall_force_by_under_one_percent() {
    let task = HybridTask::builder().duration(6.0).build().unwrap();
    let coarse = simulate(&GRASP, &task, &Hand::default()).unwrap().metrics;
    let fine_hand = Hand::builder()
        .control_period(5e-4)
        .physics_step(5e-5)
        .build()
        .unwrap();
    let fine = simulate(&GRASP, &task, &fine_hand).unwrap().metrics;
    let rel = (fine.wall_force_mean - coarse.wall_force_mean).abs() / coarse.wall_force_mean;
    println!(
        "mean wall force {:.6} N (1 ms / 0.1 ms) vs {:.6} N (0.5 ms / 0.05 ms): {:.3e}",
        coarse.wall_force_mean, fine.wall_force_mean, rel
    );
    assert!(rel < 0.01);
}

#[test]
fn same_inputs_give_bitwise_identical_outputs() {
    let task = HybridTask::builder().duration(1.5).build().unwrap();
    let a = simulate(&GRASP, &task, &Hand::default()).unwrap();
    let b = simulate(&GRASP, &task, &Hand::default()).unwrap();
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    for (x, y) in [
        (&a.t, &b.t),
        (&a.object_pose, &b.object_pose),
        (&a.wall_force, &b.wall_force),
        (&a.contact_forces, &b.contact_forces),
        (&a.joint_angles, &b.joint_angles),
        (&a.motor_current, &b.motor_current),
        (&a.motor_voltage, &b.motor_voltage),
    ] {
        assert_eq!(bits(x), bits(y));
    }
    assert_eq!(a.encoder_counts, b.encoder_counts);
    assert_eq!(a, b);
}

#[test]
fn an_unstable_run_stops_with_an_error() {
    // A contact far too stiff for the 0.1 ms step.
    let hand = Hand::builder()
        .contact(ContactParams {
            finger_stiffness: 1e8,
            ..ContactParams::default()
        })
        .build()
        .unwrap();
    let msg = sim_message(simulate(&GRASP, &HybridTask::default(), &hand));
    assert!(msg.contains("unstable"), "{msg}");
}

// ---------------------------------------------------------------- bad input

#[test]
fn non_symmetric_stiffness_is_an_error() {
    let mut k = SEED_STIFFNESS;
    k[2][0] = 100.0;
    let msg = sim_message(HybridTask::builder().stiffness(k).build());
    assert!(msg.contains("not symmetric"), "{msg}");
}

#[test]
fn non_positive_definite_stiffness_is_an_error() {
    let mut k = SEED_STIFFNESS;
    k[2][2] = 4.0; // 3000 * 4 < 120^2
    let msg = sim_message(HybridTask::builder().stiffness(k).build());
    assert!(msg.contains("not positive definite"), "{msg}");
    let msg = sim_message(rifds(
        &GRASP,
        &[[-1.0, 0.0, 0.0], [0.0, 600.0, 0.0], [0.0, 0.0, 18.0]],
    ));
    assert!(msg.contains("not positive definite"), "{msg}");
}

#[test]
fn unreachable_grasp_is_an_error() {
    let hand = Hand::builder().bases(&[[0.0, 0.0]; 3]).build().unwrap();
    let msg = sim_message(simulate(&GRASP, &HybridTask::default(), &hand));
    assert!(
        msg.contains("unreachable grasp") && msg.contains("finger"),
        "{msg}"
    );
    let short = Hand::builder().link_lengths(0.01, 0.01);
    let hand = short
        .bases(&[[0.05, 0.1], [0.15, 0.1], [0.09, -0.2]])
        .build()
        .unwrap();
    let msg = sim_message(prepare(&GRASP, &HybridTask::default(), &hand));
    assert!(msg.contains("unreachable grasp"), "{msg}");
}

#[test]
fn grasp_off_the_block_is_an_error() {
    let off = [[-0.05, -0.01, 0.0], GRASP[1], GRASP[2]];
    let msg = sim_message(prepare(&off, &HybridTask::default(), &Hand::default()));
    assert!(msg.contains("not on the surface"), "{msg}");
    let wall_side = [[0.0, 0.0, 0.0], GRASP[1], GRASP[2]];
    let msg = sim_message(prepare(
        &wall_side,
        &HybridTask::default(),
        &Hand::default(),
    ));
    assert!(msg.contains("wall-side face"), "{msg}");
    let two = [GRASP[0], GRASP[1]];
    let msg = sim_message(prepare(&two, &HybridTask::default(), &Hand::default()));
    assert!(msg.contains("3 fingers"), "{msg}");
}

#[test]
fn friction_coefficient_must_be_positive() {
    for mu in [0.0, -0.3, f64::NAN] {
        let msg = sim_message(Hand::builder().finger_friction(mu).build());
        assert!(
            msg.contains("finger friction coefficient must be > 0"),
            "{msg}"
        );
        let msg = sim_message(Hand::builder().wall_friction(mu).build());
        assert!(
            msg.contains("wall friction coefficient must be > 0"),
            "{msg}"
        );
    }
}

#[test]
fn physics_step_must_divide_the_control_period() {
    let msg = sim_message(Hand::builder().physics_step(3e-4).build());
    assert!(msg.contains("does not divide the control period"), "{msg}");
    let msg = sim_message(Hand::builder().physics_step(2e-3).build());
    assert!(msg.contains("does not divide"), "{msg}");
    // Exact divisors, also ones not representable exactly in binary, are fine.
    for dt in [1e-4, 5e-5, 2e-4, 1e-3 / 3.0] {
        assert!(Hand::builder().physics_step(dt).build().is_ok());
    }
}

#[test]
fn duration_must_be_positive() {
    for d in [0.0, -1.0, f64::INFINITY] {
        let msg = sim_message(HybridTask::builder().duration(d).build());
        assert!(msg.contains("duration"), "{msg}");
    }
}

#[test]
fn too_little_friction_for_any_internal_force_is_an_error() {
    let hand = Hand::builder().finger_friction(0.1).build().unwrap();
    let msg = sim_message(prepare(&GRASP, &HybridTask::default(), &hand));
    assert!(
        msg.contains("friction cone") && msg.contains("more friction"),
        "{msg}"
    );
}

#[test]
fn a_huge_duration_is_an_error_not_an_allocation_failure() {
    let task = HybridTask::builder()
        .speed(0.0)
        .duration(1e9)
        .build()
        .unwrap();
    let msg = sim_message(simulate(&GRASP, &task, &Hand::default()));
    assert!(msg.contains("samples"), "{msg}");
}

// ---------------------------------------------------------------- hands of 2 to 5 fingers

/// The middle of each of the default block's suggested regions for `fingers` fingers.
fn middles(fingers: usize) -> Vec<[f64; 3]> {
    default_regions(fingers)
        .unwrap()
        .iter()
        .map(|r| [0.5 * (r[0][0] + r[1][0]), 0.5 * (r[0][1] + r[1][1]), 0.0])
        .collect()
}

fn hand_of(fingers: usize) -> Hand {
    Hand::builder().fingers(fingers).build().unwrap()
}

/// Every element of `ko` is the seed's eq. (26) to 1e-9 of its largest.
fn assert_is_seed_stiffness(ko: &[[f64; 3]; 3]) {
    for (row, want_row) in ko.iter().zip(&SEED_STIFFNESS) {
        for (got, want) in row.iter().zip(want_row) {
            assert!((got - want).abs() < 1e-9 * 3000.0, "{ko:?}");
        }
    }
}

/// `|k|^2` over every stiffness.
fn norm2(k: &[f64]) -> f64 {
    k.iter().map(|x| x * x).sum()
}

#[test]
fn four_finger_hybrid_task_tracks_the_wall_force() {
    // The seed's Fig. 14 case: the hybrid task with a four-fingered hand on the default bar.
    let grasp = middles(4);
    let tr = simulate(&grasp, &HybridTask::default(), &hand_of(4)).unwrap();
    let m = &tr.metrics;
    println!(
        "four fingers: wall force mean {:.4} N, RMS error {:.4} N, x RMS error {:.3e} m",
        m.wall_force_mean, m.wall_force_rms_error, m.x_rms_error
    );
    assert_eq!(tr.fingers, 4);
    assert_eq!(tr.contact_forces.len(), tr.len() * 4 * 2);
    assert_eq!(tr.joint_angles.len(), tr.len() * 8);
    assert_eq!(tr.setup.bases.len(), 4);
    assert!((m.wall_force_mean - 3.0).abs() < 0.1, "{m:?}");
    assert!(m.wall_force_rms_error < 0.1, "{m:?}");
    assert!(m.x_rms_error < 1e-3, "{m:?}");
    assert!(m.max_friction_cone_use < 1.0, "{m:?}");
    // Internal forces cancel in x, y and moment; the grasp realises K_o.
    let f = &tr.setup.internal_forces;
    let p = &tr.setup.contact_points;
    let sum = |g: &dyn Fn(usize) -> f64| (0..4).map(g).sum::<f64>();
    assert!(sum(&|j| f[j][0]).abs() < 1e-9 && sum(&|j| f[j][1]).abs() < 1e-9);
    assert!(sum(&|j| p[j][0] * f[j][1] - p[j][1] * f[j][0]).abs() < 1e-9);
    assert_is_seed_stiffness(&tr.setup.achieved_stiffness);
}

#[test]
fn three_default_fingers_are_the_seed_hand() {
    // fingers(3) is the default hand, bit for bit.
    let a = simulate(&GRASP, &HybridTask::default(), &hand_of(3)).unwrap();
    assert_eq!(&a, default_run());
}

#[test]
fn rifds_of_four_and_five_fingers_is_least_norm_over_the_null_space() {
    for fingers in [4, 5] {
        let mut grasp = middles(4);
        if fingers == 5 {
            grasp.push([0.02, -0.16, 0.0]);
        }
        let k = rifds(&grasp, &SEED_STIFFNESS).unwrap();
        let kv: Vec<f64> = k.iter().flatten().copied().collect();
        let floor = STIFFNESS_FLOOR * 600.0;
        assert!(kv.iter().all(|&v| v >= floor - 1e-7), "{kv:?}");
        assert_is_seed_stiffness(&operational_stiffness(&grasp, &k));
        // The null space of B from its Gram matrix's eigenvectors (independent of the SVD
        // the implementation uses): no feasible step along it shortens k.
        let n = 2 * fingers;
        let b = stiffness_matrix(&grasp, Dim::Planar);
        let eig = (b.transpose() * &b).symmetric_eigen();
        let top = eig.eigenvalues.amax();
        let null: Vec<Vec<f64>> = (0..n)
            .filter(|&i| eig.eigenvalues[i].abs() < 1e-12 * top)
            .map(|i| eig.eigenvectors.column(i).iter().copied().collect())
            .collect();
        assert_eq!(null.len(), n - 5);
        let mut seed = 7u64;
        let mut unit = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let mut feasible_steps = 0;
        for _ in 0..2000 {
            let coef: Vec<f64> = null.iter().map(|_| unit()).collect();
            let eps = 10f64.powf(3.0 * unit());
            let moved: Vec<f64> = (0..n)
                .map(|i| kv[i] + eps * (0..null.len()).map(|d| coef[d] * null[d][i]).sum::<f64>())
                .collect();
            if moved.iter().all(|&v| v >= floor) {
                feasible_steps += 1;
                assert!(
                    norm2(&moved) >= norm2(&kv) - 1e-6,
                    "{fingers} fingers: {moved:?}"
                );
            }
        }
        assert!(
            feasible_steps > 0,
            "{fingers} fingers: no feasible step tried"
        );
    }
}

#[test]
fn four_finger_regions_all_admit_the_seed_stiffness() {
    let regions = default_regions(4).unwrap();
    let lerp = |r: &[[f64; 3]; 2], t: f64| {
        [
            r[0][0] + (r[1][0] - r[0][0]) * t,
            r[0][1] + (r[1][1] - r[0][1]) * t,
            0.0,
        ]
    };
    for i in 0..5usize.pow(4) {
        let g: Vec<[f64; 3]> = (0..4)
            .map(|j| lerp(&regions[j], ((i / 5usize.pow(j as u32)) % 5) as f64 / 4.0))
            .collect();
        let k = rifds(&g, &SEED_STIFFNESS).unwrap();
        let ko = operational_stiffness(&g, &k);
        assert!(
            (ko[2][2] - 18.0).abs() < 1e-6 && (ko[0][2] - 120.0).abs() < 1e-6,
            "{g:?}"
        );
    }
    assert!(default_regions(2).is_none() && default_regions(5).is_none());
}

#[test]
fn two_fingers_fit_k_o_as_closely_as_four_stiffnesses_can() {
    // Two fingers have four stiffnesses for K_o's five elements: the fit is reported, and
    // no other admissible k fits the row-scaled equations better (checked on a grid).
    let grasp = [[-0.02, -0.12, 0.0], [0.02, -0.12, 0.0]];
    let k = rifds(&grasp, &SEED_STIFFNESS).unwrap();
    assert_eq!(k.len(), 2);
    let b = stiffness_matrix(&grasp, Dim::Planar);
    let rhs = [3000.0, 600.0, 18.0, 120.0, 0.0];
    let residual = |k: &[f64]| -> f64 {
        (0..5)
            .map(|r| {
                let row: f64 = (0..4).map(|c| b[(r, c)] * b[(r, c)]).sum::<f64>().sqrt();
                let v: f64 = (0..4).map(|c| b[(r, c)] * k[c]).sum::<f64>() - rhs[r];
                (v / row).powi(2)
            })
            .sum()
    };
    let kv: Vec<f64> = k.iter().flatten().copied().collect();
    let best = residual(&kv);
    for i in 0..4 {
        for d in [-1.0, -1e-2, 1e-2, 1.0] {
            let mut moved = kv.clone();
            moved[i] += d;
            if moved[i] >= STIFFNESS_FLOOR * 600.0 {
                assert!(residual(&moved) >= best - 1e-9, "{moved:?}");
            }
        }
    }
    let tr = simulate(&grasp, &HybridTask::default(), &hand_of(2)).unwrap();
    assert_eq!(tr.setup.fingertip_stiffness, k);
    assert_eq!(
        tr.setup.achieved_stiffness,
        operational_stiffness(&grasp, &k)
    );
}

#[test]
fn finger_counts_outside_two_to_five_are_refused() {
    for n in [0, 1, 6] {
        let e = sim_message(Hand::builder().fingers(n).build());
        assert!(
            e.contains("2 to MAX_EMULATED_FINGERS = 5") && e.contains(&format!("fingers = {n}")),
            "{e}"
        );
    }
    let e = sim_message(Hand::builder().fingers(4).bases(&[[0.0, 0.0]; 3]).build());
    assert!(e.contains("4 fingers, 3 bases"), "{e}");
    let e = sim_message(simulate(&GRASP, &HybridTask::default(), &hand_of(4)));
    assert!(
        e.contains("has 4 fingers") && e.contains("3 positions"),
        "{e}"
    );
    let e = sim_message(rifds(&GRASP[..1], &SEED_STIFFNESS));
    assert!(e.contains("1 positions"), "{e}");
}
