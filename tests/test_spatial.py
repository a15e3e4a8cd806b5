"""Spatial grasps, contact models and the richer region kinds.

An independent NumPy reference below builds ``G`` and ``B`` for every contact model from
docs/model.md section 2 and samples every region kind from its documented rule; graspidx must
agree with it, with hand-derived closed forms, and with the invariants of the model.
"""

import itertools
import math
import warnings

import numpy as np
import pytest

import graspidx as gi
from graspidx.exceptions import GraspWarning, InvalidProblemError

EPS = np.finfo(float).eps
RNG = np.random.default_rng(20261212)


# --- the reference -------------------------------------------------------------------------

def skew(p):
    x, y, z = p
    return np.array([[0, -z, y], [z, 0, -x], [-y, x, 0.0]])


def contact_rows(p, n, model):
    """Rows of G_i (spatial) under a contact model."""
    pc = np.hstack([np.eye(3), -skew(p)])
    if model == "point_friction":
        return pc
    if model == "frictionless":
        return n @ pc
    return np.vstack([pc, np.hstack([np.zeros(3), n])])  # soft finger


def G_of(P, N, model):
    return np.vstack([np.atleast_2d(contact_rows(p, None if N is None else N[i], model))
                      for i, p in enumerate(P)])


ZERO = {(0, 1), (0, 2), (1, 2), (0, 3), (1, 4), (2, 5)}


def B_of(P, N, model):
    """Columns: the upper triangle of g g^T for each stiffness channel g (a row of G_i);
    rows: the elements the model can make non-zero."""
    pairs = [(r, c) for r in range(6) for c in range(r, 6)]
    if model != "frictionless":
        pairs = [rc for rc in pairs if rc not in ZERO]
    G = G_of(P, N, model)
    return np.array([[g[r] * g[c] for g in G] for r, c in pairs])


def ratio(M):
    s = np.linalg.svd(M, compute_uv=False)
    lo, hi = s.min(), s.max()
    return 0.0 if lo <= max(M.shape) * EPS * hi else lo / hi, s


def angle(a, b):
    return math.degrees(math.atan2(np.linalg.norm(np.cross(a, b)), a @ b))


def stability(P):
    nf = len(P)
    bar = 180 * (nf - 2) / nf
    tmax = (nf - 2) * (180 - bar) + 2 * bar
    return sum(abs(angle(P[i - 1] - P[i], P[(i + 1) % nf] - P[i]) - bar) for i in range(nf)) / tmax


def raw_ref(P, N, model, centres, halves):
    G = G_of(P, N, model)
    rg, sg = ratio(G)
    force = math.inf if rg == 0 else 1 / sg.min()
    rb, _ = ratio(B_of(P, N, model))
    unc = np.mean([np.linalg.norm(p - c) / h if h > 0 else 0.0
                   for p, c, h in zip(P, centres, halves, strict=True)])
    return np.array([stability(P), unc, force, rg, rb]), np.linalg.cond(B_of(P, N, model))


def samples_ref(region, n):
    """Each region kind's documented sampling rule, and its normals."""
    if isinstance(region, gi.Segment):
        t = np.arange(n) / (n - 1) if n > 1 else np.array([0.5])
        pts = region.start + (region.end - region.start) * t[:, None]
        nrm = None if region.normal is None else np.tile(region.normal, (len(pts), 1))
        return pts, nrm
    if isinstance(region, gi.Polyline):
        v = region.vertices
        edges = np.linalg.norm(np.diff(v, axis=0), axis=1)
        cum = np.concatenate([[0], np.cumsum(edges)])
        out = []
        for s in (np.linspace(0, cum[-1], n) if n > 1 else [cum[-1] / 2]):
            k = min(np.searchsorted(cum, s, side="right") - 1, len(edges) - 1)
            out.append(v[k] + (v[k + 1] - v[k]) * (s - cum[k]) / edges[k])
        return np.array(out), None
    if isinstance(region, gi.Patch):
        plane = np.cross(region.u, region.v)
        plane /= np.linalg.norm(plane)
        nrm = plane if plane @ region.centre < 0 else -plane
        if region.shape == "rectangle":
            t = np.linspace(-1, 1, n) if n > 1 else np.array([0.0])
            pts = np.array([region.centre + a * region.u + b * region.v for a in t for b in t])
        else:
            r = np.linalg.norm(region.u)
            e1 = region.u / r
            e2 = np.cross(np.cross(region.u, region.v), region.u)
            e2 /= np.linalg.norm(e2)
            pts = [region.centre]
            for k in range(1, n):
                for j in range(6 * k):
                    phi = 2 * np.pi * j / (6 * k)
                    rr = r * k / (n - 1)
                    pts.append(region.centre + rr * math.cos(phi) * e1 + rr * math.sin(phi) * e2)
            pts = np.array(pts)
        return pts, np.tile(nrm, (len(pts), 1))
    return region.coords, region.normal_vectors


