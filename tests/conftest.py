"""Session hooks of the test suite."""

from __future__ import annotations

import sys
from typing import Any


def pytest_terminal_summary(terminalreporter: Any) -> None:
    """Reports the worst differences graspidx vs the oracle that ``test_oracle.py`` saw (a
    report, not a test: the tests themselves assert the tolerances)."""
    worst = getattr(sys.modules.get("test_oracle"), "WORST", None)
    if not worst:
        return
    tr = terminalreporter
    tr.section("worst differences graspidx vs oracle")
    tr.write_line("raw: relative; norm/composite: absolute; SI_in_eps_cond: "
                  "(rel diff / (eps cond B), cond B, rel diff)")
    for key, val in worst.items():
        tr.write_line(f"  {key:32s} {val if isinstance(val, (tuple, int)) else f'{val:.3e}'}")
