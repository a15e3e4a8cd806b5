"""The ``graspidx`` command: a thin layer over the public API.

``graspidx plan [TASK.toml]``   plan a task file (no file: the seed's Fig. 6(a) peg in hole)
``graspidx reproduce``          the seed's Tables 2 and 3 and optima beside graspidx's values
``graspidx plan --scheduler ADDRESS``  plan on a Dask cluster
                                (``pip install graspidx[distributed]``)
``graspidx plan-many DIR``      plan every ``*.toml`` in DIR (local threads, or ``--scheduler``)
``graspidx simulate [TASK.toml]``  execute a grasp on the emulated hand

One module per sub-command (:mod:`.plan`, :mod:`.plan_many`, :mod:`.reproduce`,
:mod:`.simulate`), each with its ``cmd_*`` function and the ``register`` that adds its
parser; this module builds the parser and runs :func:`main`.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from ..exceptions import GraspError
from . import plan, plan_many, reproduce, simulate
from .plan import PLOT_ALL_LIMIT, cmd_plan
from .plan_many import cmd_plan_many
from .reproduce import cmd_reproduce
from .simulate import cmd_simulate

__all__ = ["main", "build_parser", "cmd_plan", "cmd_plan_many", "cmd_reproduce",
           "cmd_simulate", "PLOT_ALL_LIMIT"]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="graspidx", description="Optimal grasp planning with composite grasp indices."
    )
    sub = parser.add_subparsers(dest="command", required=True)
    plan.register(sub)
    plan_many.register(sub)
    reproduce.register(sub)
    simulate.register(sub)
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

