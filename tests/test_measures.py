"""Classical grasp quality measures against independent references: SciPy's qhull
(``ConvexHull``) for the wrench-space hulls, their volumes and the facet-offset epsilon,
NumPy for the rest; hand-derived cases; degenerate cases; the composite path."""

from __future__ import annotations

import itertools
import math
import pickle
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import ConvexHull, QhullError

import graspidx as gi
from graspidx import measures as gm
from graspidx.exceptions import (
    InvalidArgumentError,
    InvalidProblemError,
    InvalidTaskError,
    TaskFileError,
)

ROOT = Path(__file__).resolve().parents[1]
RTOL = 1e-9


# ---------------------------------------------------------------- the independent reference
def tangents(n):
    e = np.zeros(3)
    e[int(np.argmin(np.abs(n)))] = 1.0
    t1 = np.cross(n, e)
    t1 /= np.linalg.norm(t1)
    return t1, np.cross(n, t1)


def edge_wrenches(pos, nrm, mu, k, s):
    """Per contact, its cone-edge wrenches (the issue's formulas, written afresh)."""
    out = []
    for p, n in zip(pos, nrm, strict=True):
        if len(p) == 2:
            t = np.array([-n[1], n[0]])
            fs = np.array([n + mu * t, n - mu * t])
            out.append(np.column_stack([fs, s * (p[0] * fs[:, 1] - p[1] * fs[:, 0])]))
        else:
            t1, t2 = tangents(n)
            phi = 2 * np.pi * np.arange(k) / k
            fs = n + mu * (np.cos(phi)[:, None] * t1 + np.sin(phi)[:, None] * t2)
            out.append(np.hstack([fs, s * np.cross(p, fs)]))
    return out


def hull_epsilon_volume(points):
    """qhull: facet-offset epsilon (0 unless the origin is strictly inside) and volume."""
    try:
        h = ConvexHull(points)
    except QhullError:  # flat input
        return 0.0, 0.0
    eps = float(np.min(-h.equations[:, -1]))
    return (eps if eps > 1e-12 else 0.0), float(h.volume)


def grasp_matrix(pos):
    rows = []
    for p in pos:
        if len(p) == 2:
            rows += [[1, 0, -p[1]], [0, 1, p[0]]]
        else:
            x, y, z = p
            rows += [[1, 0, 0, 0, z, -y], [0, 1, 0, -z, 0, x], [0, 0, 1, y, -x, 0]]
    return np.array(rows, dtype=float)


def reference(pos, nrm, mu, k, s, centre=None):
    g = edge_wrenches(pos, nrm, mu, k, s)
    e1, vol = hull_epsilon_volume(np.vstack(g))
    sums = np.array([np.sum(c, axis=0) for c in itertools.product(*g)])
    einf, _ = hull_epsilon_volume(sums)
    sv = np.linalg.svd(grasp_matrix(pos), compute_uv=False)
    p3 = np.column_stack([pos, np.zeros(len(pos))]) if pos.shape[1] == 2 else pos
    area = 0.5 * np.linalg.norm(np.sum(np.cross(p3, np.roll(p3, -1, axis=0)), axis=0))
    c = np.zeros(pos.shape[1]) if centre is None else np.asarray(centre)
    return {
        "force_closure": float(e1 > 0),
        "epsilon_l1": e1,
        "epsilon_linf": einf,
        "gws_volume": vol,
        "min_singular": float(sv.min()),
        "ellipsoid_volume": float(np.prod(sv)),
        "polygon_area": float(area),
        "centroid_distance": float(np.linalg.norm(pos.mean(axis=0) - c)),
    }


def carrier(nf, dim):
    """A problem whose regions only carry the finger count and dimension."""
    p = [0.1] + [0.0] * (dim - 1)
    n = [1.0] + [0.0] * (dim - 1)
    return gi.Problem([gi.Points([p], normals=[n])] * nf, samples=1)


def random_grasps(rng, m, nf, dim, spread=0.3, radius=0.05):
    d = rng.normal(size=(m, nf, dim))
    d /= np.linalg.norm(d, axis=2, keepdims=True)
    nrm = -d + spread * rng.normal(size=d.shape)
    nrm /= np.linalg.norm(nrm, axis=2, keepdims=True)
    return radius * d, nrm


def close(a, b):
    return abs(a - b) <= RTOL * abs(b) + 1e-13


# ----------------------------------------------------------------------- vs the reference
@pytest.mark.parametrize("dim,nf,k,m", [(2, 3, 8, 80), (2, 4, 8, 80), (2, 6, 8, 30),
                                        (3, 3, 4, 20), (3, 3, 8, 8), (3, 4, 4, 12)])
