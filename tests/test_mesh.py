"""Meshes as grasp regions (graspidx.problem.mesh): sampling, patches, faces, sections, task files.

The checks of the surface, of inside and outside and of spacing are independent of the code
under test: points are measured against the triangles by projection, inside and outside by
the generalized winding number (the solid angle the surface subtends, over 4 pi).
"""

import math
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

trimesh = pytest.importorskip("trimesh")

import graspidx as gi  # noqa: E402
from graspidx.exceptions import (  # noqa: E402
    GraspWarning,
    InvalidProblemError,
    MissingDependencyError,
    TaskFileError,
)
from graspidx.problem import mesh as gm  # noqa: E402
from graspidx.problem import taskfile  # noqa: E402
from graspidx.scenarios import MUG_SIZE, mug_mesh  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"

# A warning nobody expected fails the test.
pytestmark = pytest.mark.filterwarnings("error::graspidx.exceptions.GraspWarning")


# --- independent references ----------------------------------------------------------------


def surface_distance(points, tri):
    """The distance from each point to the nearest triangle: the plane distance where the
    projection falls inside a triangle, else the distance to its edges."""
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    n = np.cross(b - a, c - a)
    area2 = np.linalg.norm(n, axis=1)
    ok = area2 > 0
    a, b, c, n, area2 = a[ok], b[ok], c[ok], n[ok] / area2[ok, None], area2[ok]
    out = []
    for p in points:
        h = np.einsum("ij,ij->i", p - a, n)
        q = p - h[:, None] * n
        # barycentric coordinates from sub-areas
        la = np.einsum("ij,ij->i", np.cross(b - q, c - q), n) / area2
        lb = np.einsum("ij,ij->i", np.cross(c - q, a - q), n) / area2
        lc = 1.0 - la - lb
        inside = (la >= 0) & (lb >= 0) & (lc >= 0)
        best = np.min(np.abs(h[inside])) if inside.any() else np.inf
        for s, e in ((a, b), (b, c), (c, a)):
            d = e - s
            t = np.clip(np.einsum("ij,ij->i", p - s, d) / np.einsum("ij,ij->i", d, d), 0, 1)
            best = min(best, float(np.min(np.linalg.norm(s + t[:, None] * d - p, axis=1))))
        out.append(best)
    return np.array(out)


def winding_number(points, tri):
    """The generalized winding number of a closed surface at each point: 1 inside, 0
    outside (van Oosterom and Strackee's solid angle of each triangle)."""
    out = []
    for p in points:
        a, b, c = tri[:, 0] - p, tri[:, 1] - p, tri[:, 2] - p
        la, lb, lc = (np.linalg.norm(x, axis=1) for x in (a, b, c))
        num = np.einsum("ij,ij->i", a, np.cross(b, c))
        den = (
            la * lb * lc
            + np.einsum("ij,ij->i", a, b) * lc
            + np.einsum("ij,ij->i", a, c) * lb
            + np.einsum("ij,ij->i", b, c) * la
        )
        out.append(np.sum(2.0 * np.arctan2(num, den)) / (4.0 * math.pi))
    return np.array(out)


def min_spacing(points):
    d = np.linalg.norm(points[:, None] - points[None], axis=2)
    d[np.diag_indices(len(points))] = np.inf
    return float(d.min())


def unit_cube():
    t = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
    return gi.Mesh(t.vertices, t.faces, origin="file")


def sphere():
    t = trimesh.creation.icosphere(subdivisions=3, radius=0.05)
    return gi.Mesh.from_trimesh(t)


def prism(outline, z0, z1):
    """A right prism over a convex counter-clockwise polygon, by hand (no shapely)."""
    k = len(outline)
    xy = np.asarray(outline, dtype=float)
    v = np.vstack([np.c_[xy, np.full(k, z0)], np.c_[xy, np.full(k, z1)]])
    faces = []
    for i in range(1, k - 1):
        faces.append((0, i + 1, i))  # bottom, looking down
        faces.append((k, k + i, k + i + 1))  # top, looking up
    for i in range(k):
        j = (i + 1) % k
        faces += [(i, j, k + j), (i, k + j, k + i)]
    return v, np.array(faces)


# Pegs of the seed's peg-in-hole: the rectangle x in [-0.03, 0.03], y in [-0.1, 0].
PEG = [(-0.03, -0.1), (0.03, -0.1), (0.03, 0.0), (-0.03, 0.0)]


@pytest.fixture(scope="module")
def mug():
    return mug_mesh()


@pytest.fixture(scope="module")
def meshes(mug):
    return {"cube": unit_cube(), "sphere": sphere(), "mug": mug}


# --- the mesh itself -------------------------------------------------------------------------


def test_the_mug_is_one_watertight_solid(mug):
    t = mug.trimesh
    assert mug.is_watertight and t.is_watertight and t.is_winding_consistent
    assert len(t.split(only_watertight=False)) == 1
    r, wall, bottom, h = (MUG_SIZE[k] for k in ("radius", "wall", "bottom", "height"))
    shell = math.pi * (r**2 - (r - wall) ** 2) * h + math.pi * (r - wall) ** 2 * bottom
    assert shell < mug.volume < 1.1 * shell  # the wall, the bottom and a handle
    assert mug.bounds[1, 2] - mug.bounds[0, 2] == pytest.approx(0.08)
    assert np.allclose(mug.offset, (0.0, 0.0, 0.04))


