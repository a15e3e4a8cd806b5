//! The seed's Section 4.1 (peg in hole): Tables 2 and 3 and both optima, to the printed digit.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::needless_range_loop)]

use graspcore::{plan, Dim, Keep, Problem, SearchOptions, Silent, Task};

mod common;
use common::seg;

fn peg(case: char) -> Problem {
    let (f1, f2) = match case {
        'a' => (-0.03, -0.04),
        _ => (-0.04, -0.05),
    };
    Problem::new(
        Dim::Planar,
        vec![
            seg([-0.03, -0.07], [-0.03, f1]),
            seg([0.03, -0.07], [0.03, f2]),
            seg([-0.02, -0.1], [0.02, -0.1]),
        ],
        vec![11; 3],
    )
    .unwrap()
}

fn task() -> Task {
    Task::new(&[1.0, 1.5, 1.0, 1.0, 1.0]).unwrap()
}

fn round3(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0
}

#[test]
fn fig6a_optimum_is_sample_1149() {
    let r = plan(&peg('a'), &task(), &SearchOptions::default(), &Silent).unwrap();
    let best = &r.top[0];
    assert_eq!(best.index, 1149);
    assert_eq!(r.count, 1331);
    assert_eq!(r.excluded, 0);
    let want = [[-0.03, -0.034], [0.03, -0.055], [0.0, -0.1]];
    for (p, w) in best.positions.iter().zip(want) {
        assert!(
            (p[0] - w[0]).abs() < 1e-12 && (p[1] - w[1]).abs() < 1e-12,
            "{p:?}"
        );
    }
    assert_eq!(round3(best.composite), 0.628);
}

#[test]
fn fig6b_optimum() {
    let r = plan(&peg('b'), &task(), &SearchOptions::default(), &Silent).unwrap();
    let want = [[-0.03, -0.043], [0.03, -0.06], [0.0, -0.1]];
    for (p, w) in r.top[0].positions.iter().zip(want) {
        assert!(
            (p[0] - w[0]).abs() < 1e-12 && (p[1] - w[1]).abs() < 1e-12,
            "{p:?}"
        );
    }
}

#[test]
fn tables_2_and_3() {
    let table3 = [
        [0.594, 0.600, 0.746, 0.671, 0.868],
        [0.647, 0.667, 0.755, 0.683, 0.831],
        [0.662, 0.733, 0.769, 0.698, 0.782],
        [0.682, 0.667, 0.785, 0.718, 0.723],
        [0.708, 0.600, 0.805, 0.743, 0.658],
    ];
    let table2 = [0.465, 0.544, 0.628, 0.544, 0.465];
    let opts = SearchOptions::default().keep(Keep::All);
    let r = plan(&peg('a'), &task(), &opts, &Silent).unwrap();
    let all = r.all.unwrap();
    for (row, j) in (3..=7).enumerate() {
        let idx = (9 * 11 + j) * 11 + 5;
        for k in 0..5 {
            assert_eq!(
                round3(all.normalized[idx * 5 + k]),
                table3[row][k],
                "row {row} index {k}"
            );
        }
        assert_eq!(round3(all.composite[idx]), table2[row], "row {row}");
    }
}
