"""The hand emulator with 2 to 5 fingers: the seed's four-finger hybrid task (Fig. 14) planned
and executed, the three-finger hand as the default instance, shapes that follow the finger
count, RIFDS of four fingers against an independent SciPy least-distance solution, and bad
finger counts at both layers."""

import numpy as np
import pytest
from scipy.linalg import null_space
from scipy.optimize import minimize

import graspidx as gi
from graspidx import _core
from graspidx.emulator import MAX_EMULATED_FINGERS, SEED_STIFFNESS, default_grasp
from graspidx.exceptions import SimulationError
from graspidx.scenarios import block_on_wall


@pytest.fixture(scope="module")
def four() -> gi.Simulation:
    """The seed's four-finger hybrid task: the hybrid optimum on the four regions, 43 s."""
    return gi.simulate(hand=gi.Hand(fingers=4))


def test_four_finger_plan_uses_the_fourth_region():
    problem, task = block_on_wall(fingers=4)
    assert len(problem.regions) == 4
    result = gi.plan(problem, task)
    p = result.best.positions
    assert p.shape == (4, 2)
    assert p[3, 0] == pytest.approx(-0.02) and -0.14 - 1e-12 <= p[3, 1] <= -0.10 + 1e-12
    assert np.array_equal(default_grasp(4), p)


def test_four_finger_hybrid_task_tracks_force_and_position(four):
    m = four.metrics
    assert four.grasp.shape == (4, 2)
    assert abs(m["wall_force_mean"] - 3.0) < 0.15
    assert m["wall_force_rms_error"] <= 0.15
    assert m["x_rms_error"] < 1e-3
    assert m["max_orientation_error_deg"] < 1.0
    assert m["max_friction_cone_use"] < 1.0
    assert m["max_motor_current"] <= m["current_limit"] + 1e-9


def test_shapes_follow_the_finger_count(four):
    n = len(four)
    assert four.contact_forces.shape == (n, 4, 2)
    for name in ("joint_angles", "encoder_counts", "motor_current", "motor_voltage"):
        assert getattr(four, name).shape == (n, 8), name
    s = four.setup
    assert s["fingertip_stiffness"].shape == (4, 2)
    assert s["bases"].shape == (4, 2) and s["elbows"].shape == (4,)
    assert s["joint_stiffness"].shape == (4, 2, 2)
    np.testing.assert_allclose(s["achieved_stiffness"], SEED_STIFFNESS, atol=1e-9 * 3000)
    assert four.native_hand["fingers"] == 4


def test_the_default_hand_is_the_three_finger_instance():
    a = gi.simulate(duration=0.5)
    b = gi.simulate(hand=gi.Hand(fingers=3), duration=0.5)
    for name in gi.Simulation.SERIES:
        assert np.array_equal(getattr(a, name), getattr(b, name)), name


def test_rifds_of_four_fingers_is_scipys_least_norm_solution():
    # Independent oracle: minimize |k|^2 subject to B k = K_oo and k >= floor with SciPy's
    # SLSQP, B the stiffness mapping rebuilt here from its definition (docs/model.md).
    grasp = default_grasp(4)
    k = _core.rifds(grasp, SEED_STIFFNESS).ravel()
    rows = []
    for x, y in grasp:
        rows.append(((1, 0), (0, 1), (y * y, x * x), (-y, 0), (0, x)))
    b = np.array([[r[e][a] for r in rows for a in range(2)] for e in range(5)])
    ko = np.array(SEED_STIFFNESS)
    rhs = np.array([ko[0, 0], ko[1, 1], ko[2, 2], ko[0, 2], ko[1, 2]])
    np.testing.assert_allclose(b @ k, rhs, rtol=1e-9, atol=1e-9)
    assert null_space(b).shape[1] == 3
    floor = 1e-3 * min(ko[0, 0], ko[1, 1])
    res = minimize(lambda v: v @ v, np.full(8, 500.0), jac=lambda v: 2 * v, method="SLSQP",
                   constraints=[{"type": "eq", "fun": lambda v: b @ v - rhs}],
                   bounds=[(floor, None)] * 8, options={"ftol": 1e-14, "maxiter": 500})
    assert res.success, res.message
    np.testing.assert_allclose(k, res.x, rtol=1e-5, atol=1e-3)


@pytest.mark.parametrize("fingers", [2, 5])
def test_two_and_five_fingers_run(fingers):
    grasps = {2: [[-0.02, -0.12], [0.02, -0.12]],
              5: [[-0.02, -0.01], [0.02, -0.04], [0.0, -0.24], [-0.02, -0.12], [0.02, -0.16]]}
    sim = gi.simulate(grasps[fingers], hand=gi.Hand(fingers=fingers), duration=0.5)
    assert sim.contact_forces.shape == (500, fingers, 2)
    assert np.all(np.isfinite(sim.wall_force))


@pytest.mark.parametrize("fingers", [0, 1, MAX_EMULATED_FINGERS + 1])
def test_finger_counts_outside_two_to_five_are_refused(fingers):
    with pytest.raises(SimulationError, match=f"fingers = {fingers}"):
        gi.Hand(fingers=fingers)


def test_bad_finger_arguments_are_named():
    with pytest.raises(SimulationError, match="hand fingers must be an int"):
        gi.Hand(fingers=4.0)  # type: ignore[arg-type]
    with pytest.raises(SimulationError, match=r"4 finite \(x, y\) points"):
        gi.Hand(fingers=4, bases=((0.0, 0.0),) * 3)
    with pytest.raises(SimulationError, match=r"shape \(4, 2\)"):
        gi.simulate(np.zeros((3, 2)), hand=gi.Hand(fingers=4), duration=0.01)
    with pytest.raises(SimulationError, match="3 or 4 fingers"):
        block_on_wall(fingers=5)
    with pytest.raises(SimulationError, match="4 fingers, 3 bases"):
        _core.check_hand({"fingers": 4, "bases": [[0.0, 0.0]] * 3})
