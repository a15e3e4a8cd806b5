//! Hand-derived cases of the classical grasp quality measures.
//!
//! The planar derivation used throughout: `n` contacts evenly on a disc of radius `R` with
//! inward normals `n_i`, friction `mu`, torque scale `s`. With `t_i` the normal turned by +90
//! degrees, `p_i = -R n_i`, so `p_i x n_i = 0` and `p_i x t_i = -R`: the two cone-edge
//! wrenches of contact `i` are `(n_i + mu t_i, -h)` and `(n_i - mu t_i, +h)`, `h = mu R s`.
//! Their forces have length `r = sqrt(1 + mu^2)` at angles `phi_i +- a`, `a = atan(mu)`.
//! The L1 wrench space is the hull of two regular `n`-gons (circumradius `r`) at torques
//! `-h` and `+h`, turned by `2a` against each other: its top and bottom faces lie at
//! distance `h`; a side face holds an edge of one `n`-gon (at distance `x1 = r cos(pi / n)`
//! from the torque axis, along the edge's normal) and the vertex of the other `n`-gon
//! nearest that normal (at `x2 = r cos(2a - pi / n)` along it), so in the plane of that normal
//! and the torque axis it is the line through `(x1, h)` and `(x2, -h)`, at distance
//! `h (x1 + x2) / sqrt((x2 - x1)^2 + 4 h^2)` from the origin. Epsilon is the smaller of the
//! two. Frictionless, the `n` wrenches `(n_i, 0)` have no torque: the set is flat.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use graspcore::measures::{evaluate, Measure, MeasureParams, MEASURES};
use graspcore::Dim;
use std::f64::consts::PI;

fn disc(n: usize, radius: f64) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let pos: Vec<[f64; 3]> = (0..n)
        .map(|k| {
            let a = 2.0 * PI * k as f64 / n as f64;
            [radius * a.cos(), radius * a.sin(), 0.0]
        })
        .collect();
    let nrm = pos
        .iter()
        .map(|p| [-p[0] / radius, -p[1] / radius, 0.0])
        .collect();
    (pos, nrm)
}

fn one(pos: &[[f64; 3]], nrm: &[[f64; 3]], dim: Dim, params: &MeasureParams) -> Vec<f64> {
    evaluate(pos, Some(nrm), pos.len(), dim, params, &MEASURES, Some(1))
        .unwrap()
        .into_iter()
        .map(|c| c[0])
        .collect()
}

/// The hand-derived L1 epsilon of `n` contacts on a disc (module docs).
fn disc_epsilon(n: usize, mu: f64, radius: f64, s: f64) -> f64 {
    let h = mu * radius * s;
    let r = (1.0 + mu * mu).sqrt();
    let a = mu.atan();
    let x1 = r * (PI / n as f64).cos();
    let x2 = r * (2.0 * a - PI / n as f64).cos();
    let side = h * (x1 + x2) / ((x2 - x1).powi(2) + 4.0 * h * h).sqrt();
    h.min(side)
}

#[test]
fn three_frictionless_contacts_on_a_disc_are_not_force_closure() {
    let (pos, nrm) = disc(3, 0.05);
    let v = one(
        &pos,
        &nrm,
        Dim::Planar,
        &MeasureParams::new(20.0).friction(0.0),
    );
    assert_eq!(v[Measure::ForceClosure as usize], 0.0);
    assert_eq!(v[Measure::EpsilonL1 as usize], 0.0);
    assert_eq!(v[Measure::EpsilonLinf as usize], 0.0);
    assert_eq!(v[Measure::GwsVolume as usize], 0.0);
}

#[test]
fn three_contacts_with_friction_on_a_disc_are_force_closure() {
    // mu = 0.5, R s = 1: the top and bottom faces (h = 0.5) are nearer than the sides
    // (0.7309...): epsilon = mu R s.
    let (pos, nrm) = disc(3, 0.05);
    let v = one(
        &pos,
        &nrm,
        Dim::Planar,
        &MeasureParams::new(20.0).friction(0.5),
    );
    assert_eq!(v[Measure::ForceClosure as usize], 1.0);
    assert!((v[Measure::EpsilonL1 as usize] - 0.5).abs() < 1e-12);
    assert!((disc_epsilon(3, 0.5, 0.05, 20.0) - 0.5).abs() < 1e-15);
    // R s = 4: h = 2, the side faces decide: 2 * 1.669.. / sqrt(0.551..^2 + 16) = 0.8267..
    let v = one(
        &pos,
        &nrm,
        Dim::Planar,
        &MeasureParams::new(80.0).friction(0.5),
    );
    let want = disc_epsilon(3, 0.5, 0.05, 80.0);
    assert!(want < 2.0 && (want - 0.826_70).abs() < 1e-5);
    assert!((v[Measure::EpsilonL1 as usize] - want).abs() < 1e-12 * want);
    // the triangle's area, the centroid at the centre
    let area = 0.75 * 3f64.sqrt() * 0.05 * 0.05;
    assert!((v[Measure::PolygonArea as usize] - area).abs() < 1e-15);
    assert!(v[Measure::CentroidDistance as usize] < 1e-15);
}

