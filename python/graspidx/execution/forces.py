"""The controller's side of an execution: fingertip stiffnesses (the emulator's planar RIFDS,
from the core, or a uniform stiffness), the grasp matrix, and the internal forces sized the
emulator's way (seed eqs. 22-25: the least-norm internal force that keeps every contact in
``mu / cone_safety`` of its friction cone with a minimum normal force under the load), solved
exactly as a least-distance program (Lawson and Hanson) by non-negative least squares."""

from __future__ import annotations

import math

import numpy as np

from .. import _core
from ..exceptions import InvalidArgumentError, SimulationError

__all__ = ["rifds", "grasp_matrix", "internal_forces", "nnls"]


def _skew(p: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -p[2], p[1]], [p[2], 0.0, -p[0]], [-p[1], p[0], 0.0]])


def grasp_matrix(positions: np.ndarray) -> np.ndarray:
    """The point-contact ``G`` (docs/model.md section 2) of contacts ``(nf, dim)``: planar
    ``(2 nf, 3)`` rows ``[[1, 0, -y], [0, 1, x]]``, spatial ``(3 nf, 6)`` rows
    ``[I_3, -[p]_x]``; ``G^T f`` is the wrench ``(f, p x f)`` of the contact forces ``f``."""
    p = np.asarray(positions, dtype=float)
    if p.shape[1] == 2:
        rows = []
        for x, y in p:
            rows += [[1.0, 0.0, -y], [0.0, 1.0, x]]
        return np.array(rows)
    return np.vstack([np.hstack([np.eye(3), -_skew(q)]) for q in p])


def rifds(positions: np.ndarray, k_o: np.ndarray) -> np.ndarray:
    """The emulator's RIFDS (``graspcore::emulator::rifds``, through ``_core.rifds``):
    fingertip stiffnesses ``(3, 2)`` (N/m, operational axes) of three planar contacts that
    realize ``K_o`` (3 x 3, N/m, N/rad, N m/rad) in its five achievable elements.

    Raises:
        SimulationError: a degenerate grasp or a ``K_o`` that needs a negative stiffness.
    """
    grasp = np.ascontiguousarray(positions, dtype=float)
    return _core.rifds(grasp, np.asarray(k_o, dtype=float).tolist())



def nnls(a: np.ndarray, b: np.ndarray, max_iter: int | None = None) -> np.ndarray:
    """Lawson and Hanson's non-negative least squares: ``argmin |a x - b|`` over ``x >= 0``
    (exact, finitely many steps; bounded by ``max_iter``, default ``30 n``)."""
    m, n = a.shape
    passive = np.zeros(n, dtype=bool)
    x = np.zeros(n)
    tol = 10.0 * max(m, n) * np.finfo(float).eps * max(1.0, float(np.abs(a).max()))
    w = a.T @ (b - a @ x)
    limit = max_iter if max_iter is not None else 30 * n + 30
    it = 0
    while (~passive).any() and float(np.max(np.where(passive, -np.inf, w))) > tol:
        j = int(np.argmax(np.where(passive, -np.inf, w)))
        passive[j] = True
        while True:
            it += 1
            if it > limit:
                raise SimulationError("the internal-force solver did not converge")
            z = np.zeros(n)
            z[passive] = np.linalg.lstsq(a[:, passive], b, rcond=None)[0]
            if np.all(z[passive] > tol):
                break
            neg = passive & (z <= tol)
            alpha = float(np.min(x[neg] / (x[neg] - z[neg])))
            x = x + alpha * (z - x)
            passive &= x > tol
            if not passive.any():
                z = np.zeros(n)
                break
        x = z
        w = a.T @ (b - a @ x)
    return x