def centre_ref(region):
    if isinstance(region, gi.Segment):
        return region.centre, region.half_extent
    if isinstance(region, gi.Polyline):
        c = samples_ref(region, 1)[0][0]
        return c, np.linalg.norm(region.vertices - c, axis=1).max()
    if isinstance(region, gi.Patch):
        h = math.hypot(np.linalg.norm(region.u), np.linalg.norm(region.v))
        return region.centre, (h if region.shape == "rectangle" else np.linalg.norm(region.u))
    c = region.coords.mean(axis=0)
    return c, np.linalg.norm(region.coords - c, axis=1).max()


def random_region(kind):
    c = RNG.normal(size=3)
    c *= RNG.uniform(0.05, 0.15) / np.linalg.norm(c)
    u = RNG.normal(size=3)
    u -= (u @ c) / (c @ c) * c
    u *= RNG.uniform(0.01, 0.03) / np.linalg.norm(u)
    v = np.cross(c, u)
    v *= RNG.uniform(0.01, 0.03) / np.linalg.norm(v)
    if kind == "segment":
        return gi.Segment(c - u, c + u, normal=-c / np.linalg.norm(c))
    if kind == "polyline":
        return gi.Polyline([c - u, c + 0.5 * v, c + u])
    if kind == "rectangle":
        return gi.Patch.rectangle(c, u, v)
    if kind == "disc":
        return gi.Patch.disc(c, u, v)
    pts = c + RNG.normal(scale=0.01, size=(5, 3))
    return gi.Points(pts, normals=np.tile(-c / np.linalg.norm(c), (5, 1)))


# --- hand-derived ---------------------------------------------------------------------------

def test_equilateral_triangle_in_the_xy_plane():
    r = 0.05
    P = np.array([[r * math.cos(a), r * math.sin(a), 0.0]
                  for a in (0, 2 * np.pi / 3, 4 * np.pi / 3)])
    # G^T G = [[3 I, 0], [0, J]], J = sum(|p|^2 I - p p^T) = diag(1.5 r^2, 1.5 r^2, 3 r^2).
    G = G_of(P, None, "point_friction")
    np.testing.assert_allclose(G.T @ G, np.diag([3, 3, 3, 1.5 * r * r, 1.5 * r * r, 3 * r * r]),
                               atol=1e-15)
    problem = gi.Problem([gi.Segment(p, p + [0, 0, 0.01]) for p in P], samples=1)
    raw = gi.evaluate(problem, P)
    assert raw[0] == pytest.approx(0.0, abs=1e-12)
    assert raw[2] == pytest.approx(1 / (math.sqrt(1.5) * r), rel=1e-12)
    assert raw[3] == pytest.approx(math.sqrt(1.5) * r / math.sqrt(3), rel=1e-12)


def test_regular_tetrahedron():
    r = 0.04
    V = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]]) * r / math.sqrt(3)
    # sum p = 0 and sum p p^T = (4 r^2 / 3) I, so J = (8/3) r^2 I:
    # lambda = {2, 2, 2, r sqrt(8/3) x3}.
    problem = gi.Problem([gi.Segment(p, p * 1.1) for p in V], samples=1)
    raw = gi.evaluate(problem, V)
    lam = r * math.sqrt(8 / 3)
    assert raw[2] == pytest.approx(1 / lam, rel=1e-12)
    assert raw[3] == pytest.approx(lam / 2, rel=1e-12)


