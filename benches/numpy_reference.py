"""A vectorized NumPy implementation of graspidx's plan (docs/model.md), the baseline of
``bench_plan.py``.

This is what a competent NumPy user would write: candidates are decoded from flat indices
in chunks, each chunk's contact positions are built as one ``(C, nf, dim)`` array, and the
indices come from batched linear algebra on stacked matrices -- ``np.linalg.eigvalsh`` of
the small ``G^T G`` (3x3 planar, 6x6 spatial) for the grasp Jacobian, and
``np.linalg.svd(B, compute_uv=False)`` for the stiffness mapping (squaring B would square its
condition number). Chunking bounds the memory of the big intermediates (``G`` and ``B``
stacks); the raw indices themselves (40 bytes per candidate) are kept for the second,
normalizing step.

Entry point: :func:`plan_numpy`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

SMALLER_IS_BETTER = np.array([True, True, True, False, False])
COINCIDENT_DISTANCE = 1e-12
CHUNK = 1 << 15

# Planar K_o elements (x, y, p): Kxx, Kyy, Kpp, Kxp, Kyp.
_PLANAR_B = ((0, 0), (1, 1), (2, 2), (0, 2), (1, 2))
# Spatial: 21 upper-triangle elements, row-major, minus xy, xz, yz, x-rx, y-ry, z-rz.
_SPATIAL_B = tuple(
    (r, c)
    for r in range(6)
    for c in range(r, 6)
    if (r, c) not in {(0, 1), (0, 2), (1, 2), (0, 3), (1, 4), (2, 5)}
)


def sample_regions(regions: Sequence[np.ndarray], samples: Sequence[int]) -> list[np.ndarray]:
    """Sample points ``(n_i, dim)`` of each segment region ``[start, end]``."""
    out = []
    for seg, n in zip(regions, samples, strict=True):
        seg = np.asarray(seg, dtype=float)
        start, end = seg[0], seg[1]
        if n == 1:
            out.append(((start + end) / 2)[None])
        else:
            t = np.arange(n, dtype=float) / (n - 1)
            out.append(start + (end - start) * t[:, None])
    return out


def _jacobian_rows(P: np.ndarray) -> np.ndarray:
    """Rows of ``G`` for ``P`` ``(C, nf, dim)``: ``(C, nf * m, cols)``."""
    C, nf, dim = P.shape
    if dim == 2:
        G = np.zeros((C, nf, 2, 3))
        G[..., 0, 0] = 1.0
        G[..., 1, 1] = 1.0
        G[..., 0, 2] = -P[..., 1]
        G[..., 1, 2] = P[..., 0]
        return G.reshape(C, 2 * nf, 3)
    G = np.zeros((C, nf, 3, 6))
    x, y, z = P[..., 0], P[..., 1], P[..., 2]
    G[..., 0, 0] = G[..., 1, 1] = G[..., 2, 2] = 1.0
    G[..., 0, 4], G[..., 0, 5] = z, -y
    G[..., 1, 3], G[..., 1, 5] = -z, x
    G[..., 2, 3], G[..., 2, 4] = y, -x
    return G.reshape(C, 3 * nf, 6)


def raw_indices(P: np.ndarray, centres: np.ndarray, halves: np.ndarray) -> np.ndarray:
    """Raw indices ``(C, 5)`` of the candidates ``P`` ``(C, nf, dim)`` (relative uncertainty)."""
    C, nf, dim = P.shape
    raw = np.empty((C, 5))
    # stability: vertex angles of the closed polygon, arctan2(|a x b|, a . b)
    if nf >= 3:
        a = np.roll(P, 1, axis=1) - P
        b = np.roll(P, -1, axis=1) - P
        if dim == 2:
            cross = np.abs(a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0])
        else:
            cross = np.linalg.norm(np.cross(a, b), axis=-1)
        theta = np.degrees(np.arctan2(cross, (a * b).sum(axis=-1)))
        bar = 180.0 * (nf - 2) / nf
        tmax = (nf - 2) * (180.0 - bar) + 2.0 * bar
        raw[:, 0] = np.abs(theta - bar).sum(axis=1) / tmax
    else:
        raw[:, 0] = np.nan
    # uncertainty, relative to each region's half-extent (a point region's term is 0)
    d = np.linalg.norm(P - centres, axis=-1)
    rel = np.divide(d, halves, out=np.zeros_like(d), where=halves > 0)
    raw[:, 1] = rel.mean(axis=1)
    # force ratio and task isotropy from the eigenvalues of G^T G
    G = _jacobian_rows(P)
    lam2 = np.linalg.eigvalsh(np.einsum("cki,ckj->cij", G, G))
    lam = np.sqrt(np.clip(lam2, 0.0, None))
    lmin, lmax = lam[:, 0], lam[:, -1]
    singular = lmin <= max(G.shape[1:]) * np.finfo(float).eps * lmax
    with np.errstate(divide="ignore", invalid="ignore"):
        raw[:, 2] = np.where(singular, np.inf, 1.0 / lmin)
        raw[:, 3] = np.where(singular, 0.0, lmin / lmax)
    # stiffness isotropy: singular values of B (columns: selected elements of g^T g)
    elements = _PLANAR_B if dim == 2 else _SPATIAL_B
    B = np.stack([G[:, :, r] * G[:, :, c] for r, c in elements], axis=1)
    sig = np.linalg.svd(B, compute_uv=False)
    raw[:, 4] = sig[:, -1] / sig[:, 0]
    return raw


def _excluded(P: np.ndarray) -> np.ndarray:
    nf = P.shape[1]
    bad = np.zeros(P.shape[0], dtype=bool)
    for i in range(nf):
        for j in range(i + 1, nf):
            bad |= np.linalg.norm(P[:, i] - P[:, j], axis=-1) < COINCIDENT_DISTANCE
    return bad


def plan_numpy(
    regions_as_arrays: Sequence[np.ndarray],
    samples: int | Sequence[int],
    weights: Sequence[float],
    *,
    limit: int | None = None,
    chunk: int = CHUNK,
) -> tuple[int, float, np.ndarray]:
    """Plan over segment regions given as ``(2, dim)`` arrays ``[start, end]``.

    Returns ``(best_index, composite_best, bounds)``, bounds ``(2, 5)`` (row 0 minima, row 1
    maxima of the finite raw values; NaN where none). ``limit`` restricts the search to the
    first ``limit`` flat indices (for timing a subset of a large problem; the result is then
    the optimum *of that subset*).
    """
    nf = len(regions_as_arrays)
    if isinstance(samples, (int, np.integer)):
        samples = [int(samples)] * nf
    samples = tuple(int(n) for n in samples)
    regions = [np.asarray(r, dtype=float) for r in regions_as_arrays]
    points = sample_regions(regions, samples)
    centres = np.array([(r[0] + r[1]) / 2 for r in regions])
    halves = np.array([np.linalg.norm(r[1] - r[0]) / 2 for r in regions])
    total = math.prod(samples)
    n = total if limit is None else min(limit, total)
    w = np.asarray(weights, dtype=float)
    used = [k for k in range(5) if w[k] > 0 and not (k == 0 and nf < 3)]
    if not used:
        raise ValueError("no usable positive weight")

    raw = np.empty((n, 5))
    for lo in range(0, n, chunk):
        idx = np.arange(lo, min(lo + chunk, n))
        digits = np.unravel_index(idx, samples)
        P = np.stack([points[i][digits[i]] for i in range(nf)], axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            r = raw_indices(P, centres, halves)
        r[_excluded(P)] = np.nan
        raw[lo : lo + len(idx)] = r
    excluded = np.isnan(raw).all(axis=1)

    finite = np.isfinite(raw)
    bounds = np.full((2, 5), np.nan)
    for k in range(5):
        col = raw[finite[:, k], k]
        if col.size:
            bounds[0, k], bounds[1, k] = col.min(), col.max()
    lo_b, hi_b = bounds
    span = hi_b - lo_b
    with np.errstate(invalid="ignore", divide="ignore"):
        norm = np.where(SMALLER_IS_BETTER, (hi_b - raw) / span, (raw - lo_b) / span)
    norm = np.where(span == 0, 1.0, norm)
    norm = np.where(finite, norm, 0.0)
    comp = np.min(norm[:, used] ** w[used], axis=1)
    comp[excluded] = -np.inf
    best = int(np.argmax(comp))  # first maximum: ties go to the lowest index
    return best, float(comp[best]), bounds
