"""Figures of a grasp plan: the seed's Figs. 7, 8 and 9, drawn with matplotlib.

Every function draws with matplotlib's object API (:class:`matplotlib.figure.Figure`), so no
pyplot state is touched and any backend, including ``Agg`` on a headless machine, works.
Every function returns the :class:`~matplotlib.figure.Figure` it drew on and saves it when
``path`` is given (the format follows the file suffix: ``.png``, ``.svg``, ``.pdf``, ...).
Functions that draw into a single axes take an optional ``ax`` to draw into instead of a new
figure.

- :func:`plot_grasp`: feasible grasp regions, sample points, the contacts and the grasp polygon
  (seed Fig. 8); planar problems in a 2-D axes, spatial ones in a 3-D axes.
- :func:`plot_composite`: the composite index ``I_G`` over the flat candidate index, with the
  optimum marked (seed Fig. 7); needs a plan made with ``keep="all"``.
- :func:`plot_radar`: the five normalized indices of several grasps on a radar chart (seed Fig. 9).
- :func:`plot_report`: all of the above as PNG files in one directory (the CLI's ``--plot DIR``).

Coordinates are in metres, measured from the object frame ``O_o``.
"""

from __future__ import annotations

import itertools
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any, Union

import numpy as np

try:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
except ImportError as exc:  # pragma: no cover - depends on the environment
    raise ImportError(
        "graspidx.plotting needs matplotlib; install it with `pip install matplotlib`"
    ) from exc

from .exceptions import InvalidArgumentError

__all__ = ["plot_grasp", "plot_composite", "plot_radar", "plot_report"]

PathLike = Union[str, "os.PathLike[str]"]

# Names for the radar axes; the seed's Fig. 9 calls force_ratio "force transmission ratio".
_PRETTY_NAMES = {
    "stability": "Stability",
    "uncertainty": "Uncertainty",
    "force_ratio": "Force transmission\nratio",
    "task_isotropy": "Task\nisotropy",
    "stiffness_isotropy": "Stiffness\nisotropy",
}

# Fallback order of the five indices, used only if graspidx.INDEX_NAMES cannot be imported
# (for example while graspidx/__init__.py itself is still importing this module).
_DEFAULT_INDEX_NAMES = (
    "stability",
    "uncertainty",
    "force_ratio",
    "task_isotropy",
    "stiffness_isotropy",
)

# gid values of the artists, so that callers and tests can find them again.
GID_REGION = "region-{}"
GID_SAMPLES = "samples"
GID_CONTACT = "contact-{}"
GID_POLYGON = "grasp-polygon"
GID_ORIGIN = "origin"
GID_OBJECT = "object"
GID_COMPOSITE = "composite"
GID_OPTIMUM = "optimum"
GID_RADAR = "radar-{}"


# --------------------------------------------------------------------------- helpers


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


def _index_names() -> tuple[str, ...]:
    try:
        from . import INDEX_NAMES  # noqa: PLC0415 - lazy: __init__ may import this module
    except ImportError:
        return _DEFAULT_INDEX_NAMES
    return tuple(INDEX_NAMES)


def _pretty(name: str) -> str:
    return _PRETTY_NAMES.get(name, name.replace("_", " ").capitalize())


def _is_3d(ax: Axes) -> bool:
    return getattr(ax, "name", "") == "3d"


def _region_polyline(problem: Any, i: int, region: Any, samples: list[np.ndarray]) -> tuple[np.ndarray, str]:
    """Points that draw region ``i`` and how to draw them: ``"line"`` or ``"points"``.

    Dispatches on the region's class name so that region kinds added later (polylines,
    patches, point sets) draw without a change here; anything unknown draws through its
    ``points(n)`` method, or else through the problem's own samples of it.
    """
    kind = type(region).__name__
    style = "points" if ("Point" in kind or "Patch" in kind) else "line"
    try:
        if kind == "Segment":
            pts = np.vstack([np.asarray(region.start, float), np.asarray(region.end, float)])
            return pts, "line"
        for attr in ("vertices", "corners"):
            verts = getattr(region, attr, None)
            if verts is not None and not callable(verts):
                pts = np.asarray(verts, float)
                if "Patch" in kind and len(pts) > 2:  # draw a patch by its outline
                    pts = np.vstack([pts, pts[:1]])
                    style = "line"
                return pts, style
        if callable(getattr(region, "points", None)):
            return np.asarray(region.points(64), float), style
    except Exception:  # noqa: BLE001 - any trouble: fall back to the problem's samples
        pass
    if i < len(samples):
        return np.asarray(samples[i], float), style
    return np.empty((0, _problem_dim(problem, samples))), "points"


