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
``[task]`` (read by :func:`graspidx.problem.taskfile.from_dict`); else the default grasp.
``--compare`` plans the file's ``[problem]``/``[task]`` (default: ``block_on_wall``) with
``keep="all"``.
An unknown key raises :class:`~graspidx.exceptions.TaskFileError` naming it.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from typing import Any

from ..emulator.files import SimulationFile, load_simulation
from ..emulator.hand import Hand, HybridTask, Simulation, default_grasp, simulate
from ..emulator.ranking import TRACKING, compare
from ..exceptions import SimulationError
from ._common import write_json, write_plot_paths

__all__ = ["register", "cmd_simulate"]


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
        from ..plotting import plot_simulation_report  # lazy: matplotlib is slow to import

        paths = plot_simulation_report(sim, args.plot)
    if args.json:
        doc = sim.to_dict()
        doc["real_time_factor"] = sim.real_time_factor
        if cmp is not None:
            doc["compare"] = cmp
        if paths:
            doc["plots"] = [str(p) for p in paths]
        write_json(doc)
        return 0
    out = sys.stdout
    out.write(f"{title}\n")
    out.write(f"task: {task.duration:g} s at {task.speed:g} m/s along the wall, {task.force:g} N "
              f"into it, orientation {task.orientation_deg:g} deg, "
              f"K_o {list(map(list, task.stiffness))}\n")
    out.write("grasp (m, operational frame): " + "  ".join(
        f"({p[0]:.4g}, {p[1]:.4g})" for p in sim.grasp) + "\n")
    out.write(f"{len(sim)} samples at {sim.control_period * 1e3:g} ms, physics step "
              f"{sim.hand.physics_step * 1e3:g} ms: {sim.elapsed:.3f} s wall clock, "
              f"{sim.real_time_factor:.0f}x real time\n")
    out.write(_fmt_metrics(sim) + "\n")
    if cmp is not None:
        _print_compare(cmp)
    write_plot_paths(paths)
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
