"""Hostile input through the core and the binding (docs/guarantees.md): every reproducer of
the hostile-input issue that concerns them gives a ``GraspError`` naming the argument and the
limit, and every long call stops within 0.5 s of SIGINT.

The reproducers that used to hang or abort run in a subprocess with a timeout (and an
address-space limit where memory was the risk), so a regression fails the test instead of
hanging or killing the suite.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import graspidx as gi
from graspidx import _core
from graspidx.exceptions import (
    GraspError,
    InvalidArgumentError,
    InvalidProblemError,
    ResourceLimitError,
    SimulationError,
)

SEED = [
    gi.Segment((-0.03, -0.07), (-0.03, -0.03)),
    gi.Segment((0.03, -0.07), (0.03, -0.04)),
    gi.Segment((-0.02, -0.1), (0.02, -0.1)),
]
GRASP = np.array([[[-0.03, -0.05], [0.03, -0.05], [0.0, -0.1]]])
#: The emulator's default grasp (graspidx.emulator.default_grasp(), without planning it).
HAND_GRASP = np.array([[-0.02, -0.006], [0.02, -0.04], [-0.006, -0.24]])
NORMALS = np.array([[[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0]]])


TASK = gi.Task((1.0, 1.0, 1.0, 1.0, 1.0))


def seed(samples: object = 5) -> gi.Problem:
    return gi.Problem(SEED, samples=samples)


def run_isolated(code: str, *, timeout: float = 60, memory: int | None = 4 << 30) -> str:
    """Runs `code` in a fresh interpreter (under an address-space limit of `memory` bytes)
    and returns its stdout; fails on a timeout or a non-zero exit (an abort, a panic)."""
    prelude = "import resource\n"
    if memory is not None:
        prelude += f"resource.setrlimit(resource.RLIMIT_AS, ({memory}, {memory}))\n"
    proc = subprocess.run(
        [sys.executable, "-c", prelude + textwrap.dedent(code)],
        capture_output=True, text=True, timeout=timeout,
    )
    assert proc.returncode == 0, f"rc {proc.returncode}\n{proc.stdout}\n{proc.stderr}"
    return proc.stdout


def expect(cls: type[BaseException], *words: str, code: str, timeout: float = 60) -> None:
    """`code` (which defines `call()`) raises `cls` whose message holds every one of `words`,
    in a subprocess."""
    out = run_isolated(
        "import graspidx as gi, numpy as np\n"
        "from graspidx import exceptions as ex\n"
        + textwrap.dedent(code)
        + textwrap.dedent(f"""
        try:
            call()
        except ex.{cls.__name__} as e:
            print("RAISED", e)
        else:
            print("NO ERROR")
        """),
        timeout=timeout,
    )
    assert "RAISED" in out, out
    for w in words:
        assert w in out, out


SEGS_AT = """
    def segs(s):
        return [gi.Segment((-s, 0), (s, 0)), gi.Segment((0, s), (s, s)),
                gi.Segment((0, -s), (1, -s))]