def _problem_dim(problem: Any, samples: list[np.ndarray] | None = None) -> int:
    """The problem's spatial dimension (2 or 3)."""
    dim = getattr(problem, "dim", None)
    if dim is not None:
        return int(dim)
    if samples:
        return int(np.asarray(samples[0]).shape[-1])
    raise InvalidArgumentError("cannot tell the problem's dimension: it has no .dim")


def _plot_pts(ax: Axes, pts: np.ndarray, *args: Any, **kwargs: Any) -> Any:
    """``ax.plot`` for an (n, 2) or (n, 3) array of points; returns the Line2D/Line3D."""
    pts = np.atleast_2d(np.asarray(pts, float))
    cols = [pts[:, k] for k in range(pts.shape[1])]
    (line,) = ax.plot(*cols, *args, **kwargs)
    return line


# --------------------------------------------------------------------------- Fig. 8


def plot_grasp(
    problem: Any,
    grasp: Any,
    *,
    ax: Axes | None = None,
    path: PathLike | None = None,
    title: str | None = None,
    show_samples: bool = True,
    box: Any = None,
) -> Figure:
    """Draw a grasp on its problem: the seed's Fig. 8.

    Draws the feasible grasp region of every finger (a segment as a thick line, in the finger's
    colour), the candidate sample points (small dots, if ``show_samples``), the contacts of
    ``grasp`` (large markers labelled 1..nf in finger order), the grasp polygon (the contacts
    joined in finger order and closed) and the object frame origin ``O_o``. Axes are in metres
    with equal aspect. Planar problems (``problem.dim == 2``) draw in a 2-D axes, spatial ones
    in a 3-D axes.

    Args:
        problem: a :class:`graspidx.Problem`.
        grasp: a :class:`graspidx.Grasp` (only ``.positions``, an (nf, dim) array in metres, is
            required; ``.index`` and ``.composite`` go into the default title).
        ax: an axes to draw into (a 3-D axes for a spatial problem); a new figure if ``None``.
        path: file to save the figure to, format from the suffix.
        title: the axes title; by default the grasp's flat index and composite index.
        show_samples: draw the sample points of every region.
        box: half-sizes ``(hx, hy[, hz])`` of a box-shaped object centred on ``O_o`` to
            outline (a rectangle in the plane, a wire-frame box in space), e.g.
            ``graspidx.scenarios.BOX_HALF`` for :func:`graspidx.scenarios.box_grasp`.

    Returns:
        The figure drawn on.

    Raises:
        InvalidArgumentError: ``grasp.positions`` does not match the problem, or ``ax`` has the
            wrong projection for the problem's dimension.
    """
    samples = [np.asarray(s, float) for s in problem.sample_points()]
    dim = _problem_dim(problem, samples)
    if dim not in (2, 3):
        raise InvalidArgumentError(f"plot_grasp draws planar or spatial problems, not dim={dim}")
    positions = np.asarray(grasp.positions, float)
    regions = tuple(problem.regions)
    nf = len(regions)
    if positions.ndim != 2 or positions.shape != (nf, dim):
        raise InvalidArgumentError(
            f"grasp.positions has shape {positions.shape}, expected ({nf}, {dim}) for this problem"
        )

    if ax is None:
        fig = Figure(figsize=(6.4, 5.6) if dim == 2 else (7.0, 6.4), layout="constrained")
        if dim == 3:
            import mpl_toolkits.mplot3d  # noqa: F401, PLC0415 - registers the "3d" projection

            ax = fig.add_subplot(projection="3d")
        else:
            ax = fig.add_subplot()
    else:
        fig = _root_figure(ax)
        if (dim == 3) != _is_3d(ax):
            want = "a 3-D axes (projection='3d')" if dim == 3 else "a 2-D axes"
            raise InvalidArgumentError(f"a problem with dim={dim} needs {want}, got {ax.name!r}")

    # The object's outline, if given.
    if box is not None:
        half = np.asarray(box, float)
        if half.shape != (dim,) or not np.all(half > 0):
            raise InvalidArgumentError(f"box must be {dim} positive half-sizes, got {box!r}")
        corners = np.array(list(itertools.product(*[(-h, h) for h in half])))
        for a, b in itertools.combinations(range(len(corners)), 2):
            if np.count_nonzero(corners[a] != corners[b]) == 1:  # an edge of the box
                _plot_pts(ax, corners[[a, b]], "-", lw=1.0, color="0.55", gid=GID_OBJECT,
                          label="_object", zorder=0)

    # Feasible grasp regions, one colour per finger.
    for i, region in enumerate(regions):
        pts, style = _region_polyline(problem, i, region, samples)
        if len(pts) == 0:
            continue
        common = dict(color=f"C{i}", label=f"region {i + 1}", gid=GID_REGION.format(i + 1), zorder=1)
        if style == "line":
            _plot_pts(ax, pts, "-", lw=7, alpha=0.45, solid_capstyle="round", **common)
        else:
            _plot_pts(ax, pts, "s", ls="none", ms=7, alpha=0.45, **common)

    # Candidate samples.
    if show_samples and samples:
        allpts = np.vstack([s.reshape(-1, dim) for s in samples])
        _plot_pts(ax, allpts, ".", ls="none", ms=4, color="0.15", label="samples", gid=GID_SAMPLES, zorder=3)

    # Grasp polygon: contacts in finger order, closed back to finger 1.
    closed = np.vstack([positions, positions[:1]])
    _plot_pts(ax, closed, "-", lw=1.6, color="k", label="grasp polygon", gid=GID_POLYGON, zorder=2)

    # Contacts, labelled 1..nf.
    centroid = positions.mean(axis=0)
    extent = float(np.ptp(np.vstack([closed] + [s.reshape(-1, dim) for s in samples]), axis=0).max()) or 1.0
    for i, p in enumerate(positions):
        _plot_pts(
            ax, p[None, :], "o", ls="none", ms=12, color=f"C{i}", mec="k", mew=1.2,
            label=f"_contact {i + 1}", gid=GID_CONTACT.format(i + 1), zorder=4,
        )
        away = p - centroid
        norm = float(np.linalg.norm(away))
        away = away / norm if norm > 0 else np.zeros(dim)
        if dim == 2:
            ax.annotate(
                str(i + 1), xy=(p[0], p[1]), xytext=(14 * away[0], 14 * away[1]),
                textcoords="offset points", ha="center", va="center",
                fontsize=12, fontweight="bold", zorder=5,
            )
        else:
            q = p + 0.12 * extent * away
            ax.text(q[0], q[1], q[2], str(i + 1), ha="center", va="center",
                    fontsize=12, fontweight="bold", zorder=5)

    # Object frame origin O_o.
    origin = np.zeros((1, dim))
    _plot_pts(ax, origin, "+", ls="none", ms=14, mew=2, color="k", label="$O_o$", gid=GID_ORIGIN, zorder=4)
    if dim == 2:
        arrow = 0.12 * extent
        for vec, name in (((arrow, 0.0), "x"), ((0.0, arrow), "y")):
            ax.annotate("", xy=vec, xytext=(0.0, 0.0),
                        arrowprops=dict(arrowstyle="->", color="0.3", lw=1.2))
            ax.annotate(f"${name}_o$", xy=vec, xytext=(3, 3), textcoords="offset points",
                        color="0.3", fontsize=9)
        ax.annotate("$O_o$", xy=(0.0, 0.0), xytext=(-6, -6), textcoords="offset points",
                    ha="right", va="top", fontsize=11)
        # Annotations take no part in autoscaling: keep the frame arrows in view.
        ax.update_datalim([(-0.25 * arrow, -0.25 * arrow), (1.3 * arrow, 1.3 * arrow)])
        ax.autoscale_view()
    else:
        ax.text(0.0, 0.0, 0.0, "  $O_o$", fontsize=11)

    # Axes in metres, equal aspect.
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    if dim == 3:
        ax.set_zlabel("z [m]")
        _equal_3d(ax, np.vstack([closed, origin] + [s.reshape(-1, dim) for s in samples]))
    else:
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(True, lw=0.4, alpha=0.5)
    if title is None:
        index = getattr(grasp, "index", None)
        composite = getattr(grasp, "composite", None)
        parts = []
        if index is not None:
            parts.append(f"grasp #{int(index)}")
        if composite is not None and np.isfinite(composite):
            parts.append(f"$I_G$ = {float(composite):.3f}")
        title = ", ".join(parts) if parts else "grasp"
    ax.set_title(title)
    ax.legend(loc="best", fontsize=8, framealpha=0.85)
    return _finish(fig, path)