def test_every_measure_matches_the_reference_on_random_grasps(dim, nf, k, m):
    rng = np.random.default_rng(100 * dim + 10 * nf + k)
    pos, nrm = random_grasps(rng, m, nf, dim)
    mu, s = 0.6, 20.0
    got = gi.evaluate_measures(carrier(nf, dim), pos, gi.MEASURE_NAMES, friction=mu,
                               cone_edges=k, torque_scale=s, normals=nrm)
    positive = dict.fromkeys(gi.MEASURE_NAMES, 0)
    for i in range(m):
        ref = reference(pos[i], nrm[i], mu, k, s)
        for name in gi.MEASURE_NAMES:
            assert close(got[name][i], ref[name]), (name, i, got[name][i], ref[name])
            positive[name] += ref[name] > 0
    # the comparison is not vacuous: closure and non-closure both occur
    assert 0 < positive["force_closure"] < m
    assert positive["gws_volume"] == m


def test_linf_epsilon_positive_cases_match_the_minkowski_hull():
    """Nearly symmetric grasps, where the L-infinity space contains the origin."""
    rng = np.random.default_rng(7)
    cases = []
    for _ in range(6):  # planar: 4 contacts around a square, jittered
        ang = np.pi / 2 * np.arange(4) + 0.1 * rng.normal(size=4)
        pos = 0.04 * np.column_stack([np.cos(ang), np.sin(ang)])
        cases.append((2, pos, -pos / 0.04, 8))
    for _ in range(4):  # spatial: 4 contacts on a box's equator, jittered
        ang = np.pi / 2 * np.arange(4) + 0.1 * rng.normal(size=4)
        pos = 0.04 * np.column_stack([np.cos(ang), np.sin(ang), 0.2 * rng.normal(size=4)])
        nrm = -pos / np.linalg.norm(pos, axis=1, keepdims=True)
        cases.append((3, pos, nrm, 4))
    hits = 0
    for dim, pos, nrm, k in cases:
        got = gi.evaluate_measures(carrier(len(pos), dim), pos, ["epsilon_linf"], friction=0.5,
                                   cone_edges=k, torque_scale=25.0, normals=nrm)
        ref = reference(pos, nrm, 0.5, k, 25.0)
        assert close(got["epsilon_linf"], ref["epsilon_linf"])
        hits += ref["epsilon_linf"] > 0
    assert hits >= 8


def test_centre_and_default_torque_scale():
    problem, _ = gi.scenarios.peg_in_hole("a")
    # the farthest region point from O_o: (+-0.02, -0.1)
    assert gm.default_torque_scale(problem) == pytest.approx(1 / math.hypot(0.02, 0.1), rel=1e-15)
    box = gi.Problem([gi.Patch.disc((0.0, 0.0, 0.05), (0.03, 0, 0), (0, 0.03, 0)),
                      gi.Patch.rectangle((0.04, 0, 0), (0, 0.01, 0), (0, 0, 0.01))], samples=3)
    # disc rim: sqrt(0.05^2 + 0.03^2); rectangle corner: sqrt(0.04^2 + 2 * 0.01^2)
    assert gm.default_torque_scale(box) == pytest.approx(1 / math.hypot(0.05, 0.03), rel=1e-15)
    pos = problem.positions_of(1149)
    got = gi.evaluate_measures(problem, pos, ["centroid_distance"], centre=(0.0, -0.06))
    assert got["centroid_distance"] == pytest.approx(np.linalg.norm(pos.mean(0) - [0, -0.06]))
    # torque_scale=None is 1 / L: the same numbers as passing it
    a = gi.evaluate_measures(problem, pos, ["epsilon_l1", "gws_volume"])
    b = gi.evaluate_measures(problem, pos, ["epsilon_l1", "gws_volume"],
                             torque_scale=gm.default_torque_scale(problem))
    assert a == b


# ----------------------------------------------------------------------------- hand-derived
def disc_grasp(n, radius=0.05):
    ang = 2 * np.pi * np.arange(n) / n
    pos = radius * np.column_stack([np.cos(ang), np.sin(ang)])
    return pos, -pos / radius


