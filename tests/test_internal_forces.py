"""Internal forces (graspidx.execution.forces.internal_forces, the core's
size_internal_forces) against an independent oracle: SciPy's null space of G^T and SciPy's
Lawson-Hanson NNLS for the least-distance program, constraints written out from
docs/mujoco.md; hand-derived cases; the modes' order; bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import null_space
from scipy.optimize import nnls

from graspidx.exceptions import InvalidArgumentError, InvalidProblemError
from graspidx.execution.forces import grasp_matrix, internal_forces

MODES = ("cone", "cone_full", "normal_only")


def _oracle_g(p: np.ndarray) -> np.ndarray:
    """G from its definition: G^T f = (sum f, sum p x f) (planar moment x fy - y fx)."""
    nf, dim = p.shape
    if dim == 2:
        g = np.zeros((2 * nf, 3))
        for i, (x, y) in enumerate(p):
            g[2 * i:2 * i + 2, :2] = np.eye(2)
            g[2 * i, 2], g[2 * i + 1, 2] = -y, x
        return g
    g = np.zeros((3 * nf, 6))
    for i, q in enumerate(p):
        g[3 * i:3 * i + 3, :3] = np.eye(3)
        for k in range(3):
            e = np.eye(3)[k]
            g[3 * i + k, 3:] = np.cross(q, e)  # the moment of a unit force along e
    return g


def _directions(n: np.ndarray, mu_d: float | None, edges: int) -> list[tuple[np.ndarray, float]]:
    """(d, lower) pairs: d . (f + load) >= lower for the minimum normal force (lower 1) and
    the cone of mu_d (planar: its edges; spatial: the inscribed polygon of the measures'
    tangent convention)."""
    out: list[tuple[np.ndarray, float]] = [(n, 1.0)]
    if mu_d is None:
        return out
    if n.size == 2:
        t = np.array([-n[1], n[0]])
        return out + [(mu_d * n - t, 0.0), (mu_d * n + t, 0.0)]
    e = np.eye(3)[int(np.argmin(np.abs(n)))]
    t1 = np.cross(n, e)
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(n, t1)
    c = math.cos(math.pi / edges)
    for j in range(edges):
        phi = 2 * math.pi * j / edges
        out.append((mu_d * c * n - (math.cos(phi) * t1 + math.sin(phi) * t2), 0.0))
    return out


def _oracle(p, inward, loads, mu, safety, min_normal, edges=8):
    """The least-norm internal force, by the least-distance program over an orthonormal
    null-space basis of G^T (min |x| s.t. A x >= b via NNLS on [A^T; b^T])."""
    nf, dim = p.shape
    basis = null_space(_oracle_g(p).T, rcond=1e-9)
    if basis.shape[1] == 0:
        return np.zeros((nf, dim)), "none"
    attempts = ([("cone", mu / safety), ("cone_full", mu)] if mu > 0 else []) + [
        ("normal_only", None)]
    for mode, mu_d in attempts:
        rows, lower = [], []
        for load in loads:
            for i in range(nf):
                for d, lo in _directions(inward[i], mu_d, edges):
                    rows.append(basis[dim * i:dim * (i + 1)].T @ d)
                    lower.append(lo * min_normal - d @ load[i])
        a, b = np.array(rows), np.array(lower)
        e = np.vstack([a.T, b[None, :]])
        f = np.zeros(a.shape[1] + 1)
        f[-1] = 1.0
        u, _ = nnls(e, f, maxiter=50 * e.shape[1])
        r = e @ u - f
        if abs(r[-1]) > 1e-12:
            x = -r[:-1] / r[-1]
            if np.all(a @ x >= b - 1e-7 * (1 + np.abs(b))):
                return (basis @ x).reshape(nf, dim), mode
    return np.zeros((nf, dim)), "none"


def _random_grasp(rng, nf, dim):
    """Contacts on a unit sphere (or circle) with inward normals tilted at random."""
    p = rng.normal(size=(nf, dim))
    p /= np.linalg.norm(p, axis=1, keepdims=True)
    n = -p + 0.4 * rng.normal(size=(nf, dim))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    loads = 0.5 * rng.normal(size=(int(rng.integers(1, 4)), nf, dim))
    return p, n, loads


@pytest.mark.parametrize("dim", [2, 3])
def test_internal_forces_match_the_scipy_oracle(dim):
    rng = np.random.default_rng(7 + dim)
    seen = set()
    for _ in range(60):
        nf = int(rng.integers(2, 6))
        p, n, loads = _random_grasp(rng, nf, dim)
        mu = float(rng.choice([0.0, 0.2, 0.6, 1.5]))
        f, mode = internal_forces(p, n, loads, mu=mu, cone_safety=2.0, min_normal_force=1.0)
        want, want_mode = _oracle(p, n, loads, mu, 2.0, 1.0)
        assert mode == want_mode, (p, n, loads, mu)
        np.testing.assert_allclose(f, want, atol=1e-8 * (1 + np.abs(want).max()))
        seen.add(mode)
        # Internal: no net wrench.
        wrench = _oracle_g(p).T @ f.ravel()
        np.testing.assert_allclose(wrench, 0.0, atol=1e-9 * (1 + np.abs(f).max()))
    assert seen == {*MODES, "none"}, seen


def test_two_fingers_squeeze_with_the_minimum_normal_force():
    # Hand-derived: opposite contacts on a line need only the minimum normal force, and
    # that is the least-norm internal force.
    p = np.array([[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    n = np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]])
    f, mode = internal_forces(p, n, np.zeros((1, 2, 3)), mu=0.5, cone_safety=2.0,
                              min_normal_force=0.7)
    assert mode == "cone"
    np.testing.assert_allclose(f, [[0.7, 0, 0], [-0.7, 0, 0]], atol=1e-12)


def test_a_single_contact_has_no_internal_force():
    f, mode = internal_forces(np.zeros((1, 2)), np.array([[1.0, 0.0]]), np.zeros((1, 1, 2)),
                              mu=0.5, cone_safety=2.0, min_normal_force=1.0)
    assert mode == "none" and not f.any()


def test_fingers_on_one_face_fall_back_to_the_normal_forces():
    # Three spatial contacts on the plane z = 0, all pushing up: no internal force keeps
    # their normal forces positive, with or without friction.
    p = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    n = np.tile([0.0, 0.0, 1.0], (3, 1))
    f, mode = internal_forces(p, n, np.zeros((1, 3, 3)), mu=0.5, cone_safety=2.0,
                              min_normal_force=1.0)
    assert mode == "none" and not f.any()


def test_grasp_matrix_is_the_definition():
    rng = np.random.default_rng(3)
    for dim in (2, 3):
        p = rng.normal(size=(4, dim))
        np.testing.assert_array_equal(grasp_matrix(p), _oracle_g(p))


def test_grasp_matrix_checks_its_positions_as_every_position_is_checked():
    with pytest.raises(InvalidProblemError, match=r"positions\[1\] has a non-finite"):
        grasp_matrix([[0.0, 0.0], [np.nan, 1.0]])
    with pytest.raises(InvalidProblemError, match="MAX_COORDINATE"):
        grasp_matrix([[0.0, 0.0, 2e6]])
    with pytest.raises(InvalidArgumentError, match=r"positions must be an \(n, 2\) or"):
        grasp_matrix(np.zeros((2, 4)))


def test_the_forces_scale_with_the_loads_exactly():
    # The program is positively homogeneous in the loads and the minimum normal force: a
    # power-of-two scale, however large or small, scales the answer bit for bit.
    rng = np.random.default_rng(11)
    p, n, loads = _random_grasp(rng, 4, 3)
    f, mode = internal_forces(p, n, loads, mu=0.6, cone_safety=2.0, min_normal_force=1.0)
    for k in (-900, -40, 40, 900):
        s = 2.0 ** k
        g, m = internal_forces(p, n, loads * s, mu=0.6, cone_safety=2.0, min_normal_force=s)
        assert m == mode
        np.testing.assert_array_equal(g, f * s)


GOOD = {"positions": [[-1.0, 0.0], [1.0, 0.0]], "inward": [[1.0, 0.0], [-1.0, 0.0]],
        "loads": np.zeros((1, 2, 2)), "mu": 0.5, "cone_safety": 2.0, "min_normal_force": 1.0}


@pytest.mark.parametrize(("kwargs", "error", "needle"), [
    ({"inward": [[1.0, 0.0], [0.0, 2.0]]}, InvalidArgumentError,
     "inward[1] must be a unit vector"),
    ({"inward": [[1.0, 0.0]]}, InvalidArgumentError, "inward must hold one normal per contact"),
    ({"loads": np.zeros((1, 3, 2))}, InvalidArgumentError,
     "loads[0] must hold one force per contact"),
    ({"loads": np.zeros((1, 2))}, InvalidArgumentError, "loads must be a 3-D array"),
    ({"loads": np.zeros((0, 2, 2))}, InvalidArgumentError, "loads must hold 1 to MAX_LOAD_CASES"),
    ({"loads": np.zeros((65, 2, 2))}, InvalidArgumentError,
     "loads must hold 1 to MAX_LOAD_CASES = 64"),
    ({"loads": np.full((1, 2, 2), np.inf)}, InvalidArgumentError, "loads[0][0] must be finite"),
    ({"positions": [[0.0, float("nan")], [1.0, 0.0]]}, InvalidProblemError,
     "positions[0] has a non-finite coordinate"),
    ({"positions": [[0.0, 1e7], [1.0, 0.0]]}, InvalidProblemError, "MAX_COORDINATE"),
    ({"positions": np.zeros((17, 2)), "inward": np.tile([1.0, 0.0], (17, 1)),
      "loads": np.zeros((1, 17, 2))}, InvalidArgumentError, "MAX_FINGERS = 16"),
    ({"positions": "ab"}, InvalidArgumentError, "positions must be an array of numbers"),
    ({"positions": np.zeros((2, 4))}, InvalidArgumentError,
     "positions must be an (n, 2) or (n, 3) array"),
    ({"mu": -0.1}, InvalidArgumentError, "mu must be a finite number >= 0"),
    ({"mu": 1e4}, InvalidArgumentError, "mu must be a finite number >= 0 and <= 1e3"),
    ({"cone_safety": 0.5}, InvalidArgumentError, "cone_safety must be a finite number >= 1"),
    ({"min_normal_force": float("inf")}, InvalidArgumentError,
     "min_normal_force must be a finite number >= 0"),
    ({"mu": "a"}, InvalidArgumentError, "mu must be a number"),
    ({"cone_edges": -1}, InvalidArgumentError, "cone_edges must be an integer between"),
    ({"cone_edges": 2.0}, InvalidArgumentError, "cone_edges must be an integer"),
])
def test_bad_input_names_the_argument(kwargs, error, needle):
    args = {**GOOD, **kwargs}
    pos, inward, loads = args.pop("positions"), args.pop("inward"), args.pop("loads")
    with pytest.raises(error) as err:
        internal_forces(pos, inward, loads, **args)
    assert needle in str(err.value), str(err.value)


def test_spatial_cone_edges_are_checked():
    p = np.array([[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    n = np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]])
    with pytest.raises(InvalidArgumentError, match="cone_edges must be between 3 and "
                       "MAX_CONE_EDGES = 64, got 65"):
        internal_forces(p, n, np.zeros((1, 2, 3)), mu=0.5, cone_safety=2.0,
                        min_normal_force=1.0, cone_edges=65)
