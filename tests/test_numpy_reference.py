"""The benchmarks' NumPy reference (``benches/numpy_reference.py``) against graspidx, so the
speed ratios of ``bench_plan.py --real`` compare like with like: on small problems of every
region kind, contact model and uncertainty mode, both give the same raw indices of every
candidate (keep="all"), the same bounds, and optima of the same composite.

The reference shares no code with graspidx (it samples the regions itself), so agreement
is also an independent check of the sampling, ``G``, ``B`` and the indices."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import graspidx as gi
from graspidx import scenarios

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benches"))
import numpy_reference as ref  # noqa: E402
from bench_plan import sphere_cap  # noqa: E402


def _caps(contact: str) -> gi.Problem:
    rng = np.random.default_rng(3)
    axes = ([1, 0, 0], [-1, 0.2, 0], [0, 1, 0.3])
    return gi.Problem([sphere_cap(rng, a, 9) for a in axes], samples=1, contact=contact)


def _discs(contact: str) -> gi.Problem:
    regions = [gi.Patch.disc([0.05, 0.0, 0.01], [0.0, 0.015, 0.0], [0.0, 0.0, 1.0]),
               gi.Patch.disc([-0.05, 0.01, 0.0], [0.0, 0.0, 0.012], [0.0, 1.0, 0.0]),
               gi.Patch.rectangle([0.0, 0.04, 0.0], [0.02, 0.0, 0.0], [0.0, 0.0, 0.01])]
    return gi.Problem(regions, samples=[3, 3, 4], contact=contact)


def _polylines(uncertainty: str) -> gi.Problem:
    regions = [gi.Polyline([[-0.05, -0.04], [-0.05, 0.0], [-0.03, 0.03]]),
               gi.Polyline([[0.05, -0.03], [0.045, 0.02], [0.02, 0.04], [0.0, 0.045]]),
               gi.Segment([-0.02, -0.06], [0.03, -0.06])]
    return gi.Problem(regions, samples=[9, 8, 7], uncertainty=uncertainty)


CASES = {
    "seed peg a (segments)": lambda: scenarios.peg_in_hole("a", samples=15)[0],
    "planar polylines, absolute": lambda: _polylines("absolute"),
    "planar polylines, frictionless": lambda: gi.Problem(
        _polylines("relative").regions, samples=[9, 8, 7], contact="frictionless"),
    "box 4 patches, point": lambda: scenarios.box_grasp(4, samples=3)[0],
    "box 3 patches, soft": lambda: scenarios.box_grasp(3, samples=4, contact="soft_finger")[0],
    "box 4 patches, frictionless":
        lambda: scenarios.box_grasp(4, samples=3, contact="frictionless")[0],
    "discs and a rectangle, soft": lambda: _discs("soft_finger"),
    "point caps, point": lambda: _caps("point_friction"),
    "point caps, soft": lambda: _caps("soft_finger"),
    "point caps, frictionless": lambda: _caps("frictionless"),
}


def _raw(problem: gi.Problem) -> np.ndarray:
    prep = ref.prepare_problem(problem)
    out = np.empty((problem.count, 5))
    for lo, digits in ref._chunks(prep, problem.count, 4096):
        r, _ = ref.raw_chunk(prep, digits)
        out[lo: lo + len(r)] = r
    return out


@pytest.mark.parametrize("name", list(CASES))
def test_reference_matches_graspidx(name):
    problem = CASES[name]()
    task = gi.Task.preset("equal")
    result = gi.plan(problem, task, keep="all")
    mine = _raw(problem)
    theirs = np.asarray(result.raw)
    assert mine.shape == theirs.shape
    np.testing.assert_array_equal(np.isfinite(mine), np.isfinite(theirs))
    finite = np.isfinite(theirs)
    # Indices of well-conditioned matrices agree to rounding; an isotropy near 0 (a nearly
    # singular mapping) to its absolute size.
    np.testing.assert_allclose(mine[finite], theirs[finite], rtol=1e-9, atol=1e-12)
    comp, bounds = ref.evaluate_numpy_problem(problem, task.weights)
    np.testing.assert_allclose(bounds, result.bounds, rtol=1e-9, atol=1e-12)
    # Symmetric problems tie: the optima may differ in index, never in composite.
    best = int(np.argmax(comp))
    assert comp[best] == pytest.approx(result.best.composite, rel=1e-9)
    assert result.composite[best] == pytest.approx(result.best.composite, rel=1e-9)


def test_reference_samples_like_graspidx():
    for name in ("discs and a rectangle, soft", "planar polylines, absolute",
                 "point caps, soft"):
        problem = CASES[name]()
        for region, n in zip(problem.regions, problem.samples, strict=True):
            s = ref.sample_region(region, n)
            np.testing.assert_allclose(s.points, region.points(n), rtol=0, atol=1e-15)
            want = region.normals(n)
            if want is None:
                assert s.normals is None or region.dim == 3
            else:
                assert s.normals is not None
                np.testing.assert_allclose(s.normals, want, rtol=0, atol=1e-15)


def test_reference_rejects_what_it_cannot_model():
    seg = ref.sample_segment([0.0, 0.0], [1.0, 0.0], 3)
    with pytest.raises(ValueError, match="contact model"):
        ref.prepare([seg], contact="sticky")
    with pytest.raises(ValueError, match="normals"):
        ref.prepare([ref.sample_segment([0, 0, 1.0], [1.0, 0, 1.0], 3)], contact="soft_finger")
