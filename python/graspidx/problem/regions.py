"""Problems: the fingers' feasible grasp regions and how densely to sample them."""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING, Any, TypeAlias, cast

import numpy as np
import numpy.typing as npt

from .. import _core
from .._checks import as_float, as_int, numeric_array, show
from ..exceptions import GraspWarning, InvalidProblemError

if TYPE_CHECKING:
    from .mesh import Mesh

__all__ = ["Segment", "Polyline", "Patch", "Points", "CylinderPatch", "Region", "Problem",
           "CONTACT_MODELS"]

#: Two contacts closer than this (metres) coincide; such candidates are excluded.
COINCIDENCE_TOLERANCE: float = _core.COINCIDENCE_TOLERANCE
#: The most fingers a problem may have.
MAX_FINGERS: int = _core.MAX_FINGERS

#: A region as the native core takes it: its kind's name and its parameters by name (the
#: ``RegionSpec`` of ``graspidx._core``; ``_core.REGION_KINDS`` lists the kinds).
RegionSpec: TypeAlias = tuple[str, dict[str, Any]]

#: Every region kind of the core's registry: name -> its ``doc``, ``spatial_only``, ``form``
#: (``"curve"``, ``"surface"`` or ``"set"``) and ``parameters`` (each a dict of ``name``,
#: ``shape``, ``required``, ``with`` (given together with), ``doc`` and ``choices``). Task
#: files read and write regions by it.
REGION_KINDS: dict[str, dict[str, Any]] = _core.REGION_KINDS

def _point(value: object, what: str) -> np.ndarray:
    arr = numeric_array(value, what, InvalidProblemError)
    if arr.ndim != 1 or arr.shape[0] not in (2, 3):
        raise InvalidProblemError(f"{what} must be 2 or 3 numbers, got shape {arr.shape}")
    arr.setflags(write=False)
    return arr


def _normal(value: object, what: str, dim: int | None = None) -> np.ndarray:
    arr = _point(value, what)
    if dim is not None and arr.shape[0] != dim:
        raise InvalidProblemError(f"{what} has {arr.shape[0]} coordinates, expected {dim}")
    return arr


def _points(value: object, what: str) -> np.ndarray:
    arr = np.array(numeric_array(value, what, InvalidProblemError))
    if arr.ndim != 2 or arr.shape[1] not in (2, 3) or arr.shape[0] == 0:
        raise InvalidProblemError(
            f"{what} must have shape (k, 2) or (k, 3) with k >= 1, got {arr.shape}"
        )
    arr.setflags(write=False)
    return arr


