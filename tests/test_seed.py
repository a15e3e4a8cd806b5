"""The seed's Section 4.1, reproduced to every printed digit (Tables 2 and 3, both optima)."""

import numpy as np
import pytest

import graspidx as gi
from graspidx import reproduce
from graspidx.scenarios import peg_in_hole


@pytest.fixture(scope="module")
def fig6a():
    problem, task = peg_in_hole("a")
    return problem, gi.plan(problem, task, keep="all", top=5)


def test_fig6a_optimum_is_the_1149th_sample(fig6a):
    problem, res = fig6a
    assert res.count == 1331 and res.excluded == 0
    assert res.best.index == 1149
    assert res.best.samples == (9, 5, 5)
    np.testing.assert_allclose(res.best.positions, [[-0.03, -0.034], [0.03, -0.055], [0.0, -0.1]],
                               atol=1e-12)
    assert round(res.best.composite, 3) == 0.628
    # keep="best" finds the same optimum and ranking as keep="all".
    assert gi.plan(problem, res.task, top=5).top(5) == res.top(5)


@pytest.mark.parametrize("row", range(5))
def test_tables_2_and_3(fig6a, row):
    problem, res = fig6a
    idx = (9 * 11 + 3 + row) * 11 + 5
    assert problem.positions_of(idx)[1, 1] == pytest.approx(reproduce.FINGER2_Y[row], abs=1e-12)
    assert tuple(np.round(res.normalized[idx], 3)) == reproduce.TABLE3[row]
    assert round(float(res.composite[idx]), 3) == reproduce.TABLE2[row]


def test_fig6b_optimum():
    problem, task = peg_in_hole("b")
    best = gi.plan(problem, task).best
    np.testing.assert_allclose(best.positions, [[-0.03, -0.043], [0.03, -0.06], [0.0, -0.1]],
                               atol=1e-12)


def test_reproduce_reports_every_value():
    checks = reproduce.run()
    assert len(checks) == 25 + 5 + 4
    assert all(c.ok for c in checks), [c for c in checks if not c.ok]
    assert "34 of 34 published values reproduced" in reproduce.report(checks)