"""


# ------------------------------------------------------------------ numbers out of range

@pytest.mark.parametrize("s", [1e80, 1e120, 1e154, 1e155, 1e300])
def test_huge_coordinates_are_refused_naming_the_limit(s):
    with pytest.raises(InvalidProblemError, match="MAX_COORDINATE") as e:
        gi.Problem([gi.Segment((-s, 0), (s, 0)), gi.Segment((0, s), (s, s)),
                    gi.Segment((0, -s), (1, -s))], samples=3)
    assert "segment" in str(e.value)


def test_the_hanging_1e155_reproducer_returns_at_once_in_a_subprocess():
    expect(InvalidProblemError, "MAX_COORDINATE", timeout=30, code=SEGS_AT + """
    def call():
        p = gi.Problem(segs(1e155), samples=3)
        gi.evaluate(p, p.positions_of(0))
    """)


def test_evaluate_refuses_huge_positions():
    with pytest.raises(InvalidProblemError, match="MAX_COORDINATE") as e:
        gi.evaluate(seed(), GRASP * 1e200)
    assert "grasp 0, finger 0" in str(e.value)


def test_the_limit_is_exported():
    assert _core.MAX_COORDINATE == 1e6
    assert _core.MAX_THREADS == 256
    assert _core.MAX_CONE_EDGES == 64
    assert _core.MAX_LOAD_CASES == 64
    assert _core.MAX_REGION_SAMPLES == 1 << 26


@pytest.mark.parametrize(("kw", "name"), [
    ({"friction": 1e300}, "friction"),
    ({"torque_scale": 1e300}, "torque_scale"),
    ({"cone_edges": 300}, "cone_edges"),
    ({"cone_edges": 1000}, "cone_edges"),
])
def test_measure_parameters_that_overflow_the_hull_are_refused(kw, name):
    with pytest.raises(InvalidArgumentError, match=name) as e:
        gi.evaluate_measures(seed(), GRASP, normals=NORMALS, **kw)
    assert "MAX_" in str(e.value)
    assert "inconsistent" not in str(e.value)


def test_measures_refuse_huge_positions():
    with pytest.raises(InvalidProblemError, match="MAX_COORDINATE"):
        gi.evaluate_measures(seed(), GRASP * 1e200, normals=NORMALS)


def test_a_task_refuses_too_many_cone_edges():
    with pytest.raises(GraspError, match="cone_edges"):
        gi.Task((1.0, 1.0, 1.0, 1.0, 1.0), measures={"epsilon_l1": 1.0}, cone_edges=300)


def _spatial_ring(fingers):
    """``fingers`` contacts around the unit circle of the xy-plane, inward normals."""
    a = np.linspace(0.0, 2 * np.pi, fingers, endpoint=False)
    pos = np.stack([np.cos(a), np.sin(a), np.zeros(fingers)], axis=1) * 0.05
    regions = [gi.Points(p[None, :], normals=(-p / np.linalg.norm(p))[None, :]) for p in pos]
    return gi.Problem(regions, samples=1), pos[None], -pos[None] / 0.05


def test_a_wrench_hull_too_large_is_refused_before_it_is_built():
    problem, pos, nrm = _spatial_ring(6)  # 6 contacts x 64 edges = 384 > MAX_HULL_POINTS
    with pytest.raises(ResourceLimitError, match="cone_edges") as e:
        gi.evaluate_measures(problem, pos, ["epsilon_l1"], normals=nrm, cone_edges=64)
    assert "MAX_HULL_POINTS" in str(e.value)
    task = gi.Task((0, 0, 0, 0, 0), measures={"force_closure": 1.0}, cone_edges=64)
    with pytest.raises(ResourceLimitError, match="MAX_HULL_POINTS"):
        gi.plan(problem, task)
    # Below the limit the same grasp is measured (5 x 64 = 320 points).
    got = gi.evaluate_measures(_spatial_ring(5)[0], *_spatial_ring(5)[1:2], ["epsilon_l1"],
                               normals=_spatial_ring(5)[2], cone_edges=64)
    assert got["epsilon_l1"].shape == (1,)


# ------------------------------------------------------------------ resources up front

@pytest.mark.parametrize("samples", [[2**34, 2, 2], [1, 1, 2**61]])
def test_huge_sample_counts_are_refused_before_allocating(samples):
    expect(ResourceLimitError, "samples", "MAX_REGION_SAMPLES", code=f"""
    from graspidx import Segment
    SEED = [Segment((-0.03, -0.07), (-0.03, -0.03)), Segment((0.03, -0.07), (0.03, -0.04)),
            Segment((-0.02, -0.1), (0.02, -0.1))]
    def call():
        gi.plan(gi.Problem(SEED, samples={samples!r}))
    """)


def test_frictionless_with_a_huge_count_is_refused_in_the_constructor():
    expect(ResourceLimitError, "samples", code="""
    from graspidx import Segment
    SEED = [Segment((-0.03, -0.07), (-0.03, -0.03)), Segment((0.03, -0.07), (0.03, -0.04)),
            Segment((-0.02, -0.1), (0.02, -0.1))]
    def call():
        gi.Problem(SEED, samples=[2**40, 1, 1], contact="frictionless")
    """)


@pytest.mark.parametrize("n", [2**40, 2**62])
def test_region_points_refuses_huge_counts(n):
    with pytest.raises(ResourceLimitError, match="MAX_REGION_SAMPLES"):
        SEED[0].points(n)


def test_resource_limit_error_is_a_memory_error():
    assert issubclass(ResourceLimitError, GraspError)
    assert issubclass(ResourceLimitError, MemoryError)


@pytest.mark.parametrize("threads", [257, 5000, 10**6])
def test_too_many_threads_are_refused(threads):
    with pytest.raises(InvalidArgumentError, match="threads") as e:
        gi.plan(seed(), threads=threads)
    assert "256" in str(e.value)
    with pytest.raises(InvalidArgumentError, match="threads"):
        gi.evaluate_measures(seed(), GRASP, normals=NORMALS, threads=threads)


def test_a_physics_step_past_the_limit_is_refused():
    with pytest.raises(SimulationError, match="physics_step") as e:
        gi.Hand(physics_step=1e-9)
    assert "MAX_SUBSTEPS" in str(e.value)


def test_a_transient_longer_than_the_run_is_refused():
    with pytest.raises(SimulationError, match="transient"):
        _core.simulate(HAND_GRASP, duration=1.0, transient=5.0)


@pytest.mark.parametrize("duration", [300.0, 2000.0])
def test_a_path_beyond_the_reach_names_the_path(duration):
    with pytest.raises(SimulationError, match="speed x duration") as e:
        _core.simulate(HAND_GRASP, duration=duration)
    assert "cannot reach its contact" not in str(e.value)


# ------------------------------------------------------------------ ints the binding cannot hold

@pytest.mark.parametrize(("call", "name"), [
    (lambda: gi.plan(seed(), top=2**64), "top"),
    (lambda: gi.plan(seed(), threads=2**70), "threads"),
    (lambda: gi.plan(seed(), keep="all", max_all_bytes=-1), "max_all_bytes"),
    (lambda: _core.plan(seed()._native(), TASK._native(), threads=True), "threads"),
    (lambda: _core.plan(seed()._native(), TASK._native(), top=1.5), "top"),
    (lambda: SEED[0].points(-5), "n"),
    (lambda: gi.evaluate_measures(seed(), GRASP, normals=NORMALS, threads=-1), "threads"),
    (lambda: gi.evaluate_measures(seed(), GRASP, normals=NORMALS, threads=True), "threads"),
    (lambda: gi.evaluate_measures(seed(), GRASP, normals=NORMALS, cone_edges=2**80),
     "cone_edges"),
    (lambda: gi.evaluate(seed(), GRASP, threads=2**70), "threads"),
])
def test_python_ints_out_of_range_are_grasp_errors(call, name):
    with pytest.raises(GraspError, match=name):
        call()


def test_huge_sample_parameters_of_a_point_set_are_grasp_errors():
    pts = gi.Points([(0.0, 0.1), (0.1, 0.0), (-0.1, 0.0)])
    with pytest.raises(GraspError, match="samples"):
        gi.Problem([pts, pts, pts], samples=2**70)
    with pytest.raises(GraspError, match="samples"):
        _core.Problem(2, [("segment", {"start": [0, 0], "end": [1, 0]})] * 3, [2**70, 1, 1])


# ------------------------------------------------------------------ Ctrl-C within 0.5 s

SIGINT_SETUP = """
import sys, time, numpy as np, graspidx as gi
from graspidx import _core
SEED = [gi.Segment((-0.03, -0.07), (-0.03, -0.03)), gi.Segment((0.03, -0.07), (0.03, -0.04)),
        gi.Segment((-0.02, -0.1), (0.02, -0.1))]