class _Region:
    """What every region kind shares: its kind's name in the core's registry
    (:data:`REGION_KINDS`), its parameters by name (:meth:`params`: what the core builds it
    from and a task file writes), sampling through the core (so Python and Rust agree to the
    bit), and how it is drawn (:meth:`outline`, :meth:`drawing`). A subclass names its
    ``kind`` and is registered under it (:data:`REGION_CLASSES`); its constructor takes the
    kind's parameters as keywords."""

    kind: str

    #: For a region made on a mesh (:meth:`Mesh.patch <graspidx.Mesh.patch>`, a section's
    #: :meth:`Outline.part <graspidx.Outline.part>`, a task file's mesh region): the mesh and
    #: the task-file table that makes the region again on it (what
    #: :func:`graspidx.problem.taskfile.dumps` writes); None otherwise. Not part of the
    #: region's value: ``==`` and pickling leave it out.
    made_on: tuple[Mesh, dict[str, Any]] | None = None

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if "kind" not in cls.__dict__:
            return  # a subclass of a kind's class, not a kind of its own
        if cls.kind not in REGION_KINDS:
            raise TypeError(f"{cls.__name__}: {cls.kind!r} is not a region kind of the core")
        REGION_CLASSES[cls.kind] = cls

    @property
    def dim(self) -> int:
        """2 (planar) or 3 (spatial)."""
        raise NotImplementedError

    def params(self) -> dict[str, Any]:
        """The kind's parameters as plain values (lists, floats, strings; None: not given),
        in the registry's order: what :meth:`spec` sends and :meth:`to_dict` writes."""
        raise NotImplementedError

    def spec(self) -> RegionSpec:
        """The form the native core takes: the kind and its parameters."""
        return (self.kind, self.params())

    def points(self, n: int) -> np.ndarray:
        """The samples of this region with sampling parameter ``n``, shape ``(k, dim)``."""
        return _core.sample_region(self.dim, self.spec(), as_int("n", n, InvalidProblemError))[0]

    def normals(self, n: int) -> np.ndarray | None:
        """The inward unit normal at each sample, or None where the region has none."""
        return _core.sample_region(self.dim, self.spec(), as_int("n", n, InvalidProblemError))[1]

    def sample_count(self, n: int) -> int:
        """How many samples the region has with sampling parameter ``n`` (the core's count)."""
        return _core.region_sample_count(self.dim, self.spec(),
                                         as_int("n", n, InvalidProblemError))

    def outline(self) -> np.ndarray | None:
        """Points ``(k, dim)`` that trace the region (a curve's own points, a patch's edge),
        or None when it has no outline (a point set)."""
        return None

    def drawing(self) -> tuple[np.ndarray, str]:
        """Points that draw the region and how: a curve as the line of its :meth:`outline`
        (``"line"``), anything else as its samples at ``n = 64`` (``"points"``)."""
        outline = self.outline()
        if REGION_KINDS[self.kind]["form"] == "curve" and outline is not None:
            return outline, "line"
        return np.asarray(self.points(64), float), "points"

    def to_dict(self) -> dict[str, Any]:
        """A plain dict (the TOML form): ``kind`` and the parameters given."""
        d: dict[str, Any] = {"kind": self.kind}
        d.update((k, v) for k, v in self.params().items() if v is not None)
        return d

    def __eq__(self, other: object) -> bool:
        return (type(self) is type(other) and isinstance(other, _Region)
                and self.to_dict() == other.to_dict())

    def __hash__(self) -> int:
        return hash(repr(self.to_dict()))

    def __reduce__(self) -> tuple[Any, ...]:
        return (region_from_params, (self.kind, self.params()))


#: The region class of each kind (filled as the classes are defined).
REGION_CLASSES: dict[str, type[_Region]] = {}


def region_from_params(kind: str, params: dict[str, Any]) -> Region:
    """The region of kind ``kind`` (a name of :data:`REGION_KINDS`) from its parameters by
    name (None: not given)."""
    cls = REGION_CLASSES[kind]
    return cast("Region", cls(**{k: v for k, v in params.items() if v is not None}))


class Segment(_Region):
    """A straight feasible grasp region from ``start`` to ``end`` (metres, object frame).

    Sampled at ``n`` points ``start + (end - start) * j / (n - 1)``, both ends included; one
    sample is the centre. ``normal`` is the inward unit contact normal; by default a planar
    segment takes the perpendicular on the side of the origin ``O_o`` (inside the object) and
    a spatial segment has none (give one when a contact model or measure needs it).
    """

    kind = "segment"

    def __init__(self, start: Sequence[float], end: Sequence[float],
                 normal: Sequence[float] | None = None) -> None:
        s = _point(start, "segment start")
        e = _point(end, "segment end")
        if s.shape != e.shape:
            raise InvalidProblemError(
                f"segment start and end differ in dimension: {s.shape[0]} vs {e.shape[0]}"
            )
        self.start = s
        self.end = e
        self.normal = None if normal is None else _normal(normal, "segment normal", s.shape[0])
        _core.check_region(self.dim, self.spec())

    @property
    def dim(self) -> int:
        return int(self.start.shape[0])

    @property
    def centre(self) -> np.ndarray:
        """The midpoint, metres."""
        return 0.5 * (self.start + self.end)

    @property
    def half_extent(self) -> float:
        """Half the length, metres."""
        return 0.5 * float(np.linalg.norm(self.end - self.start))

    def params(self) -> dict[str, Any]:
        return {"start": self.start.tolist(), "end": self.end.tolist(),
                "normal": None if self.normal is None else self.normal.tolist()}

    def outline(self) -> np.ndarray:
        return np.vstack([self.start, self.end]).astype(float)

    def __repr__(self) -> str:
        extra = "" if self.normal is None else f", normal={self.normal.tolist()}"
        return f"Segment(start={self.start.tolist()}, end={self.end.tolist()}{extra})"