def disc_epsilon(n, mu, radius, s):
    """Contacts evenly on a disc: the L1 space is two regular n-gons (circumradius
    r = sqrt(1 + mu^2)) at torques -+h, h = mu R s, turned by 2 atan(mu); top and bottom
    faces at distance h, side faces through an edge of one n-gon (x1 = r cos(pi/n) along its
    normal) and the nearest vertex of the other (x2 = r cos(2 atan(mu) - pi/n)): distance
    h (x1 + x2) / sqrt((x2 - x1)^2 + 4 h^2). (Derived in crates/graspcore/tests/measures.rs.)"""
    h, r, a = mu * radius * s, math.sqrt(1 + mu * mu), math.atan(mu)
    x1, x2 = r * math.cos(math.pi / n), r * math.cos(2 * a - math.pi / n)
    return min(h, h * (x1 + x2) / math.sqrt((x2 - x1) ** 2 + 4 * h * h))


def test_three_contacts_on_a_disc():
    pos, nrm = disc_grasp(3)
    prob = carrier(3, 2)
    frictionless = gi.evaluate_measures(prob, pos, gi.MEASURE_NAMES, friction=0.0,
                                        torque_scale=20.0, normals=nrm)
    assert frictionless["force_closure"] == 0.0
    assert frictionless["epsilon_l1"] == frictionless["gws_volume"] == 0.0
    for s in (20.0, 80.0):
        got = gi.evaluate_measures(prob, pos, gi.MEASURE_NAMES, friction=0.5, torque_scale=s,
                                   normals=nrm)
        assert got["force_closure"] == 1.0
        assert got["epsilon_l1"] == pytest.approx(disc_epsilon(3, 0.5, 0.05, s), rel=1e-12)
    assert disc_epsilon(3, 0.5, 0.05, 20.0) == pytest.approx(0.5)  # = mu R s
    assert got["polygon_area"] == pytest.approx(0.75 * math.sqrt(3) * 0.05**2, rel=1e-14)
    assert got["centroid_distance"] == pytest.approx(0.0, abs=1e-15)


def test_square_of_four_contacts():
    pos, nrm = disc_grasp(4, radius=1.0)
    got = gi.evaluate_measures(carrier(4, 2), pos, gi.MEASURE_NAMES, friction=0.5,
                               torque_scale=1.0, normals=nrm)
    assert got["epsilon_l1"] == pytest.approx(disc_epsilon(4, 0.5, 1.0, 1.0), rel=1e-12)
    # zonotope of 4 segments: min(2 mu, 4 h mu / sqrt(2 h^2 + mu^2)), h = mu R s
    mu = h = 0.5
    assert got["epsilon_linf"] == pytest.approx(
        min(2 * mu, 4 * h * mu / math.sqrt(2 * h * h + mu * mu)))
    # G^T G = 4 I for the unit square: every singular value is 2
    assert got["min_singular"] == pytest.approx(2.0, rel=1e-14)
    assert got["ellipsoid_volume"] == pytest.approx(8.0, rel=1e-14)
    assert got["polygon_area"] == pytest.approx(2.0, rel=1e-14)


# ------------------------------------------------------------------------------- degenerate
def test_degenerate_wrench_sets_give_zero_never_an_error():
    # spatial, zero friction (4 wrenches in R^6); coincident contacts; two planar contacts
    box, _ = gi.scenarios.box_grasp(4)
    pos = np.array([[0.04, 0, 0], [-0.04, 0, 0], [0, 0.03, 0], [0, -0.03, 0]])
    got = gi.evaluate_measures(box, pos, gi.MEASURE_NAMES, friction=0.0)
    for name in ("force_closure", "epsilon_l1", "epsilon_linf", "gws_volume"):
        assert got[name] == 0.0
    same = gi.evaluate_measures(box, np.array([[0.04, 0, 0]] * 2 + [[0, 0.03, 0]] * 2),
                                gi.MEASURE_NAMES)
    assert all(np.isfinite(v) for v in same.values())
    pos2, nrm2 = disc_grasp(2)
    got = gi.evaluate_measures(carrier(2, 2), pos2, gi.MEASURE_NAMES, friction=0.0,
                               normals=nrm2)
    assert got["force_closure"] == 0.0 and got["gws_volume"] == 0.0
    assert got["polygon_area"] == 0.0
    # antipodal with friction is force closure in the plane
    got = gi.evaluate_measures(carrier(2, 2), pos2, ["force_closure"], normals=nrm2)
    assert got["force_closure"] == 1.0


