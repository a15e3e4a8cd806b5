"""Grasp comparison on the emulated hand (``graspidx simulate --compare K``): the planner's
top grasp and ``K`` others spread over the composite's range, executed, and the composite
against the tracking metrics by Spearman's rank correlation."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .._stats import spearman
from ..exceptions import SimulationError
from ..planning import plan
from ..problem.regions import Problem
from ..problem.tasks import Task
from ..scenarios import block_on_wall
from .hand import Hand, HybridTask, simulate

__all__ = ["TRACKING", "compare", "spearman"]


#: The tracking metrics of the comparison table: (metric key, column title, scale, unit).
TRACKING = (
    ("wall_force_rms_error", "F RMS err", 1.0, "N"),
    ("x_rms_error", "x RMS err", 1e3, "mm"),
    ("max_friction_cone_use", "cone use", 1.0, ""),
    ("max_penetration", "penetr.", 1e3, "mm"),
    ("max_orientation_error_deg", "angle err", 1.0, "deg"),
    ("max_motor_current", "max I", 1.0, "A"),
)


def _positions(problem: Problem, index: int) -> np.ndarray:
    """The contact positions of flat candidate ``index`` (finger 1 slowest), by the regions'
    own sample counts (:attr:`Problem.sample_counts`: a point set has all its points, a
    rectangle patch ``n**2``, whatever ``samples`` says)."""
    return problem.positions_of(int(index))


def compare(k: int, problem: Problem | None = None, plan_task: Task | None = None,
            task: HybridTask | None = None, hand: Hand | None = None) -> dict[str, Any]:
    """Execute the planner's top grasp and ``k`` others at evenly spaced quantiles of the
    composite (0, 1/k, ..., (k-1)/k: from the worst scored grasp up), skipping candidates the
    core rejects (the next one in composite order is taken instead, and the skip reported).

    Returns a dict: ``rows`` (best first by composite: ``quantile``, ``index``, ``composite``,
    ``positions``, ``metrics``), ``skipped`` (``index``, ``composite``, ``reason``),
    ``spearman`` (composite against each tracking metric), ``verdict``.
    """
    if problem is None:
        problem, default_task = block_on_wall()
        plan_task = plan_task or default_task
    res = plan(problem, plan_task or Task.preset("hybrid"), keep="all")
    comp = np.asarray(res.composite, dtype=float)
    scored = np.flatnonzero(np.isfinite(comp))
    # Ascending composite, ties by flat index: position p has quantile p / (n - 1).
    order = scored[np.lexsort((scored, comp[scored]))]
    n = len(order)
    best_pos = int(np.flatnonzero(order == res.best.index)[0]) if n else 0
    wanted = [best_pos] + [int(round(q * (n - 1))) for q in np.arange(k) / max(k, 1)]
    used: set[int] = set()
    rows: list[dict[str, Any]] = []
    skipped: list[dict[str, Any]] = []
    for pos in wanted:
        # The nearest candidate in composite order not yet used, searched outward.
        for step in range(n):
            found = False
            for cand in (pos - step, pos + step) if step else (pos,):
                if not 0 <= cand < n or cand in used:
                    continue
                used.add(cand)
                idx = int(order[cand])
                g = _positions(problem, idx)
                try:
                    sim = simulate(g, task=task, hand=hand)
                except SimulationError as exc:
                    skipped.append({"index": idx, "composite": float(comp[idx]),
                                    "reason": str(exc)})
                    continue
                rows.append({"quantile": cand / max(n - 1, 1), "index": idx,
                             "composite": float(comp[idx]), "positions": g.tolist(),
                             "metrics": sim.metrics_dict(), "elapsed_s": sim.elapsed})
                found = True
                break
            if found:
                break
    rows.sort(key=lambda r: (-r["composite"], r["index"]))
    rho = {}
    for key, *_ in TRACKING:
        vals = [r["metrics"][key] for r in rows]
        ok = [v is not None for v in vals]
        rho[key] = spearman([r["composite"] for r, o in zip(rows, ok, strict=True) if o],
                            [v for v in vals if v is not None])
    return {"candidates": int(res.count), "scored": int(n), "rows": rows, "skipped": skipped,
            "spearman": rho, "verdict": _verdict(rho, len(rows))}


def _verdict(rho: dict[str, float], n: int) -> str:
    main = [rho[k] for k in ("wall_force_rms_error", "x_rms_error") if math.isfinite(rho[k])]
    if n < 3 or not main:
        return (f"verdict: only {n} grasp(s) ran; too few to say whether a higher composite "
                "gives better tracking")
    r = float(np.mean(main))
    caveat = f" (n = {n} grasps: anecdotal, not significant)" if n < 8 else f" (n = {n})"
    if r <= -0.5:
        return ("verdict: a higher composite went with better tracking (lower wall-force and "
                f"x errors), mean Spearman {r:+.2f}{caveat}")
    if r >= 0.5:
        return ("verdict: a higher composite went with WORSE tracking (higher wall-force and "
                f"x errors), mean Spearman {r:+.2f}{caveat}")
    return ("verdict: no clear relation between the composite and tracking error, mean "
            f"Spearman {r:+.2f}{caveat}; the compliance controller realizes K_o at every "
            "achievable grasp, so tracking depends little on which one it is")