"""

SIGINT_CALLS = {
    "plan": """
        p = gi.Problem(SEED, samples=400)
        call = lambda: gi.plan(p, prune=False, threads=1)
    """,
    "evaluate": """
        p = gi.Problem(SEED, samples=5, contact="frictionless")
        pos = np.tile(np.array([[[-0.03, -0.05], [0.03, -0.05], [0.0, -0.1]]]), (2_000_000, 1, 1))
        nrm = np.tile(np.array([[[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0]]]), (2_000_000, 1, 1))
        call = lambda: gi.evaluate(p, pos, normals=nrm, threads=1)
    """,
    "evaluate_measures": """
        p = gi.Problem(SEED, samples=5)
        pos = np.tile(np.array([[[-0.03, -0.05], [0.03, -0.05], [0.0, -0.1]]]), (1_000_000, 1, 1))
        nrm = np.tile(np.array([[[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0]]]), (1_000_000, 1, 1))
        call = lambda: gi.evaluate_measures(p, pos, normals=nrm, threads=1,
                                            measures=["epsilon_l1", "gws_volume"])
    """,
    "plan_many": """
        p = gi.Problem(SEED, samples=300)
        task = gi.Task((1.0, 1.0, 1.0, 1.0, 1.0), measures={"polygon_area": 1.0})
        call = lambda: gi.plan_many([p] * 4, task, threads=2)
    """,
    "simulate": """
        grasp = np.array([[-0.02, -0.006], [0.02, -0.04], [-0.006, -0.24]])
        call = lambda: _core.simulate(grasp, duration=1000.0, speed=0.0)
    """,
}


@pytest.mark.parametrize("name", sorted(SIGINT_CALLS))
def test_sigint_stops_the_call_within_half_a_second(name):
    code = SIGINT_SETUP + textwrap.dedent(SIGINT_CALLS[name]) + textwrap.dedent("""
        print("READY", flush=True)
        t0 = time.monotonic()
        try:
            call()
        except KeyboardInterrupt:
            print("INTERRUPTED", time.monotonic(), flush=True)
            sys.exit(0)
        print("FINISHED", time.monotonic() - t0, flush=True)
    """)
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stdout is not None
        line = proc.stdout.readline()
        assert line.startswith("READY"), line + proc.stderr.read() if proc.stderr else line
        time.sleep(2.0)  # past the argument conversion, inside the core's loop by now
        sent = time.monotonic()
        os.kill(proc.pid, signal.SIGINT)
        out, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert "INTERRUPTED" in out, out + err
    stopped = float(out.split("INTERRUPTED")[1].split()[0])
    assert stopped - sent < 0.5, f"{name} stopped {stopped - sent:.3f} s after SIGINT"
