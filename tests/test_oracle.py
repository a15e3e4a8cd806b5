"""graspidx against an independent NumPy implementation of docs/model.md (tests/oracle.py).

Part 1 checks the oracle itself against the seed (Table 2, Table 3, "the 1149th grasp
sample", the optima of Fig. 6(a) and 6(b)); it needs no graspidx. Part 2 compares
``graspidx.plan`` / ``graspidx.evaluate`` with the oracle on random problems.

Tolerances. The comparison is 1e-12 relative, with absolute floors derived from how errors
propagate, never a blanket loosening:

* raw: ``rtol = 1e-12``; uncertainty gets an absolute floor of ``8 eps max|p| / min h``
  (a contact sampled at a region's centre is there only up to one rounding of its
  coordinates, so a zero term may come out as ~1e-16 / h in either implementation);
* stiffness_isotropy: ``rtol = 1e-12 + 4 eps cond(B)`` per candidate, because the oracle's
  ``np.linalg.svd(B)`` is backward stable (absolute error ~ eps sigma_max per singular
  value) and therefore only ``eps cond(B)``-accurate relative for ``sigma_min / sigma_max``;
  graspidx's closed-form kernel can be more accurate than the oracle there;
* normalized: the raw tolerance ``e_k`` of index k carried through ``(hi - v)/(hi - lo)``:
  ``4 e_k / (hi - lo)`` (v, hi and lo may each be off by e_k), plus ``rtol = 1e-12``;
* composite: ``|min_k a_k - min_k b_k| <= max_k |a_k - b_k|`` and ``|a^w - b^w|`` bounded
  from ``|a - b|`` (mean value theorem for w >= 1, ``|a-b|^w`` for w < 1), plus 1e-12
  relative for ``pow`` rounding. The composite step alone is also checked tightly (1e-14)
  on graspidx's own normalized values, so the chain raw -> normalized -> composite is
  strict where it is well conditioned.

An index that is constant in exact arithmetic but varies by a few ulps in floating point
(it happens: e.g. a 4-finger case whose stability is 0.5 for every candidate) normalizes
to rounding noise in [0, 1] in any implementation; the propagated tolerance ``4 e_k / (hi
- lo)`` is then large, correctly. The planar kernel's own accuracy, free of the oracle's
``eps cond(B)`` limit, is checked against 50-digit mpmath SVDs.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import graspidx as gi  # noqa: E402
import oracle  # noqa: E402

EPS = np.finfo(float).eps
RTOL = 1e-12
ATOL = 1e-15


# =========================================================================== part 1: oracle
SEED_TABLE2 = [0.465, 0.544, 0.628, 0.544, 0.465]
SEED_TABLE3 = [  # I_S, I_U, I_F, I_T, I_SI for finger 2 at y = -0.061 ... -0.049
    [0.594, 0.600, 0.746, 0.671, 0.868],
    [0.647, 0.667, 0.755, 0.683, 0.831],
    [0.662, 0.733, 0.769, 0.698, 0.782],
    [0.682, 0.667, 0.785, 0.718, 0.723],
    [0.708, 0.600, 0.805, 0.743, 0.658],
]


@pytest.fixture(scope="module")
def seed_a():
    return oracle.plan(oracle.SEED_REGIONS["a"], 11, oracle.SEED_WEIGHTS)


def test_oracle_reproduces_seed_tables(seed_a):
    # Finger 1 at (-0.03, -0.034) = sample 9, finger 3 at (0, -0.1) = sample 5, finger 2
    # at y = -0.061 ... -0.049 = samples 3 ... 7 of 11 on (-0.07 -> -0.04).
    for row, j2 in enumerate(range(3, 8)):
        k = oracle.flat_index((9, j2, 5), (11, 11, 11))
        np.testing.assert_allclose(
            seed_a.positions[k], [[-0.03, -0.034], [0.03, -0.061 + 0.003 * row], [0.0, -0.1]],
            atol=1e-15,
        )
        assert np.round(seed_a.normalized[k], 3).tolist() == SEED_TABLE3[row]
        assert round(float(seed_a.composite[k]), 3) == SEED_TABLE2[row]


def test_oracle_finds_seed_optima(seed_a):
    assert seed_a.count == 1331 and not seed_a.excluded.any()
    assert seed_a.best == 1149  # "the 1149th grasp sample"
    np.testing.assert_allclose(
        seed_a.positions[1149], [[-0.03, -0.034], [0.03, -0.055], [0.0, -0.1]], atol=1e-15
    )
    assert round(float(seed_a.composite[1149]), 3) == 0.628
    b = oracle.plan(oracle.SEED_REGIONS["b"], 11, oracle.SEED_WEIGHTS)
    np.testing.assert_allclose(
        b.positions[b.best], [[-0.03, -0.043], [0.03, -0.06], [0.0, -0.1]], atol=1e-15
    )


def test_oracle_batched_matches_per_grasp_loop():
    """The vectorized path of the oracle agrees with its plain per-grasp loop."""
    rng = np.random.default_rng(7)
    for dim in (2, 3):
        for nf in (2, 3, 4, 5):
            P = rng.uniform(-0.4, 0.4, size=(40, nf, dim))
            c = rng.uniform(-0.4, 0.4, size=(nf, dim))
            h = rng.uniform(0.05, 0.3, size=nf)
            for mode in ("relative", "absolute"):
                batched = oracle.batched_raw(P, c, h, mode)
                loop = np.array([oracle.raw_indices(p, c, h, mode) for p in P])
                np.testing.assert_allclose(batched, loop, rtol=1e-13, atol=1e-15)


def test_oracle_matrices_by_definition():
    """B's columns reproduce K_o = G^T K_f G for random stiffnesses, planar and spatial."""
    rng = np.random.default_rng(3)
    for dim, elements in ((2, oracle.PLANAR_B_ELEMENTS), (3, oracle.SPATIAL_B_ELEMENTS)):
        p = rng.uniform(-0.3, 0.3, size=(4, dim))
        G = oracle.grasp_matrix(p)
        k = rng.uniform(100, 1000, size=G.shape[0])
        Ko = G.T @ np.diag(k) @ G
        Koo = oracle.stiffness_matrix(p) @ k
        np.testing.assert_allclose(Koo, [Ko[r, c] for r, c in elements], rtol=1e-13)
        zero = [(r, c) for r in range(G.shape[1]) for c in range(r, G.shape[1])
                if (r, c) not in elements and (c, r) not in elements]
        assert all(Ko[r, c] == 0.0 for r, c in zero), zero
        # fingertip velocity v_i = v_o + w x p_i
        v = rng.normal(size=G.shape[1])
        vi = (G @ v).reshape(4, dim)
        if dim == 2:
            expect = v[:2] + v[2] * np.stack([-p[:, 1], p[:, 0]], axis=1)
        else:
            expect = v[:3] + np.cross(v[3:], p)
        np.testing.assert_allclose(vi, expect, rtol=1e-13, atol=1e-15)


