"""The graspidx exception hierarchy.

Every error graspidx raises on bad input is a :class:`GraspError`. The Rust core's error
variants map one-to-one onto these classes (see ``crates/graspidx-py/src/error.rs``).
"""

from __future__ import annotations

import importlib
from typing import Any

__all__ = [
    "GraspError",
    "InvalidProblemError",
    "InvalidTaskError",
    "TaskFileError",
    "TooManyCandidatesError",
    "ResultTooLargeError",
    "InvalidArgumentError",
    "SimulationError",
    "ResourceLimitError",
    "DistributedError",
    "MissingDependencyError",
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


class ResourceLimitError(GraspError, MemoryError):
    """A call would take more memory, threads or work than a documented limit or the system
    allows (``docs/guarantees.md`` lists the limits); the message names the knob."""


class SimulationError(GraspError):
    """The hand emulator was given bad input or went unstable."""


class DistributedError(GraspError):
    """Planning on a Dask cluster failed: the scheduler cannot be reached, or the chunks'
    results do not add up to the whole candidate range (a lost chunk is never dropped)."""


class MissingDependencyError(GraspError, ImportError):
    """An optional dependency is not installed; the message says what to ``pip install``."""


def import_optional(module: str, who_needs: str, hint: str, package: str | None = None) -> Any:
    """The optional ``module``, or a :class:`MissingDependencyError` saying "``who_needs``
    ``package`` (default ``module``), which is not installed: ``hint``" (e.g. ``"meshes
    need"``, ``"trimesh"``, and what to ``pip install``)."""
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise MissingDependencyError(
            f"{who_needs} {package or module}, which is not installed: {hint}"
        ) from exc


class GraspWarning(UserWarning):
    """Something was fixed up rather than rejected (e.g. normals normalized to unit length)."""
