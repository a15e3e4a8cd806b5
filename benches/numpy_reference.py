"""A vectorized NumPy implementation of graspidx's plan (docs/model.md), the baseline of
``bench_plan.py`` and the cross-check of ``tests/test_numpy_reference.py``.

It shares no code with graspidx: the regions are sampled here (docs/model.md section 5,
with the formulas of ``Region::sample``, ``normals``, ``centre`` and ``half_extent``, so the
samples agree with graspidx's to the bit), and so are ``G``, ``B``, the five raw indices, the
bounds and the composite, for every region kind (segment, polyline, rectangle and disc
patch, point set), every contact model (point contact with friction, frictionless, soft
finger) and both uncertainty modes.

This is what a competent NumPy user would write: each finger's per-sample blocks (the rows
of ``G``, their Gram matrices, the columns of ``B``) are built once; candidates are decoded
from flat indices in chunks, and each chunk's indices come from batched linear algebra on
the gathered stacks -- ``np.linalg.eigvalsh`` of the small Gram matrix of ``G`` (``G^T G``,
or ``G G^T`` when ``G`` has fewer rows than columns), with ``np.linalg.svd`` of ``G`` for
the few ill-conditioned candidates where the Gram matrix would lose the small singular
value's digits (and could not tell rank deficiency from rounding), and
``np.linalg.svd(B, compute_uv=False)`` for the stiffness mapping. Chunking bounds the memory
of the big intermediates; the raw indices themselves (40 bytes per candidate) are kept for
the second, normalizing step.

Entry points: :func:`plan_numpy_problem` (a ``graspidx.Problem``, read through its public
attributes only), :func:`evaluate_numpy_problem` (every candidate's composite) and
:func:`plan_numpy` (segment regions as arrays, point contacts with friction).
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

SMALLER_IS_BETTER = np.array([True, True, True, False, False])
COINCIDENT_DISTANCE = 1e-12
#: A spread within this fraction of an index's magnitude is constant (docs/model.md 6).
CONSTANT_RTOL = 1e-12
#: Below this ``sigma_min / sigma_max`` the Gram matrix's eigenvalues lose too many digits
#: (their relative error grows like ``eps / ratio**2``): such candidates take the SVD of G.
GRAM_RATIO = 1e-2
CHUNK = 1 << 14
EPS = float(np.finfo(float).eps)
CONTACT_MODELS = ("point_friction", "frictionless", "soft_finger")

# Planar K_o elements (x, y, p): Kxx, Kyy, Kpp, Kxp, Kyp.
_PLANAR_B = ((0, 0), (1, 1), (2, 2), (0, 2), (1, 2))
# Spatial: 21 upper-triangle elements, row-major, minus xy, xz, yz, x-rx, y-ry, z-rz.
_SPATIAL_B = tuple(
    (r, c)
    for r in range(6)
    for c in range(r, 6)
    if (r, c) not in {(0, 1), (0, 2), (1, 2), (0, 3), (1, 4), (2, 5)}
)


# --------------------------------------------------------------------------- regions
@dataclass(frozen=True)
class SampledRegion:
    """One finger's samples ``(k, dim)``, their inward unit normals ``(k, dim)`` (None where
    the region has none), the region's centre ``(dim,)`` and half-extent (metres)."""

    points: np.ndarray
    normals: np.ndarray | None
    centre: np.ndarray
    half_extent: float


def _norm(v: np.ndarray) -> np.ndarray:
    """Euclidean norms along the last axis, summing the squares in coordinate order."""
    return np.sqrt((v * v).sum(axis=-1))


def _perpendicular(d: np.ndarray) -> np.ndarray:
    """The planar unit perpendicular ``(-d_y, d_x) / |d|`` of a planar direction."""
    length = float(_norm(d))
    return np.array([-d[1] / length, d[0] / length])


def _towards_origin(n: np.ndarray, at: np.ndarray) -> np.ndarray | None:
    """``n`` or ``-n``, whichever points from ``at`` towards the origin; None when the line or
    plane through ``at`` passes through the origin."""
    side = -float(n @ at)
    if abs(side) <= 1e-12 * max(float(_norm(at)), 1.0):
        return None
    return n if side > 0 else -n


