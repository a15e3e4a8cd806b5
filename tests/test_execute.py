"""MuJoCo executions (graspidx.execute): physics facts with hand-derived bounds, the
timestep-halving convergence on the box and the mug, the cross-check against the hand
emulator, the controller's RIFDS and internal forces against the Rust core's, bad input,
determinism, and graspidx without mujoco."""

import subprocess
import sys

import numpy as np
import pytest

import graspidx as gi
from graspidx.emulator.hand import SEED_STIFFNESS
from graspidx.exceptions import InvalidArgumentError, InvalidProblemError, MissingDependencyError
from graspidx.execution import cross_check, execute
from graspidx.execution.forces import grasp_matrix, internal_forces, rifds
from mujoco_required import needs_mujoco

G = 9.81
#: A force-closure grasp of the scenario box: the middles of the +x, -x and +y faces.
SYM = np.array([[0.04, 0.0, 0.0], [-0.04, 0.0, 0.0], [0.0, 0.03, 0.0]])
PULL_DOWN = [[0.0, 0.0, -1.0, 0.0, 0.0, 0.0]]


@pytest.fixture(scope="module")
def box():
    return gi.scenarios.box_grasp()[0]


# ---------------------------------------------------------------- physics


@needs_mujoco
def test_force_closure_box_grasp_holds_under_gravity(box):
    e = execute(SYM, box, squeeze=2.0, disturbances=PULL_DOWN)
    assert e.held and e.internal_force_mode == "cone"
    # Elastic sag only: the weight over the fingertips' z stiffness, well under a mm.
    assert e.slip < 1e-3 and e.finger_slip.max() < 1e-4
    # The fingertips carry the weight: their forces on the box sum to m g upwards.
    total = e.contact_forces[-1].sum(axis=0)
    assert total[2] == pytest.approx(e.mass * G, rel=0.02)
    assert abs(total[0]) < 0.05 and abs(total[1]) < 0.05


@needs_mujoco
def test_same_fingers_without_friction_drop_the_box(box):
    for kw in ({"friction": 0.0}, {"contact": "frictionless"}):
        e = execute(SYM, box, squeeze=2.0, disturbances=PULL_DOWN, **kw)
        assert not e.held and e.settings["condim"] == 1
        # Free fall over the hold (0.5 s): g t^2 / 2 = 1.2 m; nothing holds it up.
        assert e.slip == pytest.approx(0.5 * G * e.settings["hold_s"] ** 2, rel=0.05)
        assert e.resisted == 0.0


@needs_mujoco
def test_two_fingers_on_one_face_drop_the_box():
    face = gi.Patch.rectangle((0.04, 0.0, 0.0), (0.0, 0.015, 0.0), (0.0, 0.0, 0.0125))
    two = gi.Problem([face, face], samples=3)
    e = execute([[0.04, 0.01, 0.0], [0.04, -0.01, 0.0]], two,
                box=[[-0.04, -0.03, -0.025], [0.04, 0.03, 0.025]], disturbances=PULL_DOWN)
    # No internal force squeezes through one face: nothing presses, nothing holds.
    assert e.internal_force_mode == "none" and not e.held and e.slip > 0.5


@needs_mujoco
def test_pull_down_resisted_is_the_coulomb_bound(box):
    """Pulled down, the box slips when the friction of all contacts, mu sum(N), no longer
    carries weight plus pull: resisted = mu sum(N) - m g (the normal forces do not change
    with a vertical pull here). The ramp overshoots by a fraction of a newton."""
    for mu in (0.5, 0.8):
        e = execute(SYM, box, friction=mu, disturbances=PULL_DOWN)
        inward = np.array([[-1.0, 0, 0], [1.0, 0, 0], [0, -1.0, 0]])
        normal = np.einsum("fi,fi->f", e.contact_forces[-1], inward).sum()
        assert e.resisted == pytest.approx(mu * normal - e.mass * G, abs=0.5)


@needs_mujoco
def test_resisted_grows_with_friction_and_with_squeeze(box):
    by_mu = [execute(SYM, box, friction=mu, disturbances=PULL_DOWN).resisted
             for mu in (0.3, 0.5, 0.8)]
    by_squeeze = [execute(SYM, box, squeeze=s, disturbances=PULL_DOWN).resisted
                  for s in (1.0, 2.0, 4.0)]
    assert by_mu[0] < by_mu[1] < by_mu[2]
    assert by_squeeze[0] < by_squeeze[1] < by_squeeze[2]


@needs_mujoco
def test_soft_finger_torsion_resists_rotation_about_the_finger_axis(box):
    """About x (the line through the +x and -x contacts) a point contact resists only by the
    +y finger's friction; a soft finger adds torsional friction at the two others."""
    twist = [[0.0, 0.0, 0.0, 1.0, 0.0, 0.0]]
    point = execute(SYM, box, contact="point_friction", disturbances=twist)
    soft = execute(SYM, box, contact="soft_finger", disturbances=twist)
    assert soft.settings["condim"] == 4 and point.settings["condim"] == 3
    assert soft.resisted > point.resisted > 0


@needs_mujoco
def test_internal_forces_are_internal(box):
    e = execute(SYM, box, disturbances=PULL_DOWN)
    wrench = grasp_matrix(SYM).T @ e.internal_forces.ravel()
    assert np.abs(wrench).max() < 1e-9
    inward = np.array([[-1.0, 0, 0], [1.0, 0, 0], [0, -1.0, 0]])
    assert np.all(np.einsum("fi,fi->f", e.internal_forces, inward) >= 0.5 - 1e-9)