def test_the_example_stl_is_the_mug(mug):
    m = gi.Mesh.load(EXAMPLES / "mug.stl", origin=(0.0, 0.0, 0.04))
    assert m.is_watertight
    assert m.faces.shape == mug.faces.shape
    assert np.allclose(np.sort(m.vertices, axis=0), np.sort(mug.vertices, axis=0), atol=1e-8)


def test_properties_and_origins():
    v, f = prism(PEG, -0.02, 0.02)
    shift = np.array([1.0, 2.0, 3.0])
    m = gi.Mesh((v + shift) * 1000.0, f, scale=0.001, origin="centroid")  # millimetres
    assert m.is_watertight and m.area == pytest.approx(2 * 0.006 + 0.32 * 0.04)
    assert m.volume == pytest.approx(0.06 * 0.1 * 0.04)
    assert np.allclose(m.offset, shift + (0.0, -0.05, 0.0))
    assert np.allclose(m.bounds, [[-0.03, -0.05, -0.02], [0.03, 0.05, 0.02]])
    assert np.allclose(np.linalg.norm(m.face_normals, axis=1), 1.0)
    # outward: each face normal points away from the (convex) solid's centre
    centres = m.vertices[m.faces].mean(axis=1)
    assert np.all(np.einsum("ij,ij->i", centres, m.face_normals) > 0)
    b = gi.Mesh(v + shift, f, origin="bbox")
    assert np.allclose(b.offset, shift + (0.0, -0.05, 0.0))
    assert np.allclose(gi.Mesh(v + shift, f, origin="file").offset, 0.0)
    p = gi.Mesh(v, f, origin=(0.01, 0.0, 0.0))
    assert np.allclose(p.bounds[0], (-0.04, -0.1, -0.02))
    assert isinstance(m.trimesh, trimesh.Trimesh) and "watertight" in repr(m)


def test_an_open_mesh_warns_and_follows_its_winding():
    t = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
    keep = np.ones(len(t.faces), dtype=bool)
    keep[np.flatnonzero(t.face_normals[:, 2] > 0.9)] = False  # no lid
    with pytest.warns(GraspWarning, match="not watertight.*winding"):
        m = gi.Mesh(t.vertices, t.faces[keep])
    assert not m.is_watertight and m.volume is None
    assert np.allclose(m.offset, (0.0, 0.0, -0.1))  # the area centroid of the five faces
    s = m.sample(40)
    assert np.all(surface_distance(s.coords, m.vertices[m.faces]) < 1e-12)
    # inward as the remaining faces are wound: towards the box's middle
    inward = np.einsum("ij,ij->i", s.normal_vectors, -m.offset - s.coords)
    assert np.all(inward > 0)
    assert len(m.section((0.0, 0.0, 0.5))) == 1  # the four walls close round the box
    with pytest.warns(GraspWarning, match="1 open pieces"):
        assert m.section(normal=(1.0, 0.0, 0.0)) == []  # a U: two walls and the bottom


def test_an_inside_out_mesh_is_turned():
    t = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
    with pytest.warns(GraspWarning, match="inside out"):
        m = gi.Mesh(t.vertices, t.faces[:, ::-1])
    assert m.is_watertight and m.volume == pytest.approx(1.0)
    assert np.all(winding_number(m.sample(10).coords * 0.99, m.vertices[m.faces]) > 0.5)


# --- sampled points --------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["cube", "sphere", "mug"])
def test_samples_lie_on_the_surface_with_inward_unit_normals(meshes, name):
    m = meshes[name]
    size = float(np.linalg.norm(m.bounds[1] - m.bounds[0]))
    tri = m.vertices[m.faces]
    s = m.sample(60, seed=3)
    assert isinstance(s, gi.Points) and s.coords.shape == (60, 3)
    assert np.max(surface_distance(s.coords, tri)) < 1e-9 * size
    nrm = s.normal_vectors
    assert np.allclose(np.linalg.norm(nrm, axis=1), 1.0, atol=1e-12)
    eps = 1e-5 * size
    assert np.all(winding_number(s.coords + eps * nrm, tri) > 0.99)  # inside
    assert np.all(winding_number(s.coords - eps * nrm, tri) < 0.01)  # outside


def test_the_same_seed_gives_the_same_points(mug):
    a, b, c = mug.sample(30, seed=7), mug.sample(30, seed=7), mug.sample(30, seed=8)
    assert np.array_equal(a.coords, b.coords) and np.array_equal(a.normal_vectors, b.normal_vectors)
    assert not np.array_equal(a.coords, c.coords)
    p1 = mug.patch((-0.1, 0.0, 0.0), 0.01, 20, seed=2)
    p2 = mug.patch((-0.1, 0.0, 0.0), 0.01, 20, seed=2)
    assert np.array_equal(p1.coords, p2.coords)