def _repeat(normal: np.ndarray | None, k: int) -> np.ndarray | None:
    return None if normal is None else np.tile(normal, (k, 1))


def sample_segment(start: Any, end: Any, n: int, normal: Any = None) -> SampledRegion:
    """``start + (end - start) j / (n - 1)``, both ends included; ``n = 1`` is the centre. The
    normal: the given one, else (planar) the perpendicular on the side of the origin."""
    start, end = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
    d = end - start
    centre = start + d * 0.5
    if n == 1:
        pts = centre[None]
    else:
        pts = start + d * (np.arange(n, dtype=float) / (n - 1))[:, None]
    if normal is not None:
        nrm: np.ndarray | None = np.asarray(normal, dtype=float)
    elif start.shape[0] == 2 and float(_norm(d)) > 0:
        nrm = _towards_origin(_perpendicular(d), start)
    else:
        nrm = None
    return SampledRegion(pts, _repeat(nrm, n), centre, 0.5 * float(_norm(d)))


def _polyline_at(vertices: np.ndarray, s: np.ndarray) -> np.ndarray:
    """The points at arc lengths ``s`` along the polyline (walking its edges in order, as
    graspidx does, so the rounding is the same)."""
    left = np.array(s, dtype=float)
    out = np.tile(vertices[-1], (left.shape[0], 1))
    todo = np.ones(left.shape[0], dtype=bool)
    for a, b in zip(vertices[:-1], vertices[1:], strict=True):
        length = float(_norm(b - a))
        here = todo & (left <= length)
        out[here] = a + (b - a) * (left[here] / length)[:, None]
        todo &= ~here
        left = np.where(todo, left - length, left)
    return out


def sample_polyline(vertices: Any, n: int) -> SampledRegion:
    """``n`` samples evenly by arc length, both ends included; the centre is the arc-length
    midpoint, the half-extent the largest distance from it to a vertex. Planar samples take
    their (nearest) edge's perpendicular on the side of the origin as normal."""
    v = np.asarray(vertices, dtype=float)
    total = float(np.cumsum(_norm(np.diff(v, axis=0)))[-1])
    centre = _polyline_at(v, np.array([0.5 * total]))[0]
    if n == 1:
        pts = centre[None]
    else:
        pts = _polyline_at(v, total * np.arange(n, dtype=float) / (n - 1))
    normals = None
    if v.shape[1] == 2:
        a, d = v[:-1], np.diff(v, axis=0)  # (e, 2)
        rel = pts[:, None, :] - a[None]  # (k, e, 2)
        t = np.clip((rel * d).sum(axis=-1) / (d * d).sum(axis=-1), 0.0, 1.0)
        dist = _norm(pts[:, None, :] - (a + d * t[..., None]))
        edge = np.argmin(dist, axis=1)  # first minimum: the lowest edge on a tie
        per_edge = [_towards_origin(_perpendicular(d[e]), v[e]) for e in range(len(d))]
        if all(per_edge[e] is not None for e in set(edge.tolist())):
            normals = np.array([per_edge[e] for e in edge])
    half = float(_norm(v - centre).max())
    return SampledRegion(pts, normals, centre, half)


