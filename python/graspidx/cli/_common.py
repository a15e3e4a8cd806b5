"""What more than one sub-command needs: a connection to a Dask scheduler, strict JSON
output and the command line's exit codes."""

from __future__ import annotations

import json
import math
import sys
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..exceptions import DistributedError
from ..planning.distributed import _require_dask

#: The exit codes of the ``graspidx`` command (documented in its ``--help``).
EXIT_OK = 0
#: ``plan-many``: a task file failed; ``reproduce``: a value differs from the seed's.
EXIT_FAILED = 1
#: Bad input: a bad option, an unreadable or malformed task file, any ``GraspError``.
EXIT_INPUT = 2
#: An internal error (a bug: please report it); the message names the exception type.
EXIT_INTERNAL = 3
#: The output pipe was closed early (``graspidx ... | head``): 128 + SIGPIPE, as the shell
#: reports a command killed by a broken pipe.
EXIT_BROKEN_PIPE = 141
#: Ctrl-C (SIGINT): 128 + 2.
EXIT_INTERRUPTED = 130


def _connect(address: str, timeout: float = 20.0) -> Any:  # a dask.distributed.Client
    """A Dask client connected to the scheduler at ``address`` (``tcp://host:8786``)."""
    dd = _require_dask()
    try:
        return dd.Client(address, timeout=timeout)
    except (OSError, TimeoutError) as exc:
        raise DistributedError(
            f"cannot connect to the Dask scheduler at {address!r}: {exc}"
        ) from exc


def clean(v: Any) -> Any:
    """JSON-safe: non-finite floats become None, numpy values plain Python, tuples lists."""
    if isinstance(v, dict):
        return {str(k): clean(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [clean(x) for x in v]
    if isinstance(v, np.ndarray):
        return clean(v.tolist())
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (float, np.floating)):
        return float(v) if math.isfinite(v) else None
    if isinstance(v, np.integer):
        return int(v)
    return v


def write_json(doc: Any) -> None:
    """``doc`` on stdout as strict JSON (RFC 8259: ``null`` for NaN and infinities)."""
    sys.stdout.write(json.dumps(clean(doc), indent=2, allow_nan=False) + "\n")


def write_plot_paths(paths: Sequence[object]) -> None:
    """The files a ``--plot DIR`` wrote, one ``plots: ...`` line on stdout after a blank
    line (nothing when there are none)."""
    if paths:
        sys.stdout.write("\nplots: " + ", ".join(str(p) for p in paths) + "\n")


def _int_at_least(minimum: int, text: str) -> int:
    import argparse

    try:
        value = int(text, 10)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer, got {text!r}") from None
    if value < minimum:
        raise argparse.ArgumentTypeError(f"must be an integer >= {minimum}, got {value}")
    return value


def positive_int(text: str) -> int:
    """An argparse ``type``: an integer >= 1."""
    return _int_at_least(1, text)
