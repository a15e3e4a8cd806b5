"""The core's names of the indices and measures and which way each is better, low in the
layers so that :mod:`graspidx.problem.tasks` can check a task's measures without importing
:mod:`graspidx.measures` (which needs tasks). Every value comes from ``graspidx._core``."""

from __future__ import annotations

from collections.abc import Mapping

from . import _core

__all__ = ["INDEX_NAMES", "MEASURE_NAMES", "DIRECTIONS", "WRENCH_MEASURES"]

#: The raw indices, in their fixed order.
INDEX_NAMES: tuple[str, ...] = tuple(_core.INDEX_NAMES)

#: The classical measures, in their fixed order.
MEASURE_NAMES: tuple[str, ...] = tuple(_core.MEASURE_NAMES)

#: ``"maximize"`` or ``"minimize"`` for every measure and every seed index.
DIRECTIONS: Mapping[str, str] = {
    **dict(zip(INDEX_NAMES, _core.INDEX_DIRECTIONS, strict=True)),
    **dict(zip(MEASURE_NAMES, _core.MEASURE_DIRECTIONS, strict=True)),
}

#: The measures built from the wrench space: they need every contact's normal.
WRENCH_MEASURES: frozenset[str] = frozenset(_core.WRENCH_MEASURES)