#[test]
fn square_of_four_contacts() {
    let (pos, nrm) = disc(4, 1.0);
    // frictionless: (n_i, 0) only, no torque -> flat
    let v = one(
        &pos,
        &nrm,
        Dim::Planar,
        &MeasureParams::new(1.0).friction(0.0),
    );
    assert_eq!(v[Measure::ForceClosure as usize], 0.0);
    assert_eq!(v[Measure::EpsilonL1 as usize], 0.0);
    for (mu, s) in [(0.5, 1.0), (0.3, 3.0), (0.8, 0.25)] {
        let v = one(&pos, &nrm, Dim::Planar, &MeasureParams::new(s).friction(mu));
        let want = disc_epsilon(4, mu, 1.0, s);
        assert_eq!(v[Measure::ForceClosure as usize], 1.0);
        assert!((v[Measure::EpsilonL1 as usize] - want).abs() < 1e-12 * want);
        // L-infinity: the sum of the segments (n_i, 0) + l (mu t_i, -h) is a zonotope
        // centred at 0 (sum n_i = 0) with generators (mu, 0, -h), (0, mu, -h), (-mu, 0, -h),
        // (0, -mu, -h) in the (t_1, t_2, torque) frame. Facet normals: of opposite pairs
        // (+-t_2 or +-t_1: support 2 mu) and of adjacent pairs ((h mu, h mu, mu^2), support
        // 4 h mu^2 / (mu sqrt(2 h^2 + mu^2))).
        let h = mu * s;
        let want = (2.0 * mu).min(4.0 * h * mu / (2.0 * h * h + mu * mu).sqrt());
        assert!((v[Measure::EpsilonLinf as usize] - want).abs() < 1e-12 * want);
        // L1 hull: two squares of circumradius r at +-h, turned by 2a: volume of the
        // antiprism-like body = 2h * (A_bottom + A_top + 4 A_mid) / 6 (prismatoid formula),
        // A = 2 r^2 for both squares, A_mid = area of the octagon halfway between.
        let r = (1.0 + mu * mu).sqrt();
        let a = mu.atan();
        let mid: Vec<[f64; 2]> = (0..4)
            .flat_map(|k| {
                let phi = PI + PI / 2.0 * k as f64;
                let b = [r * (phi + a).cos(), r * (phi + a).sin()];
                let t = [r * (phi - a).cos(), r * (phi - a).sin()];
                let t2 = [
                    r * (phi + PI / 2.0 - a).cos(),
                    r * (phi + PI / 2.0 - a).sin(),
                ];
                // midpoints of the side edges bottom(k)-top(k) and bottom(k)-top(k+1)
                [
                    [(b[0] + t[0]) / 2.0, (b[1] + t[1]) / 2.0],
                    [(b[0] + t2[0]) / 2.0, (b[1] + t2[1]) / 2.0],
                ]
            })
            .collect();
        let mut mid_area = 0.0;
        let mut ordered = mid.clone();
        ordered.sort_by(|p, q| p[1].atan2(p[0]).total_cmp(&q[1].atan2(q[0])));
        for i in 0..ordered.len() {
            let (p, q) = (ordered[i], ordered[(i + 1) % ordered.len()]);
            mid_area += 0.5 * (p[0] * q[1] - p[1] * q[0]);
        }
        let vol = 2.0 * h * (4.0 * r * r + 4.0 * mid_area) / 6.0;
        let got = v[Measure::GwsVolume as usize];
        assert!((got - vol).abs() < 1e-12 * vol, "{got} vs {vol}");
        // the square's area 2 R^2
        assert!((v[Measure::PolygonArea as usize] - 2.0).abs() < 1e-14);
    }
}

#[test]
fn singular_values_of_g() {
    // planar square of side sqrt(2) (R = 1): G^T G = diag(4, 4, 4 R^2) -> all sigma = 2
    let (pos, nrm) = disc(4, 1.0);
    let v = one(&pos, &nrm, Dim::Planar, &MeasureParams::new(1.0));
    assert!((v[Measure::MinSingular as usize] - 2.0).abs() < 1e-14);
    assert!((v[Measure::EllipsoidVolume as usize] - 8.0).abs() < 1e-13);
    // coincident contacts: G is singular, min_singular and the volume are exactly 0
    let p = vec![[0.1, 0.0, 0.0]; 2];
    let n = vec![[-1.0, 0.0, 0.0]; 2];
    let v = one(&p, &n, Dim::Planar, &MeasureParams::new(1.0));
    assert_eq!(v[Measure::MinSingular as usize], 0.0);
    assert_eq!(v[Measure::EllipsoidVolume as usize], 0.0);
    assert_eq!(v[Measure::PolygonArea as usize], 0.0);
}

