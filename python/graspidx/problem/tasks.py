"""Tasks: the weights of the composite grasp index, explicit or from a task-based preset."""

from __future__ import annotations

import numbers
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from .. import _core
from .._checks import as_float, show
from .._names import INDEX_NAMES, MEASURE_NAMES
from ..exceptions import InvalidTaskError

try:  # numpy booleans are accepted for require_force_closure
    import numpy as _np

    np_bool: type = _np.bool_
except ImportError:  # pragma: no cover
    np_bool = bool

__all__ = ["INDEX_NAMES", "PRESETS", "Task"]


STRONG, MEDIUM, WEAK, UNUSED = 6.0, 3.0, 1.0, 0.0

#: Task presets after the seed's Table 5 (strong 6.0, medium 3.0, weak 1.0, a dash is 0.0:
#: not used). The seed's marks were lost from its text, so these are graspidx's own choice,
#: built from the seed's reasoning for each control mode; each entry says why.
PRESETS: Mapping[str, tuple[tuple[float, ...], str]] = {
    "equal": (
        (1.0, 1.0, 1.0, 1.0, 1.0),
        "every index counts the same (the seed's Table 4 baseline)",
    ),
    "peg_in_hole": (
        (1.0, 1.5, 1.0, 1.0, 1.0),
        "the seed's Section 4.1: uncertainty weighted up for a precise insertion",
    ),
    "trajectory": (
        (MEDIUM, STRONG, WEAK, STRONG, WEAK),
        "trajectory control wants precision and dexterity: insensitivity to position errors "
        "(uncertainty) and uniform velocity transmission (task isotropy) strong; a balanced "
        "polygon (stability) medium; force transmission and stiffness shape weak",
    ),
    "force": (
        (STRONG, WEAK, STRONG, UNUSED, MEDIUM),
        "force control wants force transmission and a firm grasp: the force transmission "
        "ratio and stability strong, an even stiffness medium, contact precision weak, and "
        "velocity isotropy is not used (the object barely moves)",
    ),
    "hybrid": (
        (MEDIUM, MEDIUM, MEDIUM, MEDIUM, STRONG),
        "hybrid position/force control wants compliance and balance: stiffness-mapping "
        "isotropy strong (the compliance controller shapes K_o), every other index medium",
    ),
}


