"""Tests of the 3-D pictures of a spatial grasp (graspidx.plotting.plot_grasp, plot_report).

The artists are found by gid and checked against values from the problem and the plan, not
from the plotting code: a normal arrow ends at its contact and runs along the region's own
inward normal at the grasp's sample; a cone's apex is the contact and its rim is at
``atan(friction)`` from the outward normal; the mesh collection has one polygon per face.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")
pytest.importorskip("trimesh")

from matplotlib.figure import Figure  # noqa: E402
from matplotlib.image import imread  # noqa: E402

import graspidx as gi  # noqa: E402
from graspidx import plotting  # noqa: E402
from graspidx.exceptions import InvalidArgumentError  # noqa: E402
from graspidx.plotting import report  # noqa: E402

# --------------------------------------------------------------------------- fixtures


@pytest.fixture(scope="module")
def mug_mesh():
    return gi.scenarios.mug_mesh()


@pytest.fixture(scope="module")
def mug_result():
    problem, task = gi.scenarios.mug(samples=12)
    return gi.plan(problem, task, keep="all", top=10)


def box_result(contact: str, friction: float = 0.5):
    problem, _ = gi.scenarios.box_grasp(fingers=3, samples=3, contact=contact)
    return gi.plan(problem, gi.Task.preset("equal") if friction == 0.5
                   else gi.Task(weights=(1, 1, 1, 1, 1), friction=friction))


def by_gid(ax, prefix: str) -> list:
    found = [a for a in [*ax.lines, *ax.collections]
             if (a.get_gid() or "").startswith(prefix)]
    return sorted(found, key=lambda a: a.get_gid())


def exact_gid(ax, name: str) -> list:
    return [a for a in [*ax.lines, *ax.collections] if a.get_gid() == name]


def region_normal(problem, grasp, f: int) -> np.ndarray:
    """The inward normal of finger f's region at the grasp's sample, from the region."""
    region, n = problem.regions[f], problem.samples[f]
    return np.asarray(region.normals(n), float)[grasp.samples[f]]


def image_std(path) -> float:
    image = imread(path)
    return float(np.asarray(image[..., :3], float).std())


def quiver_segment(coll) -> np.ndarray:
    """The shaft of a one-arrow 3-D quiver: (tail, tip) in data coordinates. mplot3d keeps
    the 3-D segments in ``_segments3d``: the shaft from tip to tail, then the head's two
    strokes, each from the tip."""
    segs = [np.asarray(s, float) for s in coll._segments3d]
    tip, tail = segs[0]
    assert len(segs) == 3 and all(np.array_equal(s[0], tip) for s in segs[1:])
    return np.array([tail, tip])


# --------------------------------------------------------------------------- the picture


@pytest.mark.parametrize("with_mesh", [False, True])
def test_png_is_written_and_not_blank(mug_result, mug_mesh, tmp_path, with_mesh):
    target = tmp_path / "grasp.png"
    fig = plotting.plot_grasp(mug_result, mesh=mug_mesh if with_mesh else None, path=target)
    assert isinstance(fig, Figure)
    assert target.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    image = imread(target)
    assert image.shape[0] > 300 and image.shape[1] > 300
    # A blank (white) picture has std 0; this one has axes, points, arrows (and a mesh).
    assert image_std(target) > 0.05
    (ax,) = fig.axes
    assert ax.name == "3d"
    assert len(exact_gid(ax, "mesh")) == (1 if with_mesh else 0)


def test_mesh_adds_to_the_picture(mug_result, mug_mesh, tmp_path):
    plain, meshed = tmp_path / "plain.png", tmp_path / "meshed.png"
    plotting.plot_grasp(mug_result, path=plain)
    plotting.plot_grasp(mug_result, mesh=mug_mesh, path=meshed)
    a, b = imread(plain)[..., :3], imread(meshed)[..., :3]
    assert a.shape == b.shape
    assert np.mean(np.any(np.abs(a - b) > 0.02, axis=-1)) > 0.05  # the mug covers > 5 %


def test_mesh_collection_has_every_face(mug_result, mug_mesh):
    fig = plotting.plot_grasp(mug_result, mesh=mug_mesh)
    (coll,) = exact_gid(fig.axes[0], "mesh")
    assert len(coll.get_facecolor()) == len(mug_mesh.faces)  # one shaded colour per face
    fig.canvas.draw()  # projects the faces: one path each
    assert len(coll.get_paths()) == len(mug_mesh.faces)
    # The 3-D limits take the whole mesh in (the handle reaches x = 0.06).
    ax = fig.axes[0]
    lo, hi = mug_mesh.bounds
    for (a, b), low, high in zip((ax.get_xlim(), ax.get_ylim(), ax.get_zlim()), lo, hi,
                                 strict=True):
        assert a <= low and b >= high


def test_point_contacts_normals_and_cones(mug_result, mug_mesh):
    fig = plotting.plot_grasp(mug_result, mesh=mug_mesh)
    ax = fig.axes[0]
    best = mug_result.best
    positions = np.asarray(best.positions, float)
    nf = len(positions)
    normals = by_gid(ax, "normal-")
    assert [a.get_gid() for a in normals] == [f"normal-{i + 1}" for i in range(nf)]
    cones = [a for a in by_gid(ax, "cone-") if not a.get_gid().endswith("-rim")]
    assert [a.get_gid() for a in cones] == [f"cone-{i + 1}" for i in range(nf)]
    assert by_gid(ax, "torsion-") == []
    mu = mug_result.task.friction
    for f in range(nf):
        n = region_normal(mug_result.problem, best, f)
        tail, tip = quiver_segment(normals[f])
        np.testing.assert_allclose(tip, positions[f], atol=1e-12)  # ends at the contact
        d = tip - tail
        np.testing.assert_allclose(d / np.linalg.norm(d), n, atol=1e-9)  # inward
        (rim,) = exact_gid(ax, f"cone-{f + 1}-rim")
        pts = np.column_stack(rim.get_data_3d())
        for r in pts:
            v = r - positions[f]
            angle = math.acos(np.clip(v @ -n / np.linalg.norm(v), -1, 1))
            assert angle == pytest.approx(math.atan(mu), abs=1e-9)


def test_frictionless_contacts_have_normals_but_no_cones():
    res = box_result("frictionless")
    fig = plotting.plot_grasp(res)
    ax = fig.axes[0]
    assert len(by_gid(ax, "normal-")) == 3
    assert by_gid(ax, "cone-") == [] and by_gid(ax, "torsion-") == []


def test_soft_fingers_have_cones_and_torsion_rings():
    res = box_result("soft_finger")
    fig = plotting.plot_grasp(res, box=gi.scenarios.BOX_HALF)
    ax = fig.axes[0]
    assert len(by_gid(ax, "normal-")) == 3
    assert len([a for a in by_gid(ax, "cone-") if not a.get_gid().endswith("-rim")]) == 3
    rings = by_gid(ax, "torsion-")
    assert len(rings) == 3
    positions = np.asarray(res.best.positions, float)
    for f, ring in enumerate(rings):
        pts = np.column_stack(ring.get_data_3d())
        n = region_normal(res.problem, res.best, f)
        # A circle about the normal: every point at the same distance from the axis, in a
        # plane perpendicular to it, outside the object.
        rel = pts - positions[f]
        along = rel @ n
        assert np.ptp(along) < 1e-12 and along[0] < 0
        radial = np.linalg.norm(rel - np.outer(along, n), axis=1)
        assert np.ptp(radial) < 1e-12 and radial[0] > 0


def test_friction_comes_from_the_task_or_the_argument():
    res = box_result("point_friction", friction=1.0)  # 45 degrees
    positions = np.asarray(res.best.positions, float)

    def angle(fig) -> float:
        (rim,) = exact_gid(fig.axes[0], "cone-1-rim")
        r = np.column_stack(rim.get_data_3d())[0]
        n = region_normal(res.problem, res.best, 0)
        v = r - positions[0]
        return math.degrees(math.acos(v @ -n / np.linalg.norm(v)))

    assert angle(plotting.plot_grasp(res)) == pytest.approx(45.0)
    assert angle(plotting.plot_grasp(res, friction=0.2)) == pytest.approx(
        math.degrees(math.atan(0.2)))
    # problem + grasp (no result): the Task default, 0.5.
    assert angle(plotting.plot_grasp(res.problem, res.best)) == pytest.approx(
        math.degrees(math.atan(0.5)))
    # zero friction: no cone.
    fig = plotting.plot_grasp(res, friction=0.0)
    assert by_gid(fig.axes[0], "cone-") == []
    for bad in (-1.0, float("nan"), "much"):
        with pytest.raises(InvalidArgumentError):
            plotting.plot_grasp(res, friction=bad)


def test_switches_leave_normals_and_cones_out(mug_result):
    ax = plotting.plot_grasp(mug_result, show_cones=False).axes[0]
    assert len(by_gid(ax, "normal-")) == 3 and by_gid(ax, "cone-") == []
    ax = plotting.plot_grasp(mug_result, show_normals=False).axes[0]
    assert by_gid(ax, "normal-") == [] and len(by_gid(ax, "cone-")) == 6  # 3 cones + 3 rims


def test_positions_array_finds_the_normals_of_coinciding_samples(mug_result):
    positions = np.asarray(mug_result.best.positions, float)
    fig = plotting.plot_grasp(mug_result.problem, positions)
    ax = fig.axes[0]
    normals = by_gid(ax, "normal-")
    assert len(normals) == 3
    for f in range(3):
        tail, tip = quiver_segment(normals[f])
        n = region_normal(mug_result.problem, mug_result.best, f)
        np.testing.assert_allclose((tip - tail) / np.linalg.norm(tip - tail), n, atol=1e-9)
    assert ax.get_title() == "grasp"
    # Off the samples: no normal is known, none is drawn.
    fig = plotting.plot_grasp(mug_result.problem, positions * 1.01)
    assert by_gid(fig.axes[0], "normal-") == []


def test_result_as_first_argument_is_the_best_grasp(mug_result):
    fig = plotting.plot_grasp(mug_result)
    contacts = by_gid(fig.axes[0], "contact-")
    got = np.vstack([np.column_stack(c.get_data_3d()) for c in contacts])
    np.testing.assert_allclose(got, mug_result.best.positions)
    assert f"#{mug_result.best.index}" in fig.axes[0].get_title()
    second = mug_result.top(2)[1]
    fig = plotting.plot_grasp(mug_result, second)
    assert f"#{second.index}" in fig.axes[0].get_title()


def test_spatial_segment_without_normals_draws_none():
    problem = gi.Problem(
        regions=[
            gi.Segment((-0.05, -0.03, 0.0), (-0.05, 0.03, 0.0)),
            gi.Segment((0.05, -0.03, 0.02), (0.05, 0.03, 0.02)),
            gi.Segment((-0.02, -0.05, -0.03), (0.02, -0.05, 0.03)),
        ],
        samples=3,
    )
    res = gi.plan(problem, gi.Task(weights=(1, 1, 1, 1, 1)))
    ax = plotting.plot_grasp(res).axes[0]
    assert by_gid(ax, "normal-") == [] and by_gid(ax, "cone-") == []
    assert len(by_gid(ax, "contact-")) == 3


def test_planar_problem_unchanged_and_rejects_a_mesh(mug_mesh):
    problem, task = gi.scenarios.peg_in_hole("a")
    res = gi.plan(problem, task)
    ax = plotting.plot_grasp(problem, res.best).axes[0]
    assert ax.name != "3d"
    assert by_gid(ax, "normal-") == [] and by_gid(ax, "cone-") == []
    with pytest.raises(InvalidArgumentError, match="spatial"):
        plotting.plot_grasp(problem, res.best, mesh=mug_mesh)


def test_bad_mesh_and_missing_grasp(mug_result):
    with pytest.raises(InvalidArgumentError, match="mesh"):
        plotting.plot_grasp(mug_result, mesh="mug.stl")
    with pytest.raises(InvalidArgumentError, match="mesh"):
        plotting.plot_grasp(mug_result, mesh=(np.zeros((3, 3)), np.array([[0, 1, 5]])))
    with pytest.raises(InvalidArgumentError, match="grasp"):
        plotting.plot_grasp(mug_result.problem)


def test_mesh_as_vertex_and_face_arrays(mug_result, mug_mesh):
    fig = plotting.plot_grasp(mug_result, mesh=(mug_mesh.vertices, mug_mesh.faces))
    assert len(exact_gid(fig.axes[0], "mesh")) == 1


def test_a_mesh_of_twenty_thousand_faces_draws_quickly(tmp_path):
    import trimesh

    sphere = gi.Mesh.from_trimesh(trimesh.creation.uv_sphere(radius=0.05, count=[72, 72]))
    assert len(sphere.faces) >= 20_000
    problem = gi.Problem([sphere.patch(c, 0.01, 8) for c in
                          ((0.05, 0, 0), (-0.03, 0.04, 0), (-0.03, -0.04, 0))])
    res = gi.plan(problem, gi.Task.preset("equal"))
    start = time.perf_counter()
    plotting.plot_grasp(res, mesh=sphere, path=tmp_path / "sphere.png")
    elapsed = time.perf_counter() - start
    # Measured: 0.8-1.3 s (20160 faces). A legend placed with loc="best" tested every face
    # against the legend and took about 9 s: keep well below that.
    assert elapsed < 4.0, f"{elapsed:.2f} s"


# --------------------------------------------------------------------------- plot_report


def test_report_of_a_spatial_plan_writes_png_and_html(mug_result, mug_mesh, tmp_path):
    pytest.importorskip("plotly")
    paths = plotting.plot_report(mug_result, tmp_path, mesh=mug_mesh)
    names = [p.name for p in paths]
    assert names == ["grasp.png", "grasp.html", "composite.png", "radar.png"]
    assert (tmp_path / "grasp.html").read_text()[:15].lower() == "<!doctype html>"


def test_report_html_switch_and_planar(mug_result, tmp_path, monkeypatch):
    paths = plotting.plot_report(mug_result, tmp_path / "a", html=False)
    assert "grasp.html" not in [p.name for p in paths]
    monkeypatch.setattr(report, "plotly_available", lambda: False)
    paths = plotting.plot_report(mug_result, tmp_path / "b")
    assert [p.name for p in paths][:2] == ["grasp.png", "composite.png"]
    problem, task = gi.scenarios.peg_in_hole("a")
    paths = plotting.plot_report(gi.plan(problem, task), tmp_path / "c", html=True)
    assert "grasp.html" not in [p.name for p in paths]
