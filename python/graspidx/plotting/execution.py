"""Figures of MuJoCo executions (:func:`graspidx.execute`): the wrench each grasp resisted
per disturbance direction, and the composite against the resisted wrench."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ._common import Axes, Figure, PathLike, _finish, _new_axes

__all__ = ["plot_resisted", "plot_composite_vs_resisted", "plot_execution_report"]

GID_RESISTED = "resisted-{}"
GID_SCATTER = "composite-vs-resisted"


def plot_resisted(executions: Sequence[Any], path: PathLike | None = None, *,
                  labels: Sequence[str] | None = None, ax: Axes | None = None) -> Figure:
    """Grouped bars: for each disturbance direction, the wrench (N; torques in scaled
    units) each execution resisted; hatched bars reached ``max_wrench`` (a lower bound).

    Args:
        executions: :class:`graspidx.Execution` objects with the same directions.
        path: save the figure here if given.
        labels: one legend label per execution (default ``grasp 1``, ...).
        ax: draw into this axes instead of a new figure.
    """
    fig, ax = _new_axes(ax)
    if not executions:
        return _finish(fig, path)
    names = list(executions[0].direction_names)
    width = 0.8 / len(executions)
    x = np.arange(len(names))
    for j, e in enumerate(executions):
        label = labels[j] if labels is not None else f"grasp {j + 1}"
        if not e.held:
            label += " (dropped)"
        bars = ax.bar(x + (j - 0.5 * (len(executions) - 1)) * width, e.resisted_per_direction,
                      width, label=label, gid=GID_RESISTED.format(j))
        for b, sat in zip(bars, e.saturated, strict=True):
            if sat:
                b.set_hatch("//")
    ax.set_xticks(x, names)
    ax.set_xlabel("disturbance direction (torques scaled by the torque scale)")
    ax.set_ylabel("resisted wrench (N)")
    ax.set_title("Largest disturbance resisted before a fingertip slipped 0.2 mm")
    ax.legend(loc="best", fontsize=8)
    ax.grid(True, axis="y", alpha=0.3)
    return _finish(fig, path)


def plot_composite_vs_resisted(comparison: dict[str, Any], path: PathLike | None = None, *,
                               ax: Axes | None = None) -> Figure:
    """The composite ``I_G`` of each compared grasp against the wrench it resisted (N), with
    Spearman's rho in the title (``comparison`` from
    :func:`graspidx.execution.compare_execution`); dropped grasps as crosses."""
    fig, ax = _new_axes(ax)
    rows = comparison["rows"]
    comp = np.array([r["composite"] for r in rows])
    res = np.array([r["resisted"] for r in rows])
    held = np.array([r["held"] for r in rows], dtype=bool)
    ax.scatter(comp[held], res[held], color="tab:blue", label="held", gid=GID_SCATTER)
    ax.scatter(comp[~held], res[~held], color="tab:red", marker="x", label="dropped")
    rho = comparison["spearman"]["composite"]
    ax.set_xlabel("composite I_G")
    ax.set_ylabel("resisted wrench, minimum over directions (N)")
    ax.set_title(f"Composite against resisted wrench: Spearman rho {rho:+.2f} (n = {len(rows)})")
    ax.legend(loc="best", fontsize=8)
    ax.grid(True, alpha=0.3)
    return _finish(fig, path)


def plot_execution_report(executions: Sequence[Any], directory: PathLike, *,
                          labels: Sequence[str] | None = None,
                          comparison: dict[str, Any] | None = None) -> list[Path]:
    """``resisted.png`` (and with a comparison ``composite_vs_resisted.png``) in
    ``directory`` (created); returns the paths."""
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / "resisted.png"]
    plot_resisted(executions, paths[0], labels=labels)
    if comparison is not None:
        paths.append(out / "composite_vs_resisted.png")
        plot_composite_vs_resisted(comparison, paths[1])
    return paths
