"""Task files round-trip: ``load(dumps(load(f)))`` equals ``load(f)`` for every example task
file and for a file with each mesh region kind: the regions' sampled points and normals bit
for bit, the samples, contact model and uncertainty, the task, the search options and the
``[object]`` mesh."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

import graspidx as gi
from graspidx.exceptions import InvalidArgumentError
from graspidx.problem import taskfile

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = sorted((ROOT / "examples").glob("*.toml"))
MUG = ROOT / "examples" / "mug.stl"


def _needs_trimesh(path: Path) -> None:
    if "[object]" in path.read_text(encoding="utf-8"):
        pytest.importorskip("trimesh")


def assert_same(a: taskfile.TaskFile, b: taskfile.TaskFile) -> None:
    pa, pb = a.problem.to_dict(), b.problem.to_dict()
    for key in ("samples", "uncertainty", "contact"):
        assert pa[key] == pb[key], key
    assert len(a.problem.regions) == len(b.problem.regions)
    counts = pa["samples"]
    for i, (ra, rb) in enumerate(zip(a.problem.regions, b.problem.regions, strict=True)):
        assert type(ra) is type(rb), f"region {i}"
        n = counts[i]
        assert np.array_equal(ra.points(n), rb.points(n)), f"region {i}: points"
        na, nb = ra.normals(n), rb.normals(n)
        assert (na is None) == (nb is None), f"region {i}: normals"
        if na is not None:
            assert np.array_equal(na, nb), f"region {i}: normals"
    assert a.problem == b.problem
    assert a.task.to_dict() == b.task.to_dict()
    assert a.search == b.search
    assert (a.mesh is None) == (b.mesh is None)
    if a.mesh is not None:
        assert np.array_equal(a.mesh.vertices, b.mesh.vertices)
        assert np.array_equal(a.mesh.faces, b.mesh.faces)
        assert a.mesh.scale == b.mesh.scale and a.mesh.origin == b.mesh.origin


def _round_trip(path: Path, tmp_path: Path) -> tuple[taskfile.TaskFile, str]:
    """load(f), its text written beside a copy of nothing (tmp_path, the mesh path relative
    to it) and loaded again; the text returned."""
    first = taskfile.load(path)
    text = taskfile.dumps(first.problem, first.task, first.search, mesh=first.mesh,
                          base=tmp_path)
    (tmp_path / "again.toml").write_text(text, encoding="utf-8")
    assert_same(first, taskfile.load(tmp_path / "again.toml"))
    return first, text


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_every_example_task_file_round_trips(path, tmp_path):
    _needs_trimesh(path)
    first, text = _round_trip(path, tmp_path)
    # Without base the mesh path is absolute: the text loads from anywhere.
    again = taskfile.loads(taskfile.dumps(first.problem, first.task, first.search))
    assert_same(first, again)


MESH_KINDS = """\
[object]
mesh = "{mesh}"
scale = 0.5
origin = "bbox"

[problem]
samples = [7, 9, 5]
contact = "soft_finger"

[[problem.regions]]
kind = "mesh_patch"
centre = [0.03, 0.0, 0.01]
radius = 0.012
seed = 3

[[problem.regions]]
kind = "mesh_faces"
normal = [0.0, 1.0, 0.0]
angle = 25
samples = 6
seed = 2

[[problem.regions]]
kind = "mesh_patch"
centre = [-0.03, 0.0, 0.0]
radius = 0.01
samples = 8

[task]
preset = "hybrid"
friction = 0.4

[search]
top = 3
"""

SECTIONS = """\
[object]
mesh = "{mesh}"
origin = [0.0, 0.0, 0.03]

[problem]
samples = [11, 6]

[[problem.regions]]
kind = "mesh_section"
origin = [0.0, 0.0, 0.001]
normal = [0.0, 0.1, 1.0]
outline = 0
start = 0.9
end = 0.2

[[problem.regions]]
kind = "mesh_section"
start = 0.3
end = 0.6
samples = 4

