"""Classical grasp quality measures beside the seed's indices.

Planar and spatial, with linearized friction cones (computed in the Rust core,
``graspcore::measures``):

========================= =========== ==========================================================
name                      better      definition
========================= =========== ==========================================================
``force_closure``         larger      1 when the origin is strictly inside the L1 grasp wrench
                                      space (by more than the hull tolerance), else 0
``epsilon_l1``            larger      Ferrari-Canny epsilon of the L1 space: radius of the
                                      largest origin-centred ball inside the convex hull of every
                                      cone-edge wrench of every contact; 0 unless force closure
``epsilon_linf``          larger      the same for the L-infinity space, the Minkowski sum of the
                                      per-contact convex hulls of the cone-edge wrenches (each
                                      contact pushes with unit normal force; Ferrari and Canny)
``gws_volume``            larger      volume of the L1 space (3-volume planar, 6-volume spatial)
``min_singular``          larger      smallest singular value of ``G`` (docs/model.md section 2, the
                                      problem's contact model; ``1 / force_ratio``)
``ellipsoid_volume``      larger      product of the singular values of ``G``
``polygon_area``          larger      area of the grasp polygon in finger order (m^2): shoelace
                                      in the plane, norm of the vector area in space
``centroid_distance``     smaller     distance from the contacts' centroid to the object centre
                                      (default ``O_o``), metres
========================= =========== ==========================================================

Cone edges have unit normal component: ``f_j = n + mu (cos(phi_j) t1 + sin(phi_j) t2)``,
``phi_j = 2 pi j / cone_edges``, ``t1 = normalize(n x e)`` with ``e`` the coordinate axis least
aligned with ``n``, ``t2 = n x t1``; planar contacts have the two edges ``n +- mu t``,
``t = (-n_y, n_x)`` (``cone_edges`` is then unused). A wrench is ``(f, s p x f)``
(planar ``(fx, fy, s (x fy - y fx))``) with the torque scale ``s``; ``torque_scale=None``
means ``s = 1 / L``, ``L`` the largest distance from ``O_o`` to any point of the problem's
regions (exact per region kind: segment ends, polyline vertices, rectangle corners, a disc's
farthest rim point, every point of a point set).

Degenerate wrench sets -- zero friction, contacts whose wrenches span fewer dimensions than
the wrench space, two planar contacts -- are detected as flat hulls before any hull is
built: epsilon 0, not force closure, volume 0. Never an exception, never NaN.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from . import _core
from ._checks import _check_int, numeric_array
from ._names import DIRECTIONS, MEASURE_NAMES, WRENCH_MEASURES
from .exceptions import InvalidArgumentError, InvalidProblemError, InvalidTaskError

if TYPE_CHECKING:
    from .problem.regions import Problem

__all__ = [
    "MEASURE_NAMES",
    "DIRECTIONS",
    "evaluate_measures",
    "contact_normals",
    "candidate_positions",
    "candidate_normals",
    "default_torque_scale",
    "normalize",
]

#: A spread of at most this fraction of an index's magnitude is constant (normalizes to 1).
CONSTANT_RTOL: float = _core.CONSTANT_RTOL


def _needs_normals(problem: Problem, names: Sequence[str]) -> bool:
    # The core's one rule (graspcore::measures::measures_need_normals).
    return bool(_core.measures_need_normals(list(names), problem.contact))


def _check_names(names: Sequence[str]) -> list[str]:
    if isinstance(names, str):
        names = [names]
    out = []
    for n in names:
        if not isinstance(n, str) or n not in MEASURE_NAMES:
            raise InvalidArgumentError(f"unknown measure {n!r}; known: {', '.join(MEASURE_NAMES)}")
        out.append(n)
    return out


def default_torque_scale(problem: Problem) -> float:
    """``1 / L`` (1/m), ``L`` the largest distance from ``O_o`` to a point of the regions."""
    from . import _core

    empty = np.zeros((0, problem.fingers, problem.dim))
    return float(_core.evaluate_measures(problem._native(), empty, [])[1])


def _region_normals(problem: Problem, names: Sequence[str]) -> list[np.ndarray]:
    out = []
    for i, (r, n) in enumerate(zip(problem.regions, problem.samples, strict=True)):
        nrm = r.normals(n)
        if nrm is None:
            wanted = ", ".join(m for m in names if m in WRENCH_MEASURES) or "the contact model"
            raise InvalidProblemError(
                f"region {i} ({r.kind}) has no contact normals, which {wanted} need: give the "
                "region an explicit normal, or pass normals="
            )
        out.append(np.asarray(nrm, dtype=float))
    return out


def contact_normals(problem: Problem, positions: np.ndarray,
                    names: Sequence[str] = ("force_closure",)) -> np.ndarray:
    """Inward unit normals ``(M, nf, dim)`` of contacts ``positions (M, nf, dim)`` from the
    problem's regions: each contact takes the normal of its region's sample it coincides
    with, else of the nearest sample (Euclidean distance; ties to the lowest sample).

    Raises :class:`InvalidProblemError` naming the region when a region has no normals."""
    pos = np.asarray(positions, dtype=float)
    normals = _region_normals(problem, names)
    out = np.empty_like(pos)
    for f, (pts, nrm) in enumerate(zip(problem.sample_points(), normals, strict=True)):
        p = pos[:, f, :]
        if len(pts) == 1:
            out[:, f, :] = nrm[0]
            continue
        step = max(1, 2_000_000 // len(pts))
        for a in range(0, len(p), step):
            d2 = ((p[a:a + step, None, :] - pts[None, :, :]) ** 2).sum(axis=2)
            out[a:a + step, f, :] = nrm[np.argmin(d2, axis=1)]
    return out


def candidate_positions(problem: Problem, indices: np.ndarray | None = None) -> np.ndarray:
    """Contact positions ``(N, nf, dim)`` of flat candidate ``indices`` (all when None),
    vectorized (finger 1 slowest, docs/model.md section 5)."""
    counts = problem.sample_counts
    idx = np.arange(problem.count) if indices is None else np.asarray(indices, dtype=np.int64)
    digits = np.unravel_index(idx, counts)
    pts = problem.sample_points()
    return np.stack([pts[f][digits[f]] for f in range(problem.fingers)], axis=1)


def candidate_normals(problem: Problem, indices: np.ndarray | None = None,
                      names: Sequence[str] = ("force_closure",)) -> np.ndarray:
    """The region normals ``(N, nf, dim)`` at the contacts of flat candidate ``indices``."""
    counts = problem.sample_counts
    idx = np.arange(problem.count) if indices is None else np.asarray(indices, dtype=np.int64)
    digits = np.unravel_index(idx, counts)
    nrm = _region_normals(problem, names)
    return np.stack([nrm[f][digits[f]] for f in range(problem.fingers)], axis=1)


def _evaluate_arrays(problem: Problem, arr: np.ndarray, names: list[str], *,
                     normals: np.ndarray | None, friction: float, cone_edges: int,
                     torque_scale: float | None, centre: Sequence[float] | None,
                     threads: int | None
                     ) -> dict[str, np.ndarray]:
    from . import _core

    if normals is None and _needs_normals(problem, names):
        normals = contact_normals(problem, arr, names)
    nrm = None if normals is None else np.ascontiguousarray(normals, dtype=float)
    c = None if centre is None else numeric_array(centre, "centre").ravel().tolist()
    out, _ = _core.evaluate_measures(
        problem._native(), np.ascontiguousarray(arr), list(names), normals=nrm,
        friction=float(friction), cone_edges=int(cone_edges),
        torque_scale=None if torque_scale is None else float(torque_scale), centre=c,
        threads=threads,
    )
    return {n: np.asarray(out[n]) for n in names}


def evaluate_measures(
    problem: Problem,
    positions: np.ndarray,
    measures: Sequence[str] = MEASURE_NAMES,
    friction: float = 0.5,
    cone_edges: int = 8,
    torque_scale: float | None = None,
    normals: np.ndarray | None = None,
    *,
    centre: Sequence[float] | None = None,
    threads: int | None = None,
) -> dict[str, Any]:
    """The classical measures of contact sets ``positions (M, nf, dim)`` (metres; or one
    grasp ``(nf, dim)``, then the values are floats): a dict ``name -> (M,) array``.

    ``normals`` (inward, unit, the shape of ``positions``) default to the regions' normals
    (:func:`contact_normals`: the coinciding or nearest sample's). ``centre`` is the object
    centre of ``centroid_distance`` (default the origin ``O_o``)."""
    from .problem.regions import Problem, normals_array, positions_array

    if not isinstance(problem, Problem):
        raise InvalidProblemError(
            f"problem must be a graspidx.Problem, got {type(problem).__name__}"
        )
    names = _check_names(measures)
    arr, single = positions_array(problem, positions)
    if threads is not None:
        threads = _check_int("threads", threads, 1)
    if centre is not None:
        centre = numeric_array(centre, "centre").ravel().tolist()
    nrm = None if normals is None else normals_array(normals, arr, single)
    _check_params(friction, cone_edges, torque_scale)
    out = _evaluate_arrays(problem, arr, names, normals=nrm, friction=friction,
                           cone_edges=cone_edges, torque_scale=torque_scale, centre=centre,
                           threads=threads)
    if single:
        return {n: float(v[0]) for n, v in out.items()}
    return out


def _check_params(friction: float, cone_edges: int, torque_scale: float | None) -> None:
    from .problem.tasks import Task

    try:  # one set of rules, the Task's
        Task((1, 1, 1, 1, 1), friction=friction, cone_edges=cone_edges,
             torque_scale=torque_scale)
    except InvalidTaskError as exc:
        raise InvalidArgumentError(str(exc)) from None


def normalize(values: np.ndarray, direction: str, mask: np.ndarray | None = None) -> np.ndarray:
    """Deprecated (planning no longer uses it: the core normalizes, docs/model.md section
    "Normalization"): the normalization over the candidates in ``mask`` (all when None),
    larger-better ``(v - min) / (max - min)``, smaller-better ``(max - v) / (max - min)``;
    non-finite values take no part in min/max and normalize to 0; a spread of at most 1e-12
    of the magnitude normalizes to 1. Candidates outside ``mask`` get NaN."""
    warnings.warn("graspidx.measures.normalize is deprecated: the core normalizes every "
                  "plan; it will be removed", DeprecationWarning, stacklevel=2)
    v = np.asarray(values, dtype=float)
    m = np.ones(v.shape, dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
    finite = m & np.isfinite(v)
    out = np.full(v.shape, np.nan)
    if not finite.any():
        out[m] = 0.0
        return out
    lo, hi = float(v[finite].min()), float(v[finite].max())
    span = hi - lo if hi - lo > CONSTANT_RTOL * max(abs(hi), abs(lo)) else 0.0
    with np.errstate(invalid="ignore"):
        if span == 0.0:
            norm = np.ones(v.shape)
        elif direction == "maximize":
            norm = (v - lo) / span
        else:
            norm = (hi - v) / span
    norm[~np.isfinite(v)] = 0.0
    out[m] = norm[m]
    return out
