"""Grasps whose indices are known in closed form (derivations in the comments).

Notation: ``G^T G = sum_i G_i^T G_i``. Planar, with ``Sx = sum x_i``, ``Sy = sum y_i``,
``S2 = sum |p_i|^2``: ``G^T G = [[nf, 0, -Sy], [0, nf, Sx], [-Sy, Sx, S2]]``. Contacts placed
symmetrically about the origin have ``Sx = Sy = 0`` and so ``G^T G = diag(nf, nf, S2)``:
``lambda = sqrt(nf), sqrt(nf), sqrt(S2)``.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import graspidx as gi  # noqa: E402
import oracle  # noqa: E402

S, U, F, T, SI = range(5)


def problem_around(points, half=0.01, samples=3):
    """A problem whose regions are short segments centred on ``points`` (so a grasp at the
    points has uncertainty 0); the segment direction is the first axis."""
    regions = []
    for p in np.asarray(points, dtype=float):
        d = np.zeros_like(p)
        d[0] = half
        regions.append(gi.Segment(tuple(p - d), tuple(p + d)))
    return gi.Problem(regions=regions, samples=samples)


def ring(nf, r, phase=0.3):
    a = phase + 2 * math.pi * np.arange(nf) / nf
    return np.stack([r * np.cos(a), r * np.sin(a)], axis=1)


# ----------------------------------------------------------------------- regular polygons
@pytest.mark.parametrize("r", [0.05, 0.2, 0.7])
def test_equilateral_three_fingers(r):
    # Sx = Sy = 0 (cosines of 3 equally spaced angles sum to 0), S2 = 3 r^2:
    # G^T G = diag(3, 3, 3 r^2), lambda_min = sqrt(3) r (r < 1), lambda_max = sqrt(3).
    p = ring(3, r)
    raw = np.asarray(gi.evaluate(problem_around(p), p))
    assert raw.shape == (5,)
    assert raw[S] == pytest.approx(0.0, abs=1e-13)  # all angles 60 = theta_bar
    assert raw[U] == pytest.approx(0.0, abs=1e-14)  # contacts at the region centres
    assert raw[F] == pytest.approx(1 / (math.sqrt(3) * r), rel=1e-12)
    assert raw[T] == pytest.approx(r, rel=1e-12)


@pytest.mark.parametrize("r", [0.05, 0.3])
def test_square_four_fingers(r):
    # Square inscribed in radius r: Sx = Sy = 0, S2 = 4 r^2 -> G^T G = diag(4, 4, 4 r^2).
    p = ring(4, r, phase=0.1)
    raw = np.asarray(gi.evaluate(problem_around(p), p))
    assert raw[S] == pytest.approx(0.0, abs=1e-13)  # all angles 90 = theta_bar
    assert raw[F] == pytest.approx(1 / (2 * r), rel=1e-12)
    assert raw[T] == pytest.approx(r, rel=1e-12)


def test_square_larger_than_unit_radius():
    # r > 1: lambda_min = sqrt(4) = 2 (translation), lambda_max = 2 r.
    r = 1.5
    p = ring(4, r)
    raw = np.asarray(gi.evaluate(problem_around(p), p))
    assert raw[F] == pytest.approx(0.5, rel=1e-12)
    assert raw[T] == pytest.approx(1 / r, rel=1e-12)


def test_two_fingers_on_a_line():
    # (+-r, 0): G^T G = diag(2, 2, 2 r^2): force_ratio = 1/(sqrt 2 r), task_isotropy = r.
    # B's kx columns of both fingers are both (1, 0, 0, 0, 0): rank(B) = 3 < 4 singular
    # values, so stiffness_isotropy = 0. Stability is undefined for 2 fingers (NaN).
    r = 0.08
    p = np.array([[r, 0.0], [-r, 0.0]])
    raw = np.asarray(gi.evaluate(problem_around(p), p))
    assert math.isnan(raw[S])
    assert raw[F] == pytest.approx(1 / (math.sqrt(2) * r), rel=1e-12)
    assert raw[T] == pytest.approx(r, rel=1e-12)
    assert abs(raw[SI]) < 1e-14


@pytest.mark.parametrize("order", [(0, 1, 2), (0, 2, 1), (1, 0, 2)])
def test_collinear_three_fingers_stability_is_one(order):
    # Angles 0, 180, 0 whichever contact is in the middle: (60 + 120 + 60) / 240 = 1.
    line = np.array([[-0.05, 0.02], [0.01, 0.02], [0.09, 0.02]])
    p = line[list(order)]
    raw = np.asarray(gi.evaluate(problem_around(p), p))
    assert raw[S] == pytest.approx(1.0, abs=1e-15)


def test_collinear_along_a_diagonal():
    # The same on a slanted line, where the angles come out of rounded coordinates.
    t = np.array([0.0, 0.3, 1.0])
    p = np.stack([0.1 + 0.07 * t, -0.2 + 0.13 * t], axis=1)
    raw = np.asarray(gi.evaluate(problem_around(p), p))
    assert raw[S] == pytest.approx(1.0, abs=1e-12)


def test_regular_tetrahedron_spatial():
    # Vertices of a regular tetrahedron inscribed in radius r, centred at the origin:
    # sum p = 0 and sum p p^T = (4 r^2 / 3) I, so G^T G = diag(4 I, 4 r^2 I - 4 r^2/3 I)
    # = diag(4, 4, 4, 8r^2/3, 8r^2/3, 8r^2/3). With r small lambda_min = sqrt(8/3) r,
    # lambda_max = 2. The closed polygon p1 p2 p3 p4 has a 60-degree angle at every vertex
    # (two edges of an equilateral face): I_S = 4 |60 - 90| / 360 = 1/3.
    r = 0.1
    v = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], dtype=float)
    p = r * v / math.sqrt(3)
    raw = np.asarray(gi.evaluate(problem_around(p), p))
    assert raw[S] == pytest.approx(1 / 3, rel=1e-12)
    assert raw[U] == pytest.approx(0.0, abs=1e-14)
    assert raw[F] == pytest.approx(1 / (math.sqrt(8 / 3) * r), rel=1e-12)
    assert raw[T] == pytest.approx(math.sqrt(8 / 3) * r / 2, rel=1e-12)


def test_uncertainty_relative_and_absolute_by_hand():
    # Region 1: (0, 0) -> (0.1, 0), centre (0.05, 0), h = 0.05. Region 2: (0, 0.2) ->
    # (0, 0.3), centre (0, 0.25), h = 0.05. Region 3: (0.3, 0) -> (0.3, 0.2), h = 0.1.
    regions = [gi.Segment((0.0, 0.0), (0.1, 0.0)), gi.Segment((0.0, 0.2), (0.0, 0.3)),
               gi.Segment((0.3, 0.0), (0.3, 0.2))]
    p = np.array([[0.0, 0.0], [0.0, 0.275], [0.3, 0.1]])  # end, half way out, centre
    rel = np.asarray(gi.evaluate(gi.Problem(regions=regions, samples=3), p))
    ab = np.asarray(gi.evaluate(gi.Problem(regions=regions, samples=3, uncertainty="absolute"), p))
    assert rel[U] == pytest.approx((1.0 + 0.5 + 0.0) / 3, rel=1e-12)
    assert ab[U] == pytest.approx((0.05 + 0.025 + 0.0) / 3, rel=1e-12)
    np.testing.assert_array_equal(np.delete(rel, U), np.delete(ab, U))


def test_evaluate_batch_shape():
    p = ring(3, 0.1)
    P = np.stack([p, ring(3, 0.2), ring(3, 0.05)])
    raw = np.asarray(gi.evaluate(problem_around(p), P))
    assert raw.shape == (3, 5)
    np.testing.assert_allclose(raw[:, T], [0.1, 0.2, 0.05], rtol=1e-12)


# ----------------------------------------------------------------------- candidate sets
def test_coincident_contacts_are_excluded():
    # A ends where B starts, at (0.1, 0): with 3 samples each, the candidates with A at
    # sample 2 and B at sample 0 coincide, for each of C's 4 samples: 4 excluded of 36.
    segs = [((0.0, 0.0), (0.1, 0.0)), ((0.1, 0.0), (0.1, 0.1)), ((-0.05, 0.2), (0.05, 0.25))]
    samples = [3, 3, 4]
    problem = gi.Problem(regions=[gi.Segment(*s) for s in segs], samples=samples)
    res = gi.plan(problem, gi.Task(weights=(1, 1, 1, 1, 1)), keep="all")
    ref = oracle.plan(segs, samples, (1, 1, 1, 1, 1))
    assert res.count == 36
    assert res.excluded == 4 == int(ref.excluded.sum())
    bad = [oracle.flat_index((2, 0, j), samples) for j in range(4)]
    assert np.flatnonzero(ref.excluded).tolist() == bad
    assert np.isnan(np.asarray(res.composite)[bad]).all()
    assert np.isnan(np.asarray(res.raw)[bad]).all()
    assert np.isfinite(np.delete(np.asarray(res.composite), bad)).all()
    assert res.best.index not in bad
    best = gi.plan(problem, gi.Task(weights=(1, 1, 1, 1, 1)), keep="best", top=36)
    assert best.excluded == 4
    top = best.top(32)  # only 32 candidates are valid
    assert len(top) == 32 and not {g.index for g in top} & set(bad)
    assert [g.index for g in top] == ref.order.tolist()


def test_three_regions_sharing_a_point():
    # All three regions contain the origin (sample 0 of each): excluded are the candidates
    # where at least two fingers sit at sample 0 of n = 3: 3 * 3 * 3 - (2^3 + 3 * 2^2) = 7.
    segs = [((0.0, 0.0), (0.1, 0.0)), ((0.0, 0.0), (0.0, 0.1)), ((0.0, 0.0), (-0.1, -0.1))]
    problem = gi.Problem(regions=[gi.Segment(*s) for s in segs], samples=3)
    res = gi.plan(problem, gi.Task(weights=(1, 1, 1, 1, 1)), keep="best")
    ref = oracle.plan(segs, 3, (1, 1, 1, 1, 1))
    assert res.excluded == 7 == int(ref.excluded.sum())
    assert res.best.index == ref.best


def test_single_candidate_normalizes_to_one():
    # One sample per finger: one candidate, every index constant -> normalized 1, I_G = 1.
    segs = [((0.0, 0.0), (0.1, 0.0)), ((0.2, 0.1), (0.2, 0.2)), ((0.0, 0.3), (-0.1, 0.2))]
    problem = gi.Problem(regions=[gi.Segment(*s) for s in segs], samples=1)
    res = gi.plan(problem, gi.Task(weights=(1, 2, 1, 1, 1)), keep="all")
    assert res.count == 1
    np.testing.assert_array_equal(np.asarray(res.normalized), np.ones((1, 5)))
    assert res.best.composite == 1.0
    np.testing.assert_allclose(res.best.positions, [[0.05, 0.0], [0.2, 0.15], [-0.05, 0.25]],
                               atol=1e-15)


def test_constant_uncertainty_normalizes_to_one():
    # Finger 1 has 2 samples, its segment's two ends (-0.25, 0.5) and (0.25, 0.5), both at
    # relative distance exactly 1 (dyadic coordinates: no rounding); fingers 2 and 3 have
    # one sample, their centres (distance 0). I_U = 1/3 for both candidates: constant -> 1.
    # The other indices differ between the two (no symmetry), so they normalize to 0 and 1.
    regions = [gi.Segment((-0.25, 0.5), (0.25, 0.5)), gi.Segment((0.5, -0.5), (0.5, 0.0)),
               gi.Segment((-0.25, -0.375), (0.0, -0.375))]
    problem = gi.Problem(regions=regions, samples=[2, 1, 1])
    res = gi.plan(problem, gi.Task(weights=(1, 1, 1, 1, 1)), keep="all")
    raw = np.asarray(res.raw)
    norm = np.asarray(res.normalized)
    assert raw[0, U] == raw[1, U] == pytest.approx(1 / 3, rel=1e-15)
    np.testing.assert_array_equal(norm[:, U], [1.0, 1.0])
    for k in (S, F, T, SI):
        assert raw[0, k] != raw[1, k]
        assert sorted(norm[:, k].tolist()) == [0.0, 1.0]


def test_weight_zero_leaves_an_index_out():
    # Switching the uncertainty convention changes only the raw uncertainty values. With
    # w_U = 0 the composites are identical; with w_U > 0 they are not (the control).
    rng = np.random.default_rng(11)
    segs = [(rng.uniform(-0.3, 0.3, 2), rng.uniform(-0.3, 0.3, 2)) for _ in range(3)]
    regions = [gi.Segment(tuple(s), tuple(e)) for s, e in segs]

    def run(mode, w):
        problem = gi.Problem(regions=regions, samples=[5, 4, 6], uncertainty=mode)
        return gi.plan(problem, gi.Task(weights=w), keep="all")

    w0 = (1.0, 0.0, 2.0, 1.0, 0.5)
    a, b = run("relative", w0), run("absolute", w0)
    assert not np.allclose(np.asarray(a.raw)[:, U], np.asarray(b.raw)[:, U])
    np.testing.assert_array_equal(np.asarray(a.composite), np.asarray(b.composite))
    assert a.best.index == b.best.index
    w1 = (1.0, 3.0, 2.0, 1.0, 0.5)
    c, d = run("relative", w1), run("absolute", w1)
    assert not np.array_equal(np.asarray(c.composite), np.asarray(d.composite))


def test_weight_zero_composite_is_min_over_the_others():
    segs = [((-0.1, 0.0), (-0.1, 0.1)), ((0.1, 0.0), (0.12, 0.1)), ((0.0, -0.1), (0.05, -0.12))]
    problem = gi.Problem(regions=[gi.Segment(*s) for s in segs], samples=6)
    w = np.array([1.0, 1.0, 1.0, 1.0, 0.0])
    res = gi.plan(problem, gi.Task(weights=tuple(w)), keep="all")
    n = np.asarray(res.normalized)
    expect = np.min(n[:, :4] ** w[:4], axis=1)
    np.testing.assert_allclose(np.asarray(res.composite), expect, rtol=1e-15)
    # and leaving index 4 in would have changed something (the test can fail)
    assert (n[:, 4] < expect).any()


def test_two_fingers_leave_stability_out():
    segs = [((-0.1, 0.0), (-0.1, 0.1)), ((0.1, 0.0), (0.12, 0.1))]
    problem = gi.Problem(regions=[gi.Segment(*s) for s in segs], samples=7)
    res = gi.plan(problem, gi.Task(weights=(3.0, 1.0, 1.0, 1.0, 1.0)), keep="all")
    n = np.asarray(res.normalized)
    assert np.isnan(np.asarray(res.raw)[:, S]).all()
    np.testing.assert_allclose(np.asarray(res.composite), n[:, 1:].min(axis=1), rtol=1e-15)
