"""A point set's own centre and half-extent for the uncertainty index (``gi.Points(...,
centre=, half_extent=)``, a mesh patch's ``q`` and ``radius``): hand-derived values, the
checks, and the forms it travels in (dict, task file, pickle)."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import graspidx as gi
from graspidx.exceptions import InvalidProblemError, TaskFileError
from graspidx.problem.taskfile import loads

SQUARE = [(0.0, 0.0, 0.0), (0.02, 0.0, 0.0), (0.0, 0.02, 0.0), (0.02, 0.02, 0.0)]


def _problem(first: gi.Points) -> gi.Problem:
    others = [gi.Points([(0.05, 0.0, 0.0), (0.05, 0.01, 0.0)]),
              gi.Points([(0.0, 0.05, 0.01), (0.01, 0.05, 0.0)])]
    return gi.Problem([first, *others], uncertainty="relative")


def test_the_reference_sets_the_uncertainty_by_hand() -> None:
    # Contacts at the first point of each region. With the reference (0.01, 0.01, 0), 0.05
    # the first region's term is |(0,0,0) - (0.01, 0.01, 0)| / 0.05 = sqrt(2) / 5.
    plain = _problem(gi.Points(SQUARE))
    ref = _problem(gi.Points(SQUARE, centre=(0.01, 0.01, 0.0), half_extent=0.05))
    pos = np.array([[SQUARE[0], (0.05, 0.0, 0.0), (0.0, 0.05, 0.01)]])
    a, b = gi.evaluate(plain, pos)[0], gi.evaluate(ref, pos)[0]
    k = gi.INDEX_NAMES.index("uncertainty")
    # The others' terms: 0.005 / 0.005 = 1 each (centroid and farthest point).
    others = 2.0
    # Without the reference: centroid (0.01, 0.01, 0), farthest distance sqrt(2) * 0.01.
    assert a[k] == pytest.approx((1.0 + others) / 3, rel=1e-12)
    assert b[k] == pytest.approx((np.sqrt(2) / 5 + others) / 3, rel=1e-12)
    # Everything else is the same.
    mask = np.arange(5) != k
    np.testing.assert_array_equal(a[mask], b[mask])


def test_properties_say_what_the_core_uses() -> None:
    pts = gi.Points(SQUARE)
    np.testing.assert_allclose(pts.centre, (0.01, 0.01, 0.0))
    assert pts.half_extent == pytest.approx(np.sqrt(2) * 0.01)
    ref = gi.Points(SQUARE, centre=(0.0, 0.0, 0.0), half_extent=0.03)
    assert ref.half_extent == 0.03
    np.testing.assert_array_equal(ref.centre, (0.0, 0.0, 0.0))


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({"centre": (0.0, 0.0, 0.0)}, "together"),
        ({"half_extent": 0.01}, "together"),
        ({"centre": (0.0, 0.0), "half_extent": 0.01}, "centre"),
        ({"centre": (0.0, 0.0, 0.0), "half_extent": 0.0}, "half-extent"),
        ({"centre": (0.0, 0.0, 0.0), "half_extent": float("nan")}, "half-extent"),
        ({"centre": (0.0, float("inf"), 0.0), "half_extent": 0.01}, "centre"),
        ({"centre": (0.0, 0.0, 0.0), "half_extent": "big"}, "half_extent"),
    ],
)
def test_bad_references_name_the_argument(kwargs: dict, needle: str) -> None:
    with pytest.raises(InvalidProblemError, match=needle):
        gi.Points(SQUARE, **kwargs)


def test_the_reference_travels() -> None:
    ref = gi.Points(SQUARE, centre=(0.01, 0.0, 0.0), half_extent=0.04)
    d = ref.to_dict()
    assert d["centre"] == [0.01, 0.0, 0.0] and d["half_extent"] == 0.04
    back = pickle.loads(pickle.dumps(ref))
    assert back.reference is not None
    np.testing.assert_array_equal(back.reference[0], ref.reference[0])
    assert back.reference[1] == 0.04
    problem = _problem(ref)
    again = pickle.loads(pickle.dumps(problem))
    pos = np.array([[SQUARE[3], (0.05, 0.01, 0.0), (0.01, 0.05, 0.0)]])
    np.testing.assert_array_equal(gi.evaluate(problem, pos), gi.evaluate(again, pos))


def _task(region: str) -> str:
    return f"""
[problem]
[[problem.regions]]
kind = "points"
points = [[0.0, 0.0, 0.0], [0.02, 0.0, 0.0], [0.0, 0.02, 0.0]]
{region}
[[problem.regions]]
kind = "points"
points = [[0.05, 0.0, 0.0], [0.05, 0.01, 0.0]]
[[problem.regions]]
kind = "points"
points = [[0.0, 0.05, 0.01], [0.01, 0.05, 0.0]]
[task]
preset = "equal"
"""


def test_task_files_take_the_reference() -> None:
    tf = loads(_task('centre = [0.01, 0.01, 0.0]\nhalf_extent = 0.05'))
    region = tf.problem.regions[0]
    assert isinstance(region, gi.Points) and region.half_extent == 0.05
    with pytest.raises(TaskFileError, match=r"regions\[0\]\.half_extent"):
        loads(_task('centre = [0.01, 0.01, 0.0]'))
    with pytest.raises(TaskFileError, match=r"regions\[0\]\.half_extent"):
        loads(_task('centre = [0.01, 0.01, 0.0]\nhalf_extent = -1.0'))


def test_mesh_patches_measure_from_their_point_and_radius() -> None:
    pytest.importorskip("trimesh")
    import trimesh

    mesh = gi.Mesh.from_trimesh(trimesh.creation.icosphere(subdivisions=3, radius=0.04))
    patch = mesh.patch((0.1, 0.0, 0.0), radius=0.01, n=20)
    q, _ = mesh.nearest((0.1, 0.0, 0.0))
    assert patch.reference is not None
    np.testing.assert_array_equal(patch.reference[0], q)
    assert patch.half_extent == 0.01
    np.testing.assert_array_equal(patch.coords[0], q)
