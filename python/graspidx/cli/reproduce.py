"""``graspidx reproduce``: the seed's Tables 2 and 3 and optima beside graspidx's values."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from ..reproduce import report, run
from ._common import write_json


def cmd_reproduce(args: argparse.Namespace) -> int:
    checks = run()
    if args.json:
        write_json(
            {
                "checks": [
                    {"what": c.what, "seed": c.seed, "graspidx": c.ours, "ok": c.ok} for c in checks
                ],
                "all_ok": all(c.ok for c in checks),
            }
        )
    else:
        sys.stdout.write("graspidx reproduce: the seed's Section 4.1 (Kim et al. 2004)\n")
        sys.stdout.write(report(checks) + "\n")
    return 0 if all(c.ok for c in checks) else 1


def register(sub: Any) -> None:
    """Adds the ``reproduce`` sub-command to the ``graspidx`` parser."""
    r = sub.add_parser("reproduce", help="the seed's Tables 2 and 3 beside graspidx's values")
    r.add_argument("--json", action="store_true", help="machine-readable output")
    r.set_defaults(func=cmd_reproduce)
