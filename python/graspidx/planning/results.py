"""Results of a plan: the ranked grasps and, with ``keep="all"``, every candidate's values."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ..exceptions import InvalidArgumentError

if TYPE_CHECKING:
    from ..problem.regions import Problem
    from ..problem.tasks import Task

__all__ = ["Grasp", "Result", "plan_result"]


@dataclass(frozen=True, eq=False)
class Grasp:
    """One candidate grasp.

    ``index`` is the flat candidate index (0-based, finger 1 slowest), ``samples`` the
    sample index per finger, ``positions`` the contacts ``(nf, dim)`` in metres, ``raw`` the
    five raw indices, ``normalized`` their normalized values and ``composite`` ``I_G``.
    When the task had classical measures (:mod:`graspidx.measures`), ``measures`` holds
    their raw values and ``measures_normalized`` their normalized ones, by name.
    """

    index: int
    samples: tuple[int, ...]
    positions: np.ndarray
    raw: np.ndarray
    normalized: np.ndarray
    composite: float
    measures: dict[str, float] | None = None
    measures_normalized: dict[str, float] | None = None

    @classmethod
    def _from_native(cls, d: dict[str, Any]) -> Grasp:
        measured = "measures" in d
        return cls(
            index=int(d["index"]),
            samples=tuple(int(s) for s in d["samples"]),
            positions=np.asarray(d["positions"]),
            raw=np.asarray(d["raw"]),
            normalized=np.asarray(d["normalized"]),
            composite=float(d["composite"]),
            measures={n: float(v) for n, v in d["measures"].items()} if measured else None,
            measures_normalized=(
                {n: float(v) for n, v in d["measures_normalized"].items()} if measured else None
            ),
        )

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python form (for JSON)."""
        from ..problem.tasks import INDEX_NAMES

        def clean(v: float) -> float | None:
            return float(v) if np.isfinite(v) else None

        d = {
            "index": self.index,
            "samples": list(self.samples),
            "positions": self.positions.tolist(),
            "raw": {k: clean(v) for k, v in zip(INDEX_NAMES, self.raw, strict=False)},
            "normalized": {k: clean(v) for k, v in zip(INDEX_NAMES, self.normalized, strict=False)},
            "composite": self.composite,
        }
        if self.measures is not None:
            d["measures"] = {k: clean(v) for k, v in self.measures.items()}
        if self.measures_normalized is not None:
            d["measures_normalized"] = {k: clean(v) for k, v in self.measures_normalized.items()}
        return d

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Grasp):
            return NotImplemented
        return (
            self.index == other.index
            and self.samples == other.samples
            and np.array_equal(self.positions, other.positions)
            and np.array_equal(self.raw, other.raw, equal_nan=True)
            and np.array_equal(self.normalized, other.normalized, equal_nan=True)
            and self.composite == other.composite
            and self.measures == other.measures
        )


@dataclass(eq=False)
class Result:
    """The outcome of :func:`graspidx.plan`."""

    problem: Problem
    task: Task
    count: int
    excluded: int
    bounds: np.ndarray
    elapsed: float
    keep: str
    _top: list[Grasp] = field(repr=False)
    #: Every candidate's values (``keep="all"``): ``raw``, ``normalized``, ``composite``
    #: arrays, and with measures the ``measures`` and ``measures_normalized`` dicts of arrays.
    _all: dict[str, Any] | None = field(default=None, repr=False)
    #: Candidates left out because they are not force closure (``require_force_closure``).
    not_force_closure: int = 0
    #: The classical measures evaluated for the composite (empty without measures).
    measure_names: tuple[str, ...] = ()

    @property
    def best(self) -> Grasp:
        """The optimum (ties go to the lowest flat index)."""
        return self._top[0]

    @property
    def scored(self) -> int:
        """Candidates scored: ``count - excluded - not_force_closure``."""
        return self.count - self.excluded - self.not_force_closure

    def top(self, k: int | None = None) -> list[Grasp]:
        """The ``k`` best grasps, best first (all that were kept when ``k`` is None)."""
        if k is None:
            return list(self._top)
        if k < 0:
            raise InvalidArgumentError(f"k must be >= 0, got {k}")
        if k > len(self._top):
            scored = self.count - self.excluded
            if len(self._top) >= scored:
                raise InvalidArgumentError(
                    f"asked for {k} grasps, but only {scored} candidates were scored"
                )
            raise InvalidArgumentError(
                f"only the top {len(self._top)} grasps were kept; plan with top={k} or more"
            )
        return list(self._top[:k])

    def _array(self, name: str) -> Any:
        if self._all is None:
            raise InvalidArgumentError(
                f"result.{name} needs every candidate's values: plan with keep=\"all\""
            )
        return self._all[name]

    @property
    def raw(self) -> np.ndarray:
        """``(count, 5)`` raw indices (``keep="all"``; NaN rows for excluded candidates)."""
        return self._array("raw")

    @property
    def normalized(self) -> np.ndarray:
        """``(count, 5)`` normalized indices (``keep="all"``)."""
        return self._array("normalized")

    @property
    def composite(self) -> np.ndarray:
        """``(count,)`` composite indices (``keep="all"``; NaN for excluded candidates)."""
        return self._array("composite")

    @property
    def measures(self) -> dict[str, np.ndarray]:
        """``name -> (count,)`` raw measure values (``keep="all"`` with measures; NaN for
        excluded candidates)."""
        if self._all is not None and "measures" not in self._all:
            raise InvalidArgumentError("result.measures needs a task with measures")
        return self._array("measures")

    def to_dict(self, top: int | None = None) -> dict[str, Any]:
        """Plain-Python form (for JSON)."""
        from ..problem.tasks import INDEX_NAMES

        grasps = self.top(min(top, len(self._top)) if top is not None else None)
        extra: dict[str, Any] = {}
        if self.measure_names:
            extra = {"measure_weights": self.task.measure_weights,
                     "friction": self.task.friction, "cone_edges": self.task.cone_edges,
                     "torque_scale": self.task.torque_scale,
                     "require_force_closure": self.task.require_force_closure,
                     "not_force_closure": self.not_force_closure}
        return {**extra, **{
            "count": self.count,
            "excluded": self.excluded,
            "elapsed_s": self.elapsed,
            "weights": dict(zip(INDEX_NAMES, self.task.weights, strict=True)),
            "bounds": {
                k: {"min": float(self.bounds[0, i]), "max": float(self.bounds[1, i])}
                for i, k in enumerate(INDEX_NAMES)
            },
            "best": self.best.to_dict(),
            "top": [g.to_dict() for g in grasps],
        }}


def plan_result(problem: Problem, task: Task, out: dict[str, Any], keep: str,
                elapsed: float) -> Result:
    """The :class:`Result` of the dict a native plan returns (``_core.plan`` or
    ``_core.assemble``; with measures it also has ``measure_names`` and the measures)."""
    bounds = np.array(out["bounds"])
    # An index with no finite value over the set (stability of two fingers) has no bounds.
    bounds[:, bounds[0] > bounds[1]] = np.nan
    everything = None
    if keep == "all":
        names = ["raw", "normalized", "composite"]
        if "measure_names" in out:
            names += ["measures", "measures_normalized"]
        everything = {k: out[k] for k in names}
    return Result(
        problem=problem,
        task=task,
        count=int(out["count"]),
        excluded=int(out["excluded"]),
        bounds=bounds,
        elapsed=elapsed,
        keep=keep,
        _top=[Grasp._from_native(d) for d in out["top"]],
        _all=everything,
        not_force_closure=int(out.get("not_force_closure", 0)),
        measure_names=tuple(out.get("measure_names", ())),
    )
