"""Argument checks shared by :mod:`graspidx` (``plan``, ``evaluate``) and
:mod:`graspidx.planning.distributed`, and the type conversions of every layer above: a wrong *type*
(a string, a float or a bool where an int is wanted, a bool for a number, a string for a
vector) is refused here, naming the argument; the values are the core's to check."""

from __future__ import annotations

import numbers
import reprlib
from typing import Any

import numpy as np

from .exceptions import GraspError, InvalidArgumentError

_REPR = reprlib.Repr()
_REPR.maxlevel, _REPR.maxlist, _REPR.maxstring, _REPR.maxother = 3, 6, 60, 60


def show(value: object) -> str:
    """A short repr of ``value`` for a message (bounded however large or deep it is)."""
    return _REPR.repr(value)


def _check_int(name: str, value: object, minimum: int,
               error: type[GraspError] = InvalidArgumentError) -> int:
    """``value`` as an int (:func:`as_int`) of at least ``minimum``."""
    n = as_int(name, value, error)
    if n < minimum:
        raise error(f"{name} must be at least {minimum}, got {n}")
    return n


def as_int(name: str, value: object, error: type[GraspError] = InvalidArgumentError) -> int:
    """``value`` as an int: an int or a numpy integer, not a bool, a float or a string (its
    range is the core's to check)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise error(f"{name} must be an int, got {show(value)}")
    return int(value)


def as_float(name: str, value: object, error: type[GraspError] = InvalidArgumentError) -> float:
    """``value`` as a float: a real number (numpy's too), not a bool or a string."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise error(f"{name} must be a number, got {show(value)}")
    try:
        return float(value)
    except (OverflowError, ValueError, TypeError) as exc:  # an int too large for a float
        raise error(f"{name} must be a number that fits a float, got {show(value)}") from exc


def as_positive(name: str, value: object,
                error: type[GraspError] = InvalidArgumentError) -> float:
    """``value`` as a finite float (:func:`as_float`) greater than 0."""
    x = as_float(name, value, error)
    if not (np.isfinite(x) and x > 0):
        raise error(f"{name} must be a finite number > 0, got {show(value)}")
    return x


def _has_bool(value: Any, depth: int) -> bool:
    if isinstance(value, (bool, np.bool_)):
        return True
    if depth > 0 and isinstance(value, (list, tuple)):
        return any(_has_bool(v, depth - 1) for v in value)
    return False


def numeric_array(value: object, what: str,
                  error: type[GraspError] = InvalidArgumentError) -> np.ndarray:
    """``value`` as a float array: numbers only (ints, floats, numpy numbers), never a
    string, a bool or anything else that numpy would convert; ``what`` names it."""
    if isinstance(value, (str, bytes)):
        raise error(f"{what} must be an array of numbers, got the string {show(value)}")
    try:
        arr = value if isinstance(value, np.ndarray) else np.asarray(value)
    except (TypeError, ValueError, OverflowError) as exc:
        raise error(f"{what} must be an array of numbers: {exc}") from exc
    kind = arr.dtype.kind
    if kind == "O":
        if not all(isinstance(x, numbers.Real) and not isinstance(x, (bool, np.bool_))
                   for x in arr.flat):
            raise error(f"{what} must be an array of numbers, got {show(value)}")
    elif kind not in "iuf":
        raise error(
            f"{what} must be an array of numbers, got {arr.dtype.name} values: {show(value)}"
        )
    if not isinstance(value, np.ndarray) and _has_bool(value, arr.ndim):
        raise error(f"{what} must be an array of numbers, got a bool in {show(value)}")
    try:
        return arr.astype(float)
    except (TypeError, ValueError, OverflowError) as exc:
        raise error(f"{what} must be an array of numbers that fit a float: {exc}") from exc
