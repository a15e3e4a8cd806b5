"""Figures of a hand-emulator run: the object's path (the seed's Fig. 18), the wall force
(Fig. 19), the motor currents, and all three in one directory."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ._common import Axes, Figure, PathLike, _finish, _new_axes

__all__ = ["plot_trajectory", "plot_wall_force", "plot_motor_currents",
           "plot_simulation_report"]

GID_ACTUAL = "actual-path"
GID_VIRTUAL = "virtual-path"
GID_WALL = "wall"
GID_WALL_FORCE = "wall-force"
GID_TARGET = "target-force"
GID_CURRENT = "motor-current-{}"
GID_CURRENT_LIMIT = "current-limit"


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


def plot_motor_currents(
    sim: Any, path: PathLike | None = None, *, ax: Axes | None = None
) -> Figure:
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
