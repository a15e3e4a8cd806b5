"""The index figures: the composite over every candidate (the seed's Fig. 7,
:func:`plot_composite`) and the normalized indices on a radar (Fig. 9, :func:`plot_radar`)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, cast

import numpy as np
from matplotlib.projections.polar import PolarAxes

from ..exceptions import InvalidArgumentError
from ..problem.tasks import INDEX_NAMES
from ._common import Axes, Figure, PathLike, _finish, _root_figure

__all__ = ["plot_composite", "plot_radar"]

# Names for the radar axes; the seed's Fig. 9 calls force_ratio "force transmission ratio".
_PRETTY_NAMES = {
    "stability": "Stability",
    "uncertainty": "Uncertainty",
    "force_ratio": "Force transmission\nratio",
    "task_isotropy": "Task\nisotropy",
    "stiffness_isotropy": "Stiffness\nisotropy",
}


# gid values of the artists, so that callers and tests can find them again.
GID_COMPOSITE = "composite"
GID_OPTIMUM = "optimum"
GID_RADAR = "radar-{}"


def _index_names() -> tuple[str, ...]:
    return tuple(INDEX_NAMES)


def _pretty(name: str) -> str:
    return _PRETTY_NAMES.get(name, name.replace("_", " ").capitalize())


# --------------------------------------------------------------------------- Fig. 7


def _composite_of(result: Any) -> np.ndarray:
    """``result.composite`` as a float array, or InvalidArgumentError if it is not available."""
    hint = "plot_composite needs the per-candidate composite index: plan with keep='all'"
    try:
        composite = result.composite
    except (InvalidArgumentError, AttributeError, ValueError, LookupError) as exc:
        raise InvalidArgumentError(hint) from exc
    except Exception as exc:
        # graspidx's own errors (GraspError and subclasses) mean the same thing here.
        if type(exc).__module__.startswith("graspidx"):
            raise InvalidArgumentError(hint) from exc
        raise
    if composite is None:
        raise InvalidArgumentError(hint)
    composite = np.asarray(composite, float)
    if composite.ndim != 1 or composite.size == 0:
        raise InvalidArgumentError(
            f"result.composite must be a non-empty (count,) array, got shape {composite.shape}"
        )
    return composite


def plot_composite(result: Any, *, ax: Axes | None = None, path: PathLike | None = None) -> Figure:
    """Draw the composite index over all candidates: the seed's Fig. 7.

    Plots ``I_G`` against the flat (0-based) candidate index; excluded candidates (NaN) leave
    gaps. The optimum ``result.best`` is marked and annotated with its index and value.

    Args:
        result: a plan result made with ``keep="all"``.
        ax: an axes to draw into; a new figure if ``None``.
        path: file to save the figure to, format from the suffix.

    Returns:
        The figure drawn on.

    Raises:
        InvalidArgumentError: the result carries no per-candidate composite index (it was
            planned with ``keep="best"``).
    """
    composite = _composite_of(result)
    count = composite.size

    if ax is None:
        fig = Figure(figsize=(8.0, 4.2), layout="constrained")
        ax = fig.add_subplot()
    else:
        fig = _root_figure(ax)

    x = np.arange(count)
    ax.plot(x, composite, "-", lw=0.7, color="C0", label="$I_G$ per candidate", gid=GID_COMPOSITE)
    if count <= 2000:
        ax.plot(x, composite, ".", ms=2, color="C0", gid=GID_COMPOSITE + "-points")

    best = getattr(result, "best", None)
    if best is not None:
        best_index, best_value = int(best.index), float(best.composite)
    else:  # pragma: no cover - every graspidx result has a best
        best_index = int(np.nanargmax(composite))
        best_value = float(composite[best_index])
    ax.plot([best_index], [best_value], "*", ms=16, color="C3", mec="k", zorder=5,
            label="optimum", gid=GID_OPTIMUM)
    right = best_index > 0.7 * count
    ax.annotate(
        f"optimum: candidate {best_index}\n$I_G$ = {best_value:.3f}",
        xy=(best_index, best_value),
        xytext=(-20 if right else 20, -28),
        textcoords="offset points",
        ha="right" if right else "left",
        va="top",
        fontsize=9,
        arrowprops=dict(arrowstyle="->", color="0.2", lw=0.8),
        bbox=dict(boxstyle="round,pad=0.3", fc="white", ec="0.6", alpha=0.9),
        gid="optimum-label",
    )

    finite = composite[np.isfinite(composite)]
    top = max(1.0, float(finite.max()) if finite.size else 1.0)
    ax.set_xlim(-0.01 * count, count - 1 + 0.01 * count)
    ax.set_ylim(0.0, top * 1.08)
    ax.set_xlabel("candidate (flat index)")
    ax.set_ylabel("composite index $I_G$")
    excluded = count - finite.size
    title = f"Composite grasp index over {count} candidates"
    if excluded:
        title += f" ({excluded} excluded)"
    ax.set_title(title)
    ax.grid(True, lw=0.4, alpha=0.5)
    ax.legend(loc="upper left", fontsize=8)
    return _finish(fig, path)


# --------------------------------------------------------------------------- Fig. 9


def plot_radar(
    grasps: Sequence[Any] | Any,
    *,
    labels: Sequence[str] | None = None,
    ax: Axes | None = None,
    path: PathLike | None = None,
) -> Figure:
    """Draw the normalized indices of several grasps on a radar chart: the seed's Fig. 9.

    One closed polygon per grasp over the five axes of ``graspidx.INDEX_NAMES`` (stability at
    the top, then clockwise), radius 0..1, with a legend.

    Args:
        grasps: a sequence of :class:`graspidx.Grasp` (or a single one); each needs
            ``.normalized``, five values in [0, 1].
        labels: legend entries, one per grasp; by default the flat index and ``I_G``.
        ax: a polar axes to draw into; a new figure if ``None``.
        path: file to save the figure to, format from the suffix.

    Returns:
        The figure drawn on.

    Raises:
        InvalidArgumentError: no grasps, the labels do not match the grasps, a grasp does not
            have five normalized values, or ``ax`` is not a polar axes.
    """
    if hasattr(grasps, "normalized"):
        grasps = [grasps]
    grasps = list(grasps)
    if not grasps:
        raise InvalidArgumentError("plot_radar needs at least one grasp")
    names = _index_names()
    k = len(names)
    values = []
    for g in grasps:
        v = np.asarray(g.normalized, float).reshape(-1)
        if v.size != k:
            raise InvalidArgumentError(f"grasp.normalized has {v.size} values, expected {k}")
        values.append(v)
    if labels is None:
        labels = []
        for g in grasps:
            index = getattr(g, "index", None)
            composite = getattr(g, "composite", None)
            text = f"#{int(index)}" if index is not None else "grasp"
            if composite is not None and np.isfinite(composite):
                text += f"  ($I_G$ = {float(composite):.3f})"
            labels.append(text)
    else:
        labels = [str(s) for s in labels]
        if len(labels) != len(grasps):
            raise InvalidArgumentError(f"{len(labels)} labels for {len(grasps)} grasps")

    if ax is None:
        fig = Figure(figsize=(7.6, 5.6), layout="constrained")
        ax = fig.add_subplot(projection="polar")
    else:
        fig = _root_figure(ax)
        if getattr(ax, "name", "") != "polar":
            raise InvalidArgumentError(
                f"plot_radar needs a polar axes (projection='polar'), got {ax.name!r}"
            )

    theta = np.linspace(0.0, 2.0 * np.pi, k, endpoint=False)
    closed_theta = np.append(theta, theta[0])
    polar = cast(PolarAxes, ax)  # a polar axes: made so, or checked above
    polar.set_theta_offset(np.pi / 2)
    polar.set_theta_direction(-1)
    for i, (v, label) in enumerate(zip(values, labels, strict=True)):
        closed_v = np.append(v, v[0])
        color = f"C{i}"
        ax.plot(closed_theta, closed_v, "-o", lw=1.6, ms=4, color=color, label=label,
                gid=GID_RADAR.format(i))
        ax.fill(closed_theta, closed_v, color=color, alpha=0.08)
    ax.set_xticks(theta)
    ax.set_xticklabels([_pretty(n) for n in names], fontsize=9)
    ax.tick_params(axis="x", pad=14)
    ax.set_ylim(0.0, 1.0)
    ax.set_yticks([0.25, 0.5, 0.75, 1.0])
    ax.set_yticklabels(["0.25", "0.5", "0.75", "1"], fontsize=7, color="0.4")
    polar.set_rlabel_position(180.0 / k)
    ax.set_title("Normalized grasp indices", pad=18)
    ax.legend(loc="upper left", bbox_to_anchor=(1.08, 1.02), fontsize=8)
    return _finish(fig, path)
