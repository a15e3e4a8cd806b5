"""A dependency-free text progress bar with rate and ETA, for long searches."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from typing import TextIO, TypeAlias

#: A ``progress(done, total)`` callback.
ProgressCallback: TypeAlias = Callable[[int, int], object]


def _si(x: float) -> str:
    for unit, scale in (("G", 1e9), ("M", 1e6), ("k", 1e3)):
        if abs(x) >= scale:
            return f"{x / scale:.2f}{unit}"
    return f"{x:.0f}"


def _clock(s: float) -> str:
    s = max(0, int(round(s)))
    h, rem = divmod(s, 3600)
    m, sec = divmod(rem, 60)
    return f"{h}:{m:02d}:{sec:02d}" if h else f"{m:02d}:{sec:02d}"


def as_progress(progress: object) -> ProgressCallback | None:
    """The callback a ``progress=`` argument asks for: ``True`` a :class:`ProgressBar`,
    ``False`` or ``None`` none, a callable itself; anything else is an error."""
    from .exceptions import InvalidArgumentError

    if progress is True:
        return ProgressBar()
    if progress is False or progress is None:
        return None
    if not callable(progress):
        raise InvalidArgumentError("progress must be a callable progress(done, total) or a bool")
    return progress


class ProgressBar:
    """Callable ``progress(done, total)`` that draws ``[####....] 42% 1.2G/2.0G 9.8M/s ETA 01:23``.

    ``done`` and ``total`` count candidates: a plan reports both of its passes within one
    total of its candidate count (each candidate counts half in each pass).
    """

    def __init__(self, stream: TextIO | None = None, width: int = 30, label: str = "plan") -> None:
        self.stream = stream if stream is not None else sys.stderr
        self.width = width
        self.label = label
        self.start = time.perf_counter()
        self._drawn = False

    def __call__(self, done: int, total: int) -> None:
        elapsed = time.perf_counter() - self.start
        frac = done / total if total else 1.0
        rate = done / elapsed if elapsed > 0 else 0.0
        eta = (total - done) / rate if rate > 0 else float("inf")
        fill = int(self.width * frac)
        bar = "#" * fill + "." * (self.width - fill)
        eta_s = _clock(eta) if eta != float("inf") else "--:--"
        line = (
            f"\r{self.label} [{bar}] {100 * frac:5.1f}% {_si(done)}/{_si(total)} "
            f"{_si(rate)}/s ETA {eta_s}"
        )
        self.stream.write(line)
        if done >= total:
            self.stream.write(f"  done in {_clock(elapsed)}\n")
        self.stream.flush()
        self._drawn = True
