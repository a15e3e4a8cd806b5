//! No public core function panics, whatever it is given (docs/guarantees.md): property tests
//! over `Problem::new`, `Region::sample`, `plan`, `evaluate`, the measures, the
//! emulator's validation and the internal forces (`size_internal_forces`, `nnls`), with
//! extreme magnitudes, NaN, infinities and huge counts. Each
//! property runs a bounded number of cases (a few seconds in all); proptest prints the seed
//! of a failure, and `PROPTEST_CASES` raises the count.

use graspcore::emulator::{
    nnls, prepare, size_internal_forces, Hand, HybridTask, InternalForceProblem, InternalForceSpec,
};
use graspcore::measures::{self, Measure, MeasureParams, MeasuredTask, MEASURES};
use graspcore::model::geometry::MAX_REGION_SAMPLES;
use graspcore::search::{Keep, SearchOptions, Silent};
use graspcore::{
    plan, ContactModel, Dim, GraspError, Patch, PatchShape, Point, Problem, Region, Segment, Task,
};
use proptest::prelude::*;

/// Numbers a hostile caller might pass: ordinary ones, extremes, NaN and infinities.
fn number() -> impl Strategy<Value = f64> {
    prop_oneof![
        150 => -0.2f64..0.2,
        1 => Just(0.0),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(1e300),
        1 => Just(-1e155),
        1 => Just(1e80),
        1 => Just(1e6),
        1 => Just(1e-300),
        1 => Just(f64::MIN_POSITIVE),
    ]
}

fn point(dim: Dim) -> impl Strategy<Value = Point> {
    (number(), number(), number())
        .prop_map(move |(x, y, z)| [x, y, if dim == Dim::Planar { 0.0 } else { z }])
}

/// Sampling parameters: small ones, and counts past every limit (never one that would
/// really allocate gigabytes: a refused count allocates nothing).
fn count() -> impl Strategy<Value = usize> {
    prop_oneof![
        40 => 1usize..6,
        1 => Just(0usize),
        3 => prop::sample::select(vec![
            MAX_REGION_SAMPLES + 1,
            1usize << 34,
            1usize << 40,
            1usize << 61,
            usize::MAX,
        ]),
    ]
}

fn region(dim: Dim) -> impl Strategy<Value = Region> {
    let seg = (point(dim), point(dim)).prop_map(|(a, b)| Region::Segment(Segment::new(a, b)));
    let poly = prop::collection::vec(point(dim), 0..4).prop_map(Region::Polyline);
    let pts = prop::collection::vec(point(dim), 0..4).prop_map(|p| Region::Points {
        points: p,
        normals: None,
        reference: None,
    });
    let patch = (point(dim), point(dim), point(dim), any::<bool>()).prop_map(|(c, u, v, d)| {
        Region::from(Patch {
            centre: c,
            u,
            v,
            shape: if d {
                PatchShape::Disc
            } else {
                PatchShape::Rectangle
            },
            normal: None,
        })
    });
    prop_oneof![6 => seg, 1 => poly, 1 => pts, 1 => patch]
}

fn dim() -> impl Strategy<Value = Dim> {
    prop_oneof![Just(Dim::Planar), Just(Dim::Spatial)]
}

fn contact() -> impl Strategy<Value = ContactModel> {
    prop_oneof![
        Just(ContactModel::PointFriction),
        Just(ContactModel::Frictionless),
        Just(ContactModel::SoftFinger),
    ]
}

fn problem_input() -> impl Strategy<Value = (Dim, Vec<Region>, Vec<usize>, ContactModel)> {
    (
        dim(),
        prop_oneof![1 => 0usize..2, 8 => 2usize..5],
        prop::bool::weighted(0.05),
    )
        .prop_flat_map(|(d, nf, mismatch)| {
            (
                Just(d),
                prop::collection::vec(region(d), nf),
                prop::collection::vec(count(), if mismatch { nf + 1 } else { nf }),
                contact(),
            )
        })
}

static PLANNED: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
/// Hostile internal-force inputs that got through the checks to the solver.
static SIZED: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