def _equal_3d(ax: Axes, pts: np.ndarray) -> None:
    """Give a 3-D axes equal scale on x, y and z around ``pts``."""
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    centre = (lo + hi) / 2
    half = max(float((hi - lo).max()) / 2, 1e-9) * 1.1
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    try:
        ax.set_box_aspect((1, 1, 1))
    except AttributeError:  # pragma: no cover - very old matplotlib
        pass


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
            raise InvalidArgumentError(f"plot_radar needs a polar axes (projection='polar'), got {ax.name!r}")

    theta = np.linspace(0.0, 2.0 * np.pi, k, endpoint=False)
    closed_theta = np.append(theta, theta[0])
    ax.set_theta_offset(np.pi / 2)
    ax.set_theta_direction(-1)
    for i, (v, label) in enumerate(zip(values, labels)):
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
    ax.set_rlabel_position(180.0 / k)
    ax.set_title("Normalized grasp indices", pad=18)
    ax.legend(loc="upper left", bbox_to_anchor=(1.08, 1.02), fontsize=8)
    return _finish(fig, path)


# --------------------------------------------------------------------------- report


def plot_report(result: Any, path_dir: PathLike) -> list[Path]:
    """Write the figures of a plan into a directory (what ``graspidx plan --plot DIR`` calls).

    Writes ``grasp.png`` (the optimal grasp, :func:`plot_grasp`), ``composite.png`` (only when
    the result holds the per-candidate composite index, i.e. ``keep="all"``;
    :func:`plot_composite`) and ``radar.png`` (the optimum and up to four runners-up from
    ``result.top(5)``; :func:`plot_radar`). The directory is created if missing.

    Args:
        result: a plan result.
        path_dir: the directory to write into.

    Returns:
        The paths written, in the order above.
    """
    out = Path(path_dir)
    out.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    best = result.best

    target = out / "grasp.png"
    plot_grasp(result.problem, best, path=target)
    written.append(target)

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