[task]
weights = [1.0, 2.0, 0.5, 1.0, 1.0]
"""


@pytest.mark.parametrize("text", [MESH_KINDS, SECTIONS], ids=["patch-faces", "sections"])
def test_each_mesh_region_kind_round_trips_as_itself(text, tmp_path):
    pytest.importorskip("trimesh")
    src = tmp_path / "src"
    src.mkdir()
    (src / "mug.stl").write_bytes(MUG.read_bytes())
    (src / "task.toml").write_text(text.format(mesh="mug.stl"), encoding="utf-8")
    first, dumped = _round_trip(src / "task.toml", tmp_path)
    assert 'mesh = "src/mug.stl"' in dumped  # relative to where the text was saved
    assert 'kind = "points"' not in dumped and 'kind = "polyline"' not in dumped
    for region in first.problem.regions:
        kind = region.made_on[1]["kind"]
        assert f'kind = "{kind}"' in dumped


def test_regions_made_in_python_are_written_as_mesh_regions(tmp_path):
    pytest.importorskip("trimesh")
    mesh = gi.Mesh.load(MUG, origin=[0.0, 0.0, 0.04])
    outline = mesh.section()[0]
    planar = gi.Problem([outline.part(0.4, 0.6), outline.part(0.1, 0.25)], samples=[5, 7])
    spatial = gi.Problem([mesh.patch((0.04, 0.0, 0.0), 0.01, 6, seed=1),
                          mesh.patch((-0.04, 0.0, 0.0), 0.01, 5)], samples=[6, 5])
    # A patch of other than its finger's samples: by its points (a task file's mesh_patch
    # gives its finger its own count).
    other = gi.Problem([mesh.patch((0.04, 0.0, 0.0), 0.01, 6), mesh.patch((0, 0.04, 0), 0.01, 4)],
                       samples=6)
    for problem, kinds in ((planar, 2), (spatial, 2), (other, 1)):
        text = taskfile.dumps(problem, gi.Task.preset("equal"))  # the regions' mesh, by default
        assert "[object]" in text and text.count('kind = "mesh_') == kinds
        again = taskfile.loads(text)
        assert_same(taskfile.TaskFile(problem, gi.Task.preset("equal"), mesh=mesh), again)


def test_regions_a_task_file_cannot_make_are_written_by_their_points():
    pytest.importorskip("trimesh")
    mesh = gi.Mesh.load(MUG)
    faces = mesh.faces_region(mesh.facing((0.0, 0.0, 1.0), 20.0), 5, seed=4)  # a face mask
    problem = gi.Problem([faces, mesh.patch((0.04, 0.0, 0.0), 0.01, 5)], samples=5)
    text = taskfile.dumps(problem, gi.Task.preset("equal"))
    assert text.count('kind = "points"') == 1 and text.count('kind = "mesh_patch"') == 1
    equal = gi.Task.preset("equal")
    assert_same(taskfile.TaskFile(problem, equal, mesh=mesh), taskfile.loads(text))


def test_a_mesh_not_read_from_a_file_cannot_be_named():
    pytest.importorskip("trimesh")
    box = gi.Mesh(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float) * 0.05,
                  np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]))
    problem = gi.Problem([box.patch((0.0, 0.0, 0.0), 0.01, 4), box.patch((0.05, 0, 0), 0.01, 4)],
                         samples=4)
    with pytest.raises(InvalidArgumentError, match="not read from a file"):
        taskfile.dumps(problem, gi.Task.preset("equal"), mesh=box)
    # By default such a mesh is not written: its regions go by their points.
    assert_same(taskfile.TaskFile(problem, gi.Task.preset("equal")),
                taskfile.loads(taskfile.dumps(problem, gi.Task.preset("equal"))))


def test_the_mesh_path_is_relative_to_base(tmp_path):
    pytest.importorskip("trimesh")
    tf = taskfile.load(ROOT / "examples" / "mug_3f.toml")
    text = taskfile.dumps(tf.problem, tf.task, mesh=tf.mesh, base=ROOT)
    assert 'mesh = "examples/mug.stl"' in text
    assert f"mesh = {str(MUG)!r}".replace("'", '"') in taskfile.dumps(tf.problem, tf.task)
    assert os.path.isabs(taskfile.loads(taskfile.dumps(tf.problem, tf.task)).mesh.source)
