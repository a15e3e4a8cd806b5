"""``graspidx plan [TASK.toml]``: plan a task file (no file: the seed's Fig. 6(a) peg in
hole), locally or on a Dask scheduler, and print, dump (``--json``) or plot (``--plot``) it."""

from __future__ import annotations

import argparse
import sys
from typing import Any

import numpy as np

from .. import plan
from ..exceptions import TaskFileError
from ..planning.results import Result
from ..problem import taskfile
from ..problem.tasks import INDEX_NAMES
from ..scenarios import peg_in_hole
from ._common import _connect, positive_int, write_json, write_plot_paths

#: Above this many candidates ``--plot`` does not keep every candidate for the composite plot.
PLOT_ALL_LIMIT = 5_000_000


def _fmt(v: float) -> str:
    return f"{v:.6g}" if np.isfinite(v) else str(v)


def _print_plan(res: Result, title: str, top: int) -> None:
    best = res.best
    out = sys.stdout
    out.write(f"{title}\n")
    rate = res.count / max(res.elapsed, 1e-12)
    out.write(f"candidates {res.count}, excluded {res.excluded}, scored {res.scored}, "
              f"time {res.elapsed:.3f} s ({rate:.3g} candidates/s)\n")
    out.write(f"weights {dict(zip(INDEX_NAMES, res.task.weights, strict=True))}\n\n")
    out.write(f"optimum: candidate {best.index}, composite I_G = {best.composite:.6f}\n")
    for f, p in enumerate(best.positions, start=1):
        out.write(f"  finger {f}: ({', '.join(f'{c:.6g}' for c in p)}) m\n")
    out.write(f"  {'index':<20}{'raw':>14}{'normalized':>12}\n")
    for k, name in enumerate(INDEX_NAMES):
        out.write(f"  {name:<20}{_fmt(best.raw[k]):>14}{best.normalized[k]:>12.6f}\n")
    if best.measures:
        t = res.task
        scale = "1/L" if t.torque_scale is None else f"{t.torque_scale:g} 1/m"
        out.write(f"  measures (friction {t.friction:g}, {t.cone_edges} cone edges, torque scale "
                  f"{scale}; weights {t.measure_weights}):\n")
        norm = best.measures_normalized or {}
        for name, v in best.measures.items():
            out.write(f"  {name:<20}{_fmt(v):>14}{norm.get(name, float('nan')):>12.6f}\n")
        if t.require_force_closure:
            out.write(f"  not force closure (left out): {res.not_force_closure}\n")
    grasps = res.top(min(top, len(res.top())))
    out.write(f"\ntop {len(grasps)}:\n")
    out.write(f"  {'rank':>4} {'index':>12} {'I_G':>9}  positions (m)\n")
    for rank, g in enumerate(grasps, start=1):
        pos = "  ".join("(" + ", ".join(f"{c:.4g}" for c in p) + ")" for p in g.positions)
        out.write(f"  {rank:>4} {g.index:>12} {g.composite:>9.6f}  {pos}\n")


def cmd_plan(args: argparse.Namespace) -> int:
    if args.task is None:
        problem, task = peg_in_hole("a")
        search: dict = {}
        mesh = None
        title = "graspidx plan: the seed's peg-in-hole, Fig. 6(a)"
    else:
        tf = taskfile.load(args.task)
        problem, task, search = tf.problem, tf.task, tf.search
        mesh = tf.mesh
        title = f"graspidx plan: {args.task}"
    top = args.top if args.top is not None else search.get("top", 5)
    if top < 1:  # how many grasps the command lists (the plan keeps at least 5)
        raise TaskFileError(f"search.top must be an integer >= 1, got {top}")
    keep = search.get("keep", "best")
    if args.plot and problem.count <= PLOT_ALL_LIMIT and not args.scheduler and keep != "all":
        keep = "all"
        # stderr: with --json, stdout is the JSON document alone
        sys.stderr.write(f'note: --plot keeps every candidate for the composite plot '
                         f'(keep="all": {problem.count:,} candidates scored without pruning, '
                         f'slower than keep="best"; plots of more than {PLOT_ALL_LIMIT:,} '
                         f'candidates keep the best only)\n')
    threads = args.threads if args.threads is not None else search.get("threads")
    show = args.progress if args.progress is not None else (sys.stderr.isatty() and not args.json)
    client = _connect(args.scheduler) if args.scheduler else None
    if client is not None:
        title += f" (on the Dask scheduler {args.scheduler})"
        threads = args.threads  # with a scheduler: core threads per Dask task
    try:
        res = plan(problem, task, keep=keep, top=max(top, 5), threads=threads,
                   progress=bool(show), client=client)
    finally:
        if client is not None:
            client.close()
    if args.json:
        write_json(res.to_dict(top=top))
    else:
        _print_plan(res, title, top)
    if args.plot:
        # lazy: matplotlib (and plotly) are slow to import
        from ..plotting import plot_report
        from ..plotting.html import PLOTLY_HINT, plotly_available

        paths = plot_report(res, args.plot, mesh=mesh)
        if not args.json:
            write_plot_paths(paths)
        if problem.dim == 3 and not plotly_available():
            # stderr: with --json, stdout is the JSON document alone
            sys.stderr.write(f"note: grasp.html (the interactive 3-D page) needs plotly, "
                             f"which is not installed: {PLOTLY_HINT}\n")
    return 0



def register(sub: Any) -> None:
    """Adds the ``plan`` sub-command to the ``graspidx`` parser."""
    p = sub.add_parser("plan", help="plan a task file (default: the seed's peg in hole)")
    p.add_argument("task", nargs="?", help="task file (TOML); none: the seed's Fig. 6(a)")
    p.add_argument("--top", type=positive_int, default=None,
                   help="how many grasps to list, at least 1 (default 5)")
    p.add_argument("--threads", type=positive_int, default=None, help="worker threads")
    p.add_argument("--plot", metavar="DIR",
                   help="write grasp, composite and radar plots here (and, for a spatial "
                        "problem, grasp.html: needs plotly)")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.add_argument("--progress", dest="progress", action="store_true", default=None,
                   help="show a progress bar (default: when stderr is a terminal)")
    p.add_argument("--no-progress", dest="progress", action="store_false",
                   help="never show the progress bar")
    p.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help="plan on the Dask scheduler at ADDRESS (tcp://host:8786); "
                        "needs dask: pip install \"dask[distributed]\"")
    p.set_defaults(func=cmd_plan)
