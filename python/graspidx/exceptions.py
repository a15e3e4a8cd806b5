"""The graspidx exception hierarchy.

Every error graspidx raises on bad input is a :class:`GraspError`. The Rust core's error
variants map one-to-one onto these classes (see ``crates/graspidx-py/src/error.rs``).
"""

from __future__ import annotations

__all__ = [
    "GraspError",
    "InvalidProblemError",
    "InvalidTaskError",
    "TaskFileError",
    "TooManyCandidatesError",
    "ResultTooLargeError",
    "InvalidArgumentError",
    "SimulationError",
]


class GraspError(Exception):
    """Base class of every graspidx error."""


class InvalidProblemError(GraspError, ValueError):
    """The grasp problem (regions, samples, positions) is malformed or degenerate."""


class InvalidTaskError(GraspError, ValueError):
    """The task (weights, preset) is malformed."""


class TaskFileError(InvalidTaskError):
    """A task file (TOML) is malformed; the message names the offending key."""


class TooManyCandidatesError(InvalidProblemError):
    """The number of candidates does not fit a 64-bit index."""


class ResultTooLargeError(GraspError, MemoryError):
    """``keep="all"`` would need more memory than is available or allowed."""


class InvalidArgumentError(GraspError, ValueError):
    """An option is out of range (``top``, ``threads``, ``keep``, ...)."""


class SimulationError(GraspError):
    """The hand emulator was given bad input or went unstable."""
