"""Planning on this machine: the core's search (``_core.plan``) and its :class:`Result`.

:func:`graspidx.plan` checks its arguments and comes here unless it is given a Dask client;
:func:`graspidx.plan_many` and :func:`graspidx.emulator.default_grasp` come here directly.
"""

from __future__ import annotations

import time
from collections.abc import Callable

from .. import _core
from ..exceptions import InvalidProblemError, InvalidTaskError
from ..problem.regions import Problem
from ..problem.tasks import Task
from .results import Result, plan_result

__all__ = ["checked", "plan_local"]


def checked(problem: object, task: object) -> tuple[Problem, Task]:
    """``(problem, task)``, the task ``Task.preset("equal")`` when None; anything that is not
    a :class:`Problem` and a :class:`Task` is refused naming the argument."""
    if not isinstance(problem, Problem):
        raise InvalidProblemError(
            f"problem must be a graspidx.Problem, got {type(problem).__name__}"
        )
    if task is None:
        task = Task.preset("equal")
    if not isinstance(task, Task):
        raise InvalidTaskError(f"task must be a graspidx.Task, got {type(task).__name__}")
    return problem, task


def plan_local(
    problem: Problem,
    task: Task,
    *,
    keep: str = "best",
    top: int = 10,
    threads: int | None = None,
    progress: Callable[[int, int], object] | None = None,
    max_all_bytes: int | None = None,
    prune: bool = True,
) -> Result:
    """The plan of :func:`graspidx.plan` on this machine's threads (arguments as there; the
    core checks their values)."""
    t0 = time.perf_counter()
    out = _core.plan(
        problem._native(),
        task._native(),
        keep=keep,
        top=top,
        threads=threads,
        progress=progress,
        max_all_bytes=max_all_bytes,
        prune=prune,
    )
    return plan_result(problem, task, out, keep, time.perf_counter() - t0)