# ---------------------------------------------------------------- convergence


@pytest.mark.parametrize("scenario", ["box", "mug"])
@needs_mujoco
def test_halving_the_timestep_changes_resisted_by_under_five_percent(scenario):
    if scenario == "box":
        problem, task = gi.scenarios.box_grasp()
        kw = {}
    else:
        problem, task = gi.scenarios.mug(samples=20)
        kw = {"mesh": gi.scenarios.mug_mesh()}
    best = gi.plan(problem, task).best
    a = execute(best, problem, **kw)
    b = execute(best, problem, timestep=5e-4, **kw)
    assert a.held and b.held and a.resisted > 0
    assert abs(b.resisted - a.resisted) < 0.05 * a.resisted


# ---------------------------------------------------------------- the emulator


@needs_mujoco
def test_cross_check_matches_the_emulator_within_the_documented_tolerances():
    c = cross_check(duration=6.0)
    assert c.ok, (c.emulator, c.mujoco)
    # Both press the wall with K_yy * depth = 3 N, within 2 %.
    assert c.mujoco["wall_force_mean"] == pytest.approx(3.0, rel=0.02)


@needs_mujoco
def test_rifds_and_internal_forces_match_the_rust_core():
    sim = gi.simulate(duration=0.05)
    pts = sim.setup["contact_points"]
    k = rifds(pts, np.array(SEED_STIFFNESS))
    np.testing.assert_allclose(k, sim.setup["fingertip_stiffness"], rtol=1e-9)
    hand, task = gi.Hand(), gi.HybridTask()
    depth = task.force / SEED_STIFFNESS[1][1]
    shift = hand.wall_friction * task.force / SEED_STIFFNESS[0][0]
    loads = np.array([[[k[j, 0] * s * shift, k[j, 1] * depth] for j in range(3)]
                      for s in (-1.0, 0.0, 1.0)])
    f, mode = internal_forces(pts, -sim.setup["contact_normals"], loads,
                              mu=hand.finger_friction, cone_safety=hand.cone_safety,
                              min_normal_force=hand.min_normal_force)
    assert mode == "cone"
    np.testing.assert_allclose(f, sim.setup["internal_forces"], atol=1e-9)


def test_the_executions_hand_constants_are_the_emulators():
    from graspidx.execution import run, scene

    hand = gi.Hand()
    assert scene.TIP_RADIUS == hand.tip_radius
    assert (run.MIN_NORMAL_FORCE, run.CONE_SAFETY) == (hand.min_normal_force, hand.cone_safety)


# ---------------------------------------------------------------- input and determinism


@needs_mujoco
def test_contacts_off_the_object_are_invalid_problem_errors(box):
    off = SYM.copy()
    off[2] = [0.0, 0.035, 0.0]  # 5 mm outside the +y face
    with pytest.raises(InvalidProblemError, match="finger 3"):
        execute(off, box, disturbances=PULL_DOWN)
    with pytest.raises(InvalidProblemError, match="shape"):
        execute(SYM[:2], box)
    p, _ = gi.scenarios.mug(samples=5)
    with pytest.raises(InvalidProblemError, match="not|surface"):
        execute(p.positions_of(0), p)  # mug contacts, but no mesh: the box is assumed


@pytest.mark.parametrize("kw, name", [
    ({"friction": -1.0}, "friction"), ({"squeeze": "a"}, "squeeze"),
    ({"disturbances": "bogus"}, "disturbances"), ({"timestep": 0.01}, "timestep"),
    ({"gravity": (0, 0)}, "gravity"), ({"duration": 0.0}, "duration"),
    ({"contact": "glue"}, "contact"), ({"disturbances": [[0, 0, 0, 0, 0, 0]]}, "disturbances"),
    ({"stiffness": -5.0}, "stiffness"), ({"collision": "hull"}, "collision"),
])
@needs_mujoco
def test_bad_arguments_name_the_argument(box, kw, name):
    with pytest.raises(InvalidArgumentError, match=name):
        execute(SYM, box, **kw)


@needs_mujoco
def test_results_are_deterministic_for_a_seed(box):
    a = execute(SYM, box, disturbances="random3", seed=7)
    b = execute(SYM, box, disturbances="random3", seed=7)
    c = execute(SYM, box, disturbances="random3", seed=8)
    np.testing.assert_array_equal(a.directions, b.directions)
    np.testing.assert_array_equal(a.resisted_per_direction, b.resisted_per_direction)
    np.testing.assert_array_equal(a.contact_forces, b.contact_forces)
    np.testing.assert_array_equal(a.disturbance_slip, b.disturbance_slip)
    assert not np.array_equal(a.directions, c.directions)


# ---------------------------------------------------------------- without mujoco


def test_missing_mujoco_is_a_missing_dependency_error_naming_the_extra(box, monkeypatch):
    monkeypatch.setitem(sys.modules, "mujoco", None)
    with pytest.raises(MissingDependencyError, match=r"graspidx\[mujoco\]"):
        execute(SYM, box)
    with pytest.raises(MissingDependencyError, match=r"graspidx\[mujoco\]"):
        cross_check(duration=3.0)
    # the rest of graspidx is unaffected
    assert gi.plan(box, gi.Task.preset("equal")).best.index >= 0


def test_import_graspidx_does_not_import_mujoco():
    code = ("import sys, graspidx, graspidx.execution, graspidx.cli; "
            "assert 'mujoco' not in sys.modules, 'mujoco imported'")
    subprocess.run([sys.executable, "-c", code], check=True)
