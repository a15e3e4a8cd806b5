"""Classical grasp quality measures beside the seed's indices (issue 6).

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
``min_singular``          larger      smallest singular value of ``G`` (MODEL.md section 2, the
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

import time
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np

from .exceptions import InvalidArgumentError, InvalidProblemError, InvalidTaskError

if TYPE_CHECKING:
    from .problem import Problem
    from .results import Result
    from .tasks import Task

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

#: ``"maximize"`` or ``"minimize"`` for every measure and every seed index.
DIRECTIONS: Mapping[str, str] = {
    **{name: "maximize" for name in MEASURE_NAMES},
    "centroid_distance": "minimize",
    "stability": "minimize",
    "uncertainty": "minimize",
    "force_ratio": "minimize",
    "task_isotropy": "maximize",
    "stiffness_isotropy": "maximize",
}

#: The measures built from the wrench space: they need every contact's normal.
WRENCH_MEASURES = frozenset({"force_closure", "epsilon_l1", "epsilon_linf", "gws_volume"})

#: A spread of at most this fraction of an index's magnitude is constant (normalizes to 1).
CONSTANT_RTOL = 1e-12


def _needs_normals(problem: "Problem", names: Sequence[str]) -> bool:
    from . import _core

    # The core's one rule (graspcore::measures::measures_need_normals).
    return _core.measures_need_normals(list(names), problem.contact)


def _check_names(names: Sequence[str]) -> list[str]:
    if isinstance(names, str):
        names = [names]
    out = []
    for n in names:
        if n not in MEASURE_NAMES:
            raise InvalidArgumentError(f"unknown measure {n!r}; known: {', '.join(MEASURE_NAMES)}")
        out.append(n)
    return out


def default_torque_scale(problem: "Problem") -> float:
    """``1 / L`` (1/m), ``L`` the largest distance from ``O_o`` to a point of the regions."""
    from . import _core

    dim, regions, samples, _ = problem._native()
    empty = np.zeros((0, problem.fingers, dim))
    return float(_core.evaluate_measures(dim, regions, samples, empty, [],
                                         **problem._options())[1])


def _region_normals(problem: "Problem", names: Sequence[str]) -> list[np.ndarray]:
    out = []
    for i, (r, n) in enumerate(zip(problem.regions, problem.samples)):
        nrm = r.normals(n)
        if nrm is None:
            wanted = ", ".join(m for m in names if m in WRENCH_MEASURES) or "the contact model"
            raise InvalidProblemError(
                f"region {i} ({r.kind}) has no contact normals, which {wanted} need: give the "
                "region an explicit normal, or pass normals="
            )
        out.append(np.asarray(nrm, dtype=float))
    return out


def contact_normals(problem: "Problem", positions: np.ndarray,
                    names: Sequence[str] = ("force_closure",)) -> np.ndarray:
    """Inward unit normals ``(M, nf, dim)`` of contacts ``positions (M, nf, dim)`` from the
    problem's regions: each contact takes the normal of its region's sample it coincides
    with, else of the nearest sample (Euclidean distance; ties to the lowest sample).

    Raises :class:`InvalidProblemError` naming the region when a region has no normals."""
    pos = np.asarray(positions, dtype=float)
    normals = _region_normals(problem, names)
    out = np.empty_like(pos)
    for f, (pts, nrm) in enumerate(zip(problem.sample_points(), normals)):
        p = pos[:, f, :]
        if len(pts) == 1:
            out[:, f, :] = nrm[0]
            continue
        step = max(1, 2_000_000 // len(pts))
        for a in range(0, len(p), step):
            d2 = ((p[a:a + step, None, :] - pts[None, :, :]) ** 2).sum(axis=2)
            out[a:a + step, f, :] = nrm[np.argmin(d2, axis=1)]
    return out


def candidate_positions(problem: "Problem", indices: np.ndarray | None = None) -> np.ndarray:
    """Contact positions ``(N, nf, dim)`` of flat candidate ``indices`` (all when None),
    vectorized (finger 1 slowest, MODEL.md section 4)."""
    counts = problem.sample_counts
    idx = np.arange(problem.count) if indices is None else np.asarray(indices, dtype=np.int64)
    digits = np.unravel_index(idx, counts)
    pts = problem.sample_points()
    return np.stack([pts[f][digits[f]] for f in range(problem.fingers)], axis=1)


def candidate_normals(problem: "Problem", indices: np.ndarray | None = None,
                      names: Sequence[str] = ("force_closure",)) -> np.ndarray:
    """The region normals ``(N, nf, dim)`` at the contacts of flat candidate ``indices``."""
    counts = problem.sample_counts
    idx = np.arange(problem.count) if indices is None else np.asarray(indices, dtype=np.int64)
    digits = np.unravel_index(idx, counts)
    nrm = _region_normals(problem, names)
    return np.stack([nrm[f][digits[f]] for f in range(problem.fingers)], axis=1)


def _evaluate_arrays(problem: "Problem", arr: np.ndarray, names: list[str], *,
                     normals: np.ndarray | None, friction: float, cone_edges: int,
                     torque_scale: float | None, centre, threads: int | None
                     ) -> dict[str, np.ndarray]:
    from . import _core

    dim, regions, samples, _ = problem._native()
    if normals is None and _needs_normals(problem, names):
        normals = contact_normals(problem, arr, names)
    nrm = None if normals is None else np.ascontiguousarray(normals, dtype=float)
    c = None if centre is None else [float(v) for v in np.asarray(centre, dtype=float).ravel()]
    out, _ = _core.evaluate_measures(
        dim, regions, samples, np.ascontiguousarray(arr), list(names), normals=nrm,
        friction=float(friction), cone_edges=int(cone_edges),
        torque_scale=None if torque_scale is None else float(torque_scale), centre=c,
        **problem._options(), threads=threads,
    )
    return {n: np.asarray(out[n]) for n in names}


def evaluate_measures(
    problem: "Problem",
    positions: np.ndarray,
    measures: Sequence[str] = MEASURE_NAMES,
    friction: float = 0.5,
    cone_edges: int = 8,
    torque_scale: float | None = None,
    normals: np.ndarray | None = None,
    *,
    centre: Sequence[float] | None = None,
    threads: int | None = None,
) -> dict[str, np.ndarray]:
    """The classical measures of contact sets ``positions (M, nf, dim)`` (metres; or one
    grasp ``(nf, dim)``, then the values are floats): a dict ``name -> (M,) array``.

    ``normals`` (inward, unit, the shape of ``positions``) default to the regions' normals
    (:func:`contact_normals`: the coinciding or nearest sample's). ``centre`` is the object
    centre of ``centroid_distance`` (default the origin ``O_o``)."""
    from .problem import Problem, normals_array, positions_array

    if not isinstance(problem, Problem):
        raise InvalidProblemError(f"problem must be a graspidx.Problem, got {type(problem).__name__}")
    names = _check_names(measures)
    arr, single = positions_array(problem, positions)
    nrm = None if normals is None else normals_array(normals, arr, single)
    _check_params(friction, cone_edges, torque_scale)
    out = _evaluate_arrays(problem, arr, names, normals=nrm, friction=friction,
                           cone_edges=cone_edges, torque_scale=torque_scale, centre=centre,
                           threads=threads)
    if single:
        return {n: float(v[0]) for n, v in out.items()}  # type: ignore[misc]
    return out


def _check_params(friction: object, cone_edges: object, torque_scale: object) -> None:
    from .tasks import Task

    try:  # one set of rules, the Task's
        Task((1, 1, 1, 1, 1), friction=friction, cone_edges=cone_edges,  # type: ignore[arg-type]
             torque_scale=torque_scale)  # type: ignore[arg-type]
    except InvalidTaskError as exc:
        raise InvalidArgumentError(str(exc)) from None


def normalize(values: np.ndarray, direction: str, mask: np.ndarray | None = None) -> np.ndarray:
    """MODEL.md section 5 over the candidates in ``mask`` (all when None): larger-better
    ``(v - min) / (max - min)``, smaller-better ``(max - v) / (max - min)``; non-finite values
    take no part in min/max and normalize to 0; a spread of at most 1e-12 of the magnitude
    normalizes to 1. Candidates outside ``mask`` get NaN."""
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


def plan_with_measures(problem: "Problem", task: "Task", *, keep: str, top: int,
                       threads: int | None, progress, max_all_bytes: int | None) -> "Result":
    """``graspidx.plan`` for a task with measures (or ``require_force_closure``).

    The core's streaming two-pass search (``graspcore::measures::plan``): pass 1 evaluates
    every candidate's five indices and the task's measures (at its region samples' normals)
    and reduces their bounds over the candidates that remain; pass 2 evaluates again,
    normalizes (MODEL.md section 5) and keeps the top ``top`` by the minimum of
    ``norm ** w``. ``keep="best"`` needs memory independent of the candidate count;
    ``keep="all"`` materializes every candidate's values (``ResultTooLargeError`` guards it).
    With ``require_force_closure`` the candidates that are not force closure are left out
    of the set (``Result.not_force_closure`` counts them)."""
    from . import _core

    t0 = time.perf_counter()
    dim, regions, samples, uncertainty = problem._native()
    out = _core.plan_measured(
        dim, regions, samples, list(task.weights), _measure_spec(task),
        **_task_options(task), uncertainty=uncertainty, **problem._options(), keep=keep,
        top=top, threads=threads, progress=progress, max_all_bytes=max_all_bytes,
    )
    return _measured_result(problem, task, out, keep, time.perf_counter() - t0)


def _measure_spec(task: "Task") -> list[tuple[str, float]]:
    """The task's measures as the native calls take them: ``(name, weight)`` pairs."""
    return [(str(n), float(w)) for n, w in task.measures]


def _task_options(task: "Task") -> dict:
    """The task's cone parameters as keyword arguments of the native calls."""
    return {"friction": task.friction, "cone_edges": task.cone_edges,
            "torque_scale": task.torque_scale,
            "require_force_closure": task.require_force_closure}


def _measured_result(problem: "Problem", task: "Task", out: dict, keep: str,
                     elapsed: float) -> "Result":
    """The :class:`Result` of a native measured plan's dict (local or assembled)."""
    from .results import Grasp, Result

    grasps = [
        Grasp(
            index=int(d["index"]),
            samples=tuple(int(v) for v in d["samples"]),
            positions=np.asarray(d["positions"]),
            raw=np.asarray(d["raw"]),
            normalized=np.asarray(d["normalized"]),
            composite=float(d["composite"]),
            measures={n: float(v) for n, v in d["measures"].items()},
            measures_normalized={n: float(v) for n, v in d["measures_normalized"].items()},
        )
        for d in out["top"]
    ]
    bounds = np.array(out["bounds"])
    # An index with no finite value over the kept candidates has no bounds.
    bounds[:, bounds[0] > bounds[1]] = np.nan
    everything = None
    if keep == "all":
        everything = {k: out[k] for k in ("raw", "normalized", "composite", "measures",
                                          "measures_normalized")}
    return Result(
        problem=problem,
        task=task,
        count=int(out["count"]),
        excluded=int(out["excluded"]),
        bounds=bounds,
        elapsed=elapsed,
        keep=keep,
        _top=grasps,
        _all=everything,
        not_force_closure=int(out["not_force_closure"]),
        measure_names=tuple(out["measure_names"]),
    )