def test_normals_from_regions_coincident_or_nearest_sample():
    problem, _ = gi.scenarios.box_grasp(3, samples=3)
    pos = np.array([problem.positions_of(i) for i in (0, 5, 13)])
    nearby = pos + 1e-4  # off the samples: the nearest one's normal
    n = gm.contact_normals(problem, nearby)
    assert np.array_equal(n[:, 0], np.tile([-1.0, 0, 0], (3, 1)))
    assert np.array_equal(n[:, 2], np.tile([0, -1.0, 0], (3, 1)))
    a = gi.evaluate_measures(problem, pos, ["epsilon_l1"])
    b = gi.evaluate_measures(problem, pos, ["epsilon_l1"], normals=gm.contact_normals(problem, pos))
    assert np.array_equal(a["epsilon_l1"], b["epsilon_l1"])
    spatial_seg = gi.Problem([gi.Segment((0.1, 0, 0), (0.1, 0.01, 0)),
                              gi.Segment((-0.1, 0, 0), (-0.1, 0.01, 0))], samples=2)
    with pytest.raises(InvalidProblemError, match="region 0"):
        gi.evaluate_measures(spatial_seg, spatial_seg.positions_of(0), ["epsilon_l1"])
    # measures that need no normals work without them
    assert gi.evaluate_measures(spatial_seg, spatial_seg.positions_of(0),
                                ["polygon_area"])["polygon_area"] == 0.0


# ------------------------------------------------------------------------------ gi.evaluate
def test_evaluate_with_measures_returns_a_dict_and_without_is_unchanged():
    problem, _ = gi.scenarios.peg_in_hole("a")
    pos = np.array([problem.positions_of(i) for i in (0, 1149, 700)])
    raw = gi.evaluate(problem, pos)
    assert raw.shape == (3, 5)
    d = gi.evaluate(problem, pos, measures=["epsilon_l1", "force_ratio", "polygon_area"],
                    friction=0.4, cone_edges=6)
    assert set(d) == {"epsilon_l1", "force_ratio", "polygon_area"}
    assert np.array_equal(d["force_ratio"], raw[:, 2])
    ref = gi.evaluate_measures(problem, pos, ["epsilon_l1"], friction=0.4)
    assert np.array_equal(d["epsilon_l1"], ref["epsilon_l1"])
    one = gi.evaluate(problem, pos[1], measures=["min_singular"])
    assert one["min_singular"] == pytest.approx(1 / raw[1, 2], rel=1e-12)
    with pytest.raises(InvalidArgumentError, match="unknown measure"):
        gi.evaluate(problem, pos, measures=["epsilon"])
    with pytest.raises(InvalidArgumentError, match="friction"):
        gi.evaluate(problem, pos, measures=["epsilon_l1"], friction=-1.0)


# ------------------------------------------------------------------------- task and files
def test_task_with_measures_validates_and_round_trips():
    t = gi.Task((1, 1.5, 1, 1, 1), measures={"epsilon_l1": 2.0}, friction=0.4, cone_edges=6,
                torque_scale=10.0, require_force_closure=True)
    assert t.measure_weights == {"epsilon_l1": 2.0} and t.uses_measures
    assert pickle.loads(pickle.dumps(t)) == t
    assert gi.Task((1, 1, 1, 1, 1)).to_dict() == {"weights": [1.0] * 5}
    assert gi.Task.preset("hybrid").to_dict() == {"preset": "hybrid"}
    assert not gi.Task.preset("hybrid").uses_measures
    only = gi.Task((0, 0, 0, 0, 0), measures={"epsilon_l1": 1.0})
    assert only.weights == (0.0,) * 5
    for bad in ({"measures": {"epsilon": 1}}, {"measures": {"epsilon_l1": -1}},
                {"friction": -0.1}, {"cone_edges": 2}, {"torque_scale": 0.0},
                {"require_force_closure": "yes"}):
        with pytest.raises(InvalidTaskError):
            gi.Task((1, 1, 1, 1, 1), **bad)
    with pytest.raises(InvalidTaskError):
        gi.Task((0, 0, 0, 0, 0), measures={"epsilon_l1": 0.0})
    from graspidx.problem import taskfile

    problem, _ = gi.scenarios.peg_in_hole("a")
    again = taskfile.loads(taskfile.dumps(problem, t))
    assert again.task == t


def test_task_file_errors_name_the_key():
    from graspidx.problem import taskfile

    base = (ROOT / "examples" / "peg_in_hole_epsilon.toml").read_text()
    tf = taskfile.loads(base)
    assert tf.task.measure_weights == {"epsilon_l1": 1.0} and tf.task.require_force_closure
    for line, key in [("measures = { epsilon = 1.0 }", "task.measures.epsilon"),
                      ('measures = "epsilon_l1"', "task.measures"),
                      ("friction = -1", "task.friction"),
                      ("cone_edges = 2.5", "task.cone_edges"),
                      ("torque_scale = 0", "task.torque_scale"),
                      ('require_force_closure = "yes"', "task.require_force_closure")]:
        name = line.split(" =")[0]
        kept = [ln for ln in base.splitlines() if not ln.startswith(name + " ")]
        text = "\n".join(kept).replace("[task]\n", f"[task]\n{line}\n")
        with pytest.raises(TaskFileError, match=key.replace(".", r"\.")):
            taskfile.loads(text)