def sample_patch(centre: Any, u: Any, v: Any, shape: str, n: int,
                 normal: Any = None) -> SampledRegion:
    """A rectangle ``centre + a u + b v`` on an ``n x n`` grid (row-major in ``u``, then
    ``v``), or a disc of radius ``|u|``: its centre and ``n - 1`` rings of ``6 k`` points. The
    normal: the given one, else the plane normal on the side of the origin."""
    c, u, v = (np.asarray(x, dtype=float) for x in (centre, u, v))
    if shape == "rectangle":
        t = np.zeros(1) if n == 1 else -1.0 + 2.0 * np.arange(n, dtype=float) / (n - 1)
        pts = ((c + u * t[:, None])[:, None, :] + v * t[None, :, None]).reshape(-1, 3)
        half = math.sqrt(float(u @ u) + float(v @ v))
    elif shape == "disc":
        radius = float(_norm(u))
        e1 = u / radius
        w = np.cross(np.cross(u, v), u)
        e2 = w / _norm(w)
        rings = [c[None]]
        for k in range(1, n):
            r = radius * k / (n - 1)
            phi = 2.0 * math.pi * np.arange(6 * k, dtype=float) / (6 * k)
            # math.cos / math.sin: the C library's, as graspidx's f64::cos / sin
            cos = np.array([math.cos(p) for p in phi])
            sin = np.array([math.sin(p) for p in phi])
            rings.append(c + e1 * (r * cos)[:, None] + e2 * (r * sin)[:, None])
        pts = np.concatenate(rings)
        half = radius
    else:
        raise ValueError(f"unknown patch shape {shape!r}")
    if normal is not None:
        nrm: np.ndarray | None = np.asarray(normal, dtype=float)
    else:
        plane = np.cross(u, v)
        nrm = _towards_origin(plane / _norm(plane), c)
    return SampledRegion(pts, _repeat(nrm, len(pts)), c, half)


def sample_points(points: Any, normals: Any = None) -> SampledRegion:
    """An explicit point set: every point a sample; centre the centroid (summed in order),
    half-extent the largest distance from it."""
    p = np.array(points, dtype=float)
    centre = np.cumsum(p, axis=0)[-1] / len(p)
    nrm = None if normals is None else np.array(normals, dtype=float)
    return SampledRegion(p, nrm, centre, float(_norm(p - centre).max()))


def sample_region(region: Any, n: int) -> SampledRegion:
    """Samples a graspidx region (``Segment``, ``Polyline``, ``Patch`` or ``Points``) from its
    public attributes, with sampling parameter ``n``."""
    kind = region.kind
    if kind == "segment":
        return sample_segment(region.start, region.end, n, region.normal)
    if kind == "polyline":
        return sample_polyline(region.vertices, n)
    if kind == "patch":
        return sample_patch(region.centre, region.u, region.v, region.shape, n, region.normal)
    if kind == "points":
        return sample_points(region.coords, region.normal_vectors)
    raise ValueError(f"unknown region kind {kind!r}")


def sample_regions(regions: Sequence[np.ndarray], samples: Sequence[int]) -> list[np.ndarray]:
    """Sample points ``(n_i, dim)`` of each segment region ``[start, end]``."""
    return [sample_segment(seg[0], seg[1], n).points
            for seg, n in zip(regions, samples, strict=True)]


# --------------------------------------------------------------------------- G and B
def contact_rows(p: np.ndarray, n: np.ndarray | None, model: str) -> np.ndarray:
    """The rows of ``G_i`` of contacts ``p`` ``(k, dim)`` with normals ``n``: ``(k, m, t)``
    (docs/model.md section 2; ``t`` = 3 planar, 6 spatial)."""
    k, dim = p.shape
    if model == "point_friction" or model == "soft_finger":
        if dim == 2:
            rows = np.zeros((k, 2, 3))
            rows[:, 0, 0] = rows[:, 1, 1] = 1.0
            rows[:, 0, 2], rows[:, 1, 2] = -p[:, 1], p[:, 0]
        else:
            rows = np.zeros((k, 3, 6))
            x, y, z = p[:, 0], p[:, 1], p[:, 2]
            rows[:, 0, 0] = rows[:, 1, 1] = rows[:, 2, 2] = 1.0
            rows[:, 0, 4], rows[:, 0, 5] = z, -y  # -[p]_x
            rows[:, 1, 3], rows[:, 1, 5] = -z, x
            rows[:, 2, 3], rows[:, 2, 4] = y, -x
        if model == "point_friction":
            return rows
        if dim == 2:
            raise ValueError("the soft-finger model is spatial")
        assert n is not None
        torsion = np.zeros((k, 1, 6))
        torsion[:, 0, 3:] = n
        return np.concatenate([rows, torsion], axis=1)
    if model == "frictionless":
        assert n is not None
        if dim == 2:
            moment = (p[:, 0] * n[:, 1] - p[:, 1] * n[:, 0])[:, None]
        else:
            moment = np.cross(p, n)
        return np.concatenate([n, moment], axis=1)[:, None, :]
    raise ValueError(f"unknown contact model {model!r}")


