"""Bad input raises the right ``graspidx.exceptions`` error, with a message that names the
problem, and never crashes the interpreter.

Where the API does not say whether a check happens when an object is built or when it is
used, the object is built *and* used inside the ``pytest.raises`` block.
"""

from __future__ import annotations

import math
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import graspidx as gi
import graspidx.exceptions as ex

SEG = [((-0.1, 0.0), (-0.1, 0.1)), ((0.1, 0.0), (0.1, 0.1)), ((0.0, -0.1), (0.05, -0.1))]
W = (1.0, 1.5, 1.0, 1.0, 1.0)


def segs(items=SEG):
    return [gi.Segment(s, e) for s, e in items]


def build_and_plan(regions, samples=3, weights=W, **kw):
    problem = gi.Problem(regions=regions, samples=samples)
    return gi.plan(problem, gi.Task(weights=weights), **kw)


def test_hierarchy():
    assert issubclass(ex.InvalidProblemError, ex.GraspError)
    assert issubclass(ex.InvalidTaskError, ex.GraspError)
    assert issubclass(ex.TooManyCandidatesError, ex.InvalidProblemError)
    assert issubclass(ex.TaskFileError, ex.InvalidTaskError)
    for cls in (ex.ResultTooLargeError, ex.InvalidArgumentError, ex.SimulationError):
        assert issubclass(cls, ex.GraspError)
    for cls in (ex.InvalidProblemError, ex.InvalidTaskError, ex.InvalidArgumentError):
        assert issubclass(cls, ValueError)
    assert issubclass(ex.GraspError, Exception)


# ----------------------------------------------------------------------- regions / problem
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
@pytest.mark.parametrize("where", ["start", "end"])
def test_non_finite_coordinates(bad, where):
    s, e = [0.0, 0.1], [0.2, 0.1]
    (s if where == "start" else e)[1] = bad
    with pytest.raises(ex.InvalidProblemError, match=r"(?i)finite|nan|inf"):
        build_and_plan([gi.Segment(s, e)] + segs()[1:])


def test_non_finite_spatial_coordinate():
    with pytest.raises(ex.InvalidProblemError, match=r"(?i)finite|nan|inf"):
        build_and_plan([gi.Segment((0, 0, math.nan), (0, 0.1, 0)),
                        gi.Segment((0.1, 0, 0), (0.1, 0.1, 0)),
                        gi.Segment((0, -0.1, 0), (0, -0.1, 0.1))])


def test_zero_length_segment_with_several_samples():
    regions = [gi.Segment((0.05, 0.05), (0.05, 0.05))] + segs()[1:]
    with pytest.raises(ex.InvalidProblemError, match=r"(?i)zero|length|degenerate"):
        build_and_plan(regions, samples=3)
    # with one sample it is a valid point region
    res = build_and_plan(regions, samples=[1, 3, 3])
    assert res.count == 9


@pytest.mark.parametrize("n", [0, 1])
def test_fewer_than_two_regions(n):
    with pytest.raises(ex.InvalidProblemError, match=r"(?i)region|finger|at least"):
        build_and_plan(segs()[:n])


@pytest.mark.parametrize("samples", [0, -2, [3, 0, 3], [3, 3, -1]])
def test_samples_below_one(samples):
    with pytest.raises(ex.InvalidProblemError, match=r"(?i)sample"):
        build_and_plan(segs(), samples=samples)


@pytest.mark.parametrize("samples", [[3, 3], [3, 3, 3, 3], []])
def test_samples_list_of_wrong_length(samples):
    with pytest.raises(ex.InvalidProblemError, match=r"(?i)sample"):
        build_and_plan(segs(), samples=samples)


def test_mixed_planar_and_spatial_regions():
    regions = [gi.Segment((0, 0), (0, 0.1)), gi.Segment((0.1, 0, 0), (0.1, 0.1, 0)),
               gi.Segment((0, -0.1), (0.05, -0.1))]
    with pytest.raises(ex.InvalidProblemError, match=r"(?i)dim|2-d|3-d|planar|spatial|mix"):
        build_and_plan(regions)


@pytest.mark.parametrize("start,end", [((0.0,), (1.0,)), ((0, 0, 0, 0), (1, 1, 1, 1)),
                                       ((0.0, 0.0), (1.0, 1.0, 1.0))])