class Polyline(_Region):
    """A region along a polyline through ``points`` (k >= 2 vertices, no repeats), sampled
    evenly by arc length, both ends included. Its centre is the arc-length midpoint, its
    half-extent the largest distance from there to a vertex. In the plane each sample's
    normal is its edge's perpendicular on the side of the origin."""

    kind = "polyline"

    def __init__(self, points: Sequence[Sequence[float]]) -> None:
        self.vertices = _points(points, "polyline points")
        _core.check_region(self.dim, self.spec())

    @property
    def dim(self) -> int:
        return int(self.vertices.shape[1])

    def params(self) -> dict[str, Any]:
        return {"points": self.vertices.tolist()}

    def outline(self) -> np.ndarray:
        return np.asarray(self.vertices, float)

    def __repr__(self) -> str:
        return f"Polyline({self.vertices.tolist()})"


class Patch(_Region):
    """A flat patch of a face (spatial): the rectangle ``centre + a u + b v`` (``a, b`` in
    [-1, 1], ``u`` and ``v`` perpendicular half-axes) sampled on an ``n x n`` grid, or the disc
    of radius ``|u|`` in the plane of ``u, v`` sampled at its centre and on ``n - 1`` rings of
    ``6 k`` points. The normal defaults to the plane normal on the side of the origin.
    """

    kind = "patch"

    def __init__(self, centre: Sequence[float], u: Sequence[float], v: Sequence[float],
                 shape: str = "rectangle", normal: Sequence[float] | None = None) -> None:
        c, uu, vv = (_point(centre, "patch centre"), _point(u, "patch axis u"),
                     _point(v, "patch axis v"))
        if c.shape[0] != 3 or uu.shape[0] != 3 or vv.shape[0] != 3:
            raise InvalidProblemError("a patch is spatial: centre, u and v need 3 coordinates")
        if not isinstance(shape, str) or shape not in ("rectangle", "disc"):
            raise InvalidProblemError(f'patch shape must be "rectangle" or "disc", got {shape!r}')
        self.centre, self.u, self.v, self.shape = c, uu, vv, shape
        self.normal = None if normal is None else _normal(normal, "patch normal", 3)
        _core.check_region(self.dim, self.spec())

    @classmethod
    def rectangle(cls, centre: Sequence[float], u: Sequence[float], v: Sequence[float],
                  normal: Sequence[float] | None = None) -> Patch:
        """A rectangle with half-axes ``u`` and ``v``."""
        return cls(centre, u, v, "rectangle", normal)

    @classmethod
    def disc(cls, centre: Sequence[float], u: Sequence[float], v: Sequence[float],
             normal: Sequence[float] | None = None) -> Patch:
        """A disc of radius ``|u|`` in the plane of ``u`` and ``v``."""
        return cls(centre, u, v, "disc", normal)

    @property
    def dim(self) -> int:
        return 3

    def params(self) -> dict[str, Any]:
        return {"shape": self.shape, "centre": self.centre.tolist(), "u": self.u.tolist(),
                "v": self.v.tolist(),
                "normal": None if self.normal is None else self.normal.tolist()}

    def outline(self) -> np.ndarray:
        """The rectangle's edge (closed), or the disc's circle (49 points, closed)."""
        c, u, v = (np.asarray(a, float) for a in (self.centre, self.u, self.v))
        if self.shape == "disc":
            t = np.linspace(0.0, 2 * math.pi, 49)
            r = float(np.linalg.norm(u))
            vv = v / (np.linalg.norm(v) or 1.0) * r
            return c + np.cos(t)[:, None] * u + np.sin(t)[:, None] * vv
        return np.array([c - u - v, c + u - v, c + u + v, c - u + v, c - u - v])

    def __repr__(self) -> str:
        return (f"Patch(centre={self.centre.tolist()}, u={self.u.tolist()}, v={self.v.tolist()}, "
                f"shape={self.shape!r})")


