//! Criterion bench of the hand emulator: the seed's 43 s hybrid experiment at the default
//! steps (1 ms control period, 0.1 ms physics step), with the real-time factor printed from
//! the same run.

use criterion::{criterion_group, criterion_main, Criterion};
use graspcore::emulator::{simulate, Hand, HybridTask};
use std::hint::black_box;
use std::time::Instant;

/// A grasp on the default block: two side fingers near the wall, one at the far end.
const GRASP: [[f64; 3]; 3] = [[-0.02, -0.01, 0.0], [0.02, -0.03, 0.0], [0.0, -0.24, 0.0]];

fn bench_simulate(c: &mut Criterion) {
    let task = HybridTask::default();
    let hand = Hand::default();
    // One timed run first, so the real-time factor sits next to criterion's figures.
    let start = Instant::now();
    let trace = match simulate(&GRASP, &task, &hand) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("simulate failed: {e}");
            return;
        }
    };
    let wall = start.elapsed().as_secs_f64();
    println!(
        "hybrid experiment: {:.1} s of task time in {:.3} s: real-time factor {:.0}x \
         ({} physics steps, {:.0} ns per step); mean wall force {:.4} N",
        task.duration(),
        wall,
        task.duration() / wall,
        trace.len() * hand.substeps(),
        wall * 1e9 / (trace.len() * hand.substeps()) as f64,
        trace.metrics.wall_force_mean
    );
    let mut group = c.benchmark_group("simulate");
    group.sample_size(10);
    group.bench_function("hybrid_43s_default_steps", |b| {
        b.iter(|| simulate(black_box(&GRASP), black_box(&task), black_box(&hand)))
    });
    group.finish();
}

criterion_group!(benches, bench_simulate);
criterion_main!(benches);
