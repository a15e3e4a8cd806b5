//! The planar fast kernel against the SVD reference, and search invariants.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::needless_range_loop)]

use graspcore::kernel::candidates::raw_indices;
use graspcore::model::indices::reference_raw;
use graspcore::{plan, Dim, Keep, Point, Problem, SearchOptions, Silent, Task};

mod common;
use common::{seg, Rng};

#[test]
fn fast_kernel_agrees_with_svd_reference() {
    let mut rng = Rng(0x9e3779b97f4a7c15);
    let mut worst = [0.0f64; 5];
    for t in 0..4000 {
        let nf = 3 + t % 4;
        let scale = 10f64.powf(rng.uniform(-1.0, 0.5));
        let p: Vec<Point> = (0..nf)
            .map(|_| {
                [
                    rng.uniform(-0.1, 0.1) * scale,
                    rng.uniform(-0.1, 0.1) * scale,
                    0.0,
                ]
            })
            .collect();
        let fast = raw_indices(&p, Dim::Planar, 0.0);
        let slow = reference_raw(&p, Dim::Planar, 0.0);
        for k in 0..5 {
            let rel = ((fast[k] - slow[k]) / slow[k]).abs();
            worst[k] = worst[k].max(if slow[k] == 0.0 { fast[k].abs() } else { rel });
        }
    }
    // The SVD reference itself is only good to about eps * kappa(B); the bound below is what
    // nalgebra's SVD reaches on these problems, the kernel is closer to the truth.
    for (k, w) in worst.iter().enumerate() {
        assert!(*w < 1e-9, "index {k}: worst relative difference {w:e}");
    }
}

#[test]
fn results_do_not_depend_on_thread_count() {
    let problem = Problem::new(
        Dim::Planar,
        vec![
            seg([-0.05, -0.03], [-0.05, 0.03]),
            seg([-0.03, 0.04], [0.03, 0.04]),
            seg([0.05, 0.03], [0.05, -0.03]),
        ],
        vec![41, 37, 43],
    )
    .unwrap();
    let task = Task::new(&[1.0, 2.0, 1.0, 0.5, 3.0]).unwrap();
    let base = SearchOptions::default().top(25).keep(Keep::All);
    let one = plan(&problem, &task, &base.clone().threads(Some(1)), &Silent).unwrap();
    let two = plan(&problem, &task, &base.clone().threads(Some(2)), &Silent).unwrap();
    let three = plan(&problem, &task, &base.threads(Some(3)), &Silent).unwrap();
    assert_eq!(one, two);
    assert_eq!(one, three);
    let best = plan(&problem, &task, &SearchOptions::default().top(25), &Silent).unwrap();
    assert_eq!(best.top, one.top);
    assert_eq!(best.bounds, one.bounds);
    // Keep::Best prunes (cells and exact work that provably cannot change the result);
    // Keep::All keeps and scores every candidate: the two agree exactly, for any thread
    // count.
    for threads in [1, 2] {
        let opts = SearchOptions::default().top(25).threads(Some(threads));
        let streamed = plan(&problem, &task, &opts, &Silent).unwrap();
        assert_eq!(streamed.top, one.top);
        assert_eq!(streamed.bounds, one.bounds);
        assert_eq!(streamed.excluded, one.excluded);
    }
}

#[test]
fn ranges_cut_anywhere_reassemble_the_local_plan() {
    use graspcore::search::shards::{assemble, bounds_in_range, top_in_range};
    // Two regions share an end point, so some candidates are excluded.
    let problem = Problem::new(
        Dim::Planar,
        vec![
            seg([-0.05, -0.03], [-0.05, 0.03]),
            seg([-0.05, 0.03], [0.03, 0.04]),
            seg([0.05, 0.03], [0.05, -0.03]),
            seg([0.03, -0.04], [-0.03, -0.04]),
        ],
        vec![9, 8, 7, 11],
    )
    .unwrap();
    let task = Task::new(&[1.0, 1.5, 1.0, 2.0, 1.0]).unwrap();
    let local = plan(&problem, &task, &SearchOptions::default().top(7), &Silent).unwrap();
    assert!(local.excluded > 0);
    let count = problem.candidate_count().unwrap();
    let cuts = [0, 1, 17, 500, 3001, count - 1, count];
    let mut bounds = graspcore::Bounds::default();
    let mut excluded = 0;
    for w in cuts.windows(2) {
        let rb = bounds_in_range(&problem, w[0], w[1], Some(1), &Silent).unwrap();
        bounds = bounds.merge(&rb.bounds);
        excluded += rb.excluded;
    }
    let mut tops = Vec::new();
    let mut scored = 0;
    for w in cuts.windows(2).rev() {
        let rt = top_in_range(&problem, &task, &bounds, w[0], w[1], 7, Some(2), &Silent).unwrap();
        scored += rt.scored;
        tops.push(rt.top);
    }
    assert_eq!(scored + excluded, count);
    let distributed = assemble(&problem, &task, bounds, excluded, tops, 7).unwrap();
    assert_eq!(distributed, local);
    assert!(bounds_in_range(&problem, 5, 4, None, &Silent).is_err());
    assert!(bounds_in_range(&problem, 0, count + 1, None, &Silent).is_err());
}

#[test]
fn secular_bounds_bracket_the_solution() {
    let mut rng = Rng(0x2545f4914f6cdd1d);
    let mut checked = 0;
    for t in 0..200000 {
        let nf = 3 + t % 4;
        let scale = 10f64.powf(rng.uniform(-2.5, 0.5));
        let x: Vec<f64> = (0..nf).map(|_| rng.uniform(-0.1, 0.1) * scale).collect();
        let y: Vec<f64> = (0..nf).map(|_| rng.uniform(-0.1, 0.1) * scale).collect();
        if let Some(sec) = graspcore::kernel::planar::stiffness_secular(&x, &y) {
            let (lo, hi) = sec.bounds();
            let v = sec.solve();
            assert!(lo <= v && v <= hi, "{lo} <= {v} <= {hi} for {x:?} {y:?}");
            checked += 1;
        }
    }
    assert!(checked > 190000);
}

#[test]
fn approximate_atan2_stays_within_its_stated_error() {
    use graspcore::model::indices::{approx_atan2_for_tests, APPROX_ATAN2_ERROR};
    let mut worst = 0.0f64;
    let n = 2_000_000;
    for i in 0..=n {
        let phi = std::f64::consts::PI * i as f64 / n as f64;
        for r in [1e-3, 1.0, 7.5] {
            let (y, x) = (r * phi.sin(), r * phi.cos());
            let e = (approx_atan2_for_tests(y.abs(), x) - y.abs().atan2(x)).abs();
            worst = worst.max(e);
        }
    }
    // The stated bound has a margin of at least 2x over the worst error on the grid.
    assert!(worst * 2.0 <= APPROX_ATAN2_ERROR, "worst error {worst:e}");
}
