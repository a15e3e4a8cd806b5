"""The cylinder patch (``gi.CylinderPatch``, kind ``"cylinder_patch"``): its samples and
normals against an independent NumPy oracle, its centre and half-extent through the plans
of the same points as a point set, exactness (pruned = exhaustive = keep="all"), task files,
pictures, a MuJoCo execution on a cylinder mesh, and bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

import graspidx as gi
from graspidx.exceptions import InvalidProblemError, TaskFileError
from graspidx.problem import taskfile
from mujoco_required import needs_mujoco


def oracle(centre, axis, radius, height, n, span=360.0, facing=None, along=None,
           around=None):
    """Samples, inward normals, centre and half-extent of a cylinder patch, from its
    definition (docs/reference/task-file.md): rings at ``t = h/2 (-1 + 2 a / (m - 1))``,
    angles over the span (edges included; the whole turn from ``-pi`` in ``k`` steps), the
    centroid ``r sin(alpha) / alpha`` from the axis towards ``facing``."""
    c = np.asarray(centre, float)
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    f = np.asarray(facing if facing is not None else
                   ((1.0, 0.0, 0.0) if abs(a[0]) < 0.9 else (0.0, 1.0, 0.0)), float)
    e1 = f - (f @ a) * a
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(a, e1)
    m, k = along or n, around or n
    t = np.zeros(1) if m == 1 else 0.5 * height * np.linspace(-1.0, 1.0, m)
    half = math.radians(span) / 2
    if span >= 360.0:
        phi = -math.pi + 2 * math.pi * np.arange(k) / k
    else:
        phi = np.zeros(1) if k == 1 else np.linspace(-half, half, k)
    radial = np.cos(phi)[:, None] * e1 + np.sin(phi)[:, None] * e2  # (k, 3)
    pts = (c + t[:, None, None] * a + radius * radial[None]).reshape(-1, 3)
    normals = np.tile(-radial, (m, 1))
    d = radius * math.sin(half) / half
    centroid = c + d * e1
    h = math.sqrt((height / 2) ** 2 + radius**2 + d * d - 2 * radius * d * math.cos(half))
    return pts, normals, centroid, h


CASES = [
    dict(centre=(0.0, 0.0, 0.05), axis=(0.0, 0.0, 1.0), radius=0.03, height=0.08),
    dict(centre=(0.01, -0.02, 0.0), axis=(0.0, 0.0, 2.0), radius=0.02, height=0.05,
         span=120.0, along=3, around=7),
    dict(centre=(0.0, 0.1, 0.0), axis=(1.0, 0.2, 0.0), radius=0.015, height=0.1, span=45.0,
         facing=(0.0, 0.0, 1.0), around=1),
    dict(centre=(0.05, 0.0, 0.02), axis=(0.3, -0.4, 0.8), radius=0.01, height=0.02,
         span=300.0, along=1),
]


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("n", [1, 2, 5])
def test_samples_and_normals_match_the_numpy_oracle(case, n):
    region = gi.CylinderPatch(**case)
    pts, nrm, _, _ = oracle(n=n, **case)
    assert region.sample_count(n) == len(pts)
    np.testing.assert_allclose(region.points(n), pts, rtol=0, atol=1e-15)
    np.testing.assert_allclose(region.normals(n), nrm, rtol=0, atol=1e-15)
    np.testing.assert_allclose(np.linalg.norm(region.normals(n), axis=1), 1.0, atol=1e-15)


@pytest.mark.parametrize("case", CASES[:2])
def test_centre_and_half_extent_are_the_oracles(case):
    """A cylinder patch plans as the point set of its samples and normals with the oracle's
    centroid and half-extent (the uncertainty index reads both)."""
    others = [gi.Patch.rectangle((0.0, 0.0, -0.03), (0.01, 0.0, 0.0), (0.0, 0.01, 0.0)),
              gi.Patch.disc((0.0, 0.0, 0.12), (0.01, 0.0, 0.0), (0.0, 0.01, 0.0))]
    cyl = gi.CylinderPatch(**case)
    pts, nrm, centroid, h = oracle(n=4, **case)
    same = gi.Points(pts, nrm, centre=centroid, half_extent=h)
    task = gi.Task.preset("equal")
    a = gi.plan(gi.Problem([cyl, *others], samples=4), task, keep="all")
    b = gi.plan(gi.Problem([same, *others], samples=4), task, keep="all")
    np.testing.assert_allclose(a.composite, b.composite, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(a.raw, b.raw, rtol=1e-12, atol=1e-15)


def _can(contact: str = "point_friction", samples: int = 3, along: int | None = None):
    """Three fingers on a can (radius 3 cm, height 6 cm, axis z): three 60-degree patches,
    120 degrees apart."""
    regions = [gi.CylinderPatch((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 0.03, 0.06, span=60.0,
                                facing=(math.cos(a), math.sin(a), 0.0), along=along)
               for a in (0.0, 2 * math.pi / 3, 4 * math.pi / 3)]
    return gi.Problem(regions, samples=samples, contact=contact)


@pytest.mark.parametrize("contact", ["point_friction", "soft_finger", "frictionless"])
def test_pruned_exhaustive_and_keep_all_plans_agree_bit_for_bit(contact):
    problem = _can(contact, samples=4)
    task = gi.Task((1.0, 1.5, 1.0, 0.5, 1.0))
    pruned = gi.plan(problem, task, top=8)
    full = gi.plan(problem, task, top=8, prune=False)
    every = gi.plan(problem, task, top=8, keep="all")
    for other in (full, every):
        assert pruned.count == other.count and pruned.excluded == other.excluded
        np.testing.assert_array_equal(pruned.bounds, other.bounds)
        assert [(g.index, g.composite) for g in pruned.top()] == \
            [(g.index, g.composite) for g in other.top()]


def test_task_files_write_and_read_it_back(tmp_path):
    problem = gi.Problem([*_can().regions[:2], gi.CylinderPatch(**CASES[1])], samples=3)
    text = taskfile.dumps(problem, gi.Task.preset("equal"))
    assert 'kind = "cylinder_patch"' in text and "span = 120.0" in text
    back = taskfile.loads(text).problem
    assert back == problem
    for r, s in zip(back.regions, problem.regions, strict=True):
        np.testing.assert_array_equal(r.points(3), s.points(3))
        np.testing.assert_array_equal(r.normals(3), s.normals(3))


@pytest.mark.parametrize(("line", "key"), [
    ("radius = -0.01", "radius"), ("height = 0", "height"), ('span = "wide"', "span"),
    ("along = 1.5", "along"), ("axis = [0.0, 1.0]", "axis"),
])
def test_task_file_errors_name_the_key(line, key):
    base = {"centre": "[0.0, 0.0, 0.0]", "axis": "[0.0, 0.0, 1.0]", "radius": "0.03",
            "height": "0.06"}
    name = line.split(" = ")[0]
    base[name] = line.split(" = ")[1]
    body = "\n".join(f"{k} = {v}" for k, v in base.items())
    text = (f'[problem]\nsamples = 2\n[[problem.regions]]\nkind = "cylinder_patch"\n{body}\n'
            '[[problem.regions]]\nkind = "cylinder_patch"\ncentre = [0.0, 0.0, 0.0]\n'
            'axis = [0.0, 0.0, 1.0]\nradius = 0.03\nheight = 0.06\n')
    with pytest.raises(TaskFileError, match=r"regions\[0\]"):
        taskfile.loads(text)
    with pytest.raises(TaskFileError, match=key):
        taskfile.loads(text)


@pytest.mark.parametrize(("kw", "what"), [
    (dict(radius=0.0), "radius"), (dict(height=-1.0), "height"), (dict(span=0.0), "span"),
    (dict(span=361.0), "span"), (dict(axis=(0.0, 0.0, 0.0)), "axis"),
    (dict(facing=(0.0, 0.0, 3.0)), "facing"), (dict(along=0), "along"),
    (dict(around=0), "around"), (dict(centre=(0.0, 0.0)), "centre"),
    (dict(radius=float("nan")), "radius"), (dict(centre=(1e7, 0.0, 0.0)), "centre"),
])
def test_bad_values_are_invalid_problem_errors_naming_them(kw, what):
    args = dict(centre=(0.0, 0.0, 0.0), axis=(0.0, 0.0, 1.0), radius=0.03, height=0.06)
    args.update(kw)
    with pytest.raises(InvalidProblemError, match=what):
        gi.CylinderPatch(**args)


def test_it_is_spatial_only_and_pickles_by_its_parameters():
    import pickle

    region = gi.CylinderPatch(**CASES[1])
    assert pickle.loads(pickle.dumps(region)) == region
    problem = _can()
    assert pickle.loads(pickle.dumps(problem)) == problem
    with pytest.raises(InvalidProblemError, match="spatial"):
        gi._core.check_region(2, ("cylinder_patch", {"centre": [0.0, 0.0], "axis": [0.0, 1.0],
                                                     "radius": 1.0, "height": 1.0}))


def test_it_is_drawn_by_its_samples_and_outlined_by_its_rims(tmp_path):
    pytest.importorskip("matplotlib")
    from graspidx.plotting import plot_grasp

    region = gi.CylinderPatch(**CASES[1])
    outline = region.outline()
    assert outline.shape == (99, 3)
    np.testing.assert_allclose(outline[0], outline[-1])
    pts, style = region.drawing()
    assert style == "points" and pts.shape == (21, 3)
    result = gi.plan(_can(), gi.Task.preset("equal"))
    fig = plot_grasp(result, path=tmp_path / "can.png")
    assert (tmp_path / "can.png").stat().st_size > 0
    assert any(getattr(a, "get_gid", lambda: None)() == "region-1"
               for a in fig.axes[0].get_children())


def test_the_interactive_page_outlines_it(tmp_path):
    pytest.importorskip("plotly")
    from graspidx.plotting import grasp_html

    result = gi.plan(_can(), gi.Task.preset("equal"))
    page = grasp_html(result, path=tmp_path / "can.html")
    assert page.exists() if hasattr(page, "exists") else (tmp_path / "can.html").exists()


def _cylinder_mesh(radius: float, height: float, sections: int = 96) -> gi.Mesh:
    """A closed prism of ``sections`` sides around the z axis, centred on the origin."""
    phi = 2 * math.pi * np.arange(sections) / sections
    ring = np.column_stack([radius * np.cos(phi), radius * np.sin(phi)])
    bottom = np.column_stack([ring, np.full(sections, -height / 2)])
    top = np.column_stack([ring, np.full(sections, height / 2)])
    verts = np.vstack([bottom, top, [[0, 0, -height / 2], [0, 0, height / 2]]])
    faces = []
    b0, t0 = 2 * sections, 2 * sections + 1
    for i in range(sections):
        j = (i + 1) % sections
        faces += [(i, j, sections + j), (i, sections + j, sections + i),
                  (b0, j, i), (t0, sections + i, sections + j)]
    return gi.Mesh(verts, np.array(faces), origin="file")


@needs_mujoco
def test_a_planned_can_grasp_executes_in_mujoco_and_holds():
    """Around the can's middle (one ring of 5 points per patch) the plan is the symmetric
    grasp, which holds the can against gravity along its axis."""
    from graspidx.execution import execute

    problem = _can(samples=5, along=1)
    best = gi.plan(problem, gi.Task.preset("equal")).best
    assert best.samples == (2, 2, 2)
    e = execute(best, problem, mesh=_cylinder_mesh(0.03, 0.06), squeeze=2.0,
                disturbances=[[0.0, 0.0, -1.0, 0.0, 0.0, 0.0]])
    assert e.held
    total = e.contact_forces[-1].sum(axis=0)
    assert total[2] == pytest.approx(e.mass * 9.81, rel=0.05)