def test_farthest_point_selection_spacing_is_its_covering_radius():
    """The exact guarantee: no two chosen points are closer than the largest distance from a
    pool point to the chosen set."""
    rng = np.random.default_rng(1)
    for pool in (rng.random((3000, 3)), rng.normal(size=(2000, 3)) * (1.0, 0.1, 0.01)):
        for n in (2, 10, 100):
            idx, h = gm._farthest_points(pool, n)
            chosen = pool[idx]
            assert len(set(idx.tolist())) == n
            assert min_spacing(chosen) >= h
            gap = np.min(np.linalg.norm(pool[:, None] - chosen[None], axis=2), axis=1).max()
            assert gap == pytest.approx(h, rel=1e-12)


@pytest.mark.parametrize("name", ["cube", "sphere", "mug"])
@pytest.mark.parametrize("n", [8, 40, 200])
def test_spacing_bound(meshes, name, n):
    """docs/meshes.md: no two points closer than 0.5 sqrt(area / n) on these shapes, and no
    surface point farther than 1.2 sqrt(area / n) from the nearest one (they cover evenly)."""
    m = meshes[name]
    s = m.sample(n, seed=0).coords
    spacing = math.sqrt(m.area / n)
    assert min_spacing(s) >= 0.5 * spacing
    probe, _ = trimesh.sample.sample_surface(m.trimesh, 20000, seed=5)
    far = np.min(np.linalg.norm(probe[:, None] - s[None], axis=2), axis=1).max()
    assert far <= 1.2 * spacing


def test_exactly_n_points(mug):
    for n in (1, 2, 5, 333):
        assert mug.sample(n).coords.shape == (n, 3)
        assert mug.patch((-0.1, 0.0, 0.0), 0.01, n).coords.shape == (n, 3)


# --- patches and faces -----------------------------------------------------------------------


def test_patch_is_within_radius_of_the_nearest_point_on_one_piece(mug):
    radius = 0.006  # more than the 4 mm wall: the inner wall is in the ball, but not joined
    p = mug.patch((-0.1, 0.0, 0.0), radius, 50)
    q = p.coords[0]
    r_out, wall = MUG_SIZE["radius"], MUG_SIZE["wall"]
    assert q == pytest.approx([-r_out * math.cos(math.pi / 40), 0.0, 0.0], abs=1e-12)
    assert np.max(np.linalg.norm(p.coords - q, axis=1)) <= radius
    rho = np.hypot(p.coords[:, 0], p.coords[:, 1])
    assert np.all(rho > r_out - wall / 2)  # all on the outer wall
    nrm = p.normal_vectors  # into the wall: the facets' (the wall is a 40-gon)
    assert np.all(nrm[:, 0] >= math.cos(3 * math.pi / 40) - 1e-12) and np.all(nrm[:, 2] == 0)
    assert np.max(surface_distance(p.coords, mug.vertices[mug.faces])) < 1e-12


def test_patch_does_not_jump_a_gap():
    a = trimesh.creation.box(extents=(0.1, 0.1, 0.01))
    b = a.copy()
    b.apply_translation((0.0, 0.0, 0.012))  # 2 mm above
    t = trimesh.util.concatenate([a, b])
    m = gi.Mesh.from_trimesh(t, origin="file")
    p = m.patch((0.0, 0.0, 0.0055), 0.02, 40)
    assert np.allclose(p.coords[:, 2], 0.005)  # a's top only, not b's bottom 2 mm above
    assert np.allclose(p.normal_vectors, [0.0, 0.0, -1.0])


def test_patch_does_not_cross_a_knife_edge():
    """The two faces of a thin wedge are adjacent and both reach into the ball, but the edge
    they share (the blade, 5 cm away) does not: the other face is not part of the patch."""
    v, f = prism([(0.0, 0.0), (0.1, -0.001), (0.1, 0.001)], -0.05, 0.05)
    m = gi.Mesh(v, f, origin="file")
    p = m.patch((0.05, 0.01, 0.0), 0.003, 30)
    assert np.all(p.coords[:, 1] > 0)
    assert np.max(np.linalg.norm(p.coords - p.coords[0], axis=1)) <= 0.003


def test_patch_round_an_edge_takes_both_faces():
    cube = unit_cube()
    p = cube.patch((1.0, 1.0, 0.0), 0.2, 60)
    assert p.coords[0] == pytest.approx([0.5, 0.5, 0.0])
    on_x = np.isclose(p.coords[:, 0], 0.5)
    on_y = np.isclose(p.coords[:, 1], 0.5)
    assert np.all(on_x | on_y) and on_x.sum() > 20 and on_y.sum() > 20
    assert np.allclose(p.normal_vectors[on_x & ~on_y], [-1.0, 0.0, 0.0])
    assert np.max(np.linalg.norm(p.coords - p.coords[0], axis=1)) <= 0.2


def test_faces_region_mask_and_indices():
    cube = unit_cube()
    up = cube.face_normals @ (0.0, 0.0, 1.0) > 0.9
    r = cube.faces_region(up, 50)
    assert np.allclose(r.coords[:, 2], 0.5) and np.allclose(r.normal_vectors, [0, 0, -1.0])
    same = cube.faces_region(np.flatnonzero(up), 50)
    assert np.array_equal(r.coords, same.coords)
    assert np.array_equal(cube.facing((0, 0, 1), 10), up)