# --------------------------------------------------------------------------- hand emulator

GID_ACTUAL = "actual-path"
GID_VIRTUAL = "virtual-path"
GID_WALL = "wall"
GID_WALL_FORCE = "wall-force"
GID_TARGET = "target-force"
GID_CURRENT = "motor-current-{}"
GID_CURRENT_LIMIT = "current-limit"

__all__ += ["plot_trajectory", "plot_wall_force", "plot_motor_currents",
            "plot_simulation_report"]


def _new_axes(ax: Axes | None, size: tuple[float, float] = (6.4, 4.2)) -> tuple[Figure, Axes]:
    if ax is not None:
        return _root_figure(ax), ax
    fig = Figure(figsize=size, layout="constrained")
    return fig, fig.add_subplot()


def plot_trajectory(sim: Any, path: PathLike | None = None, *, ax: Axes | None = None) -> Figure:
    """The object's actual and virtual path in the world x-y plane (seed Fig. 18).

    Draws the operational frame's origin (the centre of the block's wall-side face) over the
    run, the virtual trajectory the compliance controller tracks (``force / Kyy`` inside the
    wall) and the wall line ``y = wall_y``. Millimetres on both axes.

    Args:
        sim: a :class:`graspidx.Simulation`.
        path: save the figure here if given.
        ax: draw into this axes instead of a new figure.
    """
    fig, ax = _new_axes(ax)
    mm = 1e3
    actual, virtual = np.asarray(sim.object_pose), np.asarray(sim.virtual_pose)
    ax.plot(virtual[:, 0] * mm, virtual[:, 1] * mm, "--", color="tab:orange",
            label="virtual trajectory", gid=GID_VIRTUAL)
    ax.plot(actual[:, 0] * mm, actual[:, 1] * mm, "-", color="tab:blue",
            label="object (actual)", gid=GID_ACTUAL)
    wall_y = float(sim.task.wall_y)
    ax.axhline(wall_y * mm, color="0.3", lw=2.0, label=f"wall, y = {wall_y * mm:g} mm",
               gid=GID_WALL)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    depth = float(sim.metrics.get("virtual_depth", sim.task.virtual_depth))
    ax.set_title(f"Object path (seed Fig. 18): virtual y {depth * mm:.3g} mm inside the wall")
    lo = min(actual[:, 1].min(), virtual[:, 1].min(), wall_y) * mm
    hi = max(actual[:, 1].max(), virtual[:, 1].max(), wall_y) * mm
    pad = max(0.5, 0.25 * (hi - lo))
    ax.set_ylim(lo - pad, hi + pad)
    ax.legend(loc="best", fontsize=8)
    ax.grid(True, alpha=0.3)
    return _finish(fig, path)


