//! The pruned search and the bracketed exhaustive one against the plan built from every
//! candidate's exact raw indices (`Keep::All`): the same plan, bit for bit, on random
//! problems of every dimension, contact model, region kind (segments, patches, point sets,
//! polylines, cylinder patches) and finger count, including
//! regions that overlap (coinciding contacts), point sets in no particular order, symmetric
//! shapes whose candidates tie, and ranges cut at arbitrary points.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::needless_range_loop)]

use graspcore::search::shards::{bounds_in_range, top_in_range};
use graspcore::{
    plan, ContactModel, Dim, Keep, Patch, PatchShape, Plan, Point, Problem, Region, SearchOptions,
    Segment, Silent, Task,
};

mod common;
use common::{seg, Rng};

fn point(rng: &mut Rng, dim: Dim, r: f64) -> Point {
    let z = if dim == Dim::Spatial {
        rng.uniform(-r, r)
    } else {
        0.0
    };
    [rng.uniform(-r, r), rng.uniform(-r, r), z]
}

/// A random region around the origin; `share` reuses an earlier region (overlap).
fn region(rng: &mut Rng, dim: Dim, model: ContactModel) -> Region {
    let a = point(rng, dim, 0.1);
    let b = point(rng, dim, 0.1);
    let normal = |rng: &mut Rng| {
        let mut n = point(rng, dim, 1.0);
        n[0] += 0.3; // never zero
        n
    };
    if rng.next() < 0.25 {
        // A point cloud in no particular order (a patch of a surface, as from a mesh),
        // some points repeated, with unit normals.
        let k = 3 + rng.pick(6);
        let centre = point(rng, dim, 0.08);
        let mut points: Vec<Point> = Vec::with_capacity(k);
        let mut normals = Vec::with_capacity(k);
        for _ in 0..k {
            let p = if !points.is_empty() && rng.next() < 0.15 {
                points[rng.pick(points.len())]
            } else {
                let d = point(rng, dim, 0.02);
                [centre[0] + d[0], centre[1] + d[1], centre[2] + d[2]]
            };
            points.push(p);
            let n = normal(rng);
            let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            normals.push([n[0] / len, n[1] / len, n[2] / len]);
        }
        return Region::Points {
            points,
            normals: Some(normals),
            reference: None,
        };
    }
    if dim == Dim::Spatial && rng.next() < 0.3 {
        // A disc or rectangle in a random plane, its axes perpendicular.
        let u = normal(rng);
        let w = point(rng, dim, 1.0);
        let v = [
            u[1] * w[2] - u[2] * w[1],
            u[2] * w[0] - u[0] * w[2],
            u[0] * w[1] - u[1] * w[0],
        ];
        let (su, sv) = (rng.uniform(0.01, 0.05), rng.uniform(0.01, 0.05));
        let nu = su / (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
        let nv = sv / (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt().max(1e-9);
        let shape = if rng.next() < 0.5 {
            PatchShape::Disc
        } else {
            PatchShape::Rectangle
        };
        return Region::from(Patch {
            centre: a,
            u: [u[0] * nu, u[1] * nu, u[2] * nu],
            v: [v[0] * nv, v[1] * nv, v[2] * nv],
            shape,
            normal: None,
        });
    }
    let seg = Segment::new(a, b);
    if model.needs_normals() && dim == Dim::Spatial {
        let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        // A normal perpendicular to the segment.
        let n = [d[1], -d[0], 0.0];
        let len = (n[0] * n[0] + n[1] * n[1]).sqrt();
        let n = if len == 0.0 {
            [1.0, 0.0, 0.0]
        } else {
            [n[0] / len, n[1] / len, 0.0]
        };
        return Region::Segment(seg.with_normal(n));
    }
    Region::Segment(seg)
}

fn random_problem(rng: &mut Rng, t: usize) -> (Problem, Task) {
    let spatial = t % 3 == 2;
    let dim = if spatial { Dim::Spatial } else { Dim::Planar };
    let model = if spatial {
        MODELS[rng.pick(3)]
    } else if rng.next() < 0.2 {
        ContactModel::Frictionless
    } else {
        ContactModel::PointFriction
    };
    let nf = 2 + rng.pick(if spatial { 3 } else { 4 });
    let mut regions: Vec<Region> = Vec::new();
    for f in 0..nf {
        if f > 0 && rng.next() < 0.2 {
            let j = rng.pick(f);
            regions.push(regions[j].clone());
        } else {
            regions.push(region(rng, dim, model));
        }
    }
    let mut n: usize = if spatial { 5 } else { [6, 9, 14][rng.pick(3)] };
    while n.pow(nf as u32) > 30_000 {
        n -= 1;
    }
    let problem = loop {
        let p = Problem::new(dim, regions.clone(), vec![n; nf])
            .unwrap()
            .with_contact(model)
            .unwrap();
        if n == 2 || p.candidate_count().unwrap() <= 30_000 {
            break p;
        }
        n -= 1;
    };
    let mut w = [0.0; 5];
    for k in 0..5 {
        w[k] = [0.0, 1.0, 1.0, 1.5, 2.0, 0.5][rng.pick(6)];
    }
    w[rng.pick(4) + 1] = 1.0;
    (problem, Task::new(&w).unwrap())
}

/// The three contact models, in the order the tests cycle through them.
const MODELS: [ContactModel; 3] = [
    ContactModel::PointFriction,
    ContactModel::Frictionless,
    ContactModel::SoftFinger,
];

/// Weights of the symmetric and the cylinder problems.
const WEIGHTS: [[f64; 5]; 3] = [
    [1.0; 5],
    [0.0, 1.0, 2.0, 1.0, 0.5],
    [1.0, 0.0, 0.0, 1.0, 1.0],
];

/// Rectangle patches centred on the faces of an axis-aligned box, or point sets on a
/// sphere with radial normals: symmetric shapes whose candidates tie exactly, on the bounds
/// and in the top list.
fn symmetric_problem(rng: &mut Rng, t: usize) -> (Problem, Task) {
    let model = MODELS[t % 3];
    let nf = 3 + rng.pick(2);
    let faces: [(Point, Point, Point); 4] = [
        ([0.04, 0.0, 0.0], [0.0, 0.02, 0.0], [0.0, 0.0, 0.02]),
        ([-0.04, 0.0, 0.0], [0.0, 0.02, 0.0], [0.0, 0.0, 0.02]),
        ([0.0, 0.03, 0.0], [0.02, 0.0, 0.0], [0.0, 0.0, 0.02]),
        ([0.0, -0.03, 0.0], [0.02, 0.0, 0.0], [0.0, 0.0, 0.02]),
    ];
    let regions: Vec<Region> = if t.is_multiple_of(2) {
        faces[..nf]
            .iter()
            .map(|&(centre, u, v)| {
                Region::from(Patch {
                    centre,
                    u,
                    v,
                    shape: PatchShape::Rectangle,
                    normal: None,
                })
            })
            .collect()
    } else {
        // Shuffled points of a 3 x 3 grid on each face of a sphere-like cube, radial normals.
        faces[..nf]
            .iter()
            .map(|&(c, u, v)| {
                let mut points = Vec::new();
                for a in [-1.0, 0.0, 1.0] {
                    for b in [-1.0, 0.0, 1.0] {
                        points.push([
                            c[0] + a * u[0] + b * v[0],
                            c[1] + a * u[1] + b * v[1],
                            c[2] + a * u[2] + b * v[2],
                        ]);
                    }
                }
                for i in (1..points.len()).rev() {
                    points.swap(i, rng.pick(i + 1));
                }
                let normals = points
                    .iter()
                    .map(|p: &Point| {
                        let l = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
                        [-p[0] / l, -p[1] / l, -p[2] / l]
                    })
                    .collect();
                Region::Points {
                    points,
                    normals: Some(normals),
                    reference: None,
                }
            })
            .collect()
    };
    let n = if nf == 3 { 5 } else { 3 };
    let problem = Problem::new(Dim::Spatial, regions, vec![n; nf])
        .unwrap()
        .with_contact(model)
        .unwrap();
    let w = WEIGHTS[rng.pick(3)];
    (problem, Task::new(&w).unwrap())
}

fn run(problem: &Problem, task: &Task, prune: bool, top: usize) -> Option<Plan> {
    let options = SearchOptions::default().top(top).prune(prune);
    plan(problem, task, &options, &Silent).ok()
}

/// The plan from every candidate's exact raw indices (`Keep::All`: no bracket, no pruning).
fn run_all(problem: &Problem, task: &Task, top: usize) -> Option<Plan> {
    let options = SearchOptions::default().top(top).keep(Keep::All);
    plan(problem, task, &options, &Silent).ok()
}

fn same(a: &Plan, b: &Plan, what: &str) {
    assert_eq!(a.count, b.count, "{what}: count");
    assert_eq!(a.excluded, b.excluded, "{what}: excluded");
    for (side, x, y) in [
        ("min", &a.bounds.min, &b.bounds.min),
        ("max", &a.bounds.max, &b.bounds.max),
    ] {
        for k in 0..5 {
            assert_eq!(
                x[k].to_bits(),
                y[k].to_bits(),
                "{what}: {side} of index {k}: {} vs {}",
                x[k],
                y[k]
            );
        }
    }
    let ia: Vec<(u64, u64)> = a
        .top
        .iter()
        .map(|c| (c.index, c.composite.to_bits()))
        .collect();
    let ib: Vec<(u64, u64)> = b
        .top
        .iter()
        .map(|c| (c.index, c.composite.to_bits()))
        .collect();
    assert_eq!(ia, ib, "{what}: top list");
}

#[test]
fn pruned_plan_equals_exhaustive_plan() {
    let mut rng = Rng(0x2545f4914f6cdd1d);
    let mut compared = 0;
    for t in 0..240 {
        let (problem, task) = random_problem(&mut rng, t);
        let top = [1, 5, 40][t % 3];
        let all = run_all(&problem, &task, top);
        let full = run(&problem, &task, false, top);
        let fast = run(&problem, &task, true, top);
        match (all, full, fast) {
            (Some(a), Some(b), Some(c)) => {
                same(&a, &b, &format!("problem {t}, exhaustive"));
                same(&a, &c, &format!("problem {t}, pruned"));
                check_reported(&problem, &c, &format!("problem {t}"));
                compared += 1;
            }
            (None, None, None) => {}
            (a, b, c) => panic!(
                "problem {t}: some searches failed: {:?} {:?} {:?}",
                a.is_some(),
                b.is_some(),
                c.is_some()
            ),
        }
    }
    assert!(compared > 200, "only {compared} problems compared");
}

/// Every reported candidate is the one its index names: its samples are the user's
/// digits of the index (finger 1 slowest), its positions those samples of the regions.
fn check_reported(problem: &Problem, plan: &Plan, what: &str) {
    let counts = problem.sample_counts();
    for c in &plan.top {
        let mut index = c.index;
        for f in (0..counts.len()).rev() {
            assert_eq!(
                c.samples[f] as u64,
                index % counts[f] as u64,
                "{what}: samples"
            );
            index /= counts[f] as u64;
        }
        for (f, region) in problem.regions().iter().enumerate() {
            let pts = region.sample(problem.samples()[f]).unwrap();
            assert_eq!(c.positions[f], pts[c.samples[f]], "{what}: positions");
        }
    }
}

/// The every-candidate plan, the exhaustive one and the pruned one agree bit for bit, and
/// the reported candidates are the ones their indices name.
fn assert_all_agree(problem: &Problem, task: &Task, top: usize, what: &str) {
    let all = run_all(problem, task, top).unwrap();
    for (prune, how) in [(false, "exhaustive"), (true, "pruned")] {
        let plan = run(problem, task, prune, top).unwrap();
        same(&all, &plan, &format!("{what}, {how}"));
        check_reported(problem, &plan, what);
    }
}

#[test]
fn symmetric_and_unordered_problems_agree() {
    let mut rng = Rng(0x9e3779b97f4a7c15);
    for t in 0..24 {
        let (problem, task) = symmetric_problem(&mut rng, t);
        assert_all_agree(
            &problem,
            &task,
            [1, 7, 30][t % 3],
            &format!("symmetric problem {t}"),
        );
    }
}

/// Polylines (2 to 4 vertices, bent at random, sampled by arc length): planar with point
/// contacts or frictionless contacts (normals from the edges, towards the origin), spatial
/// with point contacts (which need no normals).
#[test]
fn polyline_problems_agree() {
    let mut rng = Rng(0xd1b54a32d192ed03);
    let mut compared = 0;
    for t in 0..60 {
        let spatial = t % 3 == 2;
        let dim = if spatial { Dim::Spatial } else { Dim::Planar };
        let model = if !spatial && t % 3 == 1 {
            ContactModel::Frictionless
        } else {
            ContactModel::PointFriction
        };
        let nf = 2 + rng.pick(if spatial { 3 } else { 4 });
        let regions: Vec<Region> = (0..nf)
            .map(|_| {
                let start = point(&mut rng, dim, 0.1);
                let mut pts = vec![start];
                for _ in 0..1 + rng.pick(3) {
                    let last = pts[pts.len() - 1];
                    let d = point(&mut rng, dim, 0.03);
                    pts.push([last[0] + d[0], last[1] + d[1], last[2] + d[2]]);
                }
                Region::Polyline(pts)
            })
            .collect();
        let mut n: usize = if spatial { 7 } else { 12 };
        while n.pow(nf as u32) > 30_000 {
            n -= 1;
        }
        let Ok(problem) =
            Problem::new(dim, regions, vec![n; nf]).and_then(|p| p.with_contact(model))
        else {
            continue; // (an edge through the origin has no inward normal)
        };
        let task = Task::new(&[1.0, 1.0, [0.5, 1.0, 2.0][t % 3], 1.0, 1.5]).unwrap();
        assert_all_agree(
            &problem,
            &task,
            [1, 6, 25][t % 3],
            &format!("polyline problem {t}"),
        );
        compared += 1;
    }
    assert!(compared > 50, "only {compared} problems compared");
}

#[test]
fn seed_sized_planar_problem_agrees() {
    let problem = Problem::new(
        Dim::Planar,
        vec![
            seg([-0.03, -0.07], [-0.03, -0.03]),
            seg([0.03, -0.07], [0.03, -0.04]),
            seg([-0.02, -0.1], [0.02, -0.1]),
        ],
        vec![61; 3],
    )
    .unwrap();
    for w in [
        [1.0, 1.5, 1.0, 1.0, 1.0],
        [1.0; 5],
        [0.0, 0.0, 1.0, 0.0, 2.0],
    ] {
        let task = Task::new(&w).unwrap();
        let a = run(&problem, &task, false, 25).unwrap();
        let b = run(&problem, &task, true, 25).unwrap();
        same(&a, &b, &format!("weights {w:?}"));
    }
}

#[test]
fn ranges_cut_anywhere_agree() {
    let mut rng = Rng(0x853c49e6748fea9b);
    for t in 0..30 {
        let (problem, task) = random_problem(&mut rng, t);
        let Some(full) = run(&problem, &task, false, 7) else {
            continue;
        };
        let count = full.count;
        let cut = (rng.next() * count as f64) as u64;
        let a = bounds_in_range(&problem, 0, cut, None, &Silent).unwrap();
        let b = bounds_in_range(&problem, cut, count, None, &Silent).unwrap();
        assert_eq!(a.excluded + b.excluded, full.excluded, "problem {t}");
        assert_eq!(a.bounds.merge(&b.bounds), full.bounds, "problem {t}");
        let ta = top_in_range(&problem, &task, &full.bounds, 0, cut, 7, None, &Silent).unwrap();
        let tb = top_in_range(&problem, &task, &full.bounds, cut, count, 7, None, &Silent).unwrap();
        assert_eq!(ta.scored + tb.scored + full.excluded, count, "problem {t}");
        let mut all: Vec<(f64, u64)> = ta.top.into_iter().chain(tb.top).collect();
        all.sort_by(|x, y| y.0.total_cmp(&x.0).then(x.1.cmp(&y.1)));
        all.truncate(7);
        let want: Vec<(f64, u64)> = full.top.iter().map(|c| (c.composite, c.index)).collect();
        assert_eq!(all, want, "problem {t}");
    }
}

/// The cluster's way: global seeds' bounds start every range's pass 1, their `k`-th best
/// composite is every range's pass-2 floor; the range cut into random pieces, each piece's
/// result merged in a shuffled order, with and without the seeds: the plan's bounds,
/// excluded count and top list, bit for bit, and `scored + excluded == count`.
#[test]
fn seeded_ranges_cut_anywhere_agree() {
    use graspcore::search::shards::{
        bounds_in_range_from, climbed_floor, seed_candidates, seed_floor, seed_raw,
        top_in_range_above,
    };
    use graspcore::Bounds;
    let mut rng = Rng(0x2545f4914f6cdd1d);
    for t in 0..40 {
        let (problem, task) = if t % 4 == 3 {
            symmetric_problem(&mut rng, t)
        } else {
            random_problem(&mut rng, t)
        };
        let k = [1, 5, 12][t % 3];
        let Some(full) = run(&problem, &task, true, k) else {
            continue;
        };
        let count = full.count;
        // 1 to 6 pieces cut at random points.
        let mut cuts: Vec<u64> = (0..rng.pick(6))
            .map(|_| (rng.next() * count as f64) as u64)
            .collect();
        cuts.extend([0, count]);
        cuts.sort_unstable();
        let mut pieces: Vec<(u64, u64)> = cuts.windows(2).map(|w| (w[0], w[1])).collect();
        for i in (1..pieces.len()).rev() {
            pieces.swap(i, rng.pick(i + 1));
        }
        let seeds = seed_candidates(&problem, [1, 7, 64, 4096][t % 4]).unwrap();
        let seeds = seed_raw(&problem, &seeds).unwrap();
        let raws = &seeds.raws;
        // Floors: none, the seeds' own, and the seeds' raised by the local search.
        for (seeded, climbed) in [(false, false), (true, false), (true, true)] {
            let mut start = Bounds::default();
            if seeded {
                raws.iter().for_each(|raw| start.include(raw));
            }
            let (mut bounds, mut excluded) = (Bounds::default(), 0);
            for &(a, b) in &pieces {
                let r = bounds_in_range_from(&problem, a, b, &start, None, &Silent).unwrap();
                bounds = bounds.merge(&r.bounds);
                excluded += r.excluded;
            }
            let what =
                format!("problem {t}, seeded {seeded}, climbed {climbed}, pieces {pieces:?}");
            assert_eq!(excluded, full.excluded, "{what}");
            assert_eq!(bounds, full.bounds, "{what}");
            let floor = match (seeded, climbed) {
                (false, _) => f64::NEG_INFINITY,
                (true, false) => seed_floor(&problem, &task, &bounds, raws, k).unwrap(),
                (true, true) => {
                    let f = climbed_floor(&problem, &task, &bounds, &seeds.indices, raws, k, None)
                        .unwrap();
                    let plain = seed_floor(&problem, &task, &bounds, raws, k).unwrap();
                    assert!(f >= plain, "{what}: climbed {f} below the seeds' {plain}");
                    // k candidates reach it: it is at most the true k-th best.
                    if let Some(kth) = full.top.get(k - 1) {
                        assert!(f <= kth.composite, "{what}: floor {f} above the k-th best");
                    }
                    f
                }
            };
            let (mut all, mut scored) = (Vec::new(), 0);
            for &(a, b) in &pieces {
                let r = top_in_range_above(&problem, &task, &bounds, a, b, k, floor, None, &Silent)
                    .unwrap();
                scored += r.scored;
                all.extend(r.top);
            }
            assert_eq!(scored + excluded, count, "{what}");
            all.sort_by(|x, y| y.0.total_cmp(&x.0).then(x.1.cmp(&y.1)));
            all.dedup_by_key(|it| it.1);
            all.truncate(k);
            let want: Vec<(f64, u64)> = full.top.iter().map(|c| (c.composite, c.index)).collect();
            let bits =
                |v: &[(f64, u64)]| v.iter().map(|&(x, i)| (x.to_bits(), i)).collect::<Vec<_>>();
            assert_eq!(bits(&all), bits(&want), "{what}");
        }
    }
}

/// Caps of `n` random points on a circle (planar) or sphere of radius `r` around `centre`,
/// one per finger around the directions `dirs`, radial inward normals.
fn radial_caps(
    rng: &mut Rng,
    dim: Dim,
    centre: Point,
    r: f64,
    dirs: &[Point],
    n: usize,
) -> Vec<Region> {
    dirs.iter()
        .map(|d| {
            let mut points = Vec::new();
            let mut normals = Vec::new();
            for _ in 0..n {
                let mut u = [0.0; 3];
                for a in 0..3 {
                    u[a] = d[a] + rng.uniform(-0.3, 0.3);
                }
                if dim == Dim::Planar {
                    u[2] = 0.0;
                }
                let l = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
                let u = [u[0] / l, u[1] / l, u[2] / l];
                points.push([
                    centre[0] + r * u[0],
                    centre[1] + r * u[1],
                    centre[2] + r * u[2],
                ]);
                normals.push([-u[0], -u[1], -u[2]]);
            }
            Region::Points {
                points,
                normals: Some(normals),
                reference: None,
            }
        })
        .collect()
}

/// Frictionless contacts with radial normals on a sphere (and a circle) centred at the
/// object's origin: every moment is rounding noise, `G` is singular by its pattern of
/// non-negligible entries for every candidate, the force ratio infinite and every composite
/// exactly 0; the top list is then the first candidates by index, and the pruned search
/// finds it without scoring them all. Off the origin the lines still meet at the centre,
/// `G` is singular in exact arithmetic but not by its pattern: each candidate is decided by
/// the rank cut-off on its own, and the plans agree all the same.
#[test]
fn frictionless_radial_contacts_all_tie() {
    let mut rng = Rng(0x5deece66d);
    let spatial: [Point; 4] = [
        [1.0, 0.2, 0.1],
        [-1.0, -0.1, 0.2],
        [0.1, 1.0, -0.2],
        [-0.2, -0.3, -1.0],
    ];
    let planar: [Point; 4] = [
        [1.0, 0.1, 0.0],
        [-0.1, 1.0, 0.0],
        [-1.0, -0.2, 0.0],
        [0.2, -1.0, 0.0],
    ];
    for (dim, dirs, n) in [(Dim::Spatial, &spatial, 9), (Dim::Planar, &planar, 11)] {
        for centre in [
            [0.0; 3],
            [0.01, -0.02, if dim == Dim::Spatial { 0.015 } else { 0.0 }],
        ] {
            let regions = radial_caps(&mut rng, dim, centre, 0.04, dirs, n);
            let problem = Problem::new(dim, regions, vec![n; 4])
                .unwrap()
                .with_contact(ContactModel::Frictionless)
                .unwrap();
            let task = Task::new(&[1.0; 5]).unwrap();
            let top = 12;
            let all = run_all(&problem, &task, top).unwrap();
            let tie = centre == [0.0; 3];
            if tie {
                assert!(all.top.iter().all(|c| c.composite == 0.0), "{dim:?}: all 0");
                let first: Vec<u64> = (0..top as u64).collect();
                let got: Vec<u64> = all.top.iter().map(|c| c.index).collect();
                assert_eq!(got, first, "{dim:?}: the first indices");
            }
            for (prune, what) in [(false, "exhaustive"), (true, "pruned")] {
                let plan = run(&problem, &task, prune, top).unwrap();
                same(
                    &all,
                    &plan,
                    &format!("{dim:?} radial caps at {centre:?}, {what}"),
                );
                check_reported(&problem, &plan, &format!("{dim:?} radial caps"));
            }
        }
    }
}

/// A random cylinder patch (any axis, span, facing, rings and points around) near the
/// origin, built through the registry.
fn cylinder(rng: &mut Rng) -> Region {
    use graspcore::{Params, Value};
    let mut axis = point(rng, Dim::Spatial, 1.0);
    axis[2] += 0.5;
    let mut p = Params::new()
        .with("centre", Value::Point(point(rng, Dim::Spatial, 0.05)))
        .with("axis", Value::Point(axis))
        .with("radius", Value::Number(rng.uniform(0.01, 0.04)))
        .with("height", Value::Number(rng.uniform(0.01, 0.08)));
    if rng.next() < 0.7 {
        p.set(
            "span",
            Value::Number([30.0, 90.0, 200.0, 360.0][rng.pick(4)]),
        );
    }
    if rng.next() < 0.5 {
        p.set("facing", Value::Point(point(rng, Dim::Spatial, 1.0)));
    }
    if rng.next() < 0.5 {
        p.set("along", Value::Count(1 + rng.pick(3)));
    }
    Region::from_params("cylinder_patch", &p).unwrap()
}

#[test]
fn cylinder_patches_plan_the_same_pruned_exhaustive_and_every_candidate() {
    let mut rng = Rng(0x51f15eed);
    for t in 0..24 {
        let model = MODELS[t % 3];
        let nf = 2 + rng.pick(3);
        let mut regions: Vec<Region> = (0..nf).map(|_| cylinder(&mut rng)).collect();
        if t % 4 == 3 {
            // A shared can: coinciding contacts, exact ties.
            regions[1] = regions[0].clone();
        }
        let n = if nf == 4 { 3 } else { 4 };
        let problem = Problem::new(Dim::Spatial, regions, vec![n; nf])
            .unwrap()
            .with_contact(model)
            .unwrap();
        let w = [
            [1.0; 5],
            [0.0, 1.0, 2.0, 1.0, 0.5],
            [1.0, 0.5, 0.0, 1.0, 1.0],
        ][t % 3];
        let task = Task::new(&w).unwrap();
        assert_all_agree(&problem, &task, [1, 5, 40][t % 3], &format!("cylinder {t}"));
    }
}
