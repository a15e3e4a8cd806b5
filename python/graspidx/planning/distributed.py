"""Planning beyond one machine: the chunked search and batches of problems on Dask.

``plan_distributed(problem, task, client)`` (what ``gi.plan(..., client=client)`` calls)
cuts the flat candidate range ``0..count`` into chunks and runs the core's two passes on
the cluster as Dask tasks:

1. pass 1, one task per chunk: :func:`graspidx._core.bounds_range` gives the chunk's
   summary: its raw-index bounds and excluded count, and for a task with classical measures
   (or ``require_force_closure``) the measures' bounds and the not-force-closure count too;
   the client merges them (min of the minima, max of the maxima, sums: exact in any order);
2. pass 2, one task per chunk: :func:`graspidx._core.top_range` gives the chunk's top ``k``
   under the merged summary;
3. :func:`graspidx._core.assemble` merges the lists (score, then lowest index) and builds the
   plan. However the range is cut, the answer is bit-identical to the local :func:`plan`.

Every chunk is a pure function of (problem, task, range) with a result of a few hundred
bytes. A chunk whose worker dies is rescheduled by Dask (and retried ``retries`` times on
other failures); none is ever dropped: the chunks' scored and excluded counts must add up to
the candidate count, or :class:`~graspidx.exceptions.DistributedError` is raised.

``plan_many(problems, tasks, client=None)`` plans a batch of independent problems, on local
threads or on Dask, and returns one :class:`BatchItem` per problem, in input order; a
problem that fails is reported in its item (``.error``, with ``.index``) and the others
complete.

Dask is an optional dependency: ``pip install graspidx[distributed]``.
"""

from __future__ import annotations

import math
import os
import threading
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import _core
from .._checks import _check_int
from ..exceptions import (
    DistributedError,
    GraspError,
    InvalidArgumentError,
    InvalidProblemError,
    import_optional,
)
from ..problem.regions import Problem
from ..problem.tasks import Task
from ..progress import as_progress
from .local import checked, plan_local
from .results import Result, plan_result

__all__ = [
    "BatchItem",
    "CHUNKS_PER_THREAD",
    "MIN_CHUNK",
    "MIN_MEASURED_CHUNK",
    "SEEDS",
    "MIN_SHARED",
    "chunk_size",
    "plan_distributed",
    "wave_chunk",
    "plan_many",
]

#: Default chunking: about this many chunks per worker thread of the cluster (load balance,
#: progress granularity, little work lost with a worker) ...
CHUNKS_PER_THREAD = 8
#: ... but never fewer candidates per chunk than this: the overhead of a chunk's two Dask
#: tasks, measured at about 8 ms on a LocalCluster (``benches/bench_distributed.py``), is
#: then about 2.5% of the ~0.33 s a single thread spends on 4e6 planar candidates (under 5%
#: from about 1.8e6 candidates per chunk).
MIN_CHUNK = 4_000_000
#: The same floor for a task with classical measures, whose candidates cost hundreds of times
#: more (a chunk of this many takes about a second on one thread).
MIN_MEASURED_CHUNK = 200_000
#: Refuse to submit more tasks per pass than this (a chunk size far too small).
MAX_CHUNKS = 1_000_000
#: Global seeds of a plan on a cluster: about this many candidates spread over the range,
#: evaluated on the client, whose bounds and ``top``-th best composite every chunk prunes
#: against from its start.
SEEDS = 1024

#: Below this many candidates per worker thread a plan is one chunk (a task's overhead is
#: then more than its share of the work).
MIN_SHARED = 100_000

INSTALL_HINT = ('pip install "dask[distributed]"  '
                '(from an index, also: pip install "graspidx[distributed]")')

ProgressCallback = Callable[[int, int], object]


def _require_dask() -> Any:
    """``dask.distributed``, or a :class:`MissingDependencyError` saying what to install."""
    return import_optional("dask.distributed", "planning on a Dask cluster needs",
                           INSTALL_HINT)


