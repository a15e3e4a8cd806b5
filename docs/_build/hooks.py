"""MkDocs hooks of the documentation site.

``<!-- cli-help: plan -->`` on a line of its own is replaced by the output of
``graspidx plan --help`` (``<!-- cli-help -->`` by ``graspidx --help``), so the CLI
reference is the command's own text and cannot drift from it."""

from __future__ import annotations

import re
import subprocess
import sys
from typing import Any

_MARK = re.compile(r"^<!-- cli-help(?::\s*([\w-]+))? -->$", re.M)


def _help(command: str | None) -> str:
    args = [sys.executable, "-m", "graspidx", *([command] if command else []), "--help"]
    out = subprocess.run(args, capture_output=True, text=True, timeout=120,
                         env={"COLUMNS": "96", "PATH": "/usr/bin:/bin"})
    if out.returncode != 0:
        raise RuntimeError(f"{' '.join(args[2:])} failed: {out.stderr.strip()}")
    return f"```text\n$ graspidx {command + ' ' if command else ''}--help\n{out.stdout.rstrip()}\n```"


def on_page_markdown(markdown: str, **kwargs: Any) -> str:
    return _MARK.sub(lambda m: _help(m.group(1)), markdown)