class Points(_Region):
    """An explicit set of candidate contact points ``(k, dim)`` (e.g. sampled from a mesh),
    with optional inward normals ``(k, dim)``. Every point is a sample, whatever the
    problem's sample count. Normals that are not unit length are normalized with a
    :class:`GraspWarning`; a zero normal is an error.

    ``centre`` and ``half_extent`` (both or neither) set the region's centre ``c_i`` and
    half-extent ``h_i`` for the uncertainty index (a mesh patch: the surface point it grew
    from and its radius); without them they are the points' centroid and the largest
    distance from it."""

    kind = "points"

    def __init__(
        self,
        points: npt.ArrayLike,
        normals: npt.ArrayLike | None = None,
        *,
        centre: npt.ArrayLike | None = None,
        half_extent: float | None = None,
    ) -> None:
        pts = _points(points, "points")
        self.coords = pts
        self.normal_vectors = None
        if normals is not None:
            ns = _points(normals, "normals")
            if ns.shape != pts.shape:
                raise InvalidProblemError(
                    f"a point set has {pts.shape[0]} points of dimension {pts.shape[1]} but "
                    f"normals of shape {ns.shape}"
                )
            lengths = np.linalg.norm(ns, axis=1)
            if np.any(lengths == 0):
                raise InvalidProblemError(
                    f"normal {int(np.argmax(lengths == 0))} is the zero vector"
                )
            if np.any(np.abs(lengths - 1.0) > 1e-9):
                bad = int(np.count_nonzero(np.abs(lengths - 1.0) > 1e-9))
                warnings.warn(f"{bad} of {len(lengths)} normals were not unit vectors and were "
                              "normalized", GraspWarning, stacklevel=2)
                ns = ns / lengths[:, None]
                ns.setflags(write=False)
            self.normal_vectors = ns
        self.reference: tuple[np.ndarray, float] | None = None
        if (centre is None) != (half_extent is None):
            raise InvalidProblemError(
                "a point set takes centre and half_extent together (or neither), got "
                f"centre={show(centre)}, half_extent={show(half_extent)}"
            )
        if centre is not None:
            c = _normal(centre, "centre", self.dim)
            h = as_float("half_extent", half_extent, InvalidProblemError)
            self.reference = (c, h)
        _core.check_region(self.dim, self.spec())

    @property
    def dim(self) -> int:
        return int(self.coords.shape[1])

    @property
    def centre(self) -> np.ndarray:
        """The centre ``c_i`` of the uncertainty index: the given one, else the centroid."""
        if self.reference is not None:
            return self.reference[0]
        return np.asarray(self.coords.mean(axis=0))

    @property
    def half_extent(self) -> float:
        """The half-extent ``h_i``: the given one, else the largest distance from the
        centroid, metres."""
        if self.reference is not None:
            return self.reference[1]
        return float(np.linalg.norm(self.coords - self.centre, axis=1).max())

    def params(self) -> dict[str, Any]:
        ref = self.reference
        return {"points": self.coords.tolist(),
                "normals": None if self.normal_vectors is None else self.normal_vectors.tolist(),
                "centre": None if ref is None else ref[0].tolist(),
                "half_extent": None if ref is None else ref[1]}

    def __repr__(self) -> str:
        return f"Points({self.coords.shape[0]} points)"


