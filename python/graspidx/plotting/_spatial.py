"""What the 3-D pictures share (matplotlib's :func:`~graspidx.plotting.plot_grasp` and the
plotly page :func:`~graspidx.plotting.grasp_html`): what a call was given (a result, a grasp,
positions), the contacts' inward normals, the friction cones' geometry, the mesh's arrays and
the best composite each sample reaches."""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any

import numpy as np

from ..exceptions import InvalidArgumentError

#: The friction coefficient cones are drawn with when neither ``friction=`` nor a result's
#: task gives one: :class:`graspidx.Task`'s default.
DEFAULT_FRICTION = 0.5

#: Samples (in :func:`sample_best`) whose best composite is not known: grey.
UNKNOWN_COLOUR = "#b0b0b0"


def is_result(obj: Any) -> bool:
    """Whether ``obj`` is a plan result (a :class:`graspidx.Result` or alike: it has the
    problem, the task and the ranked grasps)."""
    return all(hasattr(obj, name) for name in ("problem", "task", "best", "top"))


def as_grasp(grasp: Any) -> Any:
    """``grasp`` as something with ``.positions``: a :class:`graspidx.Grasp` (or any object
    with ``.positions``) as it is, an array-like of positions ``(nf, dim)`` wrapped."""
    if hasattr(grasp, "positions"):
        return grasp
    try:
        positions = np.asarray(grasp, float)
    except (TypeError, ValueError) as exc:
        raise InvalidArgumentError(
            f"grasp must be a graspidx.Grasp or an (nf, dim) array of positions, got {grasp!r}"
        ) from exc
    return SimpleNamespace(positions=positions)


def friction_of(result: Any, friction: float | None) -> float:
    """The friction coefficient to draw cones with: ``friction`` if given, else the result's
    task's (``result.task.friction``), else :data:`DEFAULT_FRICTION`."""
    if friction is None:
        task = getattr(result, "task", None) if result is not None else None
        friction = getattr(task, "friction", DEFAULT_FRICTION)
    try:
        mu = float(friction)
    except (TypeError, ValueError) as exc:
        raise InvalidArgumentError(f"friction must be a number >= 0, got {friction!r}") from exc
    if not (math.isfinite(mu) and mu >= 0):
        raise InvalidArgumentError(f"friction must be a number >= 0, got {friction!r}")
    return mu


def mesh_arrays(mesh: Any) -> tuple[np.ndarray, np.ndarray]:
    """The vertices ``(k, 3)`` and faces ``(m, 3)`` of a :class:`graspidx.Mesh` (or anything
    with ``vertices`` and ``faces``, e.g. a ``trimesh.Trimesh``, or a pair of arrays)."""
    if hasattr(mesh, "vertices") and hasattr(mesh, "faces"):
        verts, faces = mesh.vertices, mesh.faces
    elif isinstance(mesh, tuple) and len(mesh) == 2:
        verts, faces = mesh
    else:
        raise InvalidArgumentError(
            f"mesh must be a graspidx.Mesh (or have .vertices and .faces), got {mesh!r}"
        )
    v = np.asarray(verts, float)
    f = np.asarray(faces)
    if v.ndim != 2 or v.shape[1] != 3 or f.ndim != 2 or f.shape[1] != 3 or len(f) == 0:
        raise InvalidArgumentError(
            f"mesh vertices must be (k, 3) and faces (m, 3), got {v.shape} and {f.shape}"
        )
    if not np.issubdtype(f.dtype, np.integer) or f.min() < 0 or f.max() >= len(v):
        raise InvalidArgumentError("mesh faces must be vertex indices in range")
    return v, f.astype(np.int64, copy=False)


def contact_normals(problem: Any, grasp: Any, positions: np.ndarray) -> list[np.ndarray | None]:
    """The inward unit normal at each contact of ``grasp``, or None where its region has none.

    The normal of finger ``f`` is its region's normal at the grasp's sample
    ``grasp.samples[f]`` (a :class:`graspidx.Grasp` has them); for hand-given positions, at the
    region's sample that coincides with the contact (within 1e-9 of the scene's size), and
    None when no sample does.
    """
    regions = tuple(problem.regions)
    counts = tuple(problem.samples)
    sample_ids = getattr(grasp, "samples", None)
    scale = float(np.abs(positions).max()) if positions.size else 1.0
    tol = 1e-9 * max(scale, 1e-300) + 1e-15
    out: list[np.ndarray | None] = []
    for f, region in enumerate(regions):
        try:
            normals = region.normals(counts[f])
        except Exception:  # noqa: BLE001 - a region without normals draws none
            normals = None
        if normals is None:
            out.append(None)
            continue
        normals = np.asarray(normals, float)
        points = np.asarray(region.points(counts[f]), float)
        k: int | None = None
        if sample_ids is not None and f < len(sample_ids):
            s = int(sample_ids[f])
            if 0 <= s < len(points) and np.allclose(points[s], positions[f], rtol=0, atol=tol):
                k = s
        if k is None and len(points):
            d = np.linalg.norm(points - positions[f], axis=1)
            j = int(np.argmin(d))
            k = j if d[j] <= tol else None
        if k is None:
            out.append(None)
            continue
        n = normals[k] if normals.ndim == 2 else normals.reshape(-1)
        length = float(np.linalg.norm(n))
        out.append(n / length if length > 0 else None)
    return out


