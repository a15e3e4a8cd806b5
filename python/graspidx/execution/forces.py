"""The controller's side of an execution: fingertip stiffnesses (the emulator's planar RIFDS,
from the core, or a uniform stiffness), the grasp matrix, and the internal forces sized the
emulator's way (seed eqs. 22-25: the least-norm internal force that keeps every contact in
``mu / cone_safety`` of its friction cone with a minimum normal force under the load). All
three are the core's (``graspcore::emulator`` and ``graspcore::model::jacobian``); this module
converts and forwards."""

from __future__ import annotations

import math

import numpy as np

from .. import _core
from ..exceptions import InvalidArgumentError

__all__ = ["rifds", "grasp_matrix", "internal_forces"]


def _floats(name: str, value: object, ndim: int) -> np.ndarray:
    """``value`` as a contiguous float array of ``ndim`` dimensions (its shape the core's to
    check)."""
    from .._checks import numeric_array

    a = np.ascontiguousarray(numeric_array(value, name))
    if a.ndim != ndim:
        raise InvalidArgumentError(f"{name} must be a {ndim}-D array, got shape {a.shape}")
    return a


def grasp_matrix(positions: np.ndarray) -> np.ndarray:
    """The point-contact ``G`` (docs/model.md section 2) of contacts ``(nf, dim)``: planar
    ``(2 nf, 3)`` rows ``[[1, 0, -y], [0, 1, x]]``, spatial ``(3 nf, 6)`` rows
    ``[I_3, -[p]_x]``; ``G^T f`` is the wrench ``(f, p x f)`` of the contact forces ``f``
    (``graspcore::model::jacobian::grasp_matrix``)."""
    return np.asarray(_core.grasp_matrix(_floats("positions", positions, 2)))


def rifds(positions: np.ndarray, k_o: np.ndarray) -> np.ndarray:
    """The emulator's RIFDS (``graspcore::emulator::rifds``, through ``_core.rifds``):
    fingertip stiffnesses ``(3, 2)`` (N/m, operational axes) of three planar contacts that
    realize ``K_o`` (3 x 3, N/m, N/rad, N m/rad) in its five achievable elements.

    Raises:
        SimulationError: a degenerate grasp or a ``K_o`` that needs a negative stiffness.
    """
    grasp = np.ascontiguousarray(positions, dtype=float)
    return _core.rifds(grasp, np.asarray(k_o, dtype=float).tolist())


def internal_forces(positions: np.ndarray, inward: np.ndarray, loads: np.ndarray, *,
                    mu: float, cone_safety: float, min_normal_force: float,
                    cone_edges: int = 8) -> tuple[np.ndarray, str]:
    """Internal forces ``(nf, dim)`` (N, force of each finger on the object; ``G^T f = 0``)
    and how they were sized (``graspcore::emulator::size_internal_forces``, docs/mujoco.md).

    ``"cone"``: the least-norm internal force keeping every contact inside ``mu /
    cone_safety`` of its friction cone (planar: its two edges; spatial: an inscribed
    ``cone_edges``-gon) with at least ``min_normal_force`` of normal force under each load case
    ``loads (L, nf, dim)`` (the emulator's rule). When no internal force does (no friction,
    fingers on one face), ``"cone_full"``: the same with the whole cone (``cone_safety`` 1);
    then ``"normal_only"``: least-norm with the normal forces alone; when even that is
    infeasible, ``"none"``: zero.

    Raises:
        InvalidArgumentError: naming the argument: shapes that do not match, non-finite
            values, normals that are not unit vectors, ``mu`` or ``min_normal_force`` below 0,
            ``cone_safety`` below 1, ``cone_edges`` outside 3 to 64.
    """
    from .._checks import as_float

    forces, mode = _core.internal_forces(
        _floats("positions", positions, 2), _floats("inward", inward, 2),
        _floats("loads", loads, 3), as_float("mu", mu), as_float("cone_safety", cone_safety),
        as_float("min_normal_force", min_normal_force), cone_edges)
    return np.asarray(forces), str(mode)


def check_squeeze(squeeze: object) -> float:
    """``squeeze`` (None: 1) as a finite number >= 0."""
    from .._checks import as_float

    if squeeze is None:
        return 1.0
    s = as_float("squeeze", squeeze)
    if not (math.isfinite(s) and s >= 0):
        raise InvalidArgumentError(f"squeeze must be a finite number >= 0, got {squeeze!r}")
    return s
