//! Plans of tasks with classical measures (the one search engine's terms): equal to a
//! materialized evaluation of every candidate, pruned or not, independent of the thread
//! count and of any cut into ranges, and with the indices' one power rule.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use graspcore::measures::{default_torque_scale, evaluate, Measure, MeasureParams, MeasuredTask};
use graspcore::model::composite::CONSTANT_RTOL;
use graspcore::search::shards::{assemble_with, summary_in_range, top_in_range_with};
use graspcore::search::{plan_with_measures, Keep, MeasuredBounds, Plan, SearchOptions, Silent};
use graspcore::{
    idx, Bounds, ContactModel, Dim, GraspError, Problem, Region, Scorer, Segment, Task, DIRECTIONS,
    N_INDICES,
};

mod common;
use common::seg;

const CONSTANT: f64 = CONSTANT_RTOL;

fn planar_problem(overlap: bool) -> Problem {
    // The third segment touches the first one's end when `overlap`: some candidates coincide.
    let third = if overlap {
        seg([-0.03, -0.07], [0.02, -0.1])
    } else {
        seg([-0.02, -0.1], [0.02, -0.1])
    };
    Problem::new(
        Dim::Planar,
        vec![
            seg([-0.03, -0.07], [-0.03, -0.03]),
            seg([0.03, -0.07], [0.03, -0.04]),
            third,
        ],
        vec![9, 8, 10],
    )
    .unwrap()
}

fn spatial_problem() -> Problem {
    let s = |a: [f64; 3], b: [f64; 3], n: [f64; 3]| {
        let mut g = Segment::new(a, b);
        g.normal = Some(n);
        Region::Segment(g)
    };
    Problem::new(
        Dim::Spatial,
        vec![
            s([0.05, -0.01, 0.0], [0.05, 0.01, 0.0], [-1.0, 0.0, 0.0]),
            s([-0.05, -0.01, 0.01], [-0.05, 0.01, 0.0], [1.0, 0.0, 0.0]),
            s([-0.01, 0.05, 0.0], [0.01, 0.05, 0.01], [0.0, -1.0, 0.0]),
        ],
        vec![5, 6, 4],
    )
    .unwrap()
    .with_contact(ContactModel::SoftFinger)
    .unwrap()
}