@dataclass(frozen=True)
class Task:
    """Weights ``w_k >= 0`` of the composite ``I_G = min_k Itilde_k ** w_k`` (seed eq. 21),
    one per index in :data:`INDEX_NAMES` order. ``w_k = 0`` leaves index ``k`` out.

    ``measures`` adds classical grasp quality measures to the composite, by name with a
    weight (``{"epsilon_l1": 2.0}``; names in :data:`graspidx.measures.MEASURE_NAMES`),
    normalized like the indices (docs/model.md section 6; larger is better except for
    ``centroid_distance``). ``friction`` (>= 0), ``cone_edges`` (>= 3, spatial) and
    ``torque_scale`` (1/m, ``None``: 1 / the largest distance from ``O_o`` to a region) set
    up the linearized friction cones; ``require_force_closure`` excludes the candidates that
    are not force closure. With measures the five weights may all be 0.
    """

    weights: tuple[float, ...]
    name: str | None = None
    measures: tuple[tuple[str, float], ...] = ()
    friction: float = 0.5
    cone_edges: int = 8
    torque_scale: float | None = None
    require_force_closure: bool = False
    #: The core's task (built and checked once, in ``__init__``).
    _native_task: _core.Task = field(init=False, repr=False, compare=False)

    def __init__(
        self,
        weights: Sequence[float],
        name: str | None = None,
        measures: Mapping[str, float] | None = None,
        friction: float = 0.5,
        cone_edges: int = 8,
        torque_scale: float | None = None,
        require_force_closure: bool = False,
    ) -> None:
        # Types are converted here; every value is checked by the core, which builds the
        # task once (graspcore::measures::MeasuredTask).
        values = _weights(weights)
        if name is not None and not isinstance(name, str):
            raise InvalidTaskError(f"name must be a string or None, got {show(name)}")
        pairs = _measure_pairs(measures)
        friction = as_float("friction", friction, InvalidTaskError)
        if (isinstance(cone_edges, bool) or not isinstance(cone_edges, numbers.Integral)
                or not 0 <= cone_edges < 2**63):
            raise InvalidTaskError(f"cone_edges must be an integer >= 3, got {cone_edges!r}")
        scale = (None if torque_scale is None
                 else as_float("torque_scale", torque_scale, InvalidTaskError))
        if isinstance(require_force_closure, np_bool):
            require_force_closure = bool(require_force_closure)
        if not isinstance(require_force_closure, bool):
            raise InvalidTaskError(
                f"require_force_closure must be True or False, got {require_force_closure!r}"
            )
        native = _core.Task(list(values), list(pairs), friction, int(cone_edges), scale,
                            require_force_closure)
        object.__setattr__(self, "weights", values)
        object.__setattr__(self, "name", name)
        object.__setattr__(self, "measures", pairs)
        object.__setattr__(self, "friction", friction)
        object.__setattr__(self, "cone_edges", int(cone_edges))
        object.__setattr__(self, "torque_scale", scale)
        object.__setattr__(self, "require_force_closure", require_force_closure)
        object.__setattr__(self, "_native_task", native)

    def _native(self) -> _core.Task:
        """The core's task, validated once when this one was built: what the native calls
        take."""
        return self._native_task

    @property
    def measure_weights(self) -> dict[str, float]:
        """The measures in the composite, name -> weight (zero weights included)."""
        return dict(self.measures)

    @property
    def uses_measures(self) -> bool:
        """Whether planning needs the classical measures (a measure weighted, or force
        closure required)."""
        return bool(self.measures) or self.require_force_closure

    @classmethod
    def preset(cls, name: str) -> Task:
        """A task-based preset: ``"equal"``, ``"peg_in_hole"``, ``"trajectory"``,
        ``"force"`` or ``"hybrid"`` (see :data:`PRESETS` for the reasoning of each)."""
        try:
            weights, _ = PRESETS[name]
        except (KeyError, TypeError):
            raise InvalidTaskError(
                f"unknown preset {name!r}; choose one of {', '.join(PRESETS)}"
            ) from None
        return cls(weights, name=name)

    @staticmethod
    def describe(name: str) -> str:
        """Why a preset has its weights."""
        if not isinstance(name, str) or name not in PRESETS:
            raise InvalidTaskError(
                f"unknown preset {show(name)}; choose one of {', '.join(PRESETS)}"
            )
        return PRESETS[name][1]

    def to_dict(self) -> dict:
        """The ``[task]`` table of a task file."""
        if self.name is not None and self.name in PRESETS and PRESETS[self.name][0] == self.weights:
            d: dict = {"preset": self.name}
        else:
            d = {"weights": list(self.weights)}
        if self.measures:
            d["measures"] = dict(self.measures)
        if self.friction != 0.5:
            d["friction"] = self.friction
        if self.cone_edges != 8:
            d["cone_edges"] = self.cone_edges
        if self.torque_scale is not None:
            d["torque_scale"] = self.torque_scale
        if self.require_force_closure:
            d["require_force_closure"] = True
        return d

    def __reduce__(self) -> tuple[Any, ...]:
        return (Task, (self.weights, self.name, dict(self.measures), self.friction,
                       self.cone_edges, self.torque_scale, self.require_force_closure))


def _weights(weights: object) -> tuple[float, ...]:
    """The five index weights as floats: a sequence of real numbers (not a string, a bool or
    a mapping); how many and their values are the core's to check."""
    bad = InvalidTaskError(f"weights must be {len(INDEX_NAMES)} numbers, got {show(weights)}")
    if isinstance(weights, (str, bytes, Mapping)):
        raise bad
    try:
        items = list(weights)  # type: ignore[call-overload]
    except TypeError:
        raise bad from None
    for w in items:
        if isinstance(w, (bool, np_bool)) or not isinstance(w, numbers.Real):
            raise bad
    return tuple(float(w) for w in items)


def _measure_pairs(measures: Mapping[str, float] | None) -> tuple[tuple[str, float], ...]:
    """``(name, weight)`` pairs in :data:`MEASURE_NAMES` order (unknown names last, for the
    core to refuse)."""
    if measures is None:
        return ()
    if not isinstance(measures, Mapping):
        raise InvalidTaskError(
            f"measures must be a mapping of measure name to weight, got {type(measures).__name__}"
        )
    pairs = []
    for name, w in measures.items():
        if not isinstance(name, str):
            raise InvalidTaskError(f"measure names must be strings, got {name!r}")
        pairs.append((name, as_float(f"the weight of measure {name}", w, InvalidTaskError)))
    order = {n: i for i, n in enumerate(MEASURE_NAMES)}
    return tuple(sorted(pairs, key=lambda p: order.get(p[0], len(order))))
