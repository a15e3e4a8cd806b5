"""graspidx: optimal grasp planning for multi-fingered hands.

The seed method (Kim, Yi, Oh, Suh, Mechatronics 2004): five grasp indices (stability,
uncertainty, maximum force transmission ratio, task isotropy, stiffness-mapping isotropy),
normalized over every candidate grasp and combined as a weighted minimum; the optimum is
found by evaluating every candidate, in parallel, in a Rust core.

>>> import graspidx as gi
>>> problem, task = gi.scenarios.peg_in_hole("a")
>>> result = gi.plan(problem, task)
>>> result.best.index
1149
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from typing import Literal

import numpy as np

from . import _core, exceptions, scenarios
from .exceptions import (
    GraspError,
    InvalidArgumentError,
    InvalidProblemError,
    InvalidTaskError,
    ResultTooLargeError,
    SimulationError,
    TaskFileError,
    TooManyCandidatesError,
    GraspWarning,
)
from .problem import (
    CONTACT_MODELS,
    Patch,
    Points,
    Polyline,
    Problem,
    Region,
    Segment,
    normals_array,
    positions_array,
)
from .progress import ProgressBar, as_progress
from .results import Grasp, Result
from .tasks import INDEX_NAMES, PRESETS, Task
from . import measures
from .measures import MEASURE_NAMES, evaluate_measures
from .distributed import BatchItem, plan_many
from .simulate import Hand, HybridTask, Simulation, simulate

__version__ = _core.__version__

__all__ = [
    "INDEX_NAMES",
    "MEASURE_NAMES",
    "measures",
    "evaluate_measures",
    "PRESETS",
    "Problem",
    "Region",
    "Segment",
    "Polyline",
    "Patch",
    "Points",
    "CONTACT_MODELS",
    "Task",
    "Result",
    "Grasp",
    "plan",
    "evaluate",
    "plan_many",
    "BatchItem",
    "scenarios",
    "exceptions",
    "ProgressBar",
    "GraspError",
    "InvalidProblemError",
    "InvalidTaskError",
    "TaskFileError",
    "TooManyCandidatesError",
    "ResultTooLargeError",
    "InvalidArgumentError",
    "SimulationError",
    "Hand",
    "HybridTask",
    "Simulation",
    "simulate",
]

ProgressCallback = Callable[[int, int], object]


def _check_int(name: str, value: object, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise InvalidArgumentError(f"{name} must be an int, got {value!r}")
    if value < minimum:
        raise InvalidArgumentError(f"{name} must be at least {minimum}, got {value}")
    return int(value)


def plan(
    problem: Problem,
    task: Task | None = None,
    keep: Literal["best", "all"] = "best",
    top: int = 10,
    *,
    threads: int | None = None,
    progress: ProgressCallback | bool | None = None,
    max_all_bytes: int | None = None,
    client: object | None = None,
    prune: bool = True,
) -> Result:
    """Plan the optimal grasp: evaluate every candidate of ``problem`` and rank them by the
    composite index of ``task`` (default: equal weights).

    ``keep="best"`` keeps only the ``top`` best grasps (memory independent of the candidate
    count); ``keep="all"`` also returns every candidate's ``raw``, ``normalized`` and
    ``composite`` values, and refuses with :class:`ResultTooLargeError` when they would not
    fit in memory (or in ``max_all_bytes``). ``threads`` defaults to ``GRASPIDX_THREADS`` or one
    per core; results are identical for any thread count. ``progress`` is a callable
    ``progress(done, total)`` called from the calling thread about 20 times a second
    (``total`` counts both passes, twice the candidates), or ``True`` for a text bar on
    stderr. Ctrl-C stops the search within a fraction of a second with ``KeyboardInterrupt``.

    ``keep="best"`` decides whole cells of candidates at once where certified bounds show
    they cannot change the result; ``prune=False`` visits every candidate instead (each one
    still skips exact work that provably cannot matter). Both return the same plan, bit for
    bit; ``prune=False`` is there to measure and check that.

    ``client`` (a ``dask.distributed.Client``) plans on that Dask cluster instead, in chunks,
    with the same answer bit for bit (see :func:`graspidx.distributed.plan_distributed`;
    ``threads`` is then the core threads per Dask task; ``keep="all"`` is refused).
    """
    if not isinstance(problem, Problem):
        raise InvalidProblemError(f"problem must be a graspidx.Problem, got {type(problem).__name__}")
    if task is None:
        task = Task.preset("equal")
    if not isinstance(task, Task):
        raise InvalidTaskError(f"task must be a graspidx.Task, got {type(task).__name__}")
    if keep not in ("best", "all"):
        raise InvalidArgumentError(f'keep must be "best" or "all", got {keep!r}')
    top = _check_int("top", top, 1)
    if threads is not None:
        threads = _check_int("threads", threads, 1)
    if not isinstance(prune, bool):
        raise InvalidArgumentError(f"prune must be True or False, got {prune!r}")
    progress = as_progress(progress)
    if task.uses_measures and client is None:
        # Classical measures in the composite: the core's streaming search with measures
        # (graspidx.measures.plan_with_measures); on Dask, plan_distributed's measured passes.
        from .measures import plan_with_measures

        return plan_with_measures(problem, task, keep=keep, top=top, threads=threads,
                                  progress=progress, max_all_bytes=max_all_bytes)
    if client is not None:
        if keep == "all":
            raise InvalidArgumentError(
                'keep="all" cannot run on a Dask cluster (it materializes every candidate); '
                'use keep="best"'
            )
        from .distributed import plan_distributed

        return plan_distributed(
            problem, task, client, top=top, progress=progress,
            **({} if threads is None else {"threads_per_task": threads}),
        )
    dim, regions, samples, uncertainty = problem._native()
    t0 = time.perf_counter()
    out = _core.plan(
        dim,
        regions,
        samples,
        list(task.weights),
        uncertainty=uncertainty,
        **problem._options(),
        keep=keep,
        top=top,
        threads=threads,
        progress=progress,
        max_all_bytes=max_all_bytes,
        prune=prune,
    )
    elapsed = time.perf_counter() - t0
    everything = None
    if keep == "all":
        everything = {k: out[k] for k in ("raw", "normalized", "composite")}
    bounds = np.array(out["bounds"])
    # An index with no finite value over the set (stability of two fingers) has no bounds.
    bounds[:, bounds[0] > bounds[1]] = np.nan
    return Result(
        problem=problem,
        task=task,
        count=int(out["count"]),
        excluded=int(out["excluded"]),
        bounds=bounds,
        elapsed=elapsed,
        keep=keep,
        _top=[Grasp._from_native(d) for d in out["top"]],
        _all=everything,
    )


def evaluate(
    problem: Problem,
    positions: np.ndarray,
    *,
    normals: np.ndarray | None = None,
    threads: int | None = None,
    measures: "Sequence[str] | None" = None,
    friction: float = 0.5,
    cone_edges: int = 8,
    torque_scale: float | None = None,
) -> "np.ndarray | dict[str, np.ndarray]":
    """Raw indices of arbitrary contact sets: ``positions`` of shape ``(M, nf, dim)`` give an
    ``(M, 5)`` array, one grasp ``(nf, dim)`` gives ``(5,)``. The problem's regions supply the
    centres and extents the uncertainty index measures from (metres); contact models other
    than point contact with friction need ``normals`` of the same shape (inward, unit).

    With ``measures=[...]`` (names from :data:`MEASURE_NAMES` and :data:`INDEX_NAMES`) the
    answer is a dict ``name -> (M,) array`` (floats for one grasp) instead; ``friction``,
    ``cone_edges`` and ``torque_scale`` set up the friction cones
    (:mod:`graspidx.measures`), and the normals default to the regions' (the coinciding or
    nearest sample's)."""
    if not isinstance(problem, Problem):
        raise InvalidProblemError(f"problem must be a graspidx.Problem, got {type(problem).__name__}")
    arr, single = positions_array(problem, positions)
    if threads is not None:
        threads = _check_int("threads", threads, 1)
    dim, regions, samples, uncertainty = problem._native()
    nrm = None if normals is None else normals_array(normals, arr, single)
    if measures is not None:
        wanted = [measures] if isinstance(measures, str) else list(measures)
        for name in wanted:
            if name not in MEASURE_NAMES and name not in INDEX_NAMES:
                raise InvalidArgumentError(
                    f"unknown measure {name!r}; known: {', '.join(INDEX_NAMES + MEASURE_NAMES)}"
                )
        classical = [n for n in wanted if n in MEASURE_NAMES]
        got: dict = {}
        if classical:
            got = evaluate_measures(problem, arr, classical, friction=friction,
                                    cone_edges=cone_edges, torque_scale=torque_scale,
                                    normals=nrm, threads=threads)
        seed = [n for n in wanted if n in INDEX_NAMES]
        if seed:
            raw = evaluate(problem, arr, normals=nrm, threads=threads)
            for n in seed:
                got[n] = raw[:, INDEX_NAMES.index(n)]
        return {n: (float(got[n][0]) if single else got[n]) for n in wanted}
    raw = _core.evaluate(
        dim, regions, samples, np.ascontiguousarray(arr), uncertainty=uncertainty,
        **problem._options(), normals=nrm, threads=threads,
    )
    return raw[0] if single else raw