def test_cube_patches_agree_with_analytic_patches_at_shared_points():
    """A mesh patch of each face of a unit cube against the analytic disc Patch there: at the
    same contact points all five indices agree (the patch measures its uncertainty from the
    surface point it grew from and its radius, the disc from its centre and radius), and the
    classical measures agree exactly."""
    cube = unit_cube()
    radius = 0.3
    centres = [(0.5, 0, 0), (-0.5, 0, 0), (0, 0.5, 0)]
    axes = [
        ((0, radius, 0), (0, 0, radius)),
        ((0, radius, 0), (0, 0, radius)),
        ((radius, 0, 0), (0, 0, radius)),
    ]
    sampled = [cube.patch(np.array(c) * 4, radius, 37) for c in centres]
    analytic = [gi.Patch.disc(c, u, v) for c, (u, v) in zip(centres, axes, strict=True)]
    for r, c in zip(sampled, centres, strict=True):
        assert r.reference is not None and r.half_extent == radius
        np.testing.assert_allclose(r.centre, c, atol=1e-15)
    pm, pa = gi.Problem(sampled), gi.Problem(analytic, samples=4)
    rng = np.random.default_rng(0)
    pick = rng.integers(0, 37, size=(300, 3))
    pos = np.stack([sampled[f].coords[pick[:, f]] for f in range(3)], axis=1)
    nrm = np.stack([sampled[f].normal_vectors[pick[:, f]] for f in range(3)], axis=1)
    assert np.allclose(nrm, np.stack([r.normals(4)[0] for r in analytic])[None])
    raw_m, raw_a = gi.evaluate(pm, pos), gi.evaluate(pa, pos)
    assert np.allclose(raw_m, raw_a, rtol=1e-12, atol=1e-15)
    names = ["epsilon_l1", "force_closure", "gws_volume"]
    mm = gi.evaluate(pm, pos, normals=nrm, measures=names, torque_scale=1.0)
    ma = gi.evaluate(pa, pos, normals=nrm, measures=names, torque_scale=1.0)
    for name in names:
        assert np.allclose(mm[name], ma[name], rtol=1e-12, atol=1e-15), name


def test_cube_face_mesh_normals_plan_as_the_analytic_rectangles():
    """Points at an analytic rectangle's samples with the mesh's normals plan as the
    rectangle itself (same centre and extent: the grid's centroid and corner)."""
    cube = unit_cube()
    rects = [
        gi.Patch.rectangle((0.5, 0, 0), (0, 0.25, 0), (0, 0, 0.25)),
        gi.Patch.rectangle((-0.5, 0, 0), (0, 0.25, 0), (0, 0, 0.25)),
        gi.Patch.rectangle((0, 0.5, 0), (0.25, 0, 0), (0, 0, 0.25)),
    ]
    pts = []
    for r in rects:
        p = r.points(5)
        face = [cube.nearest(x)[1] for x in p]
        pts.append(gi.Points(p, -cube.face_normals[face]))
    task = gi.Task.preset("equal")
    a = gi.plan(gi.Problem(rects, samples=5, contact="frictionless"), task)
    b = gi.plan(gi.Problem(pts, contact="frictionless"), task)
    assert a.best.index == b.best.index
    assert a.best.composite == pytest.approx(b.best.composite, rel=1e-12)
    assert np.allclose(a.best.raw, b.best.raw, rtol=1e-12)


# --- file formats ----------------------------------------------------------------------------


def test_stl_obj_ply_plan_to_the_same_optimum(tmp_path):
    # dyadic sizes: every coordinate is exact in float32 (binary STL) and in decimal (OBJ)
    t = trimesh.creation.box(extents=(0.0625, 0.125, 0.25))
    results, regions = [], []
    for ext in ("stl", "obj", "ply"):
        path = tmp_path / f"box.{ext}"
        t.export(path)
        m = gi.Mesh.load(path)
        assert m.is_watertight and m.volume == pytest.approx(0.0625 * 0.125 * 0.25)
        rs = [m.patch(c, 0.03, 12) for c in ((0.1, 0, 0), (-0.1, 0, 0), (0, 0.1, 0.05))]
        regions.append(rs)
        results.append(gi.plan(gi.Problem(rs), gi.Task.preset("equal")))
    for rs, res in zip(regions[1:], results[1:], strict=True):
        assert res.best.index == results[0].best.index
        assert res.best.composite == pytest.approx(results[0].best.composite, rel=1e-12)
        for a, b in zip(rs, regions[0], strict=True):
            assert np.allclose(a.coords, b.coords, rtol=0, atol=1e-15)


def test_stl_obj_ply_of_the_mug_plan_alike(tmp_path):
    base = gi.Mesh.load(EXAMPLES / "mug.stl", origin="file")
    best = set()
    for ext in ("obj", "ply"):
        path = tmp_path / f"mug.{ext}"
        base.trimesh.export(path)
        m = gi.Mesh.load(path, origin=(0.0, 0.0, 0.04))
        problem = gi.Problem(
            [
                m.patch((0.1 * math.cos(a), 0.1 * math.sin(a), 0.0), 0.012, 14)
                for a in (math.pi, math.pi / 3, -math.pi / 3)
            ]
        )
        best.add(gi.plan(problem, gi.Task.preset("equal")).best.index)
    assert len(best) == 1


