"""Pruned search (the default) against prune=False and keep="all": the same plan, bit for
bit, through the Python API (segments, patches on a symmetric box, unordered point clouds,
mesh patches, cylinder patches, every contact model); and the argument check."""

import numpy as np
import pytest

import graspidx as gi
from graspidx import scenarios
from graspidx.exceptions import InvalidArgumentError


def same(a, b):
    assert a.count == b.count
    assert a.excluded == b.excluded
    np.testing.assert_array_equal(a.bounds, b.bounds)
    assert [g.index for g in a.top()] == [g.index for g in b.top()]
    assert [g.composite for g in a.top()] == [g.composite for g in b.top()]
    assert len(a.top()) == len(b.top()) > 0


CASES = [
    ("peg a, 41 samples", lambda: scenarios.peg_in_hole("a", samples=41)),
    ("peg b, 23 samples", lambda: scenarios.peg_in_hole("b", samples=23)),
    ("box 4 fingers, soft", lambda: scenarios.box_grasp(4, samples=3, contact="soft_finger")),
    ("box 3 fingers, frictionless",
     lambda: scenarios.box_grasp(3, samples=4, contact="frictionless")),
    ("four-finger hybrid", lambda: (scenarios.four_finger_hybrid()[0], gi.Task.preset("hybrid"))),
]


def _cloud(seed, contact, fingers=3, k=12):
    """Unordered random point clouds on a sphere, inward normals (the k-d search order)."""
    rng = np.random.default_rng(seed)
    regions = []
    for f in range(fingers):
        axis = np.array([np.cos(2.1 * f + seed), np.sin(2.1 * f + seed), 0.3 * (f - 1)])
        axis /= np.linalg.norm(axis)
        pts = []
        while len(pts) < k:
            d = rng.normal(size=3)
            d /= np.linalg.norm(d)
            if d @ axis > 0.85:
                pts.append(0.04 * d)
        pts = np.array(pts)
        if f == 1:
            pts[3] = pts[7]  # a repeated point: exact ties
        regions.append(gi.Points(pts, normals=-pts / 0.04))
    weights = rng.choice([0.0, 0.5, 1.0, 2.0], 5)
    weights[1 + seed % 4] = 1.0
    return gi.Problem(regions, samples=1, contact=contact), gi.Task(tuple(map(float, weights)))


CASES += [
    (f"point cloud {seed}, {contact}", lambda seed=seed, contact=contact: _cloud(seed, contact))
    for seed in range(4) for contact in ("point_friction", "soft_finger", "frictionless")
] + [
    ("box 4 fingers, point, equal",
     lambda: (scenarios.box_grasp(4, samples=3)[0], gi.Task.preset("equal"))),
    ("box 3 fingers, soft, equal",
     lambda: (scenarios.box_grasp(3, samples=5, contact="soft_finger")[0],
              gi.Task.preset("equal"))),
]


def _cans(contact):
    """Three cylinder patches on a can (radius 3 cm, height 6 cm), 120 degrees apart, and
    one on a handle beside it."""
    import math

    regions = [gi.CylinderPatch((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 0.03, 0.06, span=80.0,
                                facing=(math.cos(a), math.sin(a), 0.0), around=4)
               for a in (0.0, 2.1, 4.2)]
    regions.append(gi.CylinderPatch((0.05, 0.0, 0.0), (0.0, 1.0, 0.2), 0.008, 0.04,
                                    along=2))
    return gi.Problem(regions, samples=3, contact=contact), gi.Task.preset("hybrid")


CASES += [
    (f"cylinder patches, {contact}", lambda contact=contact: _cans(contact))
    for contact in ("point_friction", "soft_finger", "frictionless")
]


def _mesh_patches(contact, k=12):
    """graspidx's own mesh regions (``Mesh.patch``) on a capsule mesh: three patches whose
    uncertainty centre and extent are the patch's, not the points' (needs trimesh)."""
    trimesh = pytest.importorskip("trimesh")
    mesh = gi.Mesh.from_trimesh(trimesh.creation.capsule(height=0.06, radius=0.03,
                                                         count=[16, 16]))
    regions = [mesh.patch(0.06 * np.asarray(a) / np.linalg.norm(a), 0.015, k)
               for a in ([1, 0, 0.2], [-1, 0.1, -0.3], [0, 1, 0.8])]
    return gi.Problem(regions, samples=1, contact=contact), gi.Task.preset("equal")


CASES += [
    (f"mesh patches, {contact}", lambda contact=contact: _mesh_patches(contact))
    for contact in ("point_friction", "soft_finger", "frictionless")
]


@pytest.mark.parametrize("name,make", CASES, ids=[c[0] for c in CASES])
def test_pruned_equals_exhaustive_and_all(name, make):
    problem, task = make()
    pruned = gi.plan(problem, task, top=15)
    visited = gi.plan(problem, task, top=15, prune=False)
    everything = gi.plan(problem, task, keep="all", top=15)
    same(pruned, visited)
    same(pruned, everything)


def test_prune_must_be_a_bool():
    problem, task = scenarios.peg_in_hole("a")
    with pytest.raises(InvalidArgumentError, match="prune"):
        gi.plan(problem, task, prune="yes")