def test_oracle_stability_collinear_is_one():
    p = np.array([[0.0, 0.0], [0.1, 0.0], [0.3, 0.0]])
    assert oracle.stability(p) == pytest.approx(1.0, abs=1e-15)


# =========================================================================== helpers
def random_segments(rng, nf, dim=2):
    segs = []
    for _ in range(nf):
        start = rng.choice([-1.0, 1.0], size=dim) * rng.uniform(0.05, 0.5, size=dim)
        direction = rng.normal(size=dim)
        direction /= np.linalg.norm(direction)
        end = start + direction * rng.uniform(0.05, 0.4)
        segs.append((start, end))
    return segs


def random_samples(rng, nf, cap=30000):
    samples = [int(n) for n in rng.integers(3, 10, size=nf)]
    while math.prod(samples) > cap:
        i = int(np.argmax(samples))
        samples[i] -= 1
    return samples


def random_weights(rng, nf):
    while True:
        w = rng.uniform(0.0, 3.0, size=5)
        w[rng.random(5) < 0.3] = 0.0  # exercise weight 0 too
        if any(w[k] > 0 for k in range(5) if not (k == 0 and nf < 3)):
            return tuple(float(x) for x in w)


def gi_problem(segments, samples, mode="relative"):
    regions = [gi.Segment(tuple(map(float, s)), tuple(map(float, e))) for s, e in segments]
    return gi.Problem(regions=regions, samples=list(samples), uncertainty=mode)