/// Every candidate evaluated, spelled out: a keep=all index search, the measures of every
/// scored candidate, normalization over the kept ones, `min(norm ^ w)` by the one power rule
/// ([`Scorer::power`]), sort.
fn reference(
    problem: &Problem,
    task: &MeasuredTask,
    weights: &[f64],
    measures: &[(Measure, f64)],
    rfc: bool,
) -> Vec<(f64, u64)> {
    let base = graspcore::plan(
        problem,
        &Task::new(&[1.0; 5]).unwrap(),
        &SearchOptions::default().keep(Keep::All),
        &Silent,
    )
    .unwrap();
    let all = base.all.unwrap();
    let count = base.count as usize;
    let nf = problem.fingers();
    let which = task.wanted();
    let planar = problem.dim() == Dim::Planar;
    let sampled: Vec<Vec<[f64; 3]>> = problem
        .regions()
        .iter()
        .zip(problem.samples())
        .map(|(r, &n)| r.sample(n).unwrap())
        .collect();
    let normals: Vec<Vec<[f64; 3]>> = problem
        .regions()
        .iter()
        .zip(problem.samples())
        .map(|(r, &n)| r.normals(n, planar).unwrap().unwrap())
        .collect();
    let counts = problem.sample_counts();
    let scored: Vec<usize> = (0..count)
        .filter(|&i| !all.raw[i * N_INDICES + idx::UNCERTAINTY].is_nan())
        .collect();
    let mut pos = Vec::new();
    let mut nrm = Vec::new();
    for &i in &scored {
        let mut rest = i;
        let mut digits = vec![0; nf];
        for f in (0..nf).rev() {
            digits[f] = rest % counts[f];
            rest /= counts[f];
        }
        for f in 0..nf {
            pos.push(sampled[f][digits[f]]);
            nrm.push(normals[f][digits[f]]);
        }
    }
    let params = MeasureParams::new(default_torque_scale(problem))
        .friction(0.5)
        .contact(problem.contact());
    let need = graspcore::measures::measures_need_normals(&which, problem.contact());
    let nrm = need.then_some(nrm);
    let vals = evaluate(
        &pos,
        nrm.as_deref(),
        nf,
        problem.dim(),
        &params,
        &which,
        Some(1),
    )
    .unwrap();
    let fc = which.iter().position(|&m| m == Measure::ForceClosure);
    let kept: Vec<usize> = (0..scored.len())
        .filter(|&j| !rfc || vals[fc.unwrap()][j] == 1.0)
        .collect();
    let norm = |col: &dyn Fn(usize) -> f64, maximize: bool| -> Vec<f64> {
        let fin: Vec<f64> = kept
            .iter()
            .map(|&j| col(j))
            .filter(|v| v.is_finite())
            .collect();
        let lo = fin.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = fin.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let span = if hi - lo > CONSTANT * hi.abs().max(lo.abs()) {
            hi - lo
        } else {
            0.0
        };
        kept.iter()
            .map(|&j| {
                let v = col(j);
                if !v.is_finite() {
                    0.0
                } else if span == 0.0 {
                    1.0
                } else if maximize {
                    (v - lo) / span
                } else {
                    (hi - v) / span
                }
            })
            .collect()
    };
    let mut comp = vec![f64::INFINITY; kept.len()];
    for k in 0..N_INDICES {
        if weights[k] > 0.0 && !(k == idx::STABILITY && nf < 3) {
            let maximize = DIRECTIONS[k] == graspcore::Direction::Maximize;
            let n = norm(&|j| all.raw[scored[j] * N_INDICES + k], maximize);
            for (c, v) in comp.iter_mut().zip(n) {
                *c = c.min(Scorer::power(v, weights[k]));
            }
        }
    }
    for &(m, w) in measures {
        let slot = which.iter().position(|&x| x == m).unwrap();
        if w > 0.0 {
            let maximize = m.direction() == graspcore::Direction::Maximize;
            let n = norm(&|j| vals[slot][j], maximize);
            for (c, v) in comp.iter_mut().zip(n) {
                *c = c.min(Scorer::power(v, w));
            }
        }
    }
    let mut out: Vec<(f64, u64)> = kept
        .iter()
        .zip(comp)
        .map(|(&j, c)| (c, scored[j] as u64))
        .collect();
    out.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    out
}

fn plan_pruned(
    problem: &Problem,
    task: &MeasuredTask,
    keep: Keep,
    threads: usize,
    prune: bool,
) -> Plan {
    let opts = SearchOptions::default()
        .keep(keep)
        .top(12)
        .threads(Some(threads))
        .prune(prune);
    plan_with_measures(problem, task, &opts, &Silent).unwrap()
}

fn plan(problem: &Problem, task: &MeasuredTask, keep: Keep, threads: usize) -> Plan {
    plan_pruned(problem, task, keep, threads, true)
}

fn ranked(p: &Plan) -> Vec<(f64, u64)> {
    p.top.iter().map(|c| (c.composite, c.index)).collect()
}

/// A problem, index weights, measure weights, force closure required.
type Case = (Problem, Vec<f64>, Vec<(Measure, f64)>, bool);

fn cases() -> Vec<Case> {
    vec![
        (
            planar_problem(false),
            vec![1.0, 1.5, 1.0, 1.0, 1.0],
            vec![(Measure::MinSingular, 1.0), (Measure::PolygonArea, 2.0)],
            false,
        ),
        (
            planar_problem(true),
            vec![0.0, 0.5, 0.0, 3.0, 0.0],
            vec![(Measure::EpsilonL1, 0.5), (Measure::CentroidDistance, 1.5)],
            true,
        ),
        (
            planar_problem(false),
            vec![0.0; 5],
            vec![(Measure::GwsVolume, 1.0), (Measure::EpsilonLinf, 0.0)],
            false,
        ),
        (
            spatial_problem(),
            vec![1.0, 1.0, 6.0, 0.0, 1.0],
            vec![(Measure::EpsilonL1, 2.0), (Measure::EllipsoidVolume, 1.0)],
            true,
        ),
    ]
}

