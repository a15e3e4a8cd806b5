"""``graspidx simulate``: execute a grasp on the emulated hand (the seed's hybrid experiment).

``graspidx simulate``                 the seed's experiment (43 s) with the default grasp (the
                                      planner's optimum on ``gi.scenarios.block_on_wall()``)
``graspidx simulate TASK.toml``       the task and grasp of a task file (below)
``--duration S``                      task time, s (overrides the file)
``--plot DIR``                        write trajectory.png, wall_force.png, motor_currents.png
``--json``                            machine-readable output
``--compare K``                       run the planner's top grasp and K others spread over the
                                      composite's range; print composite against tracking

A task file for ``simulate`` is a ``graspidx plan`` task file with an optional
``[simulation]`` table (every key optional; SI units)::

    [simulation]
    duration = 43.0                       # s
    force = 3.0                           # N into the wall
    speed = 0.000417                      # m/s along the wall
    orientation_deg = 90.0
    stiffness = [[3000, 0, 120], [0, 600, 0], [120, 0, 18]]   # K_o, (x, y, rotation)
    grasp = [[-0.02, -0.006], [0.02, -0.04], [-0.006, -0.24]]  # m, operational frame

    [simulation.hand]                     # optional overrides of graspidx.Hand fields
    finger_friction = 0.5

Where the grasp comes from: ``simulation.grasp`` if given; else, if the file has a
``[problem]`` table, the optimum :func:`graspidx.plan` finds for its ``[problem]`` and
``[task]`` (read by :func:`graspidx.taskfile.from_dict`); else the default grasp. ``--compare``
plans the file's ``[problem]``/``[task]`` (default: ``block_on_wall``) with ``keep="all"``.
An unknown key raises :class:`~graspidx.exceptions.TaskFileError` naming it.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import tomllib
from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np

from .exceptions import GraspError, SimulationError, TaskFileError
from .problem import Problem
from .simulate import Hand, HybridTask, Simulation, default_grasp, simulate
from .tasks import Task

__all__ = ["register", "SimulationFile", "load_simulation", "compare", "spearman"]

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
        raise TaskFileError(f"{key} must be a number, got {v!r}")
    return float(v)


def _matrix(v: Any, key: str, rows: int | None, cols: int) -> list[list[float]]:
    if not isinstance(v, list) or not all(isinstance(r, list) for r in v):
        raise TaskFileError(f"{key} must be a list of lists of numbers, got {v!r}")
    if (rows is not None and len(v) != rows) or any(len(r) != cols for r in v):
        want = f"{rows} x {cols}" if rows is not None else f"N x {cols}"
        raise TaskFileError(f"{key} must be {want}, got {v!r}")
    return [[_number(x, key) for x in r] for r in v]


def from_dict(doc: dict) -> SimulationFile:
    """A :class:`SimulationFile` from parsed TOML."""
    from . import plan, taskfile  # noqa: PLC0415

    extra = sorted(set(doc) - {"problem", "task", "search", "simulation"})
    if extra:
        raise TaskFileError(f"top level: unknown key{'s' if len(extra) > 1 else ''} "
                            f"{', '.join(extra)} (allowed: problem, search, simulation, task)")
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
        tf = taskfile.from_dict({k: v for k, v in doc.items() if k != "simulation"})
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
    try:
        with open(path, "rb") as fh:
            doc = tomllib.loads(fh.read().decode("utf-8"))
    except OSError as exc:
        raise TaskFileError(f"cannot read task file {os.fspath(path)!r}: {exc.strerror}") from exc
    except (UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise TaskFileError(f"{os.fspath(path)}: not a valid UTF-8 TOML file: {exc}") from exc
    try:
        return from_dict(doc)
    except TaskFileError as exc:
        raise TaskFileError(f"{os.fspath(path)}: {exc}") from exc


# --------------------------------------------------------------------------- comparison


def _ranks(x: np.ndarray) -> np.ndarray:
    """Ranks 1..n with ties given their average rank."""
    order = np.argsort(x, kind="mergesort")
    ranks = np.empty(len(x), dtype=float)
    ranks[order] = np.arange(1, len(x) + 1, dtype=float)
    for v in np.unique(x):
        tied = x == v
        if tied.sum() > 1:
            ranks[tied] = ranks[tied].mean()
    return ranks


def spearman(a: Any, b: Any) -> float:
    """Spearman's rank correlation of two equal-length sequences (NaN if either is constant
    or there are fewer than 2 values)."""
    x, y = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if len(x) != len(y) or len(x) < 2:
        return math.nan
    rx, ry = _ranks(x), _ranks(y)
    rx, ry = rx - rx.mean(), ry - ry.mean()
    den = math.sqrt(float((rx * rx).sum() * (ry * ry).sum()))
    return float((rx * ry).sum() / den) if den > 0 else math.nan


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
    """The contact positions of flat candidate ``index`` (finger 1 slowest)."""
    samples = np.unravel_index(int(index), problem.samples)
    return np.array([r.points(n)[j] for r, n, j in zip(problem.regions, problem.samples, samples)])


def compare(k: int, problem: Problem | None = None, plan_task: Task | None = None,
            task: HybridTask | None = None, hand: Hand | None = None) -> dict[str, Any]:
    """Execute the planner's top grasp and ``k`` others at evenly spaced quantiles of the
    composite (0, 1/k, ..., (k-1)/k: from the worst scored grasp up), skipping candidates the
    core rejects (the next one in composite order is taken instead, and the skip reported).

    Returns a dict: ``rows`` (best first by composite: ``quantile``, ``index``, ``composite``,
    ``positions``, ``metrics``), ``skipped`` (``index``, ``composite``, ``reason``),
    ``spearman`` (composite against each tracking metric), ``verdict``.
    """
    from . import plan  # noqa: PLC0415
    from .scenarios import block_on_wall  # noqa: PLC0415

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
        rho[key] = spearman([r["composite"] for r, o in zip(rows, ok) if o],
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


# --------------------------------------------------------------------------- output


def _clean(v: Any) -> Any:
    """JSON-safe: non-finite floats become None, numpy values plain Python."""
    if isinstance(v, dict):
        return {k: _clean(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_clean(x) for x in v]
    if isinstance(v, np.ndarray):
        return _clean(v.tolist())
    if isinstance(v, (float, np.floating)):
        return float(v) if math.isfinite(v) else None
    if isinstance(v, np.integer):
        return int(v)
    return v


def _fmt_metrics(sim: Simulation) -> str:
    m = sim.metrics
    tgt = m["wall_force_target"]
    ok = lambda c: "ok" if c else "FAIL"  # noqa: E731
    mean_ok = abs(m["wall_force_mean"] - tgt) <= 0.05 * tgt
    lines = [
        f"  wall force mean       {m['wall_force_mean']:.4f} N   (target {tgt:g} N +-5 %, after "
        f"{m['transient']:g} s)  {ok(mean_ok)}",
        f"  wall force RMS error  {m['wall_force_rms_error']:.4f} N   (<= 0.15 N)  "
        f"{ok(m['wall_force_rms_error'] <= 0.15)}",
        f"  x RMS error           {m['x_rms_error'] * 1e3:.4f} mm  (<= 1 mm)  "
        f"{ok(m['x_rms_error'] <= 1e-3)}",
        f"  max penetration       {m['max_penetration'] * 1e3:.4f} mm  (< 0.5 mm; virtual y "
        f"{m['virtual_depth'] * 1e3:g} mm inside)  {ok(m['max_penetration'] < 5e-4)}",
        f"  max orientation error {m['max_orientation_error_deg']:.4f} deg (< 1 deg)  "
        f"{ok(m['max_orientation_error_deg'] < 1)}",
        f"  max friction-cone use {m['max_friction_cone_use']:.4f}     (< 1: no slip)  "
        f"{ok(m['max_friction_cone_use'] < 1)}",
        f"  max motor current     {m['max_motor_current']:.4f} A   (limit "
        f"{m['current_limit']:g} A)  {ok(m['max_motor_current'] <= m['current_limit'])}",
    ]
    return "\n".join(lines)


def _print_compare(cmp: dict[str, Any]) -> None:
    out = sys.stdout
    out.write(f"\ngrasp comparison: the planner's top grasp and {len(cmp['rows']) - 1} others "
              f"over the composite's range ({cmp['scored']} scored candidates)\n")
    head = f"  {'quantile':>8} {'index':>6} {'I_G':>8}"
    for _, title, _, unit in TRACKING:
        head += f" {title + (f' ({unit})' if unit else ''):>16}"
    out.write(head + "\n")
    for r in cmp["rows"]:
        line = f"  {r['quantile']:>8.3f} {r['index']:>6} {r['composite']:>8.4f}"
        for key, _, scale, _ in TRACKING:
            v = r["metrics"][key]
            line += f" {v * scale:>16.5g}" if v is not None else f" {'inf':>16}"
        out.write(line + "\n")
    for s in cmp["skipped"]:
        out.write(f"  skipped candidate {s['index']} (I_G {s['composite']:.4f}): the core "
                  f"rejected it: {s['reason']}\n")
    out.write("  Spearman rank correlation of I_G with: " + ", ".join(
        f"{title} {cmp['spearman'][key]:+.2f}" for key, title, _, _ in TRACKING) + "\n")
    out.write(f"  (negative: a higher composite gave a smaller error)\n{cmp['verdict']}\n")


def cmd_simulate(args: argparse.Namespace) -> int:
    if args.compare is not None and args.compare < 1:
        raise SimulationError(f"--compare needs K >= 1, got {args.compare}")
    if args.task is None:
        sf = SimulationFile(task=HybridTask(), hand=Hand(), grasp=None)
        title = "graspidx simulate: the seed's hybrid experiment (Section 5, Figs. 18-19)"
    else:
        sf = load_simulation(args.task)
        title = f"graspidx simulate: {args.task}"
    if args.duration is not None and not args.duration > 0:
        raise SimulationError(f"duration must be > 0 s, got {args.duration}")
    task = sf.task if args.duration is None else replace(sf.task, duration=args.duration)
    grasp = sf.grasp if sf.grasp is not None else default_grasp()
    sim = simulate(grasp, task=task, hand=sf.hand)
    cmp = None
    if args.compare is not None:
        cmp = compare(args.compare, sf.problem, sf.plan_task, task=task, hand=sf.hand)
    paths = []
    if args.plot:
        from .plotting import plot_simulation_report  # noqa: PLC0415

        paths = plot_simulation_report(sim, args.plot)
    if args.json:
        doc = sim.to_dict()
        doc["real_time_factor"] = sim.real_time_factor
        if cmp is not None:
            doc["compare"] = cmp
        if paths:
            doc["plots"] = [str(p) for p in paths]
        json.dump(_clean(doc), sys.stdout, indent=2)
        sys.stdout.write("\n")
        return 0
    out = sys.stdout
    out.write(f"{title}\n")
    out.write(f"task: {task.duration:g} s at {task.speed:g} m/s along the wall, {task.force:g} N "
              f"into it, orientation {task.orientation_deg:g} deg, K_o {list(map(list, task.stiffness))}\n")
    out.write("grasp (m, operational frame): " + "  ".join(
        f"({p[0]:.4g}, {p[1]:.4g})" for p in sim.grasp) + "\n")
    out.write(f"{len(sim)} samples at {sim.control_period * 1e3:g} ms, physics step "
              f"{sim.hand.physics_step * 1e3:g} ms: {sim.elapsed:.3f} s wall clock, "
              f"{sim.real_time_factor:.0f}x real time\n")
    out.write(_fmt_metrics(sim) + "\n")
    if cmp is not None:
        _print_compare(cmp)
    if paths:
        out.write("\nplots: " + ", ".join(str(p) for p in paths) + "\n")
    return 0


def register(subparsers: Any) -> None:
    """Adds the ``simulate`` subcommand to the ``graspidx`` parser."""
    s = subparsers.add_parser(
        "simulate", help="execute a grasp on the emulated hand (default: the seed's experiment)")
    s.add_argument("task", nargs="?",
                   help="task file (TOML) with an optional [simulation] table; none: the seed's "
                        "hybrid experiment with the default grasp")
    s.add_argument("--duration", type=float, default=None, metavar="S",
                   help="task time in seconds (default 43)")
    s.add_argument("--plot", metavar="DIR", help="write trajectory, wall-force and current plots")
    s.add_argument("--json", action="store_true", help="machine-readable output")
    s.add_argument("--compare", type=int, default=None, metavar="K",
                   help="also run K other grasps spread over the composite's range and print "
                        "composite against tracking")
    s.set_defaults(func=cmd_simulate)