def test_planar_grasp_embedded_in_space():
    """With z = 0, G^T G splits into the planar block (vx, vy, wz), which is exactly the
    planar G^T G, and the out-of-plane block H = sum (1, y, -x)(1, y, -x)^T of (vz, wx, wy).
    So the spatial singular values are the planar ones together with sqrt(eig(H)):
    force_ratio_3d = max(force_ratio_2d, 1/sqrt(min eig H)) and
    task_isotropy_3d = sqrt(min(planar, H) / max(planar, H)) over both sets of eigenvalues."""
    for _ in range(20):
        P2 = RNG.uniform(-0.1, 0.1, size=(3, 2))
        P3 = np.hstack([P2, np.zeros((3, 1))])
        planar = gi.Problem([gi.Segment(p, p + [0.01, 0.0]) for p in P2], samples=1)
        spatial = gi.Problem([gi.Segment(p, p + [0.01, 0.0, 0.0]) for p in P3], samples=1)
        r2, r3 = gi.evaluate(planar, P2), gi.evaluate(spatial, P3)
        H = sum(np.outer(v, v) for v in np.column_stack([np.ones(3), P2[:, 1], -P2[:, 0]]))
        eh = np.linalg.eigvalsh(H)
        lam2_min, lam2_max = 1 / r2[2], 1 / r2[2] / r2[3]
        lo = min(lam2_min, math.sqrt(eh[0]))
        hi = max(lam2_max, math.sqrt(eh[-1]))
        assert r3[2] == pytest.approx(1 / lo, rel=1e-11)
        assert r3[3] == pytest.approx(lo / hi, rel=1e-11)
        assert r3[2] >= r2[2] * (1 - 1e-12) and r3[3] <= r2[3] * (1 + 1e-12)
        assert r3[0] == pytest.approx(r2[0], rel=1e-12, abs=1e-15)


# --- invariants -----------------------------------------------------------------------------

def random_grasp(nf):
    P = RNG.uniform(-0.1, 0.1, size=(nf, 3))
    N = -P / np.linalg.norm(P, axis=1)[:, None]
    return P, N


def problem_for(P, contact="point_friction"):
    N = -P / np.linalg.norm(P, axis=1)[:, None]
    return gi.Problem([gi.Segment(p, p * 1.05, normal=n) for p, n in zip(P, N, strict=True)],
                      samples=1,
                      contact=contact)


@pytest.mark.parametrize("contact", ["point_friction", "frictionless", "soft_finger"])
def test_relabelling_fingers_changes_no_jacobian_index(contact):
    for nf in (3, 4, 5):
        P, N = random_grasp(nf)
        perm = RNG.permutation(nf)
        a = gi.evaluate(problem_for(P, contact), P, normals=N)
        b = gi.evaluate(problem_for(P[perm], contact), P[perm], normals=N[perm])
        np.testing.assert_allclose(b[2:], a[2:], rtol=1e-9)


def test_rotating_all_contacts_keeps_the_singular_values_of_G():
    for _ in range(10):
        P, N = random_grasp(4)
        q, _ = np.linalg.qr(RNG.normal(size=(3, 3)))
        a = gi.evaluate(problem_for(P), P)
        b = gi.evaluate(problem_for(P @ q.T), P @ q.T)
        np.testing.assert_allclose(b[2:4], a[2:4], rtol=1e-10)


def test_soft_finger_G_dominates_point_contact():
    """Adding the torsion rows can only raise G^T G (in the PSD order): every singular value,
    so lambda_min and the rank, are at least those of point contact with friction."""
    for nf in (2, 3, 4):
        P, N = random_grasp(nf)
        pc = gi.evaluate(problem_for(P), P)
        sf = gi.evaluate(problem_for(P, "soft_finger"), P, normals=N)
        assert sf[2] <= pc[2] * (1 + 1e-12)
        assert np.linalg.matrix_rank(G_of(P, N, "soft_finger")) >= np.linalg.matrix_rank(
            G_of(P, None, "point_friction"))
    # Two opposed contacts: point contact leaves the spin about their line free (rank 5,
    # force_ratio inf); soft fingers resist it.
    P = np.array([[0.05, 0.0, 0.0], [-0.05, 0.0, 0.0]])
    N = np.array([[-1.0, 0, 0], [1.0, 0, 0]])
    assert gi.evaluate(problem_for(P), P)[2] == math.inf
    assert math.isfinite(gi.evaluate(problem_for(P, "soft_finger"), P, normals=N)[2])