def plot_wall_force(sim: Any, path: PathLike | None = None, *, ax: Axes | None = None) -> Figure:
    """The normal wall force over time with the target (seed Fig. 19: 3 N), its +-5 % band
    and the start-up transient left out of the metrics shaded.

    Args:
        sim: a :class:`graspidx.Simulation`.
        path: save the figure here if given.
        ax: draw into this axes instead of a new figure.
    """
    fig, ax = _new_axes(ax)
    t = np.asarray(sim.t)
    f = np.asarray(sim.wall_force)[:, 0]
    target = float(sim.metrics.get("wall_force_target", sim.task.force))
    transient = float(sim.metrics.get("transient", sim.task.transient))
    ax.plot(t, f, color="tab:blue", lw=0.8, label="normal wall force", gid=GID_WALL_FORCE)
    ax.axhline(target, color="tab:red", ls="--", label=f"target {target:g} N", gid=GID_TARGET)
    ax.axhspan(0.95 * target, 1.05 * target, color="tab:red", alpha=0.08, label="target +-5 %")
    if transient > 0:
        ax.axvspan(0.0, min(transient, float(t[-1]) if t.size else transient), color="0.5",
                   alpha=0.12, label=f"transient ({transient:g} s)")
    m = sim.metrics
    ax.set_title(f"Wall force (seed Fig. 19): mean {m['wall_force_mean']:.3f} N, "
                 f"RMS error {m['wall_force_rms_error']:.3f} N")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("force (N)")
    ax.set_ylim(0.0, max(float(f.max()) if f.size else target, 1.2 * target) * 1.1)
    ax.legend(loc="lower right", fontsize=8)
    ax.grid(True, alpha=0.3)
    return _finish(fig, path)


def plot_motor_currents(sim: Any, path: PathLike | None = None, *, ax: Axes | None = None) -> Figure:
    """The six winding currents over time with the amplifiers' current limit.

    Args:
        sim: a :class:`graspidx.Simulation`.
        path: save the figure here if given.
        ax: draw into this axes instead of a new figure.
    """
    fig, ax = _new_axes(ax)
    t = np.asarray(sim.t)
    cur = np.asarray(sim.motor_current) * 1e3
    for k in range(cur.shape[1]):
        ax.plot(t, cur[:, k], lw=0.8, label=f"finger {k // 2 + 1} joint {k % 2 + 1}",
                gid=GID_CURRENT.format(k))
    limit = float(sim.metrics.get("current_limit", sim.hand.current_limit)) * 1e3
    peak = float(np.abs(cur).max()) if cur.size else 0.0
    if peak > 0.3 * limit:
        for sign in (1, -1):
            ax.axhline(sign * limit, color="tab:red", ls="--",
                       label="current limit" if sign > 0 else None, gid=GID_CURRENT_LIMIT)
    ax.set_title(f"Motor currents: peak {peak:.0f} mA (limit {limit:.0f} mA)")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("current (mA)")
    ax.legend(loc="best", fontsize=7, ncol=2)
    ax.grid(True, alpha=0.3)
    return _finish(fig, path)


def plot_simulation_report(sim: Any, directory: PathLike) -> list[Path]:
    """Write the figures of a simulation into a directory (``graspidx simulate --plot DIR``):
    ``trajectory.png`` (:func:`plot_trajectory`), ``wall_force.png``
    (:func:`plot_wall_force`) and ``motor_currents.png`` (:func:`plot_motor_currents`). The
    directory is created if missing.

    Returns:
        The paths written, in that order.
    """
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for name, draw in (("trajectory.png", plot_trajectory), ("wall_force.png", plot_wall_force),
                       ("motor_currents.png", plot_motor_currents)):
        target = out / name
        draw(sim, path=target)
        written.append(target)
    return written
