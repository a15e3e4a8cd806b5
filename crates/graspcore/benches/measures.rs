//! Criterion benches of the classical measures (`cargo bench -p graspcore --bench measures`).
//!
//! Each bench evaluates a batch of 1000 random spatial grasps (contacts on a sphere of radius
//! 5 cm, inward normals tilted at random, friction 0.5, 8 cone edges) on one thread, so the
//! time per element is the time per grasp.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use graspcore::measures::{evaluate, Measure, MeasureParams};
use graspcore::Dim;
use std::hint::black_box;

fn grasps(nf: usize, count: usize) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let mut seed = 0x2545_F491_4F6C_DD1Du64;
    let mut rnd = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let unit = |v: [f64; 3]| {
        let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        [v[0] / l, v[1] / l, v[2] / l]
    };
    let (mut pos, mut nrm) = (Vec::new(), Vec::new());
    for _ in 0..nf * count {
        let d = unit([rnd(), rnd(), rnd()]);
        pos.push([0.05 * d[0], 0.05 * d[1], 0.05 * d[2]]);
        nrm.push(unit([
            -d[0] + 0.3 * rnd(),
            -d[1] + 0.3 * rnd(),
            -d[2] + 0.3 * rnd(),
        ]));
    }
    (pos, nrm)
}

fn bench(c: &mut Criterion) {
    let params = MeasureParams::new(20.0);
    let mut group = c.benchmark_group("measures");
    group.sample_size(10);
    group.throughput(Throughput::Elements(1000));
    for nf in [3, 4] {
        let (pos, nrm) = grasps(nf, 1000);
        for (name, which) in [
            ("epsilon_l1", vec![Measure::EpsilonL1]),
            ("epsilon_linf", vec![Measure::EpsilonLinf]),
            ("min_singular", vec![Measure::MinSingular]),
        ] {
            group.bench_function(format!("{name}/spatial_{nf}_contacts"), |b| {
                b.iter(|| {
                    evaluate(
                        black_box(&pos),
                        Some(&nrm),
                        nf,
                        Dim::Spatial,
                        &params,
                        &which,
                        Some(1),
                    )
                    .unwrap()
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