#[test]
fn degenerate_wrench_sets_are_flat_not_failures() {
    // spatial, zero friction: 4 wrenches in R^6
    let pos = vec![
        [0.04, 0.0, 0.0],
        [0.0, 0.03, 0.0],
        [-0.04, 0.0, 0.0],
        [0.0, -0.03, 0.0],
    ];
    let nrm = vec![
        [-1.0, 0.0, 0.0],
        [0.0, -1.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
    ];
    let v = one(
        &pos,
        &nrm,
        Dim::Spatial,
        &MeasureParams::new(25.0).friction(0.0),
    );
    for m in [
        Measure::ForceClosure,
        Measure::EpsilonL1,
        Measure::EpsilonLinf,
        Measure::GwsVolume,
    ] {
        assert_eq!(v[m as usize], 0.0, "{}", m.name());
    }
    // with friction, four contacts around a box's equator are force closure
    let v = one(
        &pos,
        &nrm,
        Dim::Spatial,
        &MeasureParams::new(25.0).friction(0.5),
    );
    assert_eq!(v[Measure::ForceClosure as usize], 1.0);
    assert!(v[Measure::EpsilonL1 as usize] > 0.0 && v[Measure::GwsVolume as usize] > 0.0);
    // the rhombus in finger order: area 2 * 0.04 * 0.03
    assert!((v[Measure::PolygonArea as usize] - 0.0024).abs() < 1e-15);
    // in the other order the polygon crosses itself and its vector area cancels
    let bow = [pos[0], pos[2], pos[1], pos[3]];
    let nb = [nrm[0], nrm[2], nrm[1], nrm[3]];
    let v = one(&bow, &nb, Dim::Spatial, &MeasureParams::new(25.0));
    assert!(v[Measure::PolygonArea as usize].abs() < 1e-18);
    // three contacts on one line with parallel normals, frictionless: flat wrenches
    let pos = vec![[0.0, -0.1, 0.0], [0.01, -0.1, 0.0], [0.02, -0.1, 0.0]];
    let nrm = vec![[0.0, 1.0, 0.0]; 3];
    let v = one(
        &pos,
        &nrm,
        Dim::Planar,
        &MeasureParams::new(10.0).friction(0.0),
    );
    assert_eq!(v[Measure::ForceClosure as usize], 0.0);
    assert_eq!(v[Measure::GwsVolume as usize], 0.0);
    // with friction every edge force still has f_y = 1: the wrenches lie on that plane
    let v = one(
        &pos,
        &nrm,
        Dim::Planar,
        &MeasureParams::new(10.0).friction(0.5),
    );
    assert_eq!(v[Measure::ForceClosure as usize], 0.0);
    assert_eq!(v[Measure::EpsilonL1 as usize], 0.0);
    assert_eq!(v[Measure::GwsVolume as usize], 0.0);
    // tilt one normal: full-dimensional, but every force pushes up, the origin is outside
    let mut tilted = nrm.clone();
    tilted[0] = [0.6, 0.8, 0.0];
    let v = one(
        &pos,
        &tilted,
        Dim::Planar,
        &MeasureParams::new(10.0).friction(0.5),
    );
    assert_eq!(v[Measure::ForceClosure as usize], 0.0);
    assert_eq!(v[Measure::EpsilonL1 as usize], 0.0);
    assert!(v[Measure::GwsVolume as usize] > 0.0);
}

#[test]
fn bad_input_is_an_error() {
    let (pos, nrm) = disc(3, 0.05);
    let p = MeasureParams::new(1.0);
    assert!(evaluate(&pos, None, 3, Dim::Planar, &p, &[Measure::EpsilonL1], None).is_err());
    // measures without normals are fine without them
    assert!(evaluate(
        &pos,
        None,
        3,
        Dim::Planar,
        &p,
        &[Measure::PolygonArea],
        None
    )
    .is_ok());
    let bad = vec![[2.0, 0.0, 0.0]; 3];
    assert!(evaluate(&pos, Some(&bad), 3, Dim::Planar, &p, &MEASURES, None).is_err());
    assert!(evaluate(&pos, Some(&nrm), 2, Dim::Planar, &p, &MEASURES, None).is_err());
    for bad in [
        MeasureParams::new(0.0),
        MeasureParams::new(1.0).friction(-0.1),
        MeasureParams::new(1.0).cone_edges(2),
    ] {
        assert!(evaluate(&pos, Some(&nrm), 3, Dim::Planar, &bad, &MEASURES, None).is_err());
    }
    assert!(Measure::from_name("epsilon").is_err());
    assert_eq!(
        Measure::from_name("gws_volume").unwrap(),
        Measure::GwsVolume
    );
}