def raw_tolerances(ref, P, segments, mode):
    """Per-candidate absolute tolerance (N, 5) of the raw indices of ``ref``."""
    tol = RTOL * np.abs(ref) + ATOL
    if mode == "relative":
        halves = np.array([oracle.segment_half_extent(s, e) for s, e in segments])
        scale = max(np.abs(np.concatenate([np.ravel(s) for s in segments]
                                          + [np.ravel(e) for _, e in segments])).max(), 1.0)
        tol[:, 1] += 8 * EPS * scale / halves.min()
    else:
        tol[:, 1] += 8 * EPS
    cond = oracle.batched_cond_B(P)
    tol[:, 4] = (RTOL + 4 * EPS * cond) * np.abs(ref[:, 4]) + ATOL
    tol[~np.isfinite(ref)] = 0.0
    return tol, cond


def assert_close_tol(actual, expected, tol, what):
    actual = np.asarray(actual, dtype=float)
    expected = np.asarray(expected, dtype=float)
    assert actual.shape == expected.shape, (what, actual.shape, expected.shape)
    same_nonfinite = (~np.isfinite(expected)) & (
        (np.isnan(expected) & np.isnan(actual)) | (actual == expected)
    )
    ok = same_nonfinite | (np.abs(actual - expected) <= tol)
    if not ok.all():
        bad = np.argwhere(~ok)
        i = tuple(bad[0])
        raise AssertionError(
            f"{what}: {len(bad)} mismatches, first at {i}: graspidx {actual[i]!r} vs "
            f"oracle {expected[i]!r} (diff {abs(actual[i] - expected[i]):.3e}, "
            f"tol {np.broadcast_to(tol, expected.shape)[i]:.3e})"
        )


def normalized_tolerance(ref: oracle.OraclePlan, raw_tol):
    """(5,) absolute tolerances of the normalized indices."""
    out = np.zeros(5)
    valid = ~ref.excluded
    for k in range(5):
        lo, hi = ref.bounds[:, k]
        if not np.isfinite(lo) or hi == lo:
            continue
        e = raw_tol[valid, k].max()
        out[k] = 4 * e / (hi - lo) + 4 * EPS
    return out


def composite_tolerance(norm, weights, fingers, ntol):
    """Per-candidate absolute tolerance of the composite given the normalized ones."""
    used = oracle.used_indices(weights, fingers)
    tol = np.zeros(len(norm))
    for k in used:
        w, n, t = weights[k], norm[:, k], ntol[k] + RTOL * norm[:, k]
        if w >= 1:
            tk = w * np.minimum(n + t, 1.0) ** (w - 1) * t
        else:
            with np.errstate(divide="ignore", invalid="ignore"):
                lin = np.where(n - t > 0, w * np.maximum(n - t, 1e-300) ** (w - 1) * t, np.inf)
            tk = np.minimum(t**w, lin)
        tol = np.maximum(tol, tk)
    comp = oracle.composite(norm, weights, fingers)
    return tol + RTOL * np.abs(comp) + ATOL


WORST = {}  # worst differences per index, reported at the end of the session (conftest.py)


def record_worst(actual, expected, cond=None, prefix=""):
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = np.abs(actual - expected) / np.abs(expected)
    for k, name in enumerate(oracle.INDEX_NAMES):
        r = np.where(np.isfinite(rel[:, k]), rel[:, k], 0.0)
        if r.size:
            WORST[prefix + name] = max(WORST.get(prefix + name, 0.0), float(r.max()))
    if cond is not None:  # stiffness_isotropy error in units of eps * cond(B)
        r = np.where(np.isfinite(rel[:, 4]), rel[:, 4], 0.0) / (EPS * cond)
        i = int(np.argmax(r))
        key = prefix + "SI_in_eps_cond"
        if r[i] > WORST.get(key, (0.0,))[0]:
            WORST[key] = (float(r[i]), float(cond[i]), float(rel[i, 4]))
        WORST[prefix + "max_cond_B"] = max(WORST.get(prefix + "max_cond_B", 0.0),
                                           float(cond.max()))