fn config() -> ProptestConfig {
    ProptestConfig {
        cases: std::env::var("PROPTEST_CASES")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(512),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn region_sample_never_panics(d in dim(), r in dim().prop_flat_map(region), n in count()) {
        let _ = r.validate(n);
        if let Ok(pts) = r.sample(n) {
            prop_assert_eq!(pts.len(), r.sample_count(n));
        }
        let _ = r.normals(n, d == Dim::Planar);
        let _ = (r.centre(), r.half_extent(), r.bounding_box());
    }

    #[test]
    fn problem_plan_and_evaluate_never_panic(
        (d, regions, samples, model) in problem_input(),
        top in prop_oneof![Just(0usize), 1usize..4, Just(usize::MAX)],
        threads in prop_oneof![Just(None), Just(Some(0usize)), Just(Some(2)), Just(Some(100_000))],
        positions in prop::collection::vec(dim().prop_flat_map(point), 0..9),
    ) {
        let problem = match Problem::new(d, regions, samples).and_then(|p| p.with_contact(model)) {
            Ok(p) => p,
            Err(e) => {
                if std::env::var_os("HOSTILE_VERBOSE").is_some() {
                    eprintln!("refused: {e}");
                }
                return Ok(());
            }
        };
        let _ = graspcore::evaluate(&problem, &positions, Some(&positions), threads);
        if std::env::var_os("HOSTILE_VERBOSE").is_some() {
            eprintln!("planned {}", PLANNED.load(std::sync::atomic::Ordering::Relaxed));
        }
        // Plan only what is small enough to run in a test.
        if problem.candidate_count().is_ok_and(|c| c <= 2000) {
            PLANNED.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            let task = Task::new(&[1.0, 1.5, 1.0, 1.0, 1.0]).unwrap();
            for keep in [Keep::Best, Keep::All] {
                let options = SearchOptions::default().keep(keep).top(top).threads(threads);
                match plan(&problem, &task, &options, &Silent) {
                    Ok(p) => prop_assert!(p.top.len() <= top),
                    Err(GraspError::Interrupted) => prop_assert!(false, "not interrupted"),
                    Err(_) => {}
                }
            }
        }
    }

    #[test]
    fn measures_never_panic(
        d in dim(),
        friction in prop_oneof![number(), Just(1e300), 0.0f64..2.0],
        edges in prop_oneof![3usize..10, Just(0usize), Just(65), Just(300), Just(usize::MAX)],
        scale in prop_oneof![number(), Just(1e300), 0.1f64..10.0],
        centre in dim().prop_flat_map(point),
        fingers in 0usize..5,
        pos in prop::collection::vec(prop_oneof![3 => -0.1f64..0.1, 1 => number()], 0..15),
        which in prop::sample::subsequence(MEASURES.to_vec(), 0..=MEASURES.len()),
        threads in prop_oneof![Just(None), Just(Some(0usize)), Just(Some(1)), Just(Some(1_000_000))],
    ) {
        let c = d.coords();
        let positions: Vec<Point> = pos
            .chunks_exact(c)
            .map(|v| [v[0], v[1], if c == 3 { v[2] } else { 0.0 }])
            .collect();
        let normals: Vec<Point> = positions
            .iter()
            .map(|p| {
                let l = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
                [-p[0] / l, -p[1] / l, -p[2] / l]
            })
            .collect();
        let params = MeasureParams::new(scale)
            .friction(friction)
            .cone_edges(edges)
            .centre(centre);
        let which: Vec<Measure> = which;
        let _ = measures::evaluate(&positions, Some(&normals), fingers, d, &params, &which, threads);
        let _ = measures::evaluate(&positions, None, fingers, d, &params, &which, threads);
        let _ = MeasuredTask::new(&[1.0; 5], &[(Measure::EpsilonL1, 1.0)])
            .map(|t| t.friction(friction).cone_edges(edges).torque_scale(Some(scale)).validate());
    }

    #[test]
    fn emulator_validation_never_panics(
        step in prop_oneof![number(), Just(1e-9), Just(1e-4), Just(1e-3 / 3.0)],
        period in prop_oneof![number(), Just(1e-3)],
        duration in prop_oneof![number(), Just(200.0), Just(1e9), Just(43.0)],
        transient in prop_oneof![number(), Just(2.0), Just(50.0)],
        speed in prop_oneof![number(), Just(0.000417), Just(1e3)],
        grasp in prop::collection::vec(point(Dim::Planar), 0..5),
    ) {
        let hand = Hand::builder().physics_step(step).control_period(period).build();
        let task = HybridTask::builder()
            .duration(duration)
            .transient(transient)
            .speed(speed)
            .build();
        if let (Ok(hand), Ok(task)) = (&hand, &task) {
            prop_assert!(hand.substeps() <= graspcore::emulator::MAX_SUBSTEPS);
            let _ = prepare(&grasp, task, hand);
        }
        let _ = prepare(&grasp, &HybridTask::default(), &Hand::default());
    }

    #[test]
    fn internal_forces_never_panic(
        d in dim(),
        (positions, inward, loads) in (1usize..6, prop::bool::weighted(0.15)).prop_flat_map(|(nf, mismatch)| {
            let other = if mismatch { nf + 1 } else { nf };
            (
                prop::collection::vec(point(Dim::Spatial), nf),
                prop::collection::vec(point(Dim::Spatial), other),
                prop::collection::vec(prop::collection::vec(point(Dim::Spatial), nf), 0..4),
            )
        }),
        edges in prop_oneof![Just(8usize), 0usize..70],
        (mu, safety, normal) in (
            prop_oneof![number(), Just(0.5)],
            prop_oneof![number(), Just(2.0)],
            prop_oneof![number(), Just(0.5)],
        ),
        unit in prop::bool::weighted(0.8),
    ) {
        // Unit normals most of the time (the others as drawn), so that the solver runs too.
        let inward: Vec<Point> = if unit {
            inward
                .iter()
                .map(|n| {
                    let z = if d == Dim::Spatial { n[2] } else { 0.0 };
                    let len = (n[0] * n[0] + n[1] * n[1] + z * z).sqrt();
                    [n[0] / len, n[1] / len, z / len]
                })
                .collect()
        } else {
            inward
        };
        let problem = InternalForceProblem {
            dim: d,
            positions: &positions,
            inward: &inward,
            loads: &loads,
            cone_edges: edges,
        };
        let spec = InternalForceSpec { mu, cone_safety: safety, min_normal_force: normal };
        let sizing = size_internal_forces(&problem, &spec);
        if std::env::var_os("HOSTILE_VERBOSE").is_some() {
            if let Err(e) = &sizing {
                eprintln!("refused: {e}");
            }
        }
        if sizing.is_ok() {
            let sized = SIZED.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            if std::env::var_os("HOSTILE_VERBOSE").is_some() {
                eprintln!("sized {sized}");
            }
        }
        let flat: Vec<f64> = positions.iter().flatten().copied().collect();
        let rows = positions.len();
        let a = nalgebra::DMatrix::from_row_slice(rows, 3, &flat);
        let b = nalgebra::DVector::from_vec(inward.iter().map(|n| n[0]).collect());
        let _ = nnls(&a, &b);
    }
}