class CylinderPatch(_Region):
    """Part of a cylinder's side (spatial): a can, a bottle, a handle. The points
    ``centre + t a + radius (cos(phi) e1 + sin(phi) e2)``, ``|t| <= height / 2`` along the
    unit axis ``a``, ``|phi| <= span / 2`` (degrees, in (0, 360]) around it from ``e1``, the
    ``facing`` direction made perpendicular to the axis (default: x, or y for an axis near
    x), ``e2 = a x e1``. Sampled on ``along`` rings (ends included) of ``around`` points
    (a partial span: its edges included; the whole turn: no repeated seam), row-major along,
    then around; ``along`` and ``around`` default to the problem's sample count ``n``.
    The normals point to the axis (into the object, for a grasp from outside); the
    uncertainty index's centre is the patch's centroid on the axis side of ``e1``.
    """

    kind = "cylinder_patch"

    def __init__(self, centre: Sequence[float], axis: Sequence[float], radius: float,
                 height: float, span: float = 360.0, facing: Sequence[float] | None = None,
                 along: int | None = None, around: int | None = None) -> None:
        self.centre = _normal(centre, "cylinder patch centre", 3)
        self.axis = _normal(axis, "cylinder patch axis", 3)
        self.radius = as_float("radius", radius, InvalidProblemError)
        self.height = as_float("height", height, InvalidProblemError)
        self.span = as_float("span", span, InvalidProblemError)
        self.facing = None if facing is None else _normal(facing, "cylinder patch facing", 3)
        self.along = None if along is None else as_int("along", along, InvalidProblemError)
        self.around = None if around is None else as_int("around", around, InvalidProblemError)
        _core.check_region(self.dim, self.spec())

    @property
    def dim(self) -> int:
        return 3

    def params(self) -> dict[str, Any]:
        return {"centre": self.centre.tolist(), "axis": self.axis.tolist(),
                "radius": self.radius, "height": self.height, "span": self.span,
                "facing": None if self.facing is None else self.facing.tolist(),
                "along": self.along, "around": self.around}

    def outline(self) -> np.ndarray:
        """The bottom rim, the top rim back and the first point again (closed): the core's
        samples of the same patch on 2 rings of 49 points."""
        rims = region_from_params(self.kind, self.params() | {"along": 2, "around": 49}).points(1)
        bottom, top = rims[:49], rims[49:]
        return np.vstack([bottom, top[::-1], bottom[:1]])

    def __repr__(self) -> str:
        return (f"CylinderPatch(centre={self.centre.tolist()}, axis={self.axis.tolist()}, "
                f"radius={self.radius}, height={self.height}, span={self.span})")


def _points_from(points: Any, normals: Any, centre: Any = None,
                 half_extent: Any = None) -> Points:
    """Unpickles a :class:`Points` pickled before regions pickled by their parameters."""
    return Points(points, normals, centre=centre, half_extent=half_extent)