def check_plan_all(segments, samples, weights, mode="relative"):
    ref = oracle.plan(segments, samples, weights, mode)
    problem = gi_problem(segments, samples, mode)
    assert problem.count == ref.count
    assert tuple(problem.samples) == tuple(samples)
    for pts, (s, e), n in zip(problem.sample_points(), segments, samples, strict=True):
        np.testing.assert_allclose(pts, oracle.segment_samples(s, e, n), rtol=0, atol=1e-15)
    res = gi.plan(problem, gi.Task(weights=weights), keep="all")
    assert res.count == ref.count
    assert res.excluded == int(ref.excluded.sum())
    raw = np.asarray(res.raw)
    assert raw.shape == (ref.count, 5)
    assert np.isnan(raw[ref.excluded]).all()
    assert np.isnan(np.asarray(res.composite)[ref.excluded]).all()
    v = ~ref.excluded
    rtol_raw, cond = raw_tolerances(ref.raw[v], ref.positions[v], segments, mode)
    assert_close_tol(raw[v], ref.raw[v], rtol_raw, "raw")
    record_worst(raw[v], ref.raw[v], cond, prefix="planar_" if ref.positions.shape[2] == 2
                 else "spatial_")
    full_tol = np.zeros_like(ref.raw)
    full_tol[v] = rtol_raw
    ntol = normalized_tolerance(ref, full_tol)
    norm = np.asarray(res.normalized)
    assert_close_tol(norm[v], ref.normalized[v], ntol + RTOL * np.abs(ref.normalized[v]),
                     "normalized")
    # the composite step on graspidx's own normalized values (tight), ...
    comp = np.asarray(res.composite)
    nf = len(segments)
    np.testing.assert_allclose(comp[v], oracle.composite(norm[v], weights, nf),
                               rtol=1e-14, atol=1e-300)
    # ... and end to end against the oracle
    ctol = composite_tolerance(ref.normalized[v], weights, nf, ntol)
    assert_close_tol(comp[v], ref.composite[v], ctol, "composite")
    # statistics for the report; an index that is constant in exact arithmetic but not in
    # floating point (range of a few ulps: its normalized values are rounding noise in
    # [0, 1] in both implementations) is counted apart
    with np.errstate(invalid="ignore"):
        dn = np.nanmax(np.abs(norm[v] - ref.normalized[v]), axis=0)
    noisy = False
    for k, name in enumerate(oracle.INDEX_NAMES):
        lo, hi = ref.bounds[:, k]
        if np.isfinite(lo) and 0 < hi - lo <= 1e3 * EPS * max(abs(lo), abs(hi)):
            noisy = True
            WORST["near_constant_cases"] = WORST.get("near_constant_cases", 0) + 1
            continue
        WORST["abs_norm_" + name] = max(WORST.get("abs_norm_" + name, 0.0), float(dn[k]))
    if not noisy:
        WORST["abs_composite"] = max(WORST.get("abs_composite", 0.0),
                                     float(np.abs(comp[v] - ref.composite[v]).max()))
    # bounds
    bounds = np.asarray(res.bounds)
    assert bounds.shape == (2, 5)
    for k in range(5):
        if np.isfinite(ref.bounds[0, k]):
            e = full_tol[v, k].max()
            assert_close_tol(bounds[:, k], ref.bounds[:, k], e, f"bounds[{k}]")
        else:
            assert not np.isfinite(bounds[:, k]).any(), (k, bounds[:, k])
    # the optimum: same index unless the oracle's best two are within tolerance
    best = res.best
    o1 = ref.order[0]
    if best.index != o1:
        assert abs(ref.composite[best.index] - ref.composite[o1]) <= ctol.max(), (
            best.index, o1, ref.composite[best.index], ref.composite[o1])
    return ref, res, cond


# =========================================================================== part 2
PLANAR_CASES = [(seed, 2 + seed % 4) for seed in range(60)]


@pytest.mark.parametrize("seed,nf", PLANAR_CASES)
def test_plan_all_matches_oracle_planar(seed, nf):
    rng = np.random.default_rng(1000 + seed)
    segments = random_segments(rng, nf)
    samples = random_samples(rng, nf)
    weights = random_weights(rng, nf)
    check_plan_all(segments, samples, weights)