def perpendiculars(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors ``a, b`` with ``(a, b, n)`` a right-handed orthonormal frame."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    a = np.cross(n, helper)
    a /= np.linalg.norm(a)
    return a, np.cross(n, a)


@dataclass(frozen=True)
class Cone:
    """A friction cone drawn at a contact: apex at the contact, opening outwards (against the
    inward normal: the directions a finger may push from), slant length ``length``, half-angle
    ``atan(friction)``. ``rim`` holds the rim's points ``(k, 3)``."""

    apex: np.ndarray
    rim: np.ndarray

    def triangles(self) -> np.ndarray:
        """The cone's side as triangles ``(k, 3, 3)``: apex, rim point, next rim point."""
        k = len(self.rim)
        nxt = np.roll(self.rim, -1, axis=0)
        return np.stack([np.repeat(self.apex[None, :], k, axis=0), self.rim, nxt], axis=1)


def friction_cone(p: np.ndarray, n: np.ndarray, friction: float, length: float,
                  facets: int = 24) -> Cone | None:
    """The cone at contact ``p`` with inward unit normal ``n`` (None for zero friction)."""
    if friction <= 0:
        return None
    half = math.atan(friction)
    height, radius = length * math.cos(half), length * math.sin(half)
    a, b = perpendiculars(n)
    t = 2 * math.pi * np.arange(facets) / facets
    centre = p - height * n
    rim = centre + radius * (np.cos(t)[:, None] * a + np.sin(t)[:, None] * b)
    return Cone(apex=np.asarray(p, float), rim=rim)


def torsion_ring(p: np.ndarray, n: np.ndarray, radius: float, points: int = 33) -> np.ndarray:
    """A circle of ``radius`` about the normal through ``p``, a little outside the surface:
    the torsion a soft finger also transmits. ``(points, 3)``, closed."""
    a, b = perpendiculars(n)
    t = np.linspace(0.0, 2 * math.pi, points)
    centre = p - 0.35 * radius * n
    return centre + radius * (np.cos(t)[:, None] * a + np.sin(t)[:, None] * b)


@dataclass(frozen=True)
class SampleBest:
    """The best composite a candidate using each sample reaches, per finger (``values[f]``,
    shape ``(n_f,)``; NaN where not known), and how it is known: ``"all"`` (every candidate's
    composite was kept: exact for every sample; NaN only where every candidate using the
    sample was excluded) or ``"top"`` (from the kept top list: exact for the samples in it,
    NaN for the rest, whose best is at most ``below``, the top list's last composite)."""

    values: list[np.ndarray]
    source: str
    below: float | None = None


def sample_best(result: Any) -> SampleBest:
    """Per-sample maxima of the composite for a plan result.

    With ``keep="all"`` every candidate's composite is there and the maximum over the
    candidates that use a sample is exact. Otherwise only the top list is: a sample that is in
    it gets the composite of the best top-list grasp using it, and that is exact too (a better
    candidate using the sample would rank higher and so be in the top list itself); the other
    samples' best is no more than the top list's last composite, and they get NaN.
    """
    problem = result.problem
    counts = tuple(int(c) for c in problem.sample_counts)
    composite = None
    if getattr(result, "keep", None) == "all":
        try:
            composite = np.asarray(result.composite, float)
        except Exception:  # noqa: BLE001 - fall back to the top list
            composite = None
    if composite is not None and composite.size == math.prod(counts):
        grid = composite.reshape(counts)
        values = []
        for f in range(len(counts)):
            moved = np.moveaxis(grid, f, 0).reshape(counts[f], -1)
            finite = np.isfinite(moved)
            best = np.where(finite, moved, -np.inf).max(axis=1)
            best = np.where(finite.any(axis=1), best, np.nan)
            values.append(best.astype(float))
        return SampleBest(values=values, source="all")
    values = [np.full(c, np.nan) for c in counts]
    top = list(result.top())
    for g in top:
        for f, s in enumerate(g.samples):
            v = float(g.composite)
            if np.isfinite(v) and not v <= values[f][s]:  # NaN or smaller: replace
                values[f][s] = v
    below = float(top[-1].composite) if top else None
    return SampleBest(values=values, source="top", below=below)


def scene_extent(points: list[np.ndarray]) -> float:
    """The largest side of the bounding box of every point given (1 if there are none)."""
    pts = [np.asarray(p, float).reshape(-1, 3) for p in points if np.size(p)]
    if not pts:
        return 1.0
    allpts = np.vstack(pts)
    return float(np.ptp(allpts, axis=0).max()) or 1.0