def _least_distance(g: np.ndarray, h: np.ndarray) -> np.ndarray | None:
    """``argmin |x|`` subject to ``g x >= h`` (Lawson and Hanson's LDP by NNLS), or None when
    the constraints are infeasible."""
    rows, d = g.shape
    e = np.vstack([g.T, h[None, :]])
    f = np.zeros(d + 1)
    f[d] = 1.0
    u = nnls(e, f)
    r = e @ u - f
    if abs(r[d]) < 1e-12 or float(np.linalg.norm(r)) < 1e-12:
        return None
    x = -r[:d] / r[d]
    if np.any(g @ x < h - 1e-7 * (1.0 + np.abs(h))):
        return None
    return np.asarray(x)


def _tangents(n: np.ndarray, edges: int) -> np.ndarray:
    """``edges`` unit tangents of the plane normal to ``n`` (measures' cone convention)."""
    e = np.eye(3)[int(np.argmin(np.abs(n)))]
    t1 = np.cross(n, e)
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(n, t1)
    phi = 2.0 * np.pi * np.arange(edges) / edges
    return np.cos(phi)[:, None] * t1 + np.sin(phi)[:, None] * t2


def internal_forces(positions: np.ndarray, inward: np.ndarray, loads: np.ndarray, *,
                    mu: float, cone_safety: float, min_normal_force: float,
                    cone_edges: int = 8) -> tuple[np.ndarray, str]:
    """Internal forces ``(nf, dim)`` (N, force of each finger on the object; ``G^T f = 0``)
    and how they were sized.

    ``"cone"``: the least-norm internal force keeping every contact inside ``mu /
    cone_safety`` of its friction cone (planar: its two edges; spatial: an inscribed
    ``cone_edges``-gon) with at least ``min_normal_force`` of normal force under each load case
    ``loads (L, nf, dim)`` (the emulator's rule). When no internal force does (no friction,
    fingers on one face), ``"cone_full"``: the same with the whole cone (``cone_safety`` 1);
    then ``"normal_only"``: least-norm with the normal forces alone; when even that is
    infeasible, ``"none"``: zero.
    """
    p = np.asarray(positions, dtype=float)
    nrm = np.asarray(inward, dtype=float)
    nf, dim = p.shape
    g = grasp_matrix(p)
    _, s, vt = np.linalg.svd(g.T)
    rank = int(np.count_nonzero(s > 1e-9 * max(s.max(), 1e-300)))
    basis = vt[rank:].T  # orthonormal null space of G^T, (dim nf, d)
    if basis.shape[1] == 0:
        return np.zeros((nf, dim)), "none"
    attempts = [("cone", mu / cone_safety), ("cone_full", mu)] if mu > 0 else []
    attempts.append(("normal_only", 0.0))
    for mode, mu_d in attempts:
        rows, bounds = [], []
        for load in np.asarray(loads, dtype=float):
            for i in range(nf):
                nb = basis[dim * i: dim * (i + 1)]  # (dim, d)
                n = nrm[i]
                dirs = [(n, min_normal_force)]
                if mode != "normal_only":
                    if dim == 2:
                        t = np.array([-n[1], n[0]])
                        dirs += [(mu_d * n - t, 0.0), (mu_d * n + t, 0.0)]
                    else:
                        c = math.cos(math.pi / cone_edges)
                        dirs += [(mu_d * c * n - t, 0.0) for t in _tangents(n, cone_edges)]
                for dvec, bound in dirs:
                    rows.append(nb.T @ dvec)
                    bounds.append(bound - float(dvec @ load[i]))
        x = _least_distance(np.array(rows), np.array(bounds))
        if x is not None:
            return (basis @ x).reshape(nf, dim), mode
    return np.zeros((nf, dim)), "none"


def check_squeeze(squeeze: object) -> float:
    """``squeeze`` (None: 1) as a finite number >= 0."""
    from .._checks import as_float

    if squeeze is None:
        return 1.0
    s = as_float("squeeze", squeeze)
    if not (math.isfinite(s) and s >= 0):
        raise InvalidArgumentError(f"squeeze must be a finite number >= 0, got {squeeze!r}")
    return s
