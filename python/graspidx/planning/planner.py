"""The planning entry points :func:`plan` and :func:`evaluate` (re-exported by
:mod:`graspidx`): they check their arguments and hand the work to the core, on this machine
(:mod:`graspidx.planning.local`) or on a Dask cluster (:mod:`graspidx.planning.distributed`)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, Literal, overload

import numpy as np

from .. import _core
from .._checks import _check_int, as_int
from .._names import INDEX_NAMES, MEASURE_NAMES
from ..exceptions import InvalidArgumentError, InvalidProblemError
from ..measures import evaluate_measures
from ..problem.regions import Problem, normals_array, positions_array
from ..problem.tasks import Task
from ..progress import as_progress
from .local import checked, plan_local
from .results import Result

__all__ = ["plan", "evaluate"]

ProgressCallback = Callable[[int, int], object]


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
    (candidates: both passes within one total of the count), or ``True`` for a text bar on
    stderr. Ctrl-C stops the search within a fraction of a second with ``KeyboardInterrupt``.

    ``keep="best"`` decides whole cells of candidates at once where certified bounds show
    they cannot change the result; ``prune=False`` visits every candidate instead (each one
    still skips exact work that provably cannot matter). Both return the same plan, bit for
    bit; ``prune=False`` is there to measure and check that.

    ``client`` (a ``dask.distributed.Client``) plans on that Dask cluster instead, in chunks,
    with the same answer bit for bit (see :func:`graspidx.planning.distributed.plan_distributed`;
    ``threads`` is then the core threads per Dask task; ``keep="all"`` is refused).
    """
    problem, task = checked(problem, task)
    if not isinstance(keep, str) or keep not in ("best", "all"):
        raise InvalidArgumentError(f'keep must be "best" or "all", got {keep!r}')
    top = _check_int("top", top, 1)
    if threads is not None:
        threads = _check_int("threads", threads, 1)
    if max_all_bytes is not None:
        max_all_bytes = as_int("max_all_bytes", max_all_bytes)
    if not isinstance(prune, bool):
        raise InvalidArgumentError(f"prune must be True or False, got {prune!r}")
    progress = as_progress(progress)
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
    return plan_local(problem, task, keep=keep, top=top, threads=threads, progress=progress,
                      max_all_bytes=max_all_bytes, prune=prune)


@overload
def evaluate(
    problem: Problem,
    positions: np.ndarray,
    *,
    normals: np.ndarray | None = ...,
    threads: int | None = ...,
    measures: None = ...,
    friction: float = ...,
    cone_edges: int = ...,
    torque_scale: float | None = ...,
) -> np.ndarray: ...
@overload
def evaluate(
    problem: Problem,
    positions: np.ndarray,
    *,
    normals: np.ndarray | None = ...,
    threads: int | None = ...,
    measures: Sequence[str],
    friction: float = ...,
    cone_edges: int = ...,
    torque_scale: float | None = ...,
) -> dict[str, Any]: ...
def evaluate(
    problem: Problem,
    positions: np.ndarray,
    *,
    normals: np.ndarray | None = None,
    threads: int | None = None,
    measures: Sequence[str] | None = None,
    friction: float = 0.5,
    cone_edges: int = 8,
    torque_scale: float | None = None,
) -> np.ndarray | dict[str, Any]:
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
        raise InvalidProblemError(
            f"problem must be a graspidx.Problem, got {type(problem).__name__}"
        )
    arr, single = positions_array(problem, positions)
    if threads is not None:
        threads = _check_int("threads", threads, 1)
    nrm = None if normals is None else normals_array(normals, arr, single)
    if measures is not None:
        wanted = [measures] if isinstance(measures, str) else list(measures)
        for name in wanted:
            if not isinstance(name, str) or (name not in MEASURE_NAMES
                                             and name not in INDEX_NAMES):
                raise InvalidArgumentError(
                    f"unknown measure {name!r}; known: {', '.join(INDEX_NAMES + MEASURE_NAMES)}"
                )
        classical = [n for n in wanted if n in MEASURE_NAMES]
        got: dict[str, Any] = {}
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
    raw = _core.evaluate(problem._native(), np.ascontiguousarray(arr), normals=nrm,
                         threads=threads)
    return raw[0] if single else raw