def test_segment_of_wrong_dimension(start, end):
    with pytest.raises(ex.InvalidProblemError, match=r"(?i)dim|coordinates|2|3"):
        build_and_plan([gi.Segment(start, end)] + segs()[1:])


def test_candidate_count_overflowing_64_bits():
    regions = [gi.Segment((0.1 * i, 0.0), (0.1 * i, 0.1)) for i in range(7)]
    with pytest.raises(ex.TooManyCandidatesError, match=r"(?i)overflow|64|too many|candidates"):
        problem = gi.Problem(regions=regions, samples=2**10)
        _ = problem.count
        gi.plan(problem, gi.Task(weights=W))
    assert issubclass(ex.TooManyCandidatesError, ex.InvalidProblemError)


# ----------------------------------------------------------------------- task
@pytest.mark.parametrize("bad", [-1.0, -1e-300, math.nan, math.inf])
def test_bad_weight_values(bad):
    w = list(W)
    w[2] = bad
    with pytest.raises(ex.InvalidTaskError, match=r"(?i)weight"):
        build_and_plan(segs(), weights=tuple(w))


@pytest.mark.parametrize("w", [(1, 1, 1, 1), (1, 1, 1, 1, 1, 1), ()])
def test_weights_of_wrong_length(w):
    with pytest.raises(ex.InvalidTaskError, match=r"(?i)weight|5"):
        build_and_plan(segs(), weights=w)


def test_all_zero_weights():
    with pytest.raises(ex.InvalidTaskError, match=r"(?i)positive|zero|at least one"):
        build_and_plan(segs(), weights=(0, 0, 0, 0, 0))


def test_only_stability_weighted_on_two_fingers():
    # stability is undefined for two fingers: nothing would be left in the composite
    with pytest.raises(ex.InvalidTaskError, match=r"(?i)stability|finger|defined"):
        build_and_plan(segs()[:2], weights=(1, 0, 0, 0, 0))


def test_unknown_preset():
    with pytest.raises(ex.InvalidTaskError, match=r"(?i)gripping|preset|unknown"):
        gi.Task.preset("gripping")


def test_known_presets_are_valid():
    for name in ("equal", "trajectory", "force", "hybrid"):
        w = gi.Task.preset(name).weights
        assert len(w) == 5 and all(x >= 0 for x in w) and any(x > 0 for x in w)


# ----------------------------------------------------------------------- plan / evaluate args
def test_top_zero():
    with pytest.raises(ex.InvalidArgumentError, match=r"(?i)top"):
        build_and_plan(segs(), top=0)


def test_unknown_keep():
    with pytest.raises(ex.GraspError, match=r"(?i)keep|bogus"):
        build_and_plan(segs(), keep="bogus")


def test_zero_threads():
    with pytest.raises(ex.InvalidArgumentError, match=r"(?i)thread"):
        build_and_plan(segs(), threads=0)


@pytest.mark.parametrize(
    "shape",
    [(3,), (2, 2), (4, 2), (3, 3), (5, 3, 3), (5, 2, 2), (2, 5, 3, 2), ()],
)
def test_evaluate_positions_of_wrong_shape(shape):
    problem = gi.Problem(regions=segs(), samples=3)  # planar, 3 fingers: (nf, 2) or (M, 3, 2)
    positions = np.full(shape, 0.05) if shape else np.float64(0.05)
    with pytest.raises((ex.InvalidArgumentError, ex.InvalidProblemError),
                       match=r"(?i)shape|position|finger|dim"):
        gi.evaluate(problem, positions)


def test_evaluate_good_shapes_still_work():
    problem = gi.Problem(regions=segs(), samples=3)
    p = np.array([[-0.1, 0.05], [0.1, 0.05], [0.02, -0.1]])
    assert np.asarray(gi.evaluate(problem, p)).shape == (5,)
    assert np.asarray(gi.evaluate(problem, np.stack([p, p]))).shape == (2, 5)


