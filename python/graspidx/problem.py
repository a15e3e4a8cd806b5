"""Problems: the fingers' feasible grasp regions and how densely to sample them."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Union

import numpy as np

from .exceptions import InvalidProblemError, TooManyCandidatesError

__all__ = ["Segment", "Region", "Problem"]

#: Two contacts closer than this (metres) coincide; such candidates are excluded.
COINCIDENCE_TOLERANCE = 1e-12
#: The most fingers a problem may have.
MAX_FINGERS = 16


def _point(value: object, what: str) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidProblemError(f"{what} must be 2 or 3 numbers, got {value!r}") from exc
    if arr.ndim != 1 or arr.shape[0] not in (2, 3):
        raise InvalidProblemError(f"{what} must be 2 or 3 numbers, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InvalidProblemError(f"{what} has a non-finite coordinate: {arr.tolist()}")
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class Segment:
    """A straight feasible grasp region from ``start`` to ``end`` (metres, object frame).

    Sampled at ``n`` points ``start + (end - start) * j / (n - 1)``, both ends included;
    one sample is the centre.
    """

    start: np.ndarray
    end: np.ndarray

    kind = "segment"

    def __init__(self, start: Sequence[float], end: Sequence[float]) -> None:
        s = _point(start, "segment start")
        e = _point(end, "segment end")
        if s.shape != e.shape:
            raise InvalidProblemError(
                f"segment start and end differ in dimension: {s.shape[0]} vs {e.shape[0]}"
            )
        object.__setattr__(self, "start", s)
        object.__setattr__(self, "end", e)

    @property
    def dim(self) -> int:
        """2 (planar) or 3 (spatial)."""
        return int(self.start.shape[0])

    @property
    def centre(self) -> np.ndarray:
        """The midpoint, metres."""
        return 0.5 * (self.start + self.end)

    @property
    def half_extent(self) -> float:
        """Half the length, metres."""
        return 0.5 * float(np.linalg.norm(self.end - self.start))

    def points(self, n: int) -> np.ndarray:
        """The ``n`` sample points, shape ``(n, dim)``."""
        if n == 1:
            return self.centre[None, :]
        t = np.arange(n, dtype=float) / (n - 1)
        return self.start + (self.end - self.start) * t[:, None]

    def spec(self) -> tuple[str, list[list[float]]]:
        """The form the native core takes."""
        return ("segment", [self.start.tolist(), self.end.tolist()])

    def to_dict(self) -> dict:
        """A plain dict (the TOML form)."""
        return {"kind": "segment", "start": self.start.tolist(), "end": self.end.tolist()}

    def __eq__(self, other: object) -> bool:
        return (
            isinstance(other, Segment)
            and np.array_equal(self.start, other.start)
            and np.array_equal(self.end, other.end)
        )

    def __hash__(self) -> int:
        return hash((tuple(self.start), tuple(self.end)))

    def __repr__(self) -> str:
        return f"Segment(start={self.start.tolist()}, end={self.end.tolist()})"

    def __reduce__(self):
        return (Segment, (self.start.tolist(), self.end.tolist()))


Region = Union[Segment]


class Problem:
    """A grasp-planning problem: one feasible region per finger, each sampled ``samples``
    times (an int for all fingers, or one count per finger).

    ``uncertainty`` chooses the uncertainty index's distance: ``"relative"`` (default,
    ``|p - c| / h``, reproduces the seed's Table 3) or ``"absolute"`` (``|p - c|`` in metres,
    as the seed's eq. 2 prints it).
    """

    def __init__(
        self,
        regions: Sequence[Region],
        samples: int | Sequence[int] = 11,
        uncertainty: str = "relative",
    ) -> None:
        regions = tuple(regions)
        if len(regions) < 2:
            raise InvalidProblemError(
                f"a grasp needs at least 2 regions (fingers), got {len(regions)}"
            )
        if len(regions) > MAX_FINGERS:
            raise InvalidProblemError(
                f"at most {MAX_FINGERS} fingers are supported, got {len(regions)}"
            )
        for i, r in enumerate(regions):
            if not isinstance(r, Segment):
                raise InvalidProblemError(
                    f"region {i} must be a graspidx region (Segment), got {type(r).__name__}"
                )
        dims = {r.dim for r in regions}
        if len(dims) != 1:
            kinds = ", ".join(f"region {i}: {r.dim}-D" for i, r in enumerate(regions))
            raise InvalidProblemError(f"regions mix 2-D and 3-D coordinates ({kinds})")
        counts = self._counts(samples, len(regions))
        for i, (r, n) in enumerate(zip(regions, counts)):
            if n > 1 and r.half_extent == 0.0:
                raise InvalidProblemError(
                    f"region {i}: zero-length segment at {r.start.tolist()} cannot hold "
                    f"{n} distinct samples"
                )
        if uncertainty not in ("relative", "absolute"):
            raise InvalidProblemError(
                f'uncertainty must be "relative" or "absolute", got {uncertainty!r}'
            )
        total = math.prod(counts)
        if total >= 2**64:
            raise TooManyCandidatesError(
                f"the product of the sample counts {list(counts)} is {total}, "
                "which overflows 64 bits"
            )
        self._regions = regions
        self._samples = counts
        self._dim = dims.pop()
        self._uncertainty = uncertainty

    @staticmethod
    def _counts(samples: int | Sequence[int], nf: int) -> tuple[int, ...]:
        if isinstance(samples, (int, np.integer)) and not isinstance(samples, bool):
            counts: tuple = (int(samples),) * nf
        else:
            try:
                counts = tuple(samples)  # type: ignore[arg-type]
            except TypeError as exc:
                raise InvalidProblemError(
                    f"samples must be an int or one int per region, got {samples!r}"
                ) from exc
            if len(counts) != nf:
                raise InvalidProblemError(
                    f"samples must have one count per region: {nf} regions, "
                    f"{len(counts)} counts"
                )
        for i, n in enumerate(counts):
            if isinstance(n, bool) or not isinstance(n, (int, np.integer)):
                raise InvalidProblemError(f"samples[{i}] must be an int, got {n!r}")
            if n < 1:
                raise InvalidProblemError(f"samples[{i}] must be at least 1, got {n}")
        return tuple(int(n) for n in counts)

    @property
    def regions(self) -> tuple[Region, ...]:
        """The regions, one per finger."""
        return self._regions

    @property
    def samples(self) -> tuple[int, ...]:
        """Samples per finger."""
        return self._samples

    @property
    def dim(self) -> int:
        """2 (planar) or 3 (spatial)."""
        return self._dim

    @property
    def fingers(self) -> int:
        """Number of fingers."""
        return len(self._regions)

    @property
    def uncertainty(self) -> str:
        """``"relative"`` or ``"absolute"``."""
        return self._uncertainty

    @property
    def count(self) -> int:
        """Number of candidates (the product of the sample counts)."""
        return math.prod(self._samples)

    def sample_points(self) -> list[np.ndarray]:
        """Each finger's sample points, shapes ``(n_i, dim)``."""
        return [r.points(n) for r, n in zip(self._regions, self._samples)]

    def positions_of(self, index: int) -> np.ndarray:
        """Contact positions ``(nf, dim)`` of flat candidate ``index`` (finger 1 slowest)."""
        if not 0 <= index < self.count:
            raise InvalidProblemError(f"candidate index {index} outside 0..{self.count - 1}")
        digits = []
        for n in reversed(self._samples):
            digits.append(index % n)
            index //= n
        digits.reverse()
        pts = self.sample_points()
        return np.array([pts[f][d] for f, d in enumerate(digits)])

    def _native(self) -> tuple[int, list, list[int], str]:
        return (self._dim, [r.spec() for r in self._regions], list(self._samples),
                self._uncertainty)

    def to_dict(self) -> dict:
        """A plain dict (the ``[problem]`` table of a task file)."""
        return {
            "samples": list(self._samples),
            "uncertainty": self._uncertainty,
            "regions": [r.to_dict() for r in self._regions],
        }

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Problem) and self.to_dict() == other.to_dict()

    def __repr__(self) -> str:
        return (
            f"Problem(regions={list(self._regions)!r}, samples={list(self._samples)}, "
            f"uncertainty={self._uncertainty!r})"
        )

    def __reduce__(self):
        return (Problem, (list(self._regions), list(self._samples), self._uncertainty))
