"""What every figure module shares: the matplotlib imports, saving, axes helpers."""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Any, TypeAlias, cast

import numpy as np

try:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
except ImportError as exc:  # pragma: no cover - depends on the environment
    raise ImportError(
        "graspidx.plotting needs matplotlib; install it with `pip install matplotlib`"
    ) from exc

if TYPE_CHECKING:
    from mpl_toolkits.mplot3d.axes3d import Axes3D

PathLike: TypeAlias = str | os.PathLike[str]


def _root_figure(ax: Axes) -> Figure:
    """The top-level Figure that holds ``ax`` (walks up through SubFigures)."""
    fig = ax.figure
    while not isinstance(fig, Figure) and getattr(fig, "figure", None) not in (None, fig):
        fig = fig.figure
    # The chain of .figure ends at the root Figure (a SubFigure's parent is a figure).
    return cast(Figure, fig)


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


def _as_3d(ax: Axes) -> Axes3D:
    """``ax`` as the 3-D axes it is (where :func:`_is_3d`); for the type checker only (the
    3-D axes' ``text``, ``set_zlabel``, ``set_zlim`` ...: mpl_toolkits has no type
    information, so this is ``Any`` to mypy)."""
    return cast("Axes3D", ax)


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