# --- agreement with the reference on random spatial problems ---------------------------------

@pytest.mark.parametrize("contact", ["point_friction", "frictionless", "soft_finger"])
def test_plan_agrees_with_the_reference(contact):
    kinds = ["segment", "rectangle", "disc", "points"] + (
        ["polyline"] if contact == "point_friction" else [])
    for trial in range(4):
        nf = 3 + trial % 3
        regions = [random_region(kinds[(trial + f) % len(kinds)]) for f in range(nf)]
        samples = [2 if isinstance(r, gi.Patch) else 3 for r in regions]
        problem = gi.Problem(regions, samples=samples, contact=contact)
        weights = RNG.uniform(0.5, 2.0, size=5)
        res = gi.plan(problem, gi.Task(weights), keep="all", top=5)
        per = [samples_ref(r, n) for r, n in zip(regions, samples, strict=True)]
        geo = [centre_ref(r) for r in regions]
        assert res.count == math.prod(len(p[0]) for p in per)
        for flat, digits in enumerate(itertools.product(*[range(len(p[0])) for p in per])):
            if flat % 7:  # every 7th candidate keeps the test quick
                continue
            P = np.array([per[f][0][d] for f, d in enumerate(digits)])
            N = None if contact == "point_friction" else np.array(
                [per[f][1][d] for f, d in enumerate(digits)])
            np.testing.assert_allclose(problem.positions_of(flat), P, rtol=0, atol=1e-15)
            want, cond = raw_ref(P, N, contact, [g[0] for g in geo], [g[1] for g in geo])
            got = res.raw[flat]
            np.testing.assert_allclose(got[:4], want[:4], rtol=1e-12, atol=1e-15)
            np.testing.assert_allclose(got[4], want[4], rtol=1e-12 + 4 * EPS * cond, atol=1e-15)


# --- regions and their errors ----------------------------------------------------------------

def test_region_sampling_and_extents():
    seg = gi.Segment((0.1, -0.02), (0.1, 0.02))
    np.testing.assert_allclose(seg.normals(3), [[-1.0, 0.0]] * 3)  # towards O_o
    poly = gi.Polyline([(0.0, 0.1), (0.1, 0.1), (0.1, 0.0)])
    pts = poly.points(5)
    np.testing.assert_allclose(pts, [[0, 0.1], [0.05, 0.1], [0.1, 0.1], [0.1, 0.05], [0.1, 0]],
                               atol=1e-15)
    np.testing.assert_allclose(poly.normals(5)[0], [0, -1])
    np.testing.assert_allclose(poly.normals(5)[-1], [-1, 0])
    rect = gi.Patch.rectangle((0, 0, 0.05), (0.02, 0, 0), (0, 0.01, 0))
    assert rect.points(3).shape == (9, 3) and rect.sample_count(3) == 9
    np.testing.assert_allclose(rect.normals(3)[0], [0, 0, -1])
    disc = gi.Patch.disc((0, 0.05, 0), (0.01, 0, 0), (0, 0, 0.01))
    assert disc.points(3).shape == (1 + 6 + 12, 3)
    np.testing.assert_allclose(np.linalg.norm(disc.points(3)[7:] - disc.centre, axis=1), 0.01)
    for region in (seg, poly, rect, disc):
        for n in (1, 2, 4):
            want, _ = samples_ref(region, n)
            np.testing.assert_allclose(region.points(n), want, atol=1e-15)
    problem = gi.Problem([seg, poly, gi.Points([(0.0, -0.1), (0.01, -0.1)])], samples=4)
    assert problem.sample_counts == (4, 4, 2) and problem.count == 32