def stiffness_pairs(dim: int, model: str) -> tuple[tuple[int, int], ...]:
    """The ``K_o`` elements ``(row, col)`` that are the rows of ``B`` (docs/model.md 3)."""
    if model == "frictionless":
        t = 3 if dim == 2 else 6
        return tuple((r, c) for r in range(t) for c in range(r, t))
    return _PLANAR_B if dim == 2 else _SPATIAL_B


# --------------------------------------------------------------------------- the search
@dataclass
class Prepared:
    """A problem sampled once, with every sample's blocks: what each chunk gathers."""

    counts: tuple[int, ...]
    points: list[np.ndarray]  # per finger (k_f, dim)
    uncertainty: list[np.ndarray]  # per finger (k_f,): the uncertainty terms
    rows: list[np.ndarray]  # per finger (k_f, m, t): rows of G
    grams: list[np.ndarray]  # per finger (k_f, t, t): G_f^T G_f
    columns: list[np.ndarray]  # per finger (k_f, P, m): columns of B

    @property
    def fingers(self) -> int:
        """Number of fingers."""
        return len(self.counts)

    @property
    def count(self) -> int:
        """Number of candidates."""
        return math.prod(self.counts)


def prepare(regions: Sequence[SampledRegion], contact: str = "point_friction",
            uncertainty: str = "relative") -> Prepared:
    """Every finger's per-sample uncertainty terms and blocks of ``G`` and ``B``."""
    if contact not in CONTACT_MODELS:
        raise ValueError(f"unknown contact model {contact!r}")
    if uncertainty not in ("relative", "absolute"):
        raise ValueError(f"unknown uncertainty mode {uncertainty!r}")
    dim = regions[0].points.shape[1]
    pairs = stiffness_pairs(dim, contact)
    r_idx, c_idx = np.array(pairs).T
    unc, rows, grams, columns = [], [], [], []
    for i, reg in enumerate(regions):
        if contact != "point_friction" and reg.normals is None:
            raise ValueError(f"region {i} has no contact normals")
        d = _norm(reg.points - reg.centre)
        if uncertainty == "absolute":
            unc.append(d)
        elif reg.half_extent > 0:
            unc.append(d / reg.half_extent)
        else:
            unc.append(np.zeros_like(d))
        g = contact_rows(reg.points, reg.normals, contact)
        rows.append(g)
        grams.append(np.einsum("kmi,kmj->kij", g, g))
        columns.append((g[:, :, r_idx] * g[:, :, c_idx]).transpose(0, 2, 1))
    return Prepared(tuple(len(r.points) for r in regions), [r.points for r in regions],
                    unc, rows, grams, columns)


def _stability(P: np.ndarray) -> np.ndarray:
    """The stability index of each closed polygon ``P`` ``(C, nf, dim)`` (NaN below 3)."""
    C, nf, dim = P.shape
    if nf < 3:
        return np.full(C, np.nan)
    a = np.roll(P, 1, axis=1) - P
    b = np.roll(P, -1, axis=1) - P
    if dim == 2:
        cross = np.abs(a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0])
    else:
        cross = _norm(np.cross(a, b))
    theta = np.degrees(np.arctan2(cross, (a * b).sum(axis=-1)))
    theta[~(a.any(axis=-1) & b.any(axis=-1))] = np.nan  # a vanishing edge
    bar = 180.0 * (nf - 2) / nf
    tmax = (nf - 2) * (180.0 - bar) + 2.0 * bar
    return np.abs(theta - bar).sum(axis=1) / tmax