# ------------------------------------------------------------------------------ composite
def independent_composite(problem, task):
    """The composite recomputed from gi.plan(keep="all") raw indices and evaluate_measures."""
    base = gi.plan(problem, gi.Task.preset("equal"), keep="all")
    scored = np.isfinite(base.composite)
    idx = np.flatnonzero(scored)
    pos = np.array([problem.positions_of(int(i)) for i in idx])
    names = list(task.measure_weights)
    if task.require_force_closure and "force_closure" not in names:
        names.append("force_closure")
    vals = gi.evaluate_measures(problem, pos, names, friction=task.friction,
                                cone_edges=task.cone_edges, torque_scale=task.torque_scale)
    keep = np.ones(len(idx), bool)
    if task.require_force_closure:
        keep = vals["force_closure"] == 1.0
    columns = [(base.raw[idx, k], gi.measures.DIRECTIONS[n], w)
               for k, (n, w) in enumerate(zip(gi.INDEX_NAMES, task.weights, strict=True)) if w > 0]
    columns += [(vals[n], gi.measures.DIRECTIONS[n], w) for n, w in task.measure_weights.items()
                if w > 0]
    comp = np.full(len(idx), np.inf)
    for v, direction, w in columns:
        v = np.asarray(v, float)
        fin = keep & np.isfinite(v)
        lo, hi = v[fin].min(), v[fin].max()
        if hi - lo <= 1e-12 * max(abs(lo), abs(hi)):
            nv = np.ones_like(v)
        else:
            nv = (v - lo) / (hi - lo) if direction == "maximize" else (hi - v) / (hi - lo)
        nv[~np.isfinite(v)] = 0
        comp = np.minimum(comp, nv**w)
    comp[~keep] = -np.inf
    best = int(np.argmax(comp))
    return int(idx[best]), float(comp[best]), int(np.count_nonzero(~keep))


@pytest.mark.parametrize("case", ["peg", "box"])
def test_composite_with_epsilon_matches_an_independent_recomputation(case):
    if case == "peg":
        problem, seed = gi.scenarios.peg_in_hole("a")
        task = gi.Task(seed.weights, measures={"epsilon_l1": 1.0}, require_force_closure=True)
    else:
        problem, _ = gi.scenarios.box_grasp(3, samples=3)
        task = gi.Task((1, 1, 1, 1, 1), measures={"epsilon_l1": 2.0, "centroid_distance": 1.0},
                       friction=0.6, cone_edges=6)
    res = gi.plan(problem, task, top=5)
    index, composite, not_fc = independent_composite(problem, task)
    assert res.best.index == index
    assert res.best.composite == pytest.approx(composite, rel=1e-12)
    assert res.not_force_closure == not_fc
    assert set(res.best.measures) >= set(task.measure_weights)
    assert res.scored == res.count - res.excluded - res.not_force_closure
    if task.require_force_closure:
        assert all(g.measures["force_closure"] == 1.0 for g in res.top())
    everything = gi.plan(problem, task, keep="all")
    assert everything.best == res.best
    assert everything.measures["epsilon_l1"].shape == (problem.count,)
    assert res.to_dict()["best"]["measures"]["epsilon_l1"] == res.best.measures["epsilon_l1"]


def test_composite_refuses_a_non_client_and_an_empty_set():
    problem, _ = gi.scenarios.peg_in_hole("a")
    task = gi.Task((1, 1, 1, 1, 1), measures={"epsilon_l1": 1.0})
    # Tasks with measures run on Dask (tests/test_measures_streaming.py).
    pytest.importorskip("dask.distributed")
    with pytest.raises(InvalidArgumentError, match="dask.distributed.Client"):
        gi.plan(problem, task, client=object())
    nothing = gi.Task((1, 1, 1, 1, 1), friction=0.0, require_force_closure=True)
    with pytest.raises(InvalidTaskError, match="force closure"):
        gi.plan(problem, nothing)


@pytest.mark.parametrize("name", ["peg_in_hole_epsilon.toml", "box_epsilon.toml"])
def test_cli_plans_the_composite_with_epsilon(name):
    out = subprocess.run([sys.executable, "-m", "graspidx", "plan", str(ROOT / "examples" / name)],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert "epsilon_l1" in out.stdout and "force_closure" in out.stdout
    assert "optimum: candidate" in out.stdout