#[test]
fn streaming_plan_equals_a_materialized_evaluation() {
    for (problem, w, m, rfc) in cases() {
        let task = MeasuredTask::new(&w, &m)
            .unwrap()
            .require_force_closure(rfc);
        let want = reference(&problem, &task, &w, &m, rfc);
        let best = plan(&problem, &task, Keep::Best, 2);
        let all = plan(&problem, &task, Keep::All, 2);
        let n = want.len().min(12);
        assert_eq!(ranked(&best), want[..n].to_vec());
        assert_eq!(best.top, all.top);
        assert_eq!(best, plan_pruned(&problem, &task, Keep::Best, 2, false));
        assert_eq!(best.summary, all.summary);
        let a = all.all.as_ref().unwrap();
        for &(c, i) in &want {
            assert_eq!(a.composite[i as usize].to_bits(), c.to_bits());
        }
        let kept = a.composite.iter().filter(|c| !c.is_nan()).count();
        assert_eq!(kept, want.len());
        assert_eq!(
            best.summary.excluded + best.summary.not_force_closure + kept as u64,
            best.count
        );
    }
}

#[test]
fn thread_count_does_not_change_the_plan() {
    for (problem, w, m, rfc) in cases() {
        let task = MeasuredTask::new(&w, &m)
            .unwrap()
            .require_force_closure(rfc);
        let one = plan(&problem, &task, Keep::Best, 1);
        assert_eq!(one, plan(&problem, &task, Keep::Best, 3));
        let (a, b) = (
            plan(&problem, &task, Keep::All, 1),
            plan(&problem, &task, Keep::All, 2),
        );
        assert_eq!((&a.top, a.summary), (&b.top, b.summary));
        let (x, y) = (a.all.unwrap(), b.all.unwrap());
        let bits = |v: &[f64]| v.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
        for (u, v) in [
            (&x.raw, &y.raw),
            (&x.normalized, &y.normalized),
            (&x.composite, &y.composite),
            (&x.measures, &y.measures),
            (&x.measures_normalized, &y.measures_normalized),
        ] {
            assert_eq!(bits(u), bits(v));
        }
    }
}

#[test]
fn range_cuts_merge_to_the_same_plan() {
    for (problem, w, m, rfc) in cases() {
        let task = MeasuredTask::new(&w, &m)
            .unwrap()
            .require_force_closure(rfc);
        let local = plan(&problem, &task, Keep::Best, 2);
        let count = problem.candidate_count().unwrap();
        for cuts in [
            vec![0, count],
            vec![0, 1, 7, count / 2, count - 1, count],
            vec![0, count / 3, count / 3, count],
        ] {
            let ranges: Vec<(u64, u64)> = cuts.windows(2).map(|c| (c[0], c[1])).collect();
            let summary = ranges
                .iter()
                .rev()
                .map(|&(a, b)| {
                    summary_in_range(&problem, &task, &Bounds::default(), a, b, Some(1), &Silent)
                        .unwrap()
                })
                .fold(MeasuredBounds::default(), |x, y| x.merge(&y));
            assert_eq!(summary, local.summary);
            let tops: Vec<_> = ranges
                .iter()
                .map(|&(a, b)| {
                    top_in_range_with(
                        &problem,
                        &task,
                        &summary,
                        a,
                        b,
                        12,
                        f64::NEG_INFINITY,
                        Some(2),
                        &Silent,
                    )
                    .unwrap()
                })
                .collect();
            let assembled = assemble_with(
                &problem,
                &task,
                summary,
                tops.into_iter().map(|t| t.top).collect(),
                12,
            )
            .unwrap();
            assert_eq!(assembled, local);
        }
    }
}

