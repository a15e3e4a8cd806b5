"""The figures of a plan in one directory (the CLI's ``--plot DIR``)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ..exceptions import InvalidArgumentError
from ._common import PathLike
from .grasp import plot_grasp
from .html import grasp_html, plotly_available
from .indices import _composite_of, plot_composite, plot_radar

__all__ = ["plot_report"]


def plot_report(result: Any, path_dir: PathLike, *, mesh: Any = None,
                html: bool | None = None) -> list[Path]:
    """Write the figures of a plan into a directory (what ``graspidx plan --plot DIR`` calls).

    Writes ``grasp.png`` (the optimal grasp, :func:`plot_grasp`; for a spatial problem the
    3-D picture, with ``mesh`` if given), ``grasp.html`` (spatial problems only: the
    interactive page of :func:`~graspidx.plotting.grasp_html`, which needs plotly),
    ``composite.png`` (only when the result holds the per-candidate composite index, i.e.
    ``keep="all"``; :func:`plot_composite`) and ``radar.png`` (the optimum and up to four
    runners-up from ``result.top(5)``; :func:`plot_radar`). The directory is created if
    missing.

    Args:
        result: a plan result.
        path_dir: the directory to write into.
        mesh: the object's mesh (a :class:`graspidx.Mesh`, spatial problems), drawn in
            ``grasp.png`` and ``grasp.html``.
        html: whether to write ``grasp.html`` for a spatial problem: ``None`` (default) when
            plotly is installed, ``True`` always (a
            :class:`~graspidx.exceptions.MissingDependencyError` without plotly), ``False``
            never.

    Returns:
        The paths written, in the order above.
    """
    out = Path(path_dir)
    out.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    best = result.best
    spatial = int(result.problem.dim) == 3

    target = out / "grasp.png"
    if spatial:
        plot_grasp(result, best, path=target, mesh=mesh)
    else:
        plot_grasp(result.problem, best, path=target)
    written.append(target)

    if spatial and (html or (html is None and plotly_available())):
        written.append(grasp_html(result, mesh, out / "grasp.html"))

    try:
        _composite_of(result)
    except InvalidArgumentError:
        pass
    else:
        target = out / "composite.png"
        plot_composite(result, path=target)
        written.append(target)

    grasps = [best]
    try:
        others = list(result.top(5))
    except InvalidArgumentError:  # fewer than 5 kept (plan(..., top=k) with k < 5)
        try:
            others = list(result.top())[:5]
        except Exception:  # noqa: BLE001 - the radar of the best alone is still worth drawing
            others = []
    grasps += [g for g in others if int(g.index) != int(best.index)][:4]
    target = out / "radar.png"
    plot_radar(grasps, path=target)
    written.append(target)
    return written
