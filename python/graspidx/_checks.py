"""Argument checks shared by :mod:`graspidx` (``plan``, ``evaluate``) and
:mod:`graspidx.distributed`."""

from __future__ import annotations

import numpy as np

from .exceptions import InvalidArgumentError


def _check_int(name: str, value: object, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise InvalidArgumentError(f"{name} must be an int, got {value!r}")
    if value < minimum:
        raise InvalidArgumentError(f"{name} must be at least {minimum}, got {value}")
    return int(value)