#[test]
fn errors_keep_their_order() {
    let problem = planar_problem(false);
    // Frictionless cones: nothing is force closure.
    let none = MeasuredTask::new(&[1.0; 5], &[])
        .unwrap()
        .friction(0.0)
        .require_force_closure(true);
    let opts = SearchOptions::default();
    match plan_with_measures(&problem, &none, &opts, &Silent) {
        Err(GraspError::InvalidTask(m)) => assert!(m.contains("force closure"), "{m}"),
        other => panic!("{other:?}"),
    }
    // Only stability weighted on two fingers: nothing to rank by.
    let two = Problem::new(
        Dim::Planar,
        vec![
            seg([-0.03, -0.07], [-0.03, -0.03]),
            seg([0.03, -0.07], [0.03, -0.04]),
        ],
        vec![4, 4],
    )
    .unwrap();
    let stab =
        MeasuredTask::new(&[1.0, 0.0, 0.0, 0.0, 0.0], &[(Measure::PolygonArea, 0.0)]).unwrap();
    match plan_with_measures(&two, &stab, &opts, &Silent) {
        Err(GraspError::InvalidTask(m)) => assert!(m.contains("no index or measure"), "{m}"),
        other => panic!("{other:?}"),
    }
    assert!(MeasuredTask::new(&[0.0; 5], &[(Measure::PolygonArea, 0.0)]).is_err());
}

#[test]
fn one_normal_rule() {
    use graspcore::measures::measures_need_normals as need;
    let f = ContactModel::Frictionless;
    assert!(!need(&[Measure::PolygonArea, Measure::CentroidDistance], f));
    assert!(need(&[Measure::MinSingular], f));
    assert!(!need(&[Measure::MinSingular], ContactModel::PointFriction));
    assert!(need(&[Measure::ForceClosure], ContactModel::PointFriction));
    // A frictionless problem weighting only the polygon area plans without normals.
    let p = Problem::new(
        Dim::Planar,
        vec![
            seg([-0.03, -0.07], [-0.03, -0.03]),
            seg([0.03, -0.07], [0.03, -0.04]),
            seg([-0.02, -0.1], [0.02, -0.1]),
        ],
        vec![4, 4, 4],
    )
    .unwrap()
    .with_contact(f)
    .unwrap();
    let t = MeasuredTask::new(&[1.0; 5], &[(Measure::PolygonArea, 1.0)]).unwrap();
    assert!(plan_with_measures(&p, &t, &SearchOptions::default(), &Silent).is_ok());
    let pos = vec![[0.0, 0.1, 0.0], [0.1, 0.0, 0.0], [-0.1, 0.0, 0.0]];
    let params = MeasureParams::new(1.0).contact(f);
    assert!(evaluate(
        &pos,
        None,
        3,
        Dim::Planar,
        &params,
        &[Measure::PolygonArea],
        None
    )
    .is_ok());
}

#[test]
fn one_power_rule_for_indices_and_measures() {
    // The composite raises every normalized index and measure by one rule: itself for a
    // weight of 1, libm's powf otherwise (NumPy's `**` fast paths for 2 and 0.5 differ by an
    // ulp and are not used).
    for v in [0.0f64, 1e-300, 0.123_456_789, 0.3, 0.654_321_987_6, 1.0] {
        assert_eq!(Scorer::power(v, 1.0).to_bits(), v.to_bits());
        for w in [2.0, 0.5, 1.5] {
            assert_eq!(Scorer::power(v, w).to_bits(), v.powf(w).to_bits());
        }
    }
    // A measure of weight 0 is reported, and moves no composite: the same plan, bit for bit,
    // as the task of the indices alone.
    for problem in [planar_problem(false), planar_problem(true)] {
        let w = [1.0, 1.5, 2.0, 0.5, 1.0];
        let opts = SearchOptions::default().top(20);
        let alone = graspcore::plan(&problem, &Task::new(&w).unwrap(), &opts, &Silent).unwrap();
        let task = MeasuredTask::new(&w, &[(Measure::PolygonArea, 0.0)]).unwrap();
        let with = plan_with_measures(&problem, &task, &opts, &Silent).unwrap();
        assert_eq!(with.measures, vec![Measure::PolygonArea]);
        assert_eq!(alone.bounds, with.bounds);
        for (a, b) in alone.top.iter().zip(&with.top) {
            assert_eq!(
                (a.index, a.composite.to_bits()),
                (b.index, b.composite.to_bits())
            );
            assert_eq!(b.measures.len(), 1);
        }
    }
}
