"""``graspidx execute TASK.toml``: plan a task file and execute the optimum (or the top K) in
MuJoCo (``pip install "graspidx[mujoco]"``; docs/mujoco.md).

``--top K``        execute the K best grasps (default 1)
``--compare K``    execute K grasps at evenly spaced composite quantiles and print Spearman's
                   rank correlation of the resisted wrench with the composite, ``epsilon_l1``,
                   each index and each preset's composite
``--plot DIR``     write resisted.png (and with --compare composite_vs_resisted.png)
``--friction MU``, ``--squeeze S``, ``--timestep S``, ``--duration S``: as
                   :func:`graspidx.execute`; ``--json`` machine-readable output
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from .. import plan
from ..exceptions import InvalidArgumentError
from ..execution import compare_execution, execute
from ..execution.run import Execution
from ..problem import taskfile
from ..problem.tasks import INDEX_NAMES
from ._common import positive_int, write_json, write_plot_paths

__all__ = ["register", "cmd_execute"]


def _options(args: argparse.Namespace) -> dict[str, Any]:
    kw: dict[str, Any] = {"friction": args.friction}
    for name in ("squeeze", "timestep", "duration"):
        if getattr(args, name) is not None:
            kw[name] = getattr(args, name)
    return kw


def _print_execution(e: Execution, title: str) -> None:
    out = sys.stdout
    out.write(f"{title}\n")
    out.write(f"  held {'yes' if e.held else 'NO'}: slip {e.slip * 1e3:.3f} mm, rotation "
              f"{e.rotation_deg:.3f} deg, finger slip (mm) "
              + ", ".join(f"{s * 1e3:.3f}" for s in e.finger_slip) + "\n")
    out.write(f"  internal forces ({e.internal_force_mode}, squeeze {e.squeeze:g}): "
              + "  ".join("(" + ", ".join(f"{c:.3g}" for c in f) + ")" for f in e.internal_forces)
              + f" N; fingertip stiffness {e.stiffness_mode}\n")
    out.write("  resisted (N, torques x torque scale): " + "  ".join(
        f"{n} {v:.3f}{'+' if s else ''}" for n, v, s in
        zip(e.direction_names, e.resisted_per_direction, e.saturated, strict=True))
        + f"\n  resisted (minimum): {e.resisted:.3f} N   ({e.elapsed:.2f} s wall clock)\n")


def _print_compare(cmp: dict[str, Any]) -> None:
    out = sys.stdout
    out.write(f"\ncomparison: {len(cmp['rows'])} grasps at evenly spaced composite quantiles "
              f"({cmp['candidates']} candidates)\n")
    out.write(f"  {'quantile':>8} {'index':>7} {'I_G':>7} {'eps_l1':>7} {'held':>5} "
              f"{'resisted N':>10}\n")
    for r in cmp["rows"]:
        out.write(f"  {r['quantile']:>8.3f} {r['index']:>7} {r['composite']:>7.4f} "
                  f"{r['epsilon_l1']:>7.4f} {'yes' if r['held'] else 'no':>5} "
                  f"{r['resisted']:>10.3f}\n")
    rho = cmp["spearman"]
    out.write("  Spearman rank correlation of resisted with:\n")
    out.write("    composite {:+.2f}, epsilon_l1 {:+.2f}\n".format(rho["composite"],
                                                                rho["epsilon_l1"]))
    out.write("    " + ", ".join(f"{n} {rho[n]:+.2f}" for n in INDEX_NAMES)
              + "  (normalized: larger is better for all five)\n")
    presets = [k for k in rho if k.startswith("preset:")]
    if presets:
        out.write("    presets: " + ", ".join(f"{k[7:]} {rho[k]:+.2f}" for k in presets) + "\n")


def cmd_execute(args: argparse.Namespace) -> int:
    tf = taskfile.load(args.task)
    kw = _options(args)
    top = args.top if args.top is not None else 1
    res = plan(tf.problem, tf.task, top=max(top, 5))
    if top > len(res.top()):
        raise InvalidArgumentError(f"--top {top}: only {len(res.top())} grasps were scored")
    grasps = res.top(top)
    runs = [execute(g, tf.problem, mesh=tf.mesh, **kw) for g in grasps]
    cmp = None
    if args.compare is not None:
        cmp = compare_execution(tf.problem, tf.task, args.compare, mesh=tf.mesh, **kw)
    paths = []
    if args.plot:
        from ..plotting.execution import plot_execution_report

        shown = runs if cmp is None else cmp["executions"][::max(1, len(cmp["rows"]) // 4)]
        labels = ([f"rank {i + 1}" for i in range(len(runs))] if cmp is None else
                  [f"I_G {r['composite']:.3f}" for r in cmp["rows"][::max(1, len(cmp["rows"])
                                                                          // 4)]])
        paths = plot_execution_report(shown, args.plot, labels=labels, comparison=cmp)
    if args.json:
        doc: dict[str, Any] = {"executions": [
            {"index": g.index, "composite": g.composite, **e.to_dict()}
            for g, e in zip(grasps, runs, strict=True)]}
        if cmp is not None:
            doc["compare"] = {k: v for k, v in cmp.items() if k != "executions"}
        if paths:
            doc["plots"] = [str(p) for p in paths]
        write_json(doc)
        return 0
    out = sys.stdout
    out.write(f"graspidx execute: {args.task} in MuJoCo ({runs[0].collision}; contact "
              f"{runs[0].contact}, friction {runs[0].friction:g}, mass {runs[0].mass:.4g} kg)\n")
    for rank, (g, e) in enumerate(zip(grasps, runs, strict=True), start=1):
        _print_execution(e, f"rank {rank}: candidate {g.index}, I_G {g.composite:.4f}")
    if cmp is not None:
        _print_compare(cmp)
    write_plot_paths(paths)
    return 0


def register(subparsers: Any) -> None:
    """Adds the ``execute`` subcommand to the ``graspidx`` parser."""
    s = subparsers.add_parser(
        "execute", help="execute planned grasps in MuJoCo (pip install graspidx[mujoco])")
    s.add_argument("task", help="task file (TOML)")
    s.add_argument("--top", type=positive_int, default=None, metavar="K",
                   help="execute the K best grasps (default 1)")
    s.add_argument("--compare", type=_compare_k, default=None, metavar="K",
                   help="execute K grasps over the composite's range and print Spearman "
                        "correlations of the resisted wrench")
    s.add_argument("--plot", metavar="DIR", help="write the resisted-wrench plots here")
    s.add_argument("--friction", type=float, default=0.5, help="fingertip friction (0.5)")
    s.add_argument("--squeeze", type=float, default=None, help="internal-force factor (1)")
    s.add_argument("--timestep", type=float, default=None, metavar="S",
                   help="MuJoCo timestep, s (0.001)")
    s.add_argument("--duration", type=float, default=None, metavar="S",
                   help="gravity hold before the disturbances, s (0.5)")
    s.add_argument("--json", action="store_true", help="machine-readable output")
    s.set_defaults(func=cmd_execute)


def _compare_k(text: str) -> int:
    value = positive_int(text)
    if value < 2:
        raise argparse.ArgumentTypeError(f"must be an integer >= 2, got {value}")
    return value