def _check_client(client: object) -> Any:
    dd = _require_dask()
    if not isinstance(client, dd.Client):
        raise InvalidArgumentError(
            f"client must be a dask.distributed.Client, got {type(client).__name__}"
        )
    return dd


def _cluster_threads(client: Any) -> int:
    try:
        return max(1, sum(int(n) for n in client.nthreads().values()))
    except Exception:  # noqa: BLE001 - a scheduler that cannot say: assume one thread
        return 1


def chunk_size(count: int, threads: int, minimum: int = MIN_CHUNK) -> int:
    """The default chunk for ``count`` candidates on a cluster of ``threads`` worker
    threads: ``ceil(count / (CHUNKS_PER_THREAD * threads))``, at least ``minimum``
    (:data:`MIN_CHUNK`; or the whole range when it is smaller)."""
    per = math.ceil(count / (CHUNKS_PER_THREAD * max(1, threads)))
    return max(1, min(count, max(per, minimum)))


def wave_chunk(count: int, threads: int) -> int:
    """The default chunk of an index task: one wave, a chunk per worker thread (the whole
    range below :data:`MIN_SHARED` candidates per thread). Every chunk prunes against the
    global seeds' bounds and floor, so more and smaller chunks only add their overhead and
    prune less: on 2 workers, 2 chunks of the 1e9 planar plan took the local plan's time,
    16 chunks 1.5x it (2026-12-20)."""
    threads = max(1, threads)
    if count < MIN_SHARED * threads:
        return max(1, count)
    return math.ceil(count / threads)


def _ranges(count: int, chunk: int) -> list[tuple[int, int]]:
    return [(s, min(s + chunk, count)) for s in range(0, count, chunk)]


# --- the Dask tasks: module-level pure functions (pickled by reference) --------------------


def _bounds_chunk(
    problem: _core.Problem, task: _core.Task, start: int, end: int, threads: int | None,
    seeds: dict | None = None,
) -> dict:
    """Pass 1 of ``start..end`` on a worker: the range's summary (``_core.bounds_range``),
    pruning from the global ``seeds``' bounds when given. A graspidx error is returned, not
    raised (it is deterministic: retrying it would only repeat it)."""
    try:
        out = _core.bounds_range(problem, task, start, end, threads=threads, seeds=seeds)
    except GraspError as exc:
        return {"start": start, "end": end, "error": exc}
    return {"start": start, "end": end, **out}


def _top_chunk(
    problem: _core.Problem,
    task: _core.Task,
    summary: dict,
    start: int,
    end: int,
    top: int,
    threads: int | None,
    floor: float | None = None,
) -> dict:
    """Pass 2 of ``start..end`` on a worker, under the merged pass-1 ``summary``, skipping
    what is certainly below ``floor`` (the global seeds' ``top``-th best) when given."""
    try:
        out = _core.top_range(problem, task, summary, start, end, top, threads=threads,
                              floor=floor)
    except GraspError as exc:
        return {"start": start, "end": end, "error": exc}
    return {
        "start": start,
        "end": end,
        "scores": np.asarray(out["scores"], dtype=float),
        "indices": np.asarray(out["indices"], dtype=np.uint64),
        "scored": int(out["scored"]),
    }


def _merge_summaries(parts: list[dict]) -> dict:
    """The pass-1 summaries of every range merged exactly (in any order): minima of the
    minima and maxima of the maxima of ``bounds`` (and ``measure_bounds``), sums of the
    counts."""
    out: dict = {}
    for key in ("bounds", "measure_bounds"):
        if key in parts[0]:
            lo = np.minimum.reduce([np.asarray(r[key], dtype=float)[0] for r in parts])
            hi = np.maximum.reduce([np.asarray(r[key], dtype=float)[1] for r in parts])
            out[key] = np.ascontiguousarray(np.stack([lo, hi]))
    for key in ("excluded", "not_force_closure"):
        if key in parts[0]:
            out[key] = sum(int(r[key]) for r in parts)
    return out


