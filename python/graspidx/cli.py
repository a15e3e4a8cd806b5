"""The ``graspidx`` command: a thin layer over the public API.

``graspidx plan [TASK.toml]``   plan a task file (no file: the seed's Fig. 6(a) peg in hole)
``graspidx reproduce``          the seed's Tables 2 and 3 and optima beside graspidx's values
``graspidx plan --scheduler ADDRESS``  plan on a Dask cluster (``pip install graspidx[distributed]``)
``graspidx plan-many DIR``      plan every ``*.toml`` in DIR (local threads, or ``--scheduler``)
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence

import numpy as np

from . import INDEX_NAMES, plan, taskfile
from .exceptions import GraspError
from .results import Result
from .scenarios import peg_in_hole

#: Above this many candidates ``--plot`` does not keep every candidate for the composite plot.
PLOT_ALL_LIMIT = 5_000_000


def _fmt(v: float) -> str:
    return f"{v:.6g}" if np.isfinite(v) else str(v)


def _print_plan(res: Result, title: str, top: int) -> None:
    best = res.best
    out = sys.stdout
    out.write(f"{title}\n")
    out.write(f"candidates {res.count}, excluded {res.excluded}, scored {res.scored}, "
              f"time {res.elapsed:.3f} s ({res.count / max(res.elapsed, 1e-12):.3g} candidates/s)\n")
    out.write(f"weights {dict(zip(INDEX_NAMES, res.task.weights))}\n\n")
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
        title = "graspidx plan: the seed's peg-in-hole, Fig. 6(a)"
    else:
        tf = taskfile.load(args.task)
        problem, task, search = tf.problem, tf.task, tf.search
        title = f"graspidx plan: {args.task}"
    top = args.top if args.top is not None else int(search.get("top", 5))
    keep = search.get("keep", "best")
    if args.plot and problem.count <= PLOT_ALL_LIMIT and not args.scheduler:
        keep = "all"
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
        json.dump(res.to_dict(top=top), sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        _print_plan(res, title, top)
    if args.plot:
        from .plotting import plot_report

        paths = plot_report(res, args.plot)
        if not args.json:
            sys.stdout.write("\nplots: " + ", ".join(str(p) for p in paths) + "\n")
    return 0


def _connect(address: str, timeout: float = 20.0):  # -> dask.distributed.Client
    """A Dask client connected to the scheduler at ``address`` (``tcp://host:8786``)."""
    from .distributed import _require_dask
    from .exceptions import DistributedError

    dd = _require_dask()
    try:
        return dd.Client(address, timeout=timeout)
    except (OSError, TimeoutError) as exc:
        raise DistributedError(f"cannot connect to the Dask scheduler at {address!r}: {exc}") from exc


def cmd_plan_many(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .distributed import plan_many
    from .exceptions import TaskFileError

    folder = Path(args.dir)
    if not folder.is_dir():
        raise TaskFileError(f"{args.dir!r} is not a directory")
    files = sorted(folder.glob("*.toml"))
    if not files:
        raise TaskFileError(f"no *.toml task files in {args.dir!r}")
    outcome: dict[int, object] = {}
    loaded = []
    for i, path in enumerate(files):
        try:
            loaded.append((i, taskfile.load(path)))
        except GraspError as exc:
            outcome[i] = exc
    top = args.top if args.top is not None else 5
    client = _connect(args.scheduler) if args.scheduler else None
    try:
        items = plan_many([tf.problem for _, tf in loaded], [tf.task for _, tf in loaded],
                          client=client, top=top, threads=args.threads)
    finally:
        if client is not None:
            client.close()
    for (i, _), item in zip(loaded, items):
        outcome[i] = item.result if item.ok else item.error
    rows = []
    for i, path in enumerate(files):
        got = outcome[i]
        if isinstance(got, Result):
            rows.append({"file": path.name, "ok": True, "result": got.to_dict(top=top)})
            if not args.json:
                b = got.best
                sys.stdout.write(f"{path.name}: optimum candidate {b.index}, "
                                 f"I_G = {b.composite:.6f} ({got.count} candidates)\n")
        else:
            rows.append({"file": path.name, "ok": False,
                         "error": {"type": type(got).__name__, "message": str(got)}})
            if not args.json:
                sys.stdout.write(f"{path.name}: error: {type(got).__name__}: {got}\n")
    failed = sum(not r["ok"] for r in rows)
    if args.json:
        json.dump({"results": rows, "planned": len(rows) - failed, "failed": failed},
                  sys.stdout, indent=2)
        sys.stdout.write("\n")
    return 1 if failed else 0


def cmd_reproduce(args: argparse.Namespace) -> int:
    from .reproduce import report, run

    checks = run()
    if args.json:
        json.dump(
            {
                "checks": [
                    {"what": c.what, "seed": c.seed, "graspidx": c.ours, "ok": c.ok} for c in checks
                ],
                "all_ok": all(c.ok for c in checks),
            },
            sys.stdout,
            indent=2,
        )
        sys.stdout.write("\n")
    else:
        sys.stdout.write("graspidx reproduce: the seed's Section 4.1 (Kim et al. 2004)\n")
        sys.stdout.write(report(checks) + "\n")
    return 0 if all(c.ok for c in checks) else 1


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="graspidx", description="Optimal grasp planning with composite grasp indices."
    )
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("plan", help="plan a task file (default: the seed's peg in hole)")
    p.add_argument("task", nargs="?", help="task file (TOML); none: the seed's Fig. 6(a)")
    p.add_argument("--top", type=int, default=None, help="how many grasps to list (default 5)")
    p.add_argument("--threads", type=int, default=None, help="worker threads")
    p.add_argument("--plot", metavar="DIR", help="write grasp, composite and radar plots here")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.add_argument("--progress", dest="progress", action="store_true", default=None,
                   help="show a progress bar (default: when stderr is a terminal)")
    p.add_argument("--no-progress", dest="progress", action="store_false")
    p.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help="plan on the Dask scheduler at ADDRESS (tcp://host:8786); "
                        "needs pip install graspidx[distributed]")
    p.set_defaults(func=cmd_plan)
    m = sub.add_parser("plan-many", help="plan every *.toml task file in a directory "
                                         "(exit status 1 if any failed)")
    m.add_argument("dir", metavar="DIR", help="directory of task files (TOML), sorted by name")
    m.add_argument("--top", type=int, default=None, help="grasps kept per problem (default 5)")
    m.add_argument("--threads", type=int, default=None,
                   help="problems planned at once (default: one per core); with --scheduler: "
                        "core threads per Dask task")
    m.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help="plan on the Dask scheduler at ADDRESS (tcp://host:8786)")
    m.add_argument("--json", action="store_true", help="machine-readable output")
    m.set_defaults(func=cmd_plan_many)
    r = sub.add_parser("reproduce", help="the seed's Tables 2 and 3 beside graspidx's values")
    r.add_argument("--json", action="store_true", help="machine-readable output")
    r.set_defaults(func=cmd_reproduce)
    from .simulate_cli import register; register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except GraspError as exc:
        sys.stderr.write(f"graspidx: error: {type(exc).__name__}: {exc}\n")
        return 2
    except KeyboardInterrupt:
        sys.stderr.write("\ngraspidx: interrupted\n")
        return 130


if __name__ == "__main__":
    sys.exit(main())
