"""Tasks: the weights of the composite grasp index, explicit or from a task-based preset."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from .exceptions import InvalidTaskError

__all__ = ["INDEX_NAMES", "PRESETS", "Task"]

#: The raw indices, in their fixed order.
INDEX_NAMES: tuple[str, ...] = (
    "stability",
    "uncertainty",
    "force_ratio",
    "task_isotropy",
    "stiffness_isotropy",
)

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
    """

    weights: tuple[float, ...]
    name: str | None = None

    def __init__(self, weights: Sequence[float], name: str | None = None) -> None:
        try:
            values = tuple(float(w) for w in weights)
        except (TypeError, ValueError) as exc:
            raise InvalidTaskError(f"weights must be {len(INDEX_NAMES)} numbers, got {weights!r}") from exc
        if len(values) != len(INDEX_NAMES):
            raise InvalidTaskError(
                f"weights must have {len(INDEX_NAMES)} values (one per index "
                f"{', '.join(INDEX_NAMES)}), got {len(values)}"
            )
        for k, w in enumerate(values):
            if not math.isfinite(w) or w < 0:
                raise InvalidTaskError(
                    f"weight {k} ({INDEX_NAMES[k]}) must be finite and >= 0, got {w}"
                )
        if all(w == 0 for w in values):
            raise InvalidTaskError("at least one weight must be positive")
        object.__setattr__(self, "weights", values)
        object.__setattr__(self, "name", name)

    @classmethod
    def preset(cls, name: str) -> "Task":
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
        if name not in PRESETS:
            raise InvalidTaskError(f"unknown preset {name!r}; choose one of {', '.join(PRESETS)}")
        return PRESETS[name][1]

    def to_dict(self) -> dict:
        """The ``[task]`` table of a task file."""
        if self.name is not None and self.name in PRESETS and PRESETS[self.name][0] == self.weights:
            return {"preset": self.name}
        return {"weights": list(self.weights)}

    def __reduce__(self):
        return (Task, (self.weights, self.name))