def _run_pass(
    client: Any,
    dd: Any,
    func: Callable[..., dict],
    args: list[tuple],
    retries: int,
    on_chunk: Callable[[dict], None],
    expected: list[tuple[int, int]],
    what: str,
) -> list[dict]:
    """Submits one task per chunk, hands each result to ``on_chunk`` as it arrives, and
    checks that every chunk came back exactly once."""
    futures = [client.submit(func, *a, pure=True, retries=retries) for a in args]
    results: dict[tuple[int, int], dict] = {}
    try:
        for _, res in dd.as_completed(futures, with_results=True):
            if "error" in res:
                raise res["error"]
            rng = (int(res["start"]), int(res["end"]))
            if rng in results:
                raise DistributedError(f"{what}: chunk {rng[0]}..{rng[1]} came back twice")
            results[rng] = res
            on_chunk(res)
    except BaseException:
        client.cancel(futures)
        raise
    missing = [r for r in expected if r not in results]
    if missing:
        raise DistributedError(
            f"{what}: {len(missing)} of {len(expected)} chunks are missing "
            f"(first: {missing[0][0]}..{missing[0][1]})"
        )
    if len(results) != len(expected):
        raise DistributedError(f"{what}: got {len(results)} chunks, expected {len(expected)}")
    return [results[r] for r in expected]


