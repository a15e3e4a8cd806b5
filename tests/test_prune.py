"""Pruned search (the default) against prune=False and keep="all": the same plan, bit for
bit, through the Python API; and the argument check."""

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