# --- sections --------------------------------------------------------------------------------


def test_plane_axes():
    table = {
        (0, 0, 1): ("x", "y"),
        (0, 0, -1): ("x", "-y"),
        (0, 1, 0): ("x", "-z"),
        (0, -1, 0): ("x", "z"),
        (1, 0, 0): ("y", "z"),
        (-1, 0, 0): ("y", "-z"),
    }
    axis = {"x": (1, 0, 0), "y": (0, 1, 0), "z": (0, 0, 1)}
    for normal, (u, v) in table.items():
        uu, vv, nn = gm.plane_axes(normal)
        want_u = np.array(axis[u.strip("-")]) * (-1 if u.startswith("-") else 1)
        want_v = np.array(axis[v.strip("-")]) * (-1 if v.startswith("-") else 1)
        assert np.allclose(uu, want_u) and np.allclose(vv, want_v) and np.allclose(nn, normal)


def peg_outline():
    v, f = prism(PEG, -0.02, 0.02)
    (outline,) = gi.Mesh(v, f, origin="file").section()
    return outline


def test_section_of_an_extruded_peg_is_its_outline():
    o = peg_outline()
    assert not o.is_hole and o.length == pytest.approx(0.32) and o.area == pytest.approx(0.006)
    # starts on the right side level with the centroid, runs counter-clockwise
    want = [(0.03, -0.05), (0.03, 0.0), (-0.03, 0.0), (-0.03, -0.1), (0.03, -0.1)]
    assert np.allclose(o.vertices, want, atol=1e-15)
    assert np.allclose(o.normals, [(-1, 0), (0, -1), (1, 0), (0, 1), (-1, 0)])
    assert np.allclose(o.to_3d(o.vertices)[:, 2], 0.0)
    assert np.allclose(o.polyline.vertices, want + want[:1])


def test_planar_plan_on_the_peg_section_equals_the_hand_typed_polylines():
    o = peg_outline()
    L = o.length
    parts = [
        o.part(0.14 / L, 0.18 / L),  # left side, downwards
        o.part(0.30 / L, 0.01 / L),  # right side, upwards through the start
        o.part(0.20 / L, 0.26 / L),  # round the bottom-left corner, along the bottom
    ]
    typed = [
        gi.Polyline([(-0.03, -0.03), (-0.03, -0.07)]),
        gi.Polyline([(0.03, -0.07), (0.03, -0.05), (0.03, -0.04)]),
        gi.Polyline([(-0.03, -0.09), (-0.03, -0.1), (0.02, -0.1)]),
    ]
    for a, b in zip(parts, typed, strict=True):
        assert np.allclose(a.vertices, b.vertices, rtol=0, atol=1e-15)
    task = gi.Task.preset("peg_in_hole")
    ra = gi.plan(gi.Problem(parts, samples=11), task)
    rb = gi.plan(gi.Problem(typed, samples=11), task)
    assert ra.best.index == rb.best.index
    assert ra.best.composite == pytest.approx(rb.best.composite, rel=1e-12)
    assert np.allclose(ra.best.raw, rb.best.raw, rtol=1e-12)
    # and as Points with the outline's inward normals, sampled as a polyline is
    pts = [o.points(0.14 / L, 0.18 / L, 11)]
    assert np.allclose(pts[0].coords, typed[0].points(11), atol=1e-15)
    assert np.allclose(pts[0].normal_vectors, [1.0, 0.0])


def test_outline_parts_wrap_and_check_their_arguments():
    o = peg_outline()
    with pytest.warns(GraspWarning, match="on 1 of 5 edges"):  # the top edge's line has O_o
        whole = o.part(0.0, 1.0)
    assert np.allclose(whole.vertices, o.polyline.vertices)
    wrap = o.part(0.8, 0.1)  # from the bottom, round the corner, through the start
    assert np.allclose(wrap.vertices[0], o.at(0.8)) and np.allclose(wrap.vertices[-1], o.at(0.1))
    assert np.allclose(wrap.vertices[1:-1], [o.vertices[4], o.vertices[0]])
    for bad in ((0.5, 0.5), (-0.1, 0.5), (0.2, 1.5), ("a", 0.5), (float("nan"), 0.1)):
        with pytest.raises(InvalidProblemError, match="start|end"):
            o.part(*bad)


