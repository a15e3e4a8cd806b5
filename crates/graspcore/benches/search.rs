//! Criterion benches of the search (`cargo bench -p graspcore`).
//!
//! Each bench plans one problem end to end (both passes), pruned (the default) and visiting
//! every candidate (`prune(false)`); criterion reports the time per plan and, the group's
//! throughput being the candidate count, candidates per second directly.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::needless_range_loop)]

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use graspcore::{plan, Dim, Problem, Region, SearchOptions, Segment, Silent, Task};
use std::hint::black_box;

fn seg(a: [f64; 2], b: [f64; 2]) -> Region {
    Region::Segment(Segment::new([a[0], a[1], 0.0], [b[0], b[1], 0.0]))
}

fn peg(samples: usize) -> Problem {
    Problem::new(
        Dim::Planar,
        vec![
            seg([-0.03, -0.07], [-0.03, -0.03]),
            seg([0.03, -0.07], [0.03, -0.04]),
            seg([-0.02, -0.1], [0.02, -0.1]),
        ],
        vec![samples; 3],
    )
    .expect("valid problem")
}

fn four_finger(samples: usize) -> Problem {
    Problem::new(
        Dim::Planar,
        vec![
            seg([-0.05, -0.03], [-0.05, 0.03]),
            seg([-0.03, 0.04], [0.03, 0.04]),
            seg([0.05, 0.03], [0.05, -0.03]),
            seg([0.03, -0.04], [-0.03, -0.04]),
        ],
        vec![samples; 4],
    )
    .expect("valid problem")
}

fn seg3(a: [f64; 3], b: [f64; 3]) -> Region {
    Region::Segment(Segment::new(a, b))
}

/// Four segments on four faces of a 0.1 m cube (spatial, point contacts with friction).
fn spatial_four(samples: usize) -> Problem {
    Problem::new(
        Dim::Spatial,
        vec![
            seg3([-0.05, -0.03, -0.02], [-0.05, 0.031, 0.017]),
            seg3([0.05, -0.026, 0.02], [0.05, 0.03, -0.013]),
            seg3([-0.018, 0.05, -0.03], [0.024, 0.05, 0.029]),
            seg3([0.02, -0.05, -0.027], [-0.021, -0.05, 0.026]),
        ],
        vec![samples; 4],
    )
    .expect("valid problem")
}

fn bench(c: &mut Criterion) {
    let task = Task::new(&[1.0, 1.5, 1.0, 1.0, 1.0]).expect("valid task");
    let pruned = SearchOptions::default();
    let every = SearchOptions::default().prune(false);
    let mut group = c.benchmark_group("plan");
    group.sample_size(10);
    for (name, problem) in [
        ("planar3_101", peg(101)),
        ("planar4_31", four_finger(31)),
        ("spatial4_15", spatial_four(15)),
    ] {
        group.throughput(Throughput::Elements(
            problem.candidate_count().expect("count"),
        ));
        for (variant, opts) in [("pruned", &pruned), ("every_candidate", &every)] {
            group.bench_function(format!("{name}/{variant}"), |b| {
                b.iter(|| black_box(plan(&problem, &task, opts, &Silent).expect("plan")))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
