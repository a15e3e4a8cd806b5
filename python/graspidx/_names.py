"""The names of the classical measures, low in the layers so that :mod:`graspidx.tasks`
can check a task's measures without importing :mod:`graspidx.measures` (which needs tasks)."""

from __future__ import annotations

__all__ = ["MEASURE_NAMES"]

#: The classical measures, in their fixed order.
MEASURE_NAMES: tuple[str, ...] = (
    "force_closure",
    "epsilon_l1",
    "epsilon_linf",
    "gws_volume",
    "min_singular",
    "ellipsoid_volume",
    "polygon_area",
    "centroid_distance",
)
