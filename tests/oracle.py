"""An independent, pure-NumPy implementation of docs/model.md, used as a test oracle.

It shares no code with graspidx: it builds the grasp Jacobian ``G`` and the stiffness
mapping ``B`` as dense matrices straight from their definitions and takes their singular
values with ``np.linalg.svd``. It is written to be obviously correct, not fast; it is meant
for problems of up to some 1e5 candidates.

Conventions (docs/model.md section in brackets):

* a region is a segment ``(start, end)``; centre ``(start + end) / 2``, half-extent
  ``|end - start| / 2`` [4, uncertainty];
* ``n`` samples of a segment: ``start + (end - start) * j / (n - 1)``, ``n = 1`` gives the
  centre [5];
* candidates: Cartesian product of the fingers' samples, row-major, finger 1 slowest [5];
* a candidate with two contacts closer than 1e-12 m is excluded [5];
* raw indices in the order of ``INDEX_NAMES`` [4]. Edge conventions that the seed leaves
  implicit and that graspidx documents: stability is NaN for 2 fingers (undefined, left out
  of the composite); the relative uncertainty term of a region of zero extent is 0 (its only
  point is its centre); a singular ``G`` gives ``force_ratio = inf``, ``task_isotropy = 0``
  (numerically singular: see :func:`singular_threshold`);
* normalization over the non-excluded candidates; non-finite raw -> 0 and not part of the
  min/max; constant index (spread <= 1e-12 of its magnitude) -> 1 [6];
* composite ``min_k norm_k ** w_k`` over ``w_k > 0`` (stability left out for 2 fingers);
  optimum ``argmax``, ties to the lowest flat index [6].
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

INDEX_NAMES = (
    "stability",
    "uncertainty",
    "force_ratio",
    "task_isotropy",
    "stiffness_isotropy",
)
SMALLER_IS_BETTER = (True, True, True, False, False)
COINCIDENT_DISTANCE = 1e-12  # metres

# Upper-triangle elements (row, col) of the spatial 6x6 K_o in row-major order, variables
# (x, y, z, rx, ry, rz), without the six that are identically zero for point contacts with
# friction: xy, xz, yz, x-rx, y-ry, z-rz.
_SPATIAL_ZERO = {(0, 1), (0, 2), (1, 2), (0, 3), (1, 4), (2, 5)}
SPATIAL_B_ELEMENTS = tuple(
    (r, c) for r in range(6) for c in range(r, 6) if (r, c) not in _SPATIAL_ZERO
)
# Planar K_o variables (x, y, p): rows Kxx, Kyy, Kpp, Kxp, Kyp.
PLANAR_B_ELEMENTS = ((0, 0), (1, 1), (2, 2), (0, 2), (1, 2))
assert len(SPATIAL_B_ELEMENTS) == 15


# --------------------------------------------------------------------------- regions
def segment_samples(start, end, n: int) -> np.ndarray:
    """``n`` points of the segment, ``(n, dim)``; both ends included, ``n = 1`` the centre."""
    start = np.asarray(start, dtype=float)
    end = np.asarray(end, dtype=float)
    if n == 1:
        return ((start + end) / 2.0)[None, :]
    t = np.arange(n, dtype=float) / (n - 1)
    return start[None, :] + (end - start)[None, :] * t[:, None]


def segment_centre(start, end) -> np.ndarray:
    return (np.asarray(start, dtype=float) + np.asarray(end, dtype=float)) / 2.0


def segment_half_extent(start, end) -> float:
    return float(np.linalg.norm(np.asarray(end, float) - np.asarray(start, float)) / 2.0)


# --------------------------------------------------------------------------- matrices
def grasp_matrix(p: np.ndarray) -> np.ndarray:
    """``G`` of one grasp, ``p`` of shape ``(nf, dim)``: ``(2 nf, 3)`` or ``(3 nf, 6)``."""
    p = np.asarray(p, dtype=float)
    nf, dim = p.shape
    if dim == 2:
        G = np.zeros((2 * nf, 3))
        for i, (x, y) in enumerate(p):
            G[2 * i] = [1.0, 0.0, -y]
            G[2 * i + 1] = [0.0, 1.0, x]
        return G
    G = np.zeros((3 * nf, 6))
    for i, (x, y, z) in enumerate(p):
        cross = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])  # [p]_x
        G[3 * i : 3 * i + 3, 0:3] = np.eye(3)
        G[3 * i : 3 * i + 3, 3:6] = -cross
    return G


def stiffness_matrix(p: np.ndarray) -> np.ndarray:
    """``B`` of one grasp: column ``(i, axis)`` lists the selected elements of the rank-one
    ``g^T g``, ``g`` the row of ``G`` of finger i and that axis (``K_o = G^T K_f G``)."""
    G = grasp_matrix(p)
    elements = PLANAR_B_ELEMENTS if p.shape[1] == 2 else SPATIAL_B_ELEMENTS
    B = np.zeros((len(elements), G.shape[0]))
    for col, g in enumerate(G):
        outer = np.outer(g, g)
        for row, (r, c) in enumerate(elements):
            B[row, col] = outer[r, c]
    return B


# --------------------------------------------------------------------------- indices
def singular_threshold(shape) -> float:
    """``G`` counts as singular when ``lambda_min <= max(shape) * eps * lambda_max``, the
    numerical-rank tolerance of ``np.linalg.matrix_rank``: an SVD cannot tell a smaller
    ``lambda_min`` from 0 (e.g. spatial contacts on one line, where the exact value is 0)."""
    return max(shape) * np.finfo(float).eps


def vertex_angle(prev, cur, nxt) -> float:
    """Angle at ``cur`` in degrees, ``arctan2(|a x b|, a . b)``."""
    a = np.asarray(prev, float) - np.asarray(cur, float)
    b = np.asarray(nxt, float) - np.asarray(cur, float)
    a3 = np.zeros(3)
    b3 = np.zeros(3)
    a3[: a.size] = a
    b3[: b.size] = b
    return math.degrees(math.atan2(float(np.linalg.norm(np.cross(a3, b3))), float(a3 @ b3)))


def stability(p: np.ndarray) -> float:
    nf = len(p)
    if nf < 3:
        return math.nan
    bar = 180.0 * (nf - 2) / nf
    tmax = (nf - 2) * (180.0 - bar) + 2.0 * bar
    total = 0.0
    for i in range(nf):
        total += abs(vertex_angle(p[i - 1], p[i], p[(i + 1) % nf]) - bar)
    return total / tmax


def uncertainty(p, centres, halves, mode: str = "relative") -> float:
    terms = []
    for pi, c, h in zip(p, centres, halves, strict=True):
        d = float(np.linalg.norm(np.asarray(pi, float) - c))
        if mode == "absolute":
            terms.append(d)
        elif mode == "relative":
            terms.append(d / h if h > 0 else 0.0)
        else:
            raise ValueError(mode)
    return float(np.mean(terms))


def raw_indices(p, centres, halves, mode: str = "relative") -> np.ndarray:
    """The five raw indices of one grasp ``p`` ``(nf, dim)``, by their definitions."""
    p = np.asarray(p, dtype=float)
    G = grasp_matrix(p)
    lam = np.linalg.svd(G, compute_uv=False)
    lmin, lmax = lam.min(), lam.max()
    if lmin > singular_threshold(G.shape) * lmax:
        force, task = 1.0 / lmin, lmin / lmax
    else:
        force, task = math.inf, 0.0
    sig = np.linalg.svd(stiffness_matrix(p), compute_uv=False)  # min(rows, cols) values
    return np.array(
        [stability(p), uncertainty(p, centres, halves, mode), force, task, sig.min() / sig.max()]
    )


# --------------------------------------------------------------------------- batched
def _batched_G(P: np.ndarray) -> np.ndarray:
    """``G`` for ``P`` of shape ``(N, nf, dim)``, stacked ``(N, m nf, cols)``."""
    N, nf, dim = P.shape
    if dim == 2:
        G = np.zeros((N, nf, 2, 3))
        x, y = P[..., 0], P[..., 1]
        G[:, :, 0, 0] = 1.0
        G[:, :, 0, 2] = -y
        G[:, :, 1, 1] = 1.0
        G[:, :, 1, 2] = x
        return G.reshape(N, 2 * nf, 3)
    G = np.zeros((N, nf, 3, 6))
    x, y, z = P[..., 0], P[..., 1], P[..., 2]
    for a in range(3):
        G[:, :, a, a] = 1.0
    # -[p]_x
    G[:, :, 0, 4], G[:, :, 0, 5] = z, -y
    G[:, :, 1, 3], G[:, :, 1, 5] = -z, x
    G[:, :, 2, 3], G[:, :, 2, 4] = y, -x
    return G.reshape(N, 3 * nf, 6)


def _batched_B(G: np.ndarray, dim: int) -> np.ndarray:
    elements = PLANAR_B_ELEMENTS if dim == 2 else SPATIAL_B_ELEMENTS
    rows = [G[:, :, r] * G[:, :, c] for (r, c) in elements]  # each (N, m nf)
    return np.stack(rows, axis=1)


def _batched_stability(P: np.ndarray) -> np.ndarray:
    N, nf, dim = P.shape
    if nf < 3:
        return np.full(N, np.nan)
    bar = 180.0 * (nf - 2) / nf
    tmax = (nf - 2) * (180.0 - bar) + 2.0 * bar
    P3 = np.zeros((N, nf, 3))
    P3[..., :dim] = P
    a = np.roll(P3, 1, axis=1) - P3  # to previous vertex
    b = np.roll(P3, -1, axis=1) - P3  # to next vertex
    cross = np.linalg.norm(np.cross(a, b), axis=-1)
    dot = np.einsum("nij,nij->ni", a, b)
    theta = np.degrees(np.arctan2(cross, dot))
    return np.abs(theta - bar).sum(axis=1) / tmax


def batched_raw(P, centres, halves, mode: str = "relative") -> np.ndarray:
    """Raw indices ``(N, 5)`` of ``P`` ``(N, nf, dim)``; same math as :func:`raw_indices`."""
    P = np.asarray(P, dtype=float)
    N, nf, dim = P.shape
    centres = np.asarray(centres, dtype=float)
    halves = np.asarray(halves, dtype=float)
    out = np.empty((N, 5))
    out[:, 0] = _batched_stability(P)
    d = np.linalg.norm(P - centres[None], axis=-1)  # (N, nf)
    if mode == "relative":
        safe = np.where(halves > 0, halves, 1.0)
        d = np.where(halves[None] > 0, d / safe[None], 0.0)
    elif mode != "absolute":
        raise ValueError(mode)
    out[:, 1] = d.mean(axis=1)
    G = _batched_G(P)
    lam = np.linalg.svd(G, compute_uv=False)
    lmin, lmax = lam.min(axis=1), lam.max(axis=1)
    pos = lmin > singular_threshold(G.shape[1:]) * lmax
    with np.errstate(divide="ignore", invalid="ignore"):
        out[:, 2] = np.where(pos, 1.0 / lmin, np.inf)
        out[:, 3] = np.where(pos, lmin / lmax, 0.0)
    sig = np.linalg.svd(_batched_B(G, dim), compute_uv=False)
    out[:, 4] = sig.min(axis=1) / sig.max(axis=1)
    return out


def batched_cond_B(P) -> np.ndarray:
    """``cond(B) = sigma_max / sigma_min`` of every candidate (for error budgets)."""
    P = np.asarray(P, dtype=float)
    sig = np.linalg.svd(_batched_B(_batched_G(P), P.shape[2]), compute_uv=False)
    return sig.max(axis=1) / sig.min(axis=1)


# --------------------------------------------------------------------------- candidates
def candidate_digits(samples) -> np.ndarray:
    """``(N, nf)`` per-finger sample indices of every candidate, finger 1 slowest."""
    samples = tuple(int(n) for n in samples)
    N = math.prod(samples)
    return np.stack(np.unravel_index(np.arange(N), samples), axis=1)


def flat_index(digits, samples) -> int:
    k = 0
    for j, n in zip(digits, samples, strict=True):
        k = k * n + int(j)
    return k


def candidate_positions(points, samples) -> np.ndarray:
    """``(N, nf, dim)`` contact positions of every candidate."""
    digits = candidate_digits(samples)
    return np.stack([points[i][digits[:, i]] for i in range(len(points))], axis=1)


def coincident_mask(P: np.ndarray) -> np.ndarray:
    """True for candidates with two contacts closer than 1e-12 m."""
    N, nf, _ = P.shape
    bad = np.zeros(N, dtype=bool)
    for i in range(nf):
        for j in range(i + 1, nf):
            bad |= np.linalg.norm(P[:, i] - P[:, j], axis=-1) < COINCIDENT_DISTANCE
    return bad


# --------------------------------------------------------------------------- scoring
def bounds_of(raw: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """``(2, 5)``: minima and maxima of the finite raw values of the valid candidates
    (NaN where an index has no finite value)."""
    b = np.full((2, 5), np.nan)
    for k in range(5):
        v = raw[valid, k]
        v = v[np.isfinite(v)]
        if v.size:
            b[0, k], b[1, k] = v.min(), v.max()
    return b


#: An index whose spread over the set is at most this fraction of its magnitude is constant
#: up to rounding and normalizes to 1 (graspidx's extension of docs/model.md section 6).
CONSTANT_RTOL = 1e-12


def normalize(raw: np.ndarray, bounds: np.ndarray) -> np.ndarray:
    out = np.zeros_like(raw)
    for k in range(5):
        lo, hi = bounds[0, k], bounds[1, k]
        v = raw[:, k]
        fin = np.isfinite(v)
        if not np.isfinite(lo):
            continue  # nothing finite: all 0
        if hi - lo <= CONSTANT_RTOL * max(abs(hi), abs(lo)):
            out[fin, k] = 1.0  # constant up to rounding
        elif SMALLER_IS_BETTER[k]:
            out[fin, k] = (hi - v[fin]) / (hi - lo)
        else:
            out[fin, k] = (v[fin] - lo) / (hi - lo)
    return out


def used_indices(weights, fingers: int) -> list[int]:
    used = [k for k in range(5) if weights[k] > 0 and not (k == 0 and fingers < 3)]
    if not used:
        raise ValueError("no index with a positive weight is defined for this problem")
    return used


def composite(norm: np.ndarray, weights, fingers: int) -> np.ndarray:
    w = np.asarray(weights, dtype=float)
    used = used_indices(w, fingers)
    terms = np.stack([norm[:, k] ** w[k] for k in used], axis=1)
    return terms.min(axis=1)


def ranking(comp: np.ndarray) -> np.ndarray:
    """Flat indices of the valid (non-NaN) candidates, best first, ties to lowest index."""
    idx = np.flatnonzero(~np.isnan(comp))
    order = np.lexsort((idx, -comp[idx]))  # primary: -composite, secondary: index
    return idx[order]


@dataclass
class OraclePlan:
    """Everything the oracle computes for a problem; excluded rows of raw, normalized and
    composite are NaN."""

    positions: np.ndarray  # (N, nf, dim)
    raw: np.ndarray  # (N, 5)
    normalized: np.ndarray  # (N, 5)
    composite: np.ndarray  # (N,)
    excluded: np.ndarray  # (N,) bool
    bounds: np.ndarray  # (2, 5)
    order: np.ndarray  # ranking of valid candidates, best first

    @property
    def best(self) -> int:
        return int(self.order[0])

    @property
    def count(self) -> int:
        return len(self.composite)


def plan(segments, samples, weights, mode: str = "relative") -> OraclePlan:
    """Plan over segment regions ``[(start, end), ...]``; ``samples`` int or per finger."""
    nf = len(segments)
    if isinstance(samples, (int, np.integer)):
        samples = [int(samples)] * nf
    samples = [int(n) for n in samples]
    points = [segment_samples(s, e, n) for (s, e), n in zip(segments, samples, strict=True)]
    centres = np.array([segment_centre(s, e) for s, e in segments])
    halves = np.array([segment_half_extent(s, e) for s, e in segments])
    P = candidate_positions(points, samples)
    excl = coincident_mask(P)
    raw = np.full((len(P), 5), np.nan)
    norm = np.full((len(P), 5), np.nan)
    comp = np.full(len(P), np.nan)
    valid = ~excl
    if valid.any():
        with np.errstate(divide="ignore", invalid="ignore"):
            raw[valid] = batched_raw(P[valid], centres, halves, mode)
    bnd = bounds_of(raw, valid)
    if valid.any():
        norm[valid] = normalize(raw[valid], bnd)
        comp[valid] = composite(norm[valid], weights, nf)
    return OraclePlan(P, raw, norm, comp, excl, bnd, ranking(comp))


# --------------------------------------------------------------------------- the seed
SEED_WEIGHTS = (1.0, 1.5, 1.0, 1.0, 1.0)
SEED_REGIONS = {
    "a": [((-0.03, -0.07), (-0.03, -0.03)), ((0.03, -0.07), (0.03, -0.04)),
          ((-0.02, -0.1), (0.02, -0.1))],
    "b": [((-0.03, -0.07), (-0.03, -0.04)), ((0.03, -0.07), (0.03, -0.05)),
          ((-0.02, -0.1), (0.02, -0.1))],
}