def test_points_normals_are_normalized_with_a_warning():
    with pytest.warns(GraspWarning, match="normalized"):
        p = gi.Points([(0, 0, 0.1), (0, 0.01, 0.1)], normals=[(0, 0, -2.0), (0, 0, -1.0)])
    np.testing.assert_allclose(p.normal_vectors, [[0, 0, -1], [0, 0, -1]])


@pytest.mark.parametrize(
    "build, match",
    [
        (lambda: gi.Patch.rectangle((0, 0, 0.1), (0, 0, 0), (0, 0.01, 0)), "non-zero axes"),
        (lambda: gi.Patch.rectangle((0, 0, 0.1), (0.01, 0, 0), (0.01, 0.01, 0)), "perpendicular"),
        (lambda: gi.Patch.rectangle((0, 0, 0.1), (0.01, 0, 0), (0, 0.01, 0), normal=(0, 0, 0)),
         "zero vector"),
        (lambda: gi.Patch.rectangle((0, 0, 0.1), (0.01, 0, 0), (0, 0.01, 0), normal=(1, 0, 0)),
         "perpendicular to the patch"),
        (lambda: gi.Polyline([(0, 0), (0.1, 0), (0.1, 0), (0.2, 0)]), "repeat"),
        (lambda: gi.Polyline([(0, 0)]), "at least 2"),
        (lambda: gi.Points([(0, 0, 0), (1, 0, 0)], normals=[(0, 0, 1)]), "normals of shape"),
        (lambda: gi.Points([(0, 0, 0)], normals=[(0, 0, 0)]), "zero vector"),
        (lambda: gi.Segment((0, 0, 0), (1, 0, 0), normal=(0, 0, 2)), "unit vector"),
        (lambda: gi.Problem([gi.Segment((0, 0, 0.1), (0.1, 0, 0.1)),
                             gi.Segment((0, 0.1, 0), (0.1, 0.1, 0))], samples=2,
                            contact="frictionless"), "no contact normals"),
        (lambda: gi.Problem([gi.Segment((0.1, -0.1), (0.1, 0.1)),
                             gi.Segment((-0.1, -0.1), (-0.1, 0.1))], contact="soft_finger"),
         "spatial"),
        (lambda: gi.Problem([gi.Segment((0.1, -0.1), (0.1, 0.1)),
                             gi.Segment((-0.1, -0.1), (-0.1, 0.1))], contact="sticky"),
         "contact must be"),
        # A planar segment whose line passes through O_o has no default normal.
        (lambda: gi.Problem([gi.Segment((-0.1, 0.0), (0.1, 0.0)),
                             gi.Segment((-0.1, 0.1), (0.1, 0.1))], contact="frictionless"),
         "no contact normals"),
    ],
)
def test_bad_regions_and_models(build, match):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InvalidProblemError, match=match):
            build()


def test_evaluate_needs_normals_for_models_that_use_them():
    P, N = random_grasp(3)
    problem = problem_for(P, "frictionless")
    with pytest.raises(InvalidProblemError, match="needs a normal"):
        gi.evaluate(problem, P)
    with pytest.raises(InvalidProblemError, match="not a unit vector"):
        gi.evaluate(problem, P, normals=2 * N)


def test_scenarios_and_example_files():
    from pathlib import Path

    from graspidx.problem import taskfile

    for build in (lambda: gi.scenarios.four_finger_hybrid(5), lambda: gi.scenarios.box_grasp(3),
                  lambda: gi.scenarios.box_grasp(4, samples=2, contact="soft_finger")):
        problem, task = build()
        res = gi.plan(problem, task, top=3)
        assert res.scored == problem.count and 0 < res.best.composite <= 1
    examples = Path(__file__).resolve().parent.parent / "examples"
    for name in ("four_finger_hybrid", "box_three_fingers", "box_four_fingers_soft"):
        tf = taskfile.load(examples / f"{name}.toml")
        again = taskfile.loads(taskfile.dumps(tf.problem, tf.task))
        assert again.problem == tf.problem and again.task.weights == tf.task.weights
