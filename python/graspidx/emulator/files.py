"""Task files for ``graspidx simulate``: a ``graspidx plan`` task file with an optional
``[simulation]`` table (the format is described in :mod:`graspidx.cli.simulate`).

Where the grasp comes from: ``simulation.grasp`` if given; else, if the file has a
``[problem]`` table, the optimum :func:`graspidx.plan` finds for its ``[problem]`` and
``[task]`` (read by :func:`graspidx.problem.taskfile.from_dict`); else the default grasp.
An unknown key raises :class:`~graspidx.exceptions.TaskFileError` naming it.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from ..exceptions import GraspError, SimulationError, TaskFileError
from ..planning import plan
from ..problem import taskfile
from ..problem.regions import Problem
from ..problem.tasks import Task
from .hand import Hand, HybridTask

__all__ = ["SimulationFile", "from_dict", "load_simulation"]

_SIM_KEYS = {"duration", "force", "speed", "orientation_deg", "stiffness", "grasp", "hand"}
_HAND_KEYS = {f.name for f in fields(Hand)}


@dataclass
class SimulationFile:
    """What a task file gives ``graspidx simulate``."""

    task: HybridTask
    hand: Hand
    grasp: np.ndarray | None
    problem: Problem | None = None
    plan_task: Task | None = None


def _number(v: Any, key: str) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise TaskFileError(f"{key} must be a number, got {taskfile._show(v)}")
    return float(v)


def _matrix(v: Any, key: str, rows: int | None, cols: int) -> list[list[float]]:
    if not isinstance(v, list) or not all(isinstance(r, list) for r in v):
        raise TaskFileError(f"{key} must be a list of lists of numbers, got {taskfile._show(v)}")
    if (rows is not None and len(v) != rows) or any(len(r) != cols for r in v):
        want = f"{rows} x {cols}" if rows is not None else f"N x {cols}"
        raise TaskFileError(f"{key} must be {want}, got {taskfile._show(v)}")
    return [[_number(x, key) for x in r] for r in v]


def from_dict(doc: dict, base: str | os.PathLike | None = None) -> SimulationFile:
    """A :class:`SimulationFile` from parsed TOML; ``base`` is the directory an ``[object]``
    mesh path is relative to (as :func:`graspidx.problem.taskfile.from_dict`)."""
    extra = sorted(set(doc) - {"object", "problem", "task", "search", "simulation"})
    if extra:
        raise TaskFileError(f"top level: unknown key{'s' if len(extra) > 1 else ''} "
                            f"{', '.join(extra)} (allowed: object, problem, search, "
                            "simulation, task)")
    sim = doc.get("simulation", {})
    if not isinstance(sim, dict):
        raise TaskFileError(f"simulation must be a table, got {type(sim).__name__}")
    unknown = sorted(set(sim) - _SIM_KEYS)
    if unknown:
        raise TaskFileError(f"[simulation]: unknown key{'s' if len(unknown) > 1 else ''} "
                            f"{', '.join(unknown)} (allowed: {', '.join(sorted(_SIM_KEYS))})")
    kw: dict[str, Any] = {}
    for key in ("duration", "force", "speed"):
        if key in sim:
            kw[key] = _number(sim[key], f"simulation.{key}")
    if "orientation_deg" in sim:
        kw["orientation"] = math.radians(_number(sim["orientation_deg"],
                                                 "simulation.orientation_deg"))
    if "stiffness" in sim:
        kw["stiffness"] = _matrix(sim["stiffness"], "simulation.stiffness", 3, 3)
    try:
        task = HybridTask(**kw)
    except SimulationError as exc:
        raise TaskFileError(f"[simulation]: {exc}") from exc

    h = sim.get("hand", {})
    if not isinstance(h, dict):
        raise TaskFileError(f"simulation.hand must be a table, got {type(h).__name__}")
    unknown = sorted(set(h) - _HAND_KEYS)
    if unknown:
        raise TaskFileError(f"[simulation.hand]: unknown key{'s' if len(unknown) > 1 else ''} "
                            f"{', '.join(unknown)} (allowed: {', '.join(sorted(_HAND_KEYS))})")
    try:
        hand = Hand(**h)
    except (SimulationError, TypeError) as exc:
        raise TaskFileError(f"[simulation.hand]: {exc}") from exc

    problem = plan_task = None
    if "problem" in doc:
        tf = taskfile.from_dict({k: v for k, v in doc.items() if k != "simulation"}, base)
        problem, plan_task = tf.problem, tf.task
    elif "task" in doc or "search" in doc:
        raise TaskFileError("[task] and [search] need a [problem] table to plan from")
    grasp = None
    if "grasp" in sim:
        grasp = np.array(_matrix(sim["grasp"], "simulation.grasp", None, 2))
    elif problem is not None:
        try:
            grasp = np.array(plan(problem, plan_task).best.positions, dtype=float)
        except GraspError as exc:
            raise TaskFileError(f"[problem]: planning the grasp failed: {exc}") from exc
    return SimulationFile(task=task, hand=hand, grasp=grasp, problem=problem,
                          plan_task=plan_task)


def load_simulation(path: str | os.PathLike) -> SimulationFile:
    """Reads a task file for ``graspidx simulate``."""
    text = taskfile.read_text(path)
    try:
        return from_dict(taskfile.parse_toml(text), os.path.dirname(os.path.abspath(path)))
    except TaskFileError as exc:
        raise TaskFileError(f"{os.fspath(path)}: {exc}") from exc
