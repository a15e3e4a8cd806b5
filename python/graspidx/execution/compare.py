"""``graspidx execute --compare K``: K grasps at evenly spaced quantiles of the composite,
executed in MuJoCo, and Spearman's rank correlation of the resisted wrench with the
composite, with ``epsilon_l1``, with each normalized index and with each preset's composite."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from .._checks import _check_int
from .._stats import spearman
from ..measures import evaluate_measures
from ..planning.planner import plan
from ..problem.regions import Problem
from ..problem.tasks import INDEX_NAMES, PRESETS, Task
from .run import Execution, execute

if TYPE_CHECKING:
    from ..problem.mesh import Mesh

__all__ = ["compare_execution", "quantile_picks"]


def quantile_picks(composite: np.ndarray, k: int) -> list[tuple[float, int]]:
    """``k`` distinct scored candidates at the composite quantiles ``j / (k - 1)``
    (``j = 0 .. k-1``; ascending composite; quantile 1 is the plan's optimum, ties going to
    the lowest flat index): ``(quantile, index)``."""
    comp = np.asarray(composite, dtype=float)
    scored = np.flatnonzero(np.isfinite(comp))
    # ascending composite; among ties the lowest flat index last (the plan's optimum on top)
    order = scored[np.lexsort((-scored, comp[scored]))]
    n = len(order)
    used: set[int] = set()
    picks = []
    for q in np.linspace(0.0, 1.0, k) if k > 1 else [1.0]:
        want = int(round(q * (n - 1)))
        for step in range(n):
            cand = next((c for c in ((want - step, want + step) if step else (want,))
                         if 0 <= c < n and c not in used), None)
            if cand is not None:
                used.add(cand)
                picks.append((cand / max(n - 1, 1), int(order[cand])))
                break
    return picks


def compare_execution(problem: Problem, task: Task, k: int, *, mesh: Mesh | None = None,
                      presets: bool = True,
                      progress: Callable[[int, int], object] | None = None,
                      **execute_kwargs: Any) -> dict[str, Any]:
    """Execute ``k`` grasps of ``problem`` at evenly spaced quantiles of ``task``'s composite
    (:func:`quantile_picks`) and rank-correlate ``resisted`` with the composite, ``epsilon_l1``
    (friction and torque scale of ``task``), each normalized index (larger is better for all
    five) and, with ``presets``, each preset's composite at the same grasps.

    Returns a dict: ``rows`` (``quantile``, ``index``, ``composite``, ``epsilon_l1``,
    ``normalized``, ``held``, ``resisted``, ``resisted_per_direction``, ``positions``),
    ``spearman`` (name -> rho), ``executions`` (the :class:`Execution` of each row).
    """

    k = _check_int("k", k, 2)
    res = plan(problem, task, keep="all")
    picks = quantile_picks(np.asarray(res.composite), k)
    idx = np.array([i for _, i in picks], dtype=np.int64)
    positions = np.array([problem.positions_of(int(i)) for i in idx])
    eps = evaluate_measures(problem, positions, ["epsilon_l1"], friction=task.friction,
                            cone_edges=task.cone_edges,
                            torque_scale=task.torque_scale)["epsilon_l1"]
    normalized = np.asarray(res.normalized)[idx]
    rows: list[dict[str, Any]] = []
    executions: list[Execution] = []
    for j, ((q, i), pos) in enumerate(zip(picks, positions, strict=True)):
        e = execute(pos, problem, mesh=mesh, **execute_kwargs)
        executions.append(e)
        rows.append({"quantile": q, "index": i, "composite": float(res.composite[i]),
                     "epsilon_l1": float(eps[j]),
                     "normalized": dict(zip(INDEX_NAMES, normalized[j].tolist(), strict=True)),
                     "held": e.held, "resisted": e.resisted,
                     "resisted_per_direction": dict(zip(e.direction_names,
                                                        e.resisted_per_direction.tolist(),
                                                        strict=True)),
                     "positions": pos.tolist(), "elapsed_s": e.elapsed})
        if progress is not None:
            progress(j + 1, len(picks))
    resisted = [r["resisted"] for r in rows]
    rho: dict[str, float] = {
        "composite": spearman([r["composite"] for r in rows], resisted),
        "epsilon_l1": spearman(eps, resisted),
    }
    for c, name in enumerate(INDEX_NAMES):
        rho[name] = spearman(normalized[:, c], resisted)
    if presets:
        for name in PRESETS:
            other = task if Task.preset(name).weights == task.weights else Task.preset(name)
            comp = np.asarray(plan(problem, other, keep="all").composite)[idx]
            rho[f"preset:{name}"] = spearman(comp, resisted)
    return {"candidates": int(res.count), "task_weights": list(task.weights), "rows": rows,
            "spearman": rho, "executions": executions}