def test_plan_all_matches_oracle_absolute_uncertainty():
    rng = np.random.default_rng(77)
    segments = random_segments(rng, 3)
    check_plan_all(segments, [7, 6, 5], (1.0, 2.0, 0.5, 1.0, 1.0), mode="absolute")


def test_plan_all_matches_oracle_with_shared_endpoints():
    """Finger 2's region starts where finger 1's ends: those candidates are excluded."""
    rng = np.random.default_rng(5)
    segs = random_segments(rng, 4)
    segs[1] = (segs[0][1].copy(), segs[1][1])
    segs[3] = (segs[3][0], segs[2][0].copy())
    ref, res, _ = check_plan_all(segs, [5, 4, 6, 3], (1.0, 1.0, 1.0, 1.0, 1.0))
    assert ref.excluded.sum() > 0 and res.excluded == ref.excluded.sum()


@pytest.mark.parametrize("seed,nf", [(0, 3), (1, 4), (2, 3), (3, 5), (4, 4)])
def test_plan_all_matches_oracle_spatial(seed, nf):
    rng = np.random.default_rng(500 + seed)
    segments = random_segments(rng, nf, dim=3)
    samples = random_samples(rng, nf, cap=4000)
    check_plan_all(segments, samples, random_weights(rng, nf))


@pytest.mark.parametrize("seed,nf", [(s, 2 + s % 4) for s in range(24)])
def test_plan_best_top_k_matches_oracle_ranking(seed, nf):
    rng = np.random.default_rng(2000 + seed)
    segments = random_segments(rng, nf)
    samples = random_samples(rng, nf)
    weights = random_weights(rng, nf)
    ref = oracle.plan(segments, samples, weights)
    k = 7
    res = gi.plan(gi_problem(segments, samples), gi.Task(weights=weights), keep="best", top=k)
    top = res.top(k)
    assert len(top) == min(k, len(ref.order))
    assert res.best.index == top[0].index
    assert res.count == ref.count and res.excluded == int(ref.excluded.sum())
    v = ~ref.excluded
    raw_tol, _ = raw_tolerances(ref.raw[v], ref.positions[v], segments, "relative")
    full_tol = np.zeros_like(ref.raw)
    full_tol[v] = raw_tol
    ntol = normalized_tolerance(ref, full_tol)
    ctol = composite_tolerance(ref.normalized[v], weights, nf, ntol).max()
    expected = ref.order[:k]
    got = [g.index for g in top]
    for rank, (g, e) in enumerate(zip(top, expected, strict=True)):
        # same index, or a genuine tie (equal composites within the error bound)
        if g.index != e:
            assert abs(ref.composite[g.index] - ref.composite[e]) <= ctol, (rank, got, expected)
        assert tuple(g.samples) == tuple(int(j) for j in np.unravel_index(g.index, samples))
        np.testing.assert_allclose(g.positions, ref.positions[g.index], rtol=0, atol=1e-15)
        assert_close_tol(g.raw, ref.raw[g.index], full_tol[g.index], "top raw")
        assert_close_tol(g.normalized, ref.normalized[g.index],
                         ntol + RTOL * np.abs(ref.normalized[g.index]), "top normalized")
        assert abs(g.composite - ref.composite[g.index]) <= ctol
    assert len(set(got)) == len(got)
    # bests are in non-increasing composite order
    comps = [g.composite for g in top]
    assert all(a >= b for a, b in zip(comps, comps[1:], strict=False))


def test_plan_seed_scenario_matches_oracle():
    problem, task = gi.scenarios.peg_in_hole("a")
    res = gi.plan(problem, task, keep="best", top=5)
    ref = oracle.plan(oracle.SEED_REGIONS["a"], 11, oracle.SEED_WEIGHTS)
    assert res.best.index == 1149 == ref.best
    assert [g.index for g in res.top(5)] == ref.order[:5].tolist()
    np.testing.assert_allclose(res.best.raw, ref.raw[1149], rtol=1e-12)