# ----------------------------------------------------------------------- no crash, ever
CRASH_SCRIPT = textwrap.dedent(
    """
    import math, numpy as np, graspidx as gi
    from graspidx.exceptions import GraspError
    S = lambda *a: gi.Segment(*a)
    good = [S((-0.1, 0), (-0.1, 0.1)), S((0.1, 0), (0.1, 0.1)), S((0, -0.1), (0.05, -0.1))]
    W = (1, 1.5, 1, 1, 1)
    cases = [
        lambda: gi.plan(gi.Problem(regions=[S((0, math.nan), (0, 1))] + good[1:]),
                        gi.Task(weights=W)),
        lambda: gi.plan(gi.Problem(regions=[S((0, 0), (0, 0))] + good[1:], samples=3),
                        gi.Task(weights=W)),
        lambda: gi.plan(gi.Problem(regions=good[:1]), gi.Task(weights=W)),
        lambda: gi.plan(gi.Problem(regions=good, samples=0), gi.Task(weights=W)),
        lambda: gi.plan(gi.Problem(regions=good, samples=[3, 3]), gi.Task(weights=W)),
        lambda: gi.plan(gi.Problem(regions=[S((0, 0, 0), (0, 1, 0))] + good[1:]),
                        gi.Task(weights=W)),
        lambda: gi.Task(weights=(1, -1, 1, 1, 1)),
        lambda: gi.Task(weights=(1, math.nan, 1, 1, 1)),
        lambda: gi.Task(weights=(1, 1)),
        lambda: gi.Task(weights=(0, 0, 0, 0, 0)),
        lambda: gi.Task.preset("nope"),
        lambda: gi.plan(gi.Problem(regions=[S((i, 0), (i, 1)) for i in range(7)], samples=2**10),
                        gi.Task(weights=W)),
        lambda: gi.evaluate(gi.Problem(regions=good), np.zeros((4, 2))),
        lambda: gi.evaluate(gi.Problem(regions=good), np.zeros((2, 3, 3))),
        lambda: gi.plan(gi.Problem(regions=good), gi.Task(weights=W), top=0),
        lambda: gi.plan(gi.Problem(regions=good), gi.Task(weights=W), top=-1),
        lambda: gi.plan(gi.Problem(regions=good, samples=2000), gi.Task(weights=W), keep="all"),
        # every candidate excluded: two single-point regions at the same place
        lambda: gi.plan(gi.Problem(regions=[S((0, 0), (0, 0)), S((0, 0), (0, 0)), good[2]],
                                   samples=[1, 1, 3]), gi.Task(weights=W)),
    ]
    for i, case in enumerate(cases):
        try:
            out = case()
            print(i, "no error", type(out).__name__, getattr(out, "excluded", ""),
                  getattr(out, "count", ""))
        except GraspError as e:
            print(i, type(e).__name__, str(e)[:100])
        except Exception as e:
            print(i, "OTHER", type(e).__name__, str(e)[:100])
    print("survived")
    """
)


def test_no_bad_input_crashes_the_interpreter():
    proc = subprocess.run([sys.executable, "-c", CRASH_SCRIPT], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 0, (proc.returncode, proc.stdout[-2000:], proc.stderr[-2000:])
    assert "survived" in proc.stdout
    lines = [ln for ln in proc.stdout.splitlines() if ln[:1].isdigit()]
    other = [ln for ln in lines if " OTHER " in ln]
    assert not other, other  # only graspidx.exceptions errors, no bare TypeError / panic
    # all but the last case are invalid input and must raise
    no_error = [ln for ln in lines[:-1] if "no error" in ln]
    assert not no_error, no_error


def test_all_candidates_excluded_is_reported_not_a_crash():
    regions = [gi.Segment((0, 0), (0, 0)), gi.Segment((0, 0), (0, 0)),
               gi.Segment((0.0, -0.1), (0.05, -0.1))]
    problem = gi.Problem(regions=regions, samples=[1, 1, 3])
    try:
        res = gi.plan(problem, gi.Task(weights=W))
    except ex.GraspError as e:  # a clear error is acceptable ...
        assert "exclu" in str(e).lower() or "coinc" in str(e).lower() or "candidate" in str(e)
    else:  # ... and so is a result that says so
        assert res.count == 3 and res.excluded == 3


def test_keep_all_too_large():
    # 2000^3 = 8e9 candidates cannot be materialized; must be refused up front (quickly).
    code = textwrap.dedent(
        """
        import graspidx as gi
        from graspidx.exceptions import ResultTooLargeError
        S = gi.Segment
        good = [S((-0.1, 0), (-0.1, 0.1)), S((0.1, 0), (0.1, 0.1)), S((0, -0.1), (0.05, -0.1))]
        try:
            gi.plan(gi.Problem(regions=good, samples=2000), gi.Task(weights=(1, 1, 1, 1, 1)),
                    keep="all")
        except ResultTooLargeError as e:
            print("raised", e)
        """
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=30)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "raised" in proc.stdout, proc.stdout