Region: TypeAlias = Segment | Polyline | Patch | Points | CylinderPatch
REGION_TYPES = tuple(REGION_CLASSES.values())
CONTACT_MODELS = ("point_friction", "frictionless", "soft_finger")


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
        contact: str = "point_friction",
    ) -> None:
        if isinstance(regions, (str, bytes)) or isinstance(regions, REGION_TYPES):
            raise InvalidProblemError(
                f"regions must be a sequence of graspidx regions, got {show(regions)}"
            )
        try:
            regions = tuple(regions)
        except TypeError:
            raise InvalidProblemError(
                f"regions must be a sequence of graspidx regions, got {show(regions)}"
            ) from None
        for i, r in enumerate(regions):
            if not isinstance(r, REGION_TYPES):
                names = [c.__name__ for c in REGION_TYPES]
                raise InvalidProblemError(
                    f"region {i} must be a graspidx region ({', '.join(names[:-1])} or "
                    f"{names[-1]}), got {type(r).__name__}"
                )
        dims = {r.dim for r in regions}
        if len(dims) > 1:
            kinds = ", ".join(f"region {i}: {r.dim}-D" for i, r in enumerate(regions))
            raise InvalidProblemError(f"regions mix 2-D and 3-D coordinates ({kinds})")
        counts = self._counts(samples, len(regions))
        for name, value in (("uncertainty", uncertainty), ("contact", contact)):
            if not isinstance(value, str):
                raise InvalidProblemError(f"{name} must be a string, got {value!r}")
        # Every value check is the core's: it builds the problem once, here.
        self._core = _core.Problem(dims.pop() if dims else 2, [r.spec() for r in regions],
                                   list(counts), uncertainty, contact)
        self._regions = regions
        self._samples = counts
        self._dim = self._core.dim
        self._uncertainty = uncertainty
        self._contact = contact

    @staticmethod
    def _counts(samples: int | Sequence[int], nf: int) -> tuple[int, ...]:
        if isinstance(samples, (int, np.integer)) and not isinstance(samples, bool):
            counts: tuple[int, ...] = (int(samples),) * nf
        else:
            try:
                # Anything but ints (a bool, a non-iterable) raises TypeError, reported below.
                counts = tuple(cast("Iterable[int]", samples))
            except TypeError as exc:
                raise InvalidProblemError(
                    f"samples must be an int or one int per region, got {samples!r}"
                ) from exc
        for i, n in enumerate(counts):
            if isinstance(n, bool) or not isinstance(n, (int, np.integer)):
                raise InvalidProblemError(f"samples[{i}] must be an int, got {n!r}")
            if not 0 <= n < 2**64:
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
    def contact(self) -> str:
        """The contact model: ``"point_friction"``, ``"frictionless"`` or ``"soft_finger"``."""
        return self._contact

    @property
    def sample_counts(self) -> tuple[int, ...]:
        """Samples per finger as the regions take them (a rectangle patch ``n**2``, ...)."""
        return tuple(self._core.sample_counts)

    @property
    def count(self) -> int:
        """Number of candidates (the product of the sample counts)."""
        return int(self._core.count)

    def sample_points(self) -> list[np.ndarray]:
        """Each finger's sample points, shapes ``(n_i, dim)``."""
        return [r.points(n) for r, n in zip(self._regions, self._samples, strict=True)]

    def positions_of(self, index: int) -> np.ndarray:
        """Contact positions ``(nf, dim)`` of flat candidate ``index`` (finger 1 slowest)."""
        index = as_int("index", index, InvalidProblemError)
        if not 0 <= index < self.count:
            raise InvalidProblemError(f"candidate index {index} outside 0..{self.count - 1}")
        digits = []
        for n in reversed(self.sample_counts):
            digits.append(index % n)
            index //= n
        digits.reverse()
        pts = self.sample_points()
        return np.array([pts[f][d] for f, d in enumerate(digits)])

    def _native(self) -> _core.Problem:
        """The core's problem, validated once when this one was built: what the native
        calls take."""
        return self._core

    def to_dict(self) -> dict[str, Any]:
        """A plain dict (the ``[problem]`` table of a task file)."""
        return {
            "samples": list(self._samples),
            "uncertainty": self._uncertainty,
            "contact": self._contact,
            "regions": [r.to_dict() for r in self._regions],
        }

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Problem) and self.to_dict() == other.to_dict()

    def __repr__(self) -> str:
        return (
            f"Problem(regions={list(self._regions)!r}, samples={list(self._samples)}, "
            f"uncertainty={self._uncertainty!r}, contact={self._contact!r})"
        )

    def __reduce__(self) -> tuple[Any, ...]:
        return (Problem, (list(self._regions), list(self._samples), self._uncertainty,
                          self._contact))


def positions_array(problem: Problem, positions: npt.ArrayLike) -> tuple[np.ndarray, bool]:
    """``positions`` of contact sets for ``problem`` as a float array ``(M, nf, dim)``, and
    whether one set ``(nf, dim)`` was given; :class:`InvalidProblemError` for anything else
    (not numeric, wrong shape, a non-finite coordinate)."""
    arr = numeric_array(positions, "positions", InvalidProblemError)
    single = arr.ndim == 2
    if single:
        arr = arr[None]
    if arr.ndim != 3 or arr.shape[1] != problem.fingers or arr.shape[2] != problem.dim:
        raise InvalidProblemError(
            f"positions must have shape (M, {problem.fingers}, {problem.dim}) or "
            f"({problem.fingers}, {problem.dim}), got {np.shape(positions)}"
        )
    if not np.all(np.isfinite(arr)):
        raise InvalidProblemError("positions contain a non-finite coordinate")
    return arr, single


def normals_array(normals: npt.ArrayLike, positions: np.ndarray, single: bool) -> np.ndarray:
    """``normals`` as a contiguous float array of the shape of ``positions`` ``(M, nf, dim)``;
    ``single``: they were given for one grasp ``(nf, dim)``."""
    nrm = numeric_array(normals, "normals", InvalidProblemError)
    if single:
        nrm = nrm[None]
    if nrm.shape != positions.shape:
        raise InvalidProblemError(
            f"normals must have the shape of positions {positions.shape}, got {np.shape(normals)}"
        )
    return np.ascontiguousarray(nrm)