@pytest.mark.parametrize("dim", [2, 3])
def test_evaluate_matches_oracle(dim):
    rng = np.random.default_rng(42 + dim)
    for nf in ((2, 3, 4, 5) if dim == 2 else (3, 4, 5)):  # spatial 2 fingers: test below
        segments = random_segments(rng, nf, dim)
        problem = gi_problem(segments, [3] * nf)
        centres = np.array([oracle.segment_centre(s, e) for s, e in segments])
        halves = np.array([oracle.segment_half_extent(s, e) for s, e in segments])
        P = rng.uniform(-0.5, 0.5, size=(25, nf, dim))
        got = np.asarray(gi.evaluate(problem, P))
        ref = oracle.batched_raw(P, centres, halves)
        tol, _ = raw_tolerances(ref, P, segments, "relative")
        assert_close_tol(got, ref, tol, f"evaluate dim={dim} nf={nf}")
        record_worst(got, ref, prefix=f"evaluate{dim}d_")
        one = np.asarray(gi.evaluate(problem, P[0]))
        assert one.shape == (5,)
        assert_close_tol(one, ref[0], tol[0], "evaluate single")


def _mp_truth(P):
    """(force_ratio, task_isotropy, stiffness_isotropy) from 50-digit SVDs of G and B."""
    mp = pytest.importorskip("mpmath")
    out = []
    with mp.workdps(50):
        for M in (oracle.grasp_matrix(P), oracle.stiffness_matrix(P)):
            s = mp.svd_r(mp.matrix(M.tolist()), compute_uv=False)
            sv = [s[j] for j in range(min(M.shape))]
            out.append((min(sv), max(sv)))
        (gl, gh), (bl, bh) = out
        return np.array([float(1 / gl), float(gl / gh), float(bl / bh)])


@pytest.mark.parametrize("scale", [0.5, 0.05, 0.005])
def test_planar_svd_indices_against_high_precision(scale):
    """graspidx's planar force_ratio, task_isotropy and stiffness_isotropy are within 1e-12
    relative of a 50-digit SVD, however ill-conditioned B gets (small objects: cond(B) up
    to ~1e7 at 5 mm). Here no eps*cond(B) allowance: graspidx claims an exact kernel."""
    rng = np.random.default_rng(int(scale * 1e4))
    for nf in (2, 3, 4, 5):
        segs = [(s * scale / 0.5, e * scale / 0.5) for s, e in random_segments(rng, nf)]
        problem = gi_problem(segs, [3] * nf)
        P = rng.uniform(-scale, scale, size=(12, nf, 2))
        got = np.asarray(gi.evaluate(problem, P))[:, 2:]
        truth = np.array([_mp_truth(p) for p in P])
        rel = np.abs(got - truth) / truth
        WORST[f"mp_rel_err_planar_scale{scale}"] = max(
            WORST.get(f"mp_rel_err_planar_scale{scale}", 0.0), float(rel.max()))
        assert (rel <= 1e-12).all(), (nf, rel.max(axis=0), oracle.batched_cond_B(P).max())


def test_spatial_collinear_contacts_give_singular_G():
    """Spatial point contacts on one line (always so for 2 fingers) leave the rotation about
    that line free: lambda_min(G) = 0 exactly, so docs/model.md section 4 asks force_ratio = inf
    and task_isotropy = 0, not a rounding-noise lambda_min of ~1e-17 turned into ~1e16."""
    rng = np.random.default_rng(9)
    segments = random_segments(rng, 2, dim=3)
    problem = gi_problem(segments, [3, 3])
    P = rng.uniform(-0.5, 0.5, size=(200, 2, 3))
    raw = np.asarray(gi.evaluate(problem, P))
    finite = np.flatnonzero(np.isfinite(raw[:, 2]))
    assert finite.size == 0, (
        f"{finite.size}/200 two-finger spatial grasps got a finite force_ratio, e.g. "
        f"{raw[finite[:3], 2]} (task_isotropy {raw[finite[:3], 3]}); "
        f"first positions {P[finite[0]].tolist()}")
    assert (raw[:, 3] == 0).all()
    # three collinear contacts
    d = rng.normal(size=3)
    P3 = np.array([0.1, -0.2, 0.05]) + np.outer([0.0, 0.3, 1.0], d * 0.2)
    problem3 = gi_problem(random_segments(rng, 3, dim=3), [3, 3, 3])
    raw3 = np.asarray(gi.evaluate(problem3, P3[None]))[0]
    assert raw3[2] == np.inf and raw3[3] == 0.0, raw3