def test_mug_section_outlines_and_normals(mug):
    outer, inner, handle = mug.section()
    assert not outer.is_hole and inner.is_hole and not handle.is_hole
    r_out, wall = MUG_SIZE["radius"], MUG_SIZE["wall"]
    assert np.allclose(np.hypot(*outer.vertices.T).max(), r_out)
    assert np.allclose(np.hypot(*inner.vertices.T).max(), r_out - wall)
    assert handle.vertices[:, 0].min() > r_out
    # inward normals point into the material: the hole's away from the axis
    mid = 0.5 * (inner.vertices + np.roll(inner.vertices, -1, axis=0))
    assert np.all(np.einsum("ij,ij->i", inner.normals, mid) > 0)
    mid = 0.5 * (outer.vertices + np.roll(outer.vertices, -1, axis=0))
    assert np.all(np.einsum("ij,ij->i", outer.normals, mid) < 0)
    outer.part(0.4, 0.6)  # the 2-D origin is inside the outer wall: no warning
    with pytest.warns(GraspWarning, match="not inward"):
        inner.part(0.4, 0.6)
    pts = inner.points(0.4, 0.6, 9)
    assert np.all(np.einsum("ij,ij->i", pts.normal_vectors, pts.coords) > 0)
    assert mug.section((0.0, 0.0, 1.0)) == []


def test_section_through_a_face_cuts_just_below_it():
    """Vertices on the plane count as on its normal side: a plane through the peg's top face
    cuts just below it (the top's outline), one through its bottom face misses the peg."""
    v, f = prism(PEG, -0.02, 0.02)
    m = gi.Mesh(v, f, origin="file")
    (o,) = m.section((0.0, 0.0, 0.02))
    assert np.allclose(o.vertices, peg_outline().vertices, atol=1e-15)
    assert m.section((0.0, 0.0, -0.02)) == []


# --- bad input -------------------------------------------------------------------------------


def test_bad_files_name_the_file(tmp_path):
    cases = {
        "missing.stl": None,
        "empty.stl": b"",
        "garbage.stl": b"this is not a mesh at all" * 4,
        "garbage.ply": b"garbage\n",
        "points.obj": b"v 0 0 0\nv 1 0 0\nv 0 1 0\n",
        "nan.obj": b"v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n",
        "flat.obj": b"v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n",
        "mesh.xyz": b"v 0 0 0\n",
        "noext": b"v 0 0 0\n",
    }
    why = {
        "missing.stl": "cannot read",
        "empty.stl": "empty",
        "garbage.stl": "no triangles",
        "garbage.ply": "not a readable PLY",
        "points.obj": "no triangles",
        "nan.obj": "not finite",
        "flat.obj": "zero area",
        "mesh.xyz": "unknown mesh format",
        "noext": "unknown mesh format",
    }
    for name, data in cases.items():
        path = tmp_path / name
        if data is not None:
            path.write_bytes(data)
        with pytest.raises(InvalidProblemError, match=why[name]) as err:
            gi.Mesh.load(path)
        assert str(path) in str(err.value), name


def test_bad_arrays_and_arguments_name_the_argument(mug):
    t = trimesh.creation.box()
    v, f = t.vertices, t.faces
    bad_mesh = [
        ((v[:, :2], f), {}, "vertices"),
        ((v, f.astype(float)), {}, "faces"),
        ((v, f + 100), {}, "outside"),
        ((np.where(np.arange(8)[:, None] == 3, np.inf, v), f), {}, "not finite"),
        ((v, f), {"origin": "middle"}, "origin"),
        ((v, f), {"origin": (1.0, 2.0)}, "origin"),
        ((v, f), {"origin": (0.0, float("nan"), 0.0)}, "origin"),
        ((v, f), {"scale": 0}, "scale"),
        ((v, f), {"scale": -1.0}, "scale"),
        ((v, f), {"scale": "big"}, "scale"),
    ]
    for args, kw, match in bad_mesh:
        with pytest.raises(InvalidProblemError, match=match):
            gi.Mesh(*args, **kw)
    for n in (0, -1, 1.5, True, "3", gm.MAX_SAMPLES + 1):
        with pytest.raises(InvalidProblemError, match="n must"):
            mug.sample(n)
    for seed in (-1, 0.5, None):
        with pytest.raises(InvalidProblemError, match="seed"):
            mug.sample(5, seed=seed)
    for radius in (0, -0.01, float("nan"), float("inf"), "wide", None):
        with pytest.raises(InvalidProblemError, match="radius"):
            mug.patch((0.1, 0.0, 0.0), radius, 5)
    for centre in ((0.1, 0.0), "here", (0.0, float("nan"), 0.0)):
        with pytest.raises(InvalidProblemError, match="centre"):
            mug.patch(centre, 0.01, 5)
    count = len(mug.faces)
    for faces, match in (
        (np.ones(count - 1, dtype=bool), "one entry per face"),
        (np.zeros(count, dtype=bool), "no face"),
        ([count], "outside"),
        ([0.5], "indices"),
        ([[1, 2]], "indices"),
    ):
        with pytest.raises(InvalidProblemError, match=match):
            mug.faces_region(faces, 5)
    for normal in ((0, 0, 0), (0, 1)):
        with pytest.raises(InvalidProblemError, match="normal"):
            mug.section(normal=normal)
    with pytest.raises(InvalidProblemError, match="angle"):
        mug.facing((0, 0, 1), 200)
    with pytest.raises(InvalidProblemError, match="trimesh.Trimesh"):
        gi.Mesh.from_trimesh("mug.stl")


