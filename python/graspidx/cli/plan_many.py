"""``graspidx plan-many DIR``: plan every ``*.toml`` task file in a directory (local threads,
or ``--scheduler``); exit status 1 if any failed."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from ..exceptions import GraspError, TaskFileError
from ..planning.distributed import plan_many
from ..planning.results import Result
from ..problem import taskfile
from ._common import _connect, positive_int, write_json


def cmd_plan_many(args: argparse.Namespace) -> int:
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
    for (i, _), item in zip(loaded, items, strict=True):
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
        write_json({"results": rows, "planned": len(rows) - failed, "failed": failed})
    return 1 if failed else 0


def register(sub: Any) -> None:
    """Adds the ``plan-many`` sub-command to the ``graspidx`` parser."""
    m = sub.add_parser("plan-many", help="plan every *.toml task file in a directory "
                                         "(exit status 1 if any failed)")
    m.add_argument("dir", metavar="DIR", help="directory of task files (TOML), sorted by name")
    m.add_argument("--top", type=positive_int, default=None,
                   help="grasps kept per problem (default 5)")
    m.add_argument("--threads", type=positive_int, default=None,
                   help="problems planned at once (default: one per core); with --scheduler: "
                        "core threads per Dask task")
    m.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help="plan on the Dask scheduler at ADDRESS (tcp://host:8786)")
    m.add_argument("--json", action="store_true", help="machine-readable output")
    m.set_defaults(func=cmd_plan_many)
