"""What every figure module shares: the matplotlib imports, saving, axes helpers."""

from __future__ import annotations

import os
from typing import Any, Union

import numpy as np

try:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
except ImportError as exc:  # pragma: no cover - depends on the environment
    raise ImportError(
        "graspidx.plotting needs matplotlib; install it with `pip install matplotlib`"
    ) from exc

PathLike = Union[str, "os.PathLike[str]"]


def _root_figure(ax: Axes) -> Figure:
    """The top-level Figure that holds ``ax`` (walks up through SubFigures)."""
    fig = ax.figure
    while not isinstance(fig, Figure) and getattr(fig, "figure", None) not in (None, fig):
        fig = fig.figure
    return fig  # type: ignore[return-value]


def _finish(fig: Figure, path: PathLike | None, dpi: float | None = None) -> Figure:
    """Save ``fig`` to ``path`` if given (format from the suffix) and return it."""
    if path is not None:
        kwargs: dict[str, Any] = {}
        if dpi is not None:
            kwargs["dpi"] = dpi
        fig.savefig(os.fspath(path), **kwargs)
    return fig


def _is_3d(ax: Axes) -> bool:
    return getattr(ax, "name", "") == "3d"


def _plot_pts(ax: Axes, pts: np.ndarray, *args: Any, **kwargs: Any) -> Any:
    """``ax.plot`` for an (n, 2) or (n, 3) array of points; returns the Line2D/Line3D."""
    pts = np.atleast_2d(np.asarray(pts, float))
    cols = [pts[:, k] for k in range(pts.shape[1])]
    (line,) = ax.plot(*cols, *args, **kwargs)
    return line


def _new_axes(ax: Axes | None, size: tuple[float, float] = (6.4, 4.2)) -> tuple[Figure, Axes]:
    if ax is not None:
        return _root_figure(ax), ax
    fig = Figure(figsize=size, layout="constrained")
    return fig, fig.add_subplot()