def test_missing_trimesh_is_a_clear_error(monkeypatch):
    monkeypatch.setitem(sys.modules, "trimesh", None)
    with pytest.raises(MissingDependencyError, match=r'pip install trimesh'):
        gi.Mesh.load(EXAMPLES / "mug.stl")
    with pytest.raises(ImportError, match="trimesh"):
        gi.scenarios.mug()


def test_import_graspidx_does_not_import_trimesh():
    code = (
        "import sys; sys.modules['trimesh'] = None; import graspidx as gi; "
        "p, t = gi.scenarios.peg_in_hole('a'); print(gi.plan(p, t).best.index)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "1149"


# --- task files ------------------------------------------------------------------------------


def write_task(tmp_path, body, mesh="cube.stl"):
    t = trimesh.creation.box(extents=(0.1, 0.1, 0.1))
    t.export(tmp_path / "cube.stl")
    path = tmp_path / "task.toml"
    obj = f'[object]\nmesh = "{mesh}"\n' if mesh else ""
    path.write_text(obj + body)
    return path


PATCHES = """
[problem]
samples = 9

[[problem.regions]]
kind = "mesh_patch"
centre = [0.2, 0.0, 0.0]
radius = 0.02

[[problem.regions]]
kind = "mesh_patch"
centre = [-0.2, 0.0, 0.0]
radius = 0.02
samples = 7
seed = 3

[[problem.regions]]
kind = "mesh_faces"
normal = [0.0, 1.0, 0.0]
"""


def test_task_file_mesh_regions(tmp_path, monkeypatch):
    path = write_task(tmp_path, PATCHES)
    monkeypatch.chdir(ROOT)  # the mesh is found next to the task file, not here
    tf = taskfile.load(path)
    assert isinstance(tf.mesh, gi.Mesh) and tf.mesh.source == str(tmp_path / "cube.stl")
    m = gi.Mesh.load(tmp_path / "cube.stl")
    want = [
        m.patch((0.2, 0, 0), 0.02, 9),
        m.patch((-0.2, 0, 0), 0.02, 7, seed=3),
        m.faces_region(m.facing((0, 1, 0), 10), 9),
    ]
    for got, w in zip(tf.problem.regions, want, strict=True):
        assert np.array_equal(got.coords, w.coords)
    assert tf.problem.sample_counts == (9, 7, 9)


def test_task_file_section_and_object_keys(tmp_path):
    v, f = prism(PEG, -0.02, 0.02)
    trimesh.Trimesh(v * 1000.0, f).export(tmp_path / "peg.ply")
    body = """
[object]
mesh = "peg.ply"
scale = 0.001
origin = "file"

[problem]
samples = 11

[[problem.regions]]
kind = "mesh_section"
start = 0.4375
end = 0.5625

[[problem.regions]]
kind = "mesh_section"
origin = [0.0, 0.0, 0.01]
normal = [0.0, 0.0, 1.0]
start = 0.9375
end = 0.03125

[[problem.regions]]
kind = "mesh_section"
start = 0.625
end = 0.8125
samples = 5

[task]
preset = "peg_in_hole"
"""
    (tmp_path / "sec.toml").write_text(body)
    tf = taskfile.load(tmp_path / "sec.toml")
    o = peg_outline()
    want = [o.part(0.4375, 0.5625), o.part(0.9375, 0.03125), o.part(0.625, 0.8125)]
    for got, w in zip(tf.problem.regions, want, strict=True):
        assert isinstance(got, gi.Polyline)
        assert np.allclose(got.vertices, w.vertices, atol=1e-15)
    assert tf.problem.samples == (11, 11, 5)
    gi.plan(tf.problem, tf.task)


BAD_TASKS = [
    ('[object]\nmesh = "nothere.stl"\n' + PATCHES, "object.mesh: cannot read"),
    ('[object]\nmesh = "cube.stl"\ncolour = "red"\n' + PATCHES, r"\[object\]: unknown key colour"),
    ("[object]\nscale = 2.0\n" + PATCHES, "object.mesh is missing"),
    ("[object]\nmesh = 3\n" + PATCHES, "object.mesh must be a file name"),
    ('[object]\nmesh = "cube.stl"\nscale = -1\n' + PATCHES, "object.scale must be a number > 0"),
    ('[object]\nmesh = "cube.stl"\norigin = "top"\n' + PATCHES, "object.origin must be"),
    ('[object]\nmesh = "cube.stl"\norigin = [1, 2]\n' + PATCHES, "object.origin must have 3"),
    (PATCHES, r"problem.regions\[0\].kind: a mesh_patch region needs an \[object\] mesh"),
]


@pytest.mark.parametrize("body,match", BAD_TASKS)
def test_task_file_object_errors_name_the_key(tmp_path, body, match):
    path = write_task(tmp_path, body, mesh=None)
    with pytest.raises(TaskFileError, match=match):
        taskfile.load(path)


REGION_ERRORS = [
    ('kind = "mesh_patch"\nradius = 0.01', r"regions\[0\].centre is missing"),
    ('kind = "mesh_patch"\ncentre = [0.1, 0.0]\nradius = 0.01', r"regions\[0\].centre must have 3"),
    ('kind = "mesh_patch"\ncentre = [0.1, 0, 0]', r"regions\[0\].radius is missing"),
    ('kind = "mesh_patch"\ncentre = [0.1, 0, 0]\nradius = 0', r"regions\[0\].radius must be"),
    (
        'kind = "mesh_patch"\ncentre = [0.1, 0, 0]\nradius = 0.01\nseed = -2',
        r"regions\[0\].seed must be an integer >= 0",
    ),
    (
        'kind = "mesh_patch"\ncentre = [0.1, 0, 0]\nradius = 0.01\nsamples = 0',
        r"regions\[0\]: n must be at least 1",
    ),
    (
        'kind = "mesh_patch"\ncentre = [0.1, 0, 0]\nradius = 0.01\nshape = "disc"',
        r"regions\[0\]: unknown key shape",
    ),
    ('kind = "mesh_faces"\nangle = 5', r"regions\[0\].normal is missing"),
    ('kind = "mesh_faces"\nnormal = [0, 0, 1]\nangle = 200', r"regions\[0\].angle must be"),
    ('kind = "mesh_faces"\nnormal = [1, 1, 0]\nangle = 1', r"regions\[0\]: no face"),
    ('kind = "mesh_faces"\nnormal = [0, 0, 0]', r"regions\[0\]: normal must not be the zero"),
    ('kind = "mesh_section"\noutline = 1', r"regions\[0\].outline must be below 1"),
    ('kind = "mesh_section"\nstart = 0.5\nend = 0.5', r"regions\[0\].end must differ"),
    ('kind = "mesh_section"\nstart = 1.5', r"regions\[0\].start must be a number in \[0, 1\]"),
    ('kind = "mesh_section"\norigin = [0, 0, 1]', r"regions\[0\]: the plane .* does not cut"),
]


@pytest.mark.parametrize("region,match", REGION_ERRORS)
def test_task_file_region_errors_name_the_key(tmp_path, region, match):
    path = write_task(tmp_path, f"[[problem.regions]]\n{region}\n")
    with pytest.raises(TaskFileError, match=match):
        taskfile.load(path)


# --- examples and scenarios ------------------------------------------------------------------


@pytest.mark.parametrize("fingers,example", [(3, "mug_3f.toml"), (4, "mug_4f.toml")])
def test_mug_scenario_plans_as_its_example(fingers, example):
    problem, task = gi.scenarios.mug(fingers)
    assert problem.count >= 97336
    res = gi.plan(problem, task)
    tf = taskfile.load(EXAMPLES / example)
    assert tf.problem.count == problem.count
    ex = gi.plan(tf.problem, tf.task)
    # the example reads the STL (float32 coordinates): the same optimum
    assert ex.best.index == res.best.index
    assert ex.best.composite == pytest.approx(res.best.composite, rel=1e-5)


def test_mug_section_example_plans():
    tf = taskfile.load(EXAMPLES / "mug_section.toml")
    assert tf.problem.dim == 2 and tf.problem.count == 21**3
    res = gi.plan(tf.problem, tf.task)
    p = res.best.positions
    assert np.allclose(np.hypot(p[:, 0], p[:, 1]), MUG_SIZE["radius"], rtol=0.01)


def test_make_mug_writes_the_example(tmp_path):
    out = tmp_path / "mug.stl"
    subprocess.run(
        [sys.executable, str(EXAMPLES / "make_mug.py"), str(out)], check=True, capture_output=True
    )
    assert out.read_bytes() == (EXAMPLES / "mug.stl").read_bytes()


def test_readme_one_liner_plans_1e5_candidates_in_about_a_second():
    start = time.perf_counter()
    m = gi.Mesh.load(EXAMPLES / "mug.stl", origin=(0, 0, 0.04))
    fingers = [
        m.patch((0.1 * math.cos(a), 0.1 * math.sin(a), 0), 0.012, 47)
        for a in np.radians([180, 60, -60])
    ]
    result = gi.plan(gi.Problem(fingers), gi.Task.preset("equal"))
    elapsed = time.perf_counter() - start
    assert result.count == 47**3 > 1e5
    print(
        f"\nload + regions + plan of {result.count} candidates: {elapsed:.3f} s "
        f"(plan {result.elapsed:.3f} s)"
    )
    assert elapsed < 5.0  # about 0.1 s here; generous for slow machines


def test_simulation_files_take_an_object_relative_to_themselves(tmp_path, monkeypatch):
    """``graspidx simulate`` files take ``[object]`` too, its mesh relative to the file (not
    to the current directory)."""
    import shutil

    from graspidx.emulator.files import load_simulation

    here = tmp_path / "tasks"
    here.mkdir()
    shutil.copy(EXAMPLES / "mug.stl", here / "mug.stl")
    text = (EXAMPLES / "mug_section.toml").read_text()
    (here / "sim.toml").write_text(text + '\n[simulation]\nduration = 0.1\n')
    monkeypatch.chdir(tmp_path)  # the mesh is not in the current directory
    sim = load_simulation(here / "sim.toml")
    assert sim.problem is not None and len(sim.problem.regions) == 3
    assert sim.grasp is not None and sim.grasp.shape == (3, 2)
