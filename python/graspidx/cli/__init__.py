"""The ``graspidx`` command: a thin layer over the public API.

``graspidx plan [TASK.toml]``   plan a task file (no file: the seed's Fig. 6(a) peg in hole)
``graspidx reproduce``          the seed's Tables 2 and 3 and optima beside graspidx's values
``graspidx plan --scheduler ADDRESS``  plan on a Dask cluster
                                (``pip install graspidx[distributed]``)
``graspidx plan-many DIR``      plan every ``*.toml`` in DIR (local threads, or ``--scheduler``)
``graspidx simulate [TASK.toml]``  execute a grasp on the emulated hand
``graspidx execute TASK.toml``  execute planned grasps in MuJoCo
                                (``pip install graspidx[mujoco]``)
``graspidx help [COMMAND]``     the overview (also bare ``graspidx``), or a command's help

One module per sub-command (:mod:`.plan`, :mod:`.plan_many`, :mod:`.reproduce`,
:mod:`.simulate`, :mod:`.execute`), each with its ``cmd_*`` function and the ``register``
that adds its parser; this module builds the parser and runs :func:`main`. Every failure is one
``error: ...`` line on stderr with the exit status of :data:`EPILOG`, never a traceback.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from typing import NoReturn

from .._core import __version__
from ..exceptions import GraspError
from . import execute, plan, plan_many, reproduce, simulate
from ._common import EXIT_BROKEN_PIPE, EXIT_INPUT, EXIT_INTERNAL, EXIT_INTERRUPTED
from .execute import cmd_execute
from .plan import PLOT_ALL_LIMIT, cmd_plan
from .plan_many import cmd_plan_many
from .reproduce import cmd_reproduce
from .simulate import cmd_simulate

__all__ = ["main", "build_parser", "EPILOG", "cmd_plan", "cmd_plan_many", "cmd_reproduce",
           "cmd_simulate", "cmd_execute", "PLOT_ALL_LIMIT"]


EPILOG = """\
exit status:
  0    success
  1    plan-many: a task file failed; reproduce: a value differs from the seed's
  2    bad input: a bad option or argument, an unreadable or malformed task file, or any
       other graspidx error (GraspError); the message names the argument or key
  3    internal error (a bug in graspidx: please report it; the message names the
       exception type)
  130  interrupted (Ctrl-C)
  141  the output pipe was closed early (e.g. graspidx plan-many DIR --json | head)

Every failure is one line on stderr, "error: ...", never a traceback.
"""


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one ``error:`` line (exit status 2)."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_INPUT, f"error: {self.prog}: {_one_line(message)}\n")


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="graspidx", description="Optimal grasp planning with composite grasp indices.",
        epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"graspidx {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    plan.register(sub)
    plan_many.register(sub)
    reproduce.register(sub)
    simulate.register(sub)
    execute.register(sub)
    h = sub.add_parser("help", help="show the help of graspidx, or of COMMAND")
    h.add_argument("topic", nargs="?", metavar="COMMAND", choices=sorted(sub.choices),
                   help="a command (default: the overview)")
    h.set_defaults(func=lambda args: _help(parser, sub, args.topic))
    return parser


def _help(parser: argparse.ArgumentParser,
          sub: argparse._SubParsersAction[_Parser], topic: str | None) -> int:
    """``graspidx help [COMMAND]``: the overview with the commands, or one command's help."""
    (sub.choices[topic] if topic else parser).print_help()
    return 0


def _fail(message: str) -> None:
    try:
        sys.stderr.write(f"error: {_one_line(message)}\n")
        sys.stderr.flush()
    except (OSError, ValueError):  # stderr itself is gone: nothing left to tell
        pass


def _quiet_stdout() -> None:
    """Points stdout at /dev/null, so that the interpreter's flush at exit cannot raise
    again on a closed pipe."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):
        pass


def main(argv: Sequence[str] | None = None) -> int:
    """Runs the command line; returns its exit status (see :data:`EPILOG`). Never raises
    (but ``SystemExit`` for ``--help`` and usage errors, exit status 0 and 2)."""
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        if args.command is None:  # bare `graspidx`: the overview, with the commands
            parser.print_help()
            return 0
        code = int(args.func(args))
        sys.stdout.flush()  # a closed pipe shows here, not in the interpreter's exit
        return code
    except BrokenPipeError:
        _quiet_stdout()
        return EXIT_BROKEN_PIPE
    except GraspError as exc:
        _fail(f"{type(exc).__name__}: {exc}")
        return EXIT_INPUT
    except KeyboardInterrupt:
        _fail("interrupted")
        return EXIT_INTERRUPTED
    except SystemExit:
        raise
    except RecursionError as exc:
        _fail(f"internal error: RecursionError: {exc} (input nested too deeply?)")
        return EXIT_INTERNAL
    except Exception as exc:  # a bug: one line, never a traceback
        _fail(f"internal error: {type(exc).__name__}: {exc} (please report this as a bug)")
        return EXIT_INTERNAL