def _extremes(lo: np.ndarray, hi: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    """``lo`` with the rank cut-off applied: 0 at or below ``max(rows, cols) eps hi``."""
    return np.where(lo <= max(shape) * EPS * hi, 0.0, lo)


def _grasp_indices(prep: Prepared, digits: Sequence[np.ndarray],
                   G: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(force_ratio, task_isotropy)`` of the gathered ``G`` ``(C, R, t)``."""
    R, t = G.shape[1:]
    if R >= t:
        gram = sum(prep.grams[f][digits[f]] for f in range(prep.fingers))
    else:
        gram = G @ G.transpose(0, 2, 1)
    lam = np.sqrt(np.clip(np.linalg.eigvalsh(gram), 0.0, None))
    lo, hi = lam[:, 0], lam[:, -1]
    ill = lo < GRAM_RATIO * hi
    if ill.any():
        s = np.linalg.svd(G[ill], compute_uv=False)
        lo[ill], hi[ill] = s[:, -1], s[:, 0]
    lo = _extremes(lo, hi, (R, t))
    safe = lo > 0
    force = np.full(lo.shape, np.inf)
    task = np.zeros(lo.shape)
    np.divide(1.0, lo, out=force, where=safe)
    np.divide(lo, hi, out=task, where=safe)
    return force, task


def _stiffness_isotropy(B: np.ndarray) -> np.ndarray:
    """``sigma_min(B) / sigma_max(B)`` of the gathered ``B`` ``(C, P, R)``; 0 when ``B``
    vanishes or is rank-deficient."""
    s = np.linalg.svd(B, compute_uv=False)
    lo, hi = _extremes(s[:, -1], s[:, 0], B.shape[1:]), s[:, 0]
    out = np.zeros(lo.shape)
    np.divide(lo, hi, out=out, where=hi > 0)
    return out


def _excluded(P: np.ndarray) -> np.ndarray:
    """Whether two contacts of each candidate coincide (closer than 1e-12 m)."""
    nf = P.shape[1]
    bad = np.zeros(P.shape[0], dtype=bool)
    for i in range(nf):
        for j in range(i + 1, nf):
            bad |= _norm(P[:, i] - P[:, j]) < COINCIDENT_DISTANCE
    return bad


def raw_chunk(prep: Prepared, digits: Sequence[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """The raw indices ``(C, 5)`` of the candidates with per-finger sample indices
    ``digits`` and whether each is excluded (its row then NaN)."""
    nf = prep.fingers
    P = np.stack([prep.points[f][digits[f]] for f in range(nf)], axis=1)
    raw = np.empty((P.shape[0], 5))
    with np.errstate(invalid="ignore", divide="ignore"):
        raw[:, 0] = _stability(P)
    raw[:, 1] = sum(prep.uncertainty[f][digits[f]] for f in range(nf)) / nf
    G = np.concatenate([prep.rows[f][digits[f]] for f in range(nf)], axis=1)
    raw[:, 2], raw[:, 3] = _grasp_indices(prep, digits, G)
    B = np.concatenate([prep.columns[f][digits[f]] for f in range(nf)], axis=2)
    raw[:, 4] = _stiffness_isotropy(B)
    excluded = _excluded(P)
    raw[excluded] = np.nan
    return raw, excluded


def _chunks(prep: Prepared, n: int, chunk: int) -> Iterator[tuple[int, tuple[np.ndarray, ...]]]:
    for lo in range(0, n, chunk):
        idx = np.arange(lo, min(lo + chunk, n))
        yield lo, np.unravel_index(idx, prep.counts)  # finger 1 slowest


def bounds_of(raw: np.ndarray) -> np.ndarray:
    """``(2, 5)``: minima and maxima of the finite raw values (NaN where none)."""
    finite = np.isfinite(raw)
    bounds = np.stack([np.where(finite, raw, np.inf).min(axis=0),
                       np.where(finite, raw, -np.inf).max(axis=0)])
    bounds[:, ~finite.any(axis=0)] = np.nan
    return bounds


def composite(raw: np.ndarray, bounds: np.ndarray, weights: Sequence[float],
              fingers: int) -> np.ndarray:
    """The composite ``min_k Itilde_k ** w_k`` of each row of ``raw`` (docs/model.md 6)."""
    w = np.asarray(weights, dtype=float)
    used = [k for k in range(5) if w[k] > 0 and not (k == 0 and fingers < 3)]
    if not used:
        raise ValueError("no usable positive weight")
    lo_b, hi_b = bounds
    with np.errstate(invalid="ignore"):
        spread = hi_b - lo_b
        span = np.where(spread > CONSTANT_RTOL * np.maximum(abs(hi_b), abs(lo_b)), spread, 0.0)
    finite = np.isfinite(raw)
    with np.errstate(invalid="ignore", divide="ignore"):
        norm = np.where(SMALLER_IS_BETTER, hi_b - raw, raw - lo_b) / span
    norm = np.where(span == 0, 1.0, norm)
    norm = np.where(finite, norm, 0.0)
    return np.min(norm[:, used] ** w[used], axis=1)


def evaluate_prepared(prep: Prepared, weights: Sequence[float], *, limit: int | None = None,
                      chunk: int = CHUNK) -> tuple[np.ndarray, np.ndarray]:
    """Every candidate's composite (``-inf`` where excluded) and the bounds ``(2, 5)``, over
    the first ``limit`` flat indices (all by default)."""
    n = prep.count if limit is None else min(limit, prep.count)
    raw = np.empty((n, 5))
    excluded = np.empty(n, dtype=bool)
    for lo, digits in _chunks(prep, n, chunk):
        r, e = raw_chunk(prep, digits)
        raw[lo : lo + len(r)] = r
        excluded[lo : lo + len(r)] = e
    bounds = bounds_of(raw)
    comp = composite(raw, bounds, weights, prep.fingers)
    comp[excluded] = -np.inf
    return comp, bounds


def prepare_problem(problem: Any) -> Prepared:
    """A ``graspidx.Problem`` prepared from its public attributes (regions, samples,
    contact, uncertainty)."""
    regions = [sample_region(r, n) for r, n in zip(problem.regions, problem.samples,
                                                    strict=True)]
    return prepare(regions, problem.contact, problem.uncertainty)


def evaluate_numpy_problem(problem: Any, weights: Sequence[float], *, limit: int | None = None,
                           chunk: int = CHUNK) -> tuple[np.ndarray, np.ndarray]:
    """Every candidate's composite (``-inf`` where excluded) and the bounds ``(2, 5)`` of a
    ``graspidx.Problem``."""
    return evaluate_prepared(prepare_problem(problem), weights, limit=limit, chunk=chunk)


def _best(comp: np.ndarray, bounds: np.ndarray) -> tuple[int, float, np.ndarray]:
    best = int(np.argmax(comp))  # first maximum: ties go to the lowest index
    return best, float(comp[best]), bounds


def plan_numpy_problem(problem: Any, weights: Sequence[float], *, limit: int | None = None,
                       chunk: int = CHUNK) -> tuple[int, float, np.ndarray]:
    """Plan a ``graspidx.Problem`` (any region kind, contact model, uncertainty mode).

    Returns ``(best_index, composite_best, bounds)``, bounds ``(2, 5)`` (row 0 minima, row 1
    maxima of the finite raw values; NaN where none). ``limit`` restricts the search to the
    first ``limit`` flat indices (for timing a subset of a large problem; the result is then
    the optimum *of that subset*).
    """
    return _best(*evaluate_numpy_problem(problem, weights, limit=limit, chunk=chunk))


def plan_numpy(
    regions_as_arrays: Sequence[np.ndarray],
    samples: int | Sequence[int],
    weights: Sequence[float],
    *,
    limit: int | None = None,
    chunk: int = CHUNK,
) -> tuple[int, float, np.ndarray]:
    """Plan over segment regions given as ``(2, dim)`` arrays ``[start, end]``, point
    contacts with friction, relative uncertainty; returns as :func:`plan_numpy_problem`."""
    nf = len(regions_as_arrays)
    if isinstance(samples, (int, np.integer)):
        samples = [int(samples)] * nf
    regions = [sample_segment(np.asarray(r, dtype=float)[0], np.asarray(r, dtype=float)[1],
                              int(n))
               for r, n in zip(regions_as_arrays, samples, strict=True)]
    return _best(*evaluate_prepared(prepare(regions), weights, limit=limit, chunk=chunk))
