"""Problems, tasks and results pickle cleanly (Dask ships them to workers) and problems and
tasks round-trip through their TOML form."""

import pickle

import numpy as np
import pytest

import graspidx as gi
from graspidx.problem import taskfile


def box_problem(samples=(5, 4, 3), uncertainty="relative"):
    h = 0.05
    return gi.Problem(
        [
            gi.Segment((-h, -0.03, -0.02), (-h, 0.03, 0.02)),
            gi.Segment((h, 0.02, -0.03), (h, -0.02, 0.03)),
            gi.Segment((-0.03, -h, 0.01), (0.03, -h, -0.01)),
        ],
        samples=samples,
        uncertainty=uncertainty,
    )


PROBLEMS = [
    gi.scenarios.peg_in_hole("a")[0],
    gi.scenarios.peg_in_hole("b", samples=7)[0],
    gi.Problem([gi.Segment((0.1, -1 / 3), (0.7, 0.2)), gi.Segment((-0.3, 0.0), (0.0, 1e-7)),
                gi.Segment((0.0, 0.5), (0.0, 0.5))], samples=[4, 6, 1], uncertainty="absolute"),
    box_problem(),
    box_problem(samples=2, uncertainty="absolute"),
]
PROBLEMS += [  # the other region kinds and contact models
    gi.Problem([gi.Polyline([(-0.05, 0.0), (0.0, -0.05), (0.05, 0.0)]),
                gi.Segment((-0.05, 0.05), (0.05, 0.05)),
                gi.Segment((0.06, -0.02), (0.06, 0.03))], samples=[9, 4, 5],
               contact="frictionless"),
    gi.Problem([gi.Patch.rectangle((0.0, 0.0, -0.05), (0.03, 0, 0), (0, 0.02, 0)),
                gi.Segment((-0.05, -0.03, 0.0), (-0.05, 0.03, 0.0), normal=(1, 0, 0)),
                gi.Segment((0.05, 0.03, 0.01), (0.05, -0.03, 0.01), normal=(-1, 0, 0))],
               samples=[9, 3, 4], contact="soft_finger"),
]
TASKS = [gi.Task.preset(name) for name in gi.PRESETS] + [
    gi.Task((0.1, 2.5, 1 / 3, 0.0, 7.0)),
    gi.Task((1, 1, 1, 1, 1)),
]


@pytest.mark.parametrize("protocol", range(2, pickle.HIGHEST_PROTOCOL + 1))
def test_problems_and_tasks_pickle(protocol):
    for p in PROBLEMS:
        q = pickle.loads(pickle.dumps(p, protocol=protocol))
        assert q == p and q is not p
        assert q.samples == p.samples and q.uncertainty == p.uncertainty and q.dim == p.dim
        for a, b in zip(p.regions, q.regions, strict=True):
            assert a == b and type(a) is type(b)
            if isinstance(b, gi.Segment):
                assert not b.start.flags.writeable
    for t in TASKS:
        u = pickle.loads(pickle.dumps(t, protocol=protocol))
        assert u == t and u.weights == t.weights and u.name == t.name


def test_problems_and_tasks_round_trip_through_toml():
    for p in PROBLEMS:
        for t in TASKS:
            text = taskfile.dumps(p, t)
            back = taskfile.loads(text)
            assert back.problem == p
            assert back.task == t
            assert taskfile.dumps(back.problem, back.task) == text
    back = taskfile.loads(taskfile.dumps(PROBLEMS[0], TASKS[0], {"top": 3, "keep": "all"}))
    assert back.search == {"top": 3, "keep": "all"}


def test_results_pickle_with_their_grasps():
    problem, task = gi.scenarios.peg_in_hole("a")
    res = gi.plan(problem, task, top=5)
    back = pickle.loads(pickle.dumps(res))
    assert back.top() == res.top() and back.best.index == 1149
    assert np.array_equal(back.bounds, res.bounds, equal_nan=True)
    assert (back.count, back.excluded, back.scored) == (res.count, res.excluded, res.scored)
    assert back.problem == problem and back.task == task