def plan_distributed(
    problem: Problem,
    task: Task | None,
    client: Any,
    top: int = 10,
    chunk: int | None = None,
    progress: ProgressCallback | bool | None = None,
    *,
    retries: int = 3,
    threads_per_task: int | None = 1,
) -> Result:
    """Plans ``problem`` under ``task`` on the Dask cluster behind ``client`` (a
    ``dask.distributed.Client``), with the same answer, bit for bit, as :func:`graspidx.plan`
    with ``keep="best"``.

    ``chunk`` is the number of candidates per Dask task (default :func:`wave_chunk`: one
    chunk per worker thread; tasks with classical measures :func:`chunk_size`, about
    :data:`CHUNKS_PER_THREAD` chunks per worker thread but at least
    :data:`MIN_MEASURED_CHUNK` candidates). ``progress(done, total)`` is called on this
    thread as chunks finish (candidates: both passes within one total of the count), or
    ``True`` for a text bar on stderr.

    ``retries`` is how often Dask retries a chunk that failed for other reasons than bad
    input (a chunk whose worker was lost is rescheduled by Dask anyway).
    ``threads_per_task`` is the core threads each task uses (default 1: the workers' Dask
    threads are the parallelism, so start workers with one thread per core; ``None`` uses
    every core of the worker's machine, for workers started with ``--nthreads 1``).

    The result's ``scored`` (``count - excluded``) is checked against the chunks' scored
    counts: a chunk lost or counted twice raises :class:`DistributedError`.
    """
    dd = _check_client(client)
    problem, task = checked(problem, task)
    top = _check_int("top", top, 1)
    retries = _check_int("retries", retries, 0)
    if threads_per_task is not None:
        threads_per_task = _check_int("threads_per_task", threads_per_task, 1)
    progress = as_progress(progress)

    count = problem.count
    native, native_task = problem._native(), task._native()
    if chunk is None:
        if task.uses_measures:
            chunk = chunk_size(count, _cluster_threads(client), MIN_MEASURED_CHUNK)
        else:
            chunk = wave_chunk(count, _cluster_threads(client))
    else:
        chunk = _check_int("chunk", chunk, 1)
    n_chunks = math.ceil(count / chunk)
    if n_chunks > MAX_CHUNKS:
        raise InvalidArgumentError(
            f"chunk={chunk} cuts {count} candidates into {n_chunks} chunks (at most "
            f"{MAX_CHUNKS}); use a larger chunk"
        )
    ranges = _ranges(count, chunk)
    done = 0  # pass units: each candidate once per pass
    t0 = time.perf_counter()

    def tick(res: dict) -> None:
        nonlocal done
        done += int(res["end"]) - int(res["start"])
        if progress is not None:
            progress(done // 2, count)  # candidates: both passes within one total of count

    # The global seeds (index tasks): candidates spread over the whole range, evaluated
    # here; their bounds start every chunk's pass 1. After pass 1 a local search from the
    # best of them (`climbed_floor`, a few hundred candidates here) finds `top` grasps whose
    # worst composite under the merged bounds is a floor every chunk's pass 2 may prune at,
    # as the local plan's shared bounds and threshold do.
    seeds = None if task.uses_measures else _core.seed_summary(native, SEEDS)
    seed_bounds = None if seeds is None else {"bounds": seeds["bounds"]}
    # Pass 1: every chunk's summary (bounds, counts), merged exactly.
    pass1 = _run_pass(
        client, dd, _bounds_chunk,
        [(native, native_task, s, e, threads_per_task, seed_bounds) for s, e in ranges],
        retries, tick, ranges, "pass 1 (bounds)",
    )
    summary = _merge_summaries(pass1)
    excluded = summary["excluded"]
    if excluded >= count:
        raise InvalidProblemError(
            f"every one of the {count} candidates has coinciding contacts; no grasp to score"
        )

    # Pass 2: the top `top` of every chunk under the merged summary. (A task that ranks
    # nothing fails in every chunk alike, before any work.)
    floor = (None if seeds is None else
             _core.climbed_floor(native, native_task, summary, seeds["indices"], seeds["raw"],
                                 top))
    pass2 = _run_pass(
        client, dd, _top_chunk,
        [(native, native_task, summary, s, e, top, threads_per_task, floor)
         for s, e in ranges],
        retries, tick, ranges, "pass 2 (scores)",
    )
    scored = sum(r["scored"] for r in pass2)
    if scored + excluded != count:
        raise DistributedError(
            f"the chunks scored {scored} and excluded {excluded} candidates, which is not "
            f"the {count} candidates of the problem: a chunk was lost or counted twice"
        )
    scores = np.concatenate([r["scores"] for r in pass2])
    indices = np.concatenate([r["indices"] for r in pass2])
    out = _core.assemble(
        native, native_task, summary, scores.tolist(), [int(i) for i in indices], top,
    )
    if int(out["count"]) != count or int(out["excluded"]) != excluded:
        raise DistributedError("the assembled plan disagrees with the chunks' counts")
    result = plan_result(problem, task, out, "best", time.perf_counter() - t0)
    if result.scored + result.not_force_closure != scored:  # as the chunks reported it
        raise DistributedError(f"result.scored {result.scored} != chunks' scored {scored}")
    return result


# --- batches ---------------------------------------------------------------------------


@dataclass(frozen=True)
class BatchItem:
    """One problem of a :func:`plan_many` batch: its ``index`` in the input, and either its
    ``result`` (a :class:`~graspidx.Result`) or the ``error`` it raised."""

    index: int
    result: Result | None = None
    error: BaseException | None = None

    @property
    def ok(self) -> bool:
        """True when the problem was planned."""
        return self.error is None

    def unwrap(self) -> Result:
        """The result, or the problem's error raised."""
        if self.error is not None:
            raise self.error
        assert self.result is not None
        return self.result

    def __repr__(self) -> str:
        if self.error is not None:
            return f"BatchItem(index={self.index}, error={type(self.error).__name__}: {self.error})"
        assert self.result is not None
        best = self.result.best
        return (f"BatchItem(index={self.index}, best={best.index}, "
                f"composite={best.composite:.6f})")


def _plan_one(problem: Problem, task: Task, top: int, threads: int | None,
              cancel: threading.Event | None = None) -> tuple:
    """One problem of a batch, local or on a worker: ``("ok", result)`` or ``("error", exc)``
    (errors come back as values: a deterministic error is not worth a Dask retry). A local
    batch passes ``cancel``: once it is set, the plan stops at its next progress report
    (Ctrl-C reaches only the main thread, so the pool's plans are stopped this way)."""

    def stop_when_cancelled(done: int, total: int) -> None:
        if cancel is not None and cancel.is_set():
            raise KeyboardInterrupt

    try:
        problem, task = checked(problem, task)
        return ("ok", plan_local(problem, task, top=top, threads=threads,
                                 progress=None if cancel is None else stop_when_cancelled))
    except Exception as exc:  # noqa: BLE001 - reported per problem, not fatal to the batch
        return ("error", exc)


def _item(index: int, out: tuple) -> BatchItem:
    kind, value = out
    if kind == "ok":
        return BatchItem(index=index, result=value)
    return BatchItem(index=index, error=value)


def plan_many(
    problems: Sequence[Problem],
    tasks: Task | Sequence[Task] | None = None,
    client: Any = None,
    top: int = 10,
    threads: int | None = None,
    *,
    progress: ProgressCallback | None = None,
    retries: int = 3,
) -> list[BatchItem]:
    """Plans a batch of independent problems (``keep="best"``) and returns one
    :class:`BatchItem` per problem, in input order. ``tasks`` is one :class:`Task` for all,
    one per problem, or None (equal weights).

    Without ``client`` the problems run on a local thread pool of ``threads`` threads
    (default: one per core), each plan sharing the core's thread pool (the core releases
    the GIL). With a ``dask.distributed.Client`` each problem is one Dask task and
    ``threads`` is the core threads each task uses (default 1).

    A problem that raises (bad input, a task that scores nothing, every candidate excluded)
    is reported in its item's ``error`` with its ``index``; the other problems complete.
    ``progress(done, total)`` counts finished problems.
    """
    problems = list(problems)
    n = len(problems)
    if tasks is None or isinstance(tasks, Task):
        task_list: list[Any] = [tasks] * n
    else:
        task_list = list(tasks)
        if len(task_list) != n:
            raise InvalidArgumentError(
                f"tasks must be one Task or one per problem: {n} problems, "
                f"{len(task_list)} tasks"
            )
    top = _check_int("top", top, 1)
    if threads is not None:
        threads = _check_int("threads", threads, 1)
    if progress is not None and not callable(progress):
        raise InvalidArgumentError("progress must be a callable progress(done, total)")
    if n == 0:
        return []

    if client is None:
        workers = threads if threads is not None else (os.cpu_count() or 1)
        items: list[BatchItem | None] = [None] * n
        cancel = threading.Event()
        pool = ThreadPoolExecutor(max_workers=min(workers, n))
        try:
            futures = {
                pool.submit(_plan_one, p, t, top, None, cancel): i
                for i, (p, t) in enumerate(zip(problems, task_list, strict=True))
            }
            for done, fut in enumerate(as_completed(futures), start=1):
                i = futures[fut]
                items[i] = _item(i, fut.result())
                if progress is not None:
                    progress(done, n)
        except BaseException:
            # Ctrl-C (or a progress callback that raised): the running plans stop at their
            # next progress report, the queued ones never start.
            cancel.set()
            pool.shutdown(wait=True, cancel_futures=True)
            raise
        pool.shutdown(wait=True)
        return [it for it in items if it is not None]

    dd = _check_client(client)
    retries = _check_int("retries", retries, 0)
    per_task = 1 if threads is None else threads
    futs = client.map(
        _plan_one, problems, task_list, top=top, threads=per_task, pure=False, retries=retries
    )
    index_of = {f.key: i for i, f in enumerate(futs)}
    items = [None] * n
    try:
        for done, fut in enumerate(dd.as_completed(futs), start=1):
            i = index_of[fut.key]
            if fut.status == "finished":
                items[i] = _item(i, fut.result())
            else:  # a task Dask itself gave up on (e.g. its workers kept dying)
                items[i] = BatchItem(index=i, error=fut.exception())
            if progress is not None:
                progress(done, n)
    except BaseException:
        client.cancel(futs)
        raise
    missing = [i for i, it in enumerate(items) if it is None]
    if missing:
        raise DistributedError(f"plan_many: no result for problems {missing}")
    return [it for it in items if it is not None]
