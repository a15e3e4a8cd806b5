"""The hand emulator from Python: the acceptance figures of the seed's hybrid
experiment recomputed from the returned arrays, shapes and sampling, determinism, bad
input at both layers (the Python checks and the core's), plots and the CLI.

The default experiment (43 s of task time, the default planned grasp) runs once per session.
"""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

import graspidx as gi
from graspidx import _core
from graspidx._stats import spearman
from graspidx.emulator.files import from_dict
from graspidx.emulator.hand import Block, default_grasp
from graspidx.exceptions import SimulationError, TaskFileError

TRANSIENT = 2.0


@pytest.fixture(scope="module")
def sim() -> gi.Simulation:
    return gi.simulate()


def after_transient(sim, series):
    return series[sim.t >= TRANSIENT]


# ---------------------------------------------------------------- the default experiment


def test_default_grasp_is_the_hybrid_optimum_on_block_on_wall(sim):
    problem, task = gi.scenarios.block_on_wall()
    assert task == gi.Task.preset("hybrid")
    assert problem.fingers == 3 and problem.dim == 2 and problem.samples == (11, 11, 11)
    best = gi.plan(problem, task).best
    np.testing.assert_array_equal(sim.grasp, best.positions)
    # Each contact lies on its region of the default block (left, right, far face).
    block = _core.default_block()
    w, h = block["width"], block["height"]
    assert sim.grasp[0, 0] == -w / 2 and -0.015 <= sim.grasp[0, 1] <= -0.005
    assert sim.grasp[1, 0] == w / 2 and -0.05 <= sim.grasp[1, 1] <= -0.025
    assert sim.grasp[2, 1] == -h and abs(sim.grasp[2, 0]) <= 0.01


def test_wall_force_mean_within_five_percent_after_the_transient(sim):
    f = after_transient(sim, sim.wall_force[:, 0])
    assert abs(f.mean() - 3.0) <= 0.05 * 3.0
    assert sim.metrics["wall_force_mean"] == pytest.approx(f.mean(), rel=1e-12)


def test_wall_force_rms_error_at_most_0_15_newton(sim):
    f = after_transient(sim, sim.wall_force[:, 0])
    rms = math.sqrt(np.mean((f - 3.0) ** 2))
    assert rms <= 0.15
    assert sim.metrics["wall_force_rms_error"] == pytest.approx(rms, rel=1e-9)


def test_x_follows_the_virtual_x_within_a_millimetre(sim):
    rms = math.sqrt(np.mean((sim.object_pose[:, 0] - sim.virtual_pose[:, 0]) ** 2))
    assert rms <= 1e-3
    assert sim.metrics["x_rms_error"] == pytest.approx(rms, rel=1e-9)
    # The virtual x moves at the task speed from start_x (seed Fig. 18: 0.088 ... 0.106 m).
    np.testing.assert_allclose(sim.virtual_pose[:, 0], 0.088 + 0.000417 * sim.t, atol=1e-12)
    assert sim.object_pose[-1, 0] > 0.105


def test_object_stays_on_the_wall_while_the_virtual_y_is_5_mm_inside(sim):
    wall_y = sim.task.wall_y
    np.testing.assert_allclose(sim.virtual_pose[:, 1] - wall_y, 3.0 / 600.0, rtol=1e-12)
    assert sim.metrics["virtual_depth"] == pytest.approx(0.005)
    # The wall-side face's centre: never more than 0.5 mm into the wall, never off it (the
    # force is pushing throughout).
    depth = sim.object_pose[:, 1] - wall_y
    assert depth.max() < 5e-4
    assert sim.metrics["max_penetration"] < 5e-4
    assert np.all(after_transient(sim, sim.wall_force[:, 0]) > 0)


def test_orientation_error_below_one_degree(sim):
    err = np.degrees(np.abs(sim.object_pose[:, 2] - math.pi / 2))
    assert err.max() < 1.0
    assert sim.metrics["max_orientation_error_deg"] < 1.0
    assert sim.metrics["max_orientation_error_deg"] >= err.max() - 1e-12
    np.testing.assert_array_equal(sim.virtual_pose[:, 2], math.pi / 2)


def test_no_contact_slips_or_separates(sim):
    fn, ft = sim.contact_forces[:, :, 0], sim.contact_forces[:, :, 1]
    assert fn.min() > 0
    use = np.abs(ft) / (sim.hand.finger_friction * fn)
    assert use.max() < 1.0
    assert sim.metrics["max_friction_cone_use"] < 1.0
    assert sim.metrics["max_friction_cone_use"] >= use.max() - 1e-12


def test_motor_currents_stay_within_their_limit(sim):
    limit = sim.hand.current_limit
    assert sim.metrics["current_limit"] == limit == 1.0
    assert np.abs(sim.motor_current).max() <= limit
    assert sim.metrics["max_motor_current"] <= limit
    assert np.abs(sim.motor_voltage).max() <= sim.hand.supply_voltage


def test_shapes_dtypes_and_sampling(sim):
    T = 43_000
    assert len(sim) == T and sim.duration == pytest.approx(43.0)
    shapes = {"t": (T,), "object_pose": (T, 3), "virtual_pose": (T, 3), "wall_force": (T, 2),
              "contact_forces": (T, 3, 2), "joint_angles": (T, 6), "encoder_counts": (T, 6),
              "motor_current": (T, 6), "motor_voltage": (T, 6)}
    for name, shape in shapes.items():
        arr = getattr(sim, name)
        assert isinstance(arr, np.ndarray) and arr.shape == shape, name
        assert np.all(np.isfinite(arr)), name
    assert sim.encoder_counts.dtype == np.int64
    assert sim.control_period == 1e-3
    np.testing.assert_allclose(sim.t, np.arange(T) * 1e-3, rtol=0, atol=1e-12)
    assert set(sim.setup) >= {"fingertip_stiffness", "internal_forces", "bases", "joint_stiffness"}
    assert sim.setup["joint_stiffness"].shape == (3, 2, 2)
    # The internal forces cancel (eqs. 22-25): zero net force on the object.
    np.testing.assert_allclose(sim.setup["internal_forces"].sum(axis=0), 0.0, atol=1e-9)
    assert np.all(sim.setup["fingertip_stiffness"] > 0)


def test_encoder_counts_are_the_quantized_motor_angles(sim):
    # count = floor(gear_ratio * joint angle / (2 pi / 4000)), from the joint angles alone.
    step = 2 * math.pi / sim.hand.encoder_edges
    expect = np.floor(sim.hand.gear_ratio * sim.joint_angles / step).astype(np.int64)
    assert np.array_equal(expect, sim.encoder_counts)


def test_python_hand_defaults_are_the_cores():
    out = _core.simulate(default_grasp(), duration=0.01, hand={})
    core = out["hand"]
    ours = gi.Hand().to_dict()
    for key, value in core.items():
        if key == "substeps":
            assert value == gi.Hand().substeps == 10
        else:
            assert ours[key] == value, key
    assert len(core) >= 28
    task = gi.HybridTask()
    assert out["metrics"]["wall_force_target"] == task.force
    assert out["metrics"]["transient"] == task.transient
    assert out["metrics"]["virtual_depth"] == task.virtual_depth
    b = Block.default()
    assert (b.width, b.height) == (0.04, 0.24) and b.mass == pytest.approx(0.1728)


def test_same_inputs_give_bitwise_identical_outputs():
    a = gi.simulate(duration=1.5)
    b = gi.simulate(duration=1.5)
    assert len(a) == 1500
    for name in gi.Simulation.SERIES:
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert a.metrics == b.metrics


def test_a_grasp_object_and_an_array_run_the_same():
    problem, task = gi.scenarios.block_on_wall(samples=5)
    g = gi.plan(problem, task).top(2)[1]
    a = gi.simulate(g, duration=0.2)
    b = gi.simulate(np.array(g.positions), duration=0.2)
    assert np.array_equal(a.wall_force, b.wall_force)
    np.testing.assert_array_equal(a.grasp, g.positions)


def test_task_options_reach_the_core():
    task = gi.HybridTask(force=2.0, speed=0.0).with_orientation_deg(90.0)
    assert task.orientation == pytest.approx(math.pi / 2)
    s = gi.simulate(task=task, duration=3.0)
    assert s.metrics["wall_force_target"] == 2.0
    assert s.metrics["virtual_depth"] == pytest.approx(2.0 / 600.0)
    np.testing.assert_array_equal(s.virtual_pose[:, 0], 0.088)
    assert abs(s.metrics["wall_force_mean"] - 2.0) < 0.1


# ---------------------------------------------------------------- bad input


SEED_K = [[3000.0, 0.0, 120.0], [0.0, 600.0, 0.0], [120.0, 0.0, 18.0]]


def with_k(r, c, v, sym=True):
    k = [list(row) for row in SEED_K]
    k[r][c] = v
    if sym:
        k[c][r] = v
    return k


@pytest.mark.parametrize(
    "stiffness, match",
    [
        (with_k(2, 0, 100.0, sym=False), "not symmetric"),
        (with_k(2, 2, 4.0), "not positive definite"),
        (with_k(0, 0, -1.0), "not positive definite"),
        (with_k(0, 1, 50.0), r"Kxy = 50(\.0)? is not achievable with diagonal fingertip stiffness"),
        ([[1.0, 0.0], [0.0, 1.0]], "3 x 3"),
        (with_k(1, 1, math.nan), "finite"),
    ],
)
def test_bad_stiffness_is_a_simulation_error_at_both_layers(stiffness, match):
    with pytest.raises(SimulationError, match=match):
        gi.HybridTask(stiffness=stiffness)
    # The core checks the same on its own (the Python layer is not the only guard).
    with pytest.raises(SimulationError, match=match):
        _core.simulate(default_grasp(), stiffness=stiffness, duration=0.01)


def test_kxy_explains_why():
    with pytest.raises(SimulationError) as info:
        gi.HybridTask(stiffness=with_k(0, 1, 50.0))
    assert "G^T K_f G has Kxy = 0 identically" in str(info.value)
    with pytest.raises(SimulationError) as info:
        _core.simulate(default_grasp(), stiffness=with_k(0, 1, 50.0), duration=0.01)
    assert "not achievable with diagonal fingertip stiffness" in str(info.value)


@pytest.mark.parametrize("mu", [0.0, -0.3])
@pytest.mark.parametrize("which", ["finger_friction", "wall_friction"])
def test_friction_coefficient_must_be_positive(which, mu):
    pretty = which.replace("_", " ")
    with pytest.raises(SimulationError, match=f"{pretty} coefficient must be > 0"):
        gi.Hand(**{which: mu})
    with pytest.raises(SimulationError, match=f"{pretty} coefficient must be > 0"):
        _core.simulate(default_grasp(), duration=0.01, hand={which: mu})


def test_nan_friction_is_named():
    with pytest.raises(SimulationError, match="finger friction coefficient must be > 0, got NaN"):
        gi.Hand(finger_friction=math.nan)


@pytest.mark.parametrize("step", [3e-4, 2e-3, 0.7e-4])
def test_physics_step_must_divide_the_control_period(step):
    with pytest.raises(SimulationError, match="does not divide the control period"):
        gi.Hand(physics_step=step)
    with pytest.raises(SimulationError, match="does not divide"):
        _core.simulate(default_grasp(), duration=0.01, hand={"physics_step": step})
    # Exact divisors are fine, also ones not representable in binary.
    assert gi.Hand(physics_step=1e-3 / 3).substeps == 3


@pytest.mark.parametrize("duration", [0.0, -1.0, math.inf, math.nan])
def test_duration_must_be_positive(duration):
    with pytest.raises(SimulationError, match="duration must be"):
        gi.simulate(duration=duration)
    with pytest.raises(SimulationError, match="duration must be"):
        gi.HybridTask(duration=duration)
    with pytest.raises(SimulationError, match="duration"):
        _core.simulate(default_grasp(), duration=duration)


def test_unreachable_grasp_is_a_simulation_error():
    # Every base at the origin: far from the block near (0.09, 0.1) m.
    hand = gi.Hand(bases=((0.0, 0.0),) * 3)
    with pytest.raises(SimulationError, match=r"unreachable grasp: finger \d cannot reach"):
        gi.simulate(hand=hand, duration=0.1)
    with pytest.raises(SimulationError, match="unreachable grasp"):
        gi.simulate(hand=gi.Hand(link1=0.01, link2=0.01,
                                 bases=((0.05, 0.1), (0.15, 0.1), (0.09, -0.2))), duration=0.1)


@pytest.mark.parametrize(
    "grasp, match",
    [
        (np.zeros((2, 2)), r"shape \(3, 2\).*3 planar fingers"),
        (np.zeros((3, 4)), r"shape \(3, 2\)"),
        (np.zeros(6), r"shape \(3, 2\)"),
        ([[-0.02, math.nan], [0.02, -0.03], [0.0, -0.24]], "non-finite"),
        ([[-0.02, -0.01, 0.1], [0.02, -0.03, 0], [0.0, -0.24, 0]], r"planar \(z = 0\)"),
        ("abc", "array of numbers"),
    ],
)
def test_bad_grasp_is_named(grasp, match):
    with pytest.raises(SimulationError, match=match):
        gi.simulate(grasp, duration=0.01)


def test_the_core_names_grasps_off_the_block_and_bad_shapes():
    with pytest.raises(SimulationError, match="not on the surface"):
        gi.simulate([[-0.05, -0.01], [0.02, -0.03], [0.0, -0.24]], duration=0.01)
    with pytest.raises(SimulationError, match="3 fingers"):
        _core.simulate(np.zeros((2, 2)), duration=0.01)
    with pytest.raises(SimulationError, match="NaN|finite"):
        _core.simulate(np.array([[-0.02, np.nan], [0.02, -0.03], [0.0, -0.24]]), duration=0.01)
    with pytest.raises(SimulationError, match='unknown hand parameter "gear"'):
        _core.simulate(default_grasp(), duration=0.01, hand={"gear": 3.0})


def test_a_compact_grasp_cannot_realize_the_seed_stiffness():
    # Three contacts within 20 mm of the wall do not spread enough for eq. (26): say so.
    with pytest.raises(SimulationError, match="not achievable with positive diagonal"):
        gi.simulate([[-0.02, -0.01], [0.02, -0.012], [0.02, -0.02]], duration=0.01)


def test_wrong_types_are_simulation_errors():
    with pytest.raises(SimulationError, match="task must be a graspidx.HybridTask"):
        gi.simulate(task={"force": 3.0})
    with pytest.raises(SimulationError, match="hand must be a graspidx.Hand"):
        gi.simulate(hand={"finger_friction": 0.5})


# ---------------------------------------------------------------- plots, task files, CLI


def test_plots_are_written(tmp_path):
    from graspidx.plotting import plot_simulation_report, plot_trajectory, plot_wall_force

    s = gi.simulate(duration=2.5)
    paths = plot_simulation_report(s, tmp_path / "plots")
    assert [p.name for p in paths] == ["trajectory.png", "wall_force.png", "motor_currents.png"]
    assert all(p.stat().st_size > 5000 for p in paths)
    fig = plot_wall_force(s)
    line = next(a for a in fig.axes[0].lines if a.get_gid() == "wall-force")
    np.testing.assert_array_equal(line.get_ydata(), s.wall_force[:, 0])
    target = next(a for a in fig.axes[0].lines if a.get_gid() == "target-force")
    assert target.get_ydata()[0] == 3.0
    fig = plot_trajectory(s)
    virtual = next(a for a in fig.axes[0].lines if a.get_gid() == "virtual-path")
    np.testing.assert_allclose(virtual.get_ydata(), 115.0)


def test_simulation_table_of_a_task_file():
    sf = from_dict({"simulation": {"duration": 2.0, "force": 2.5, "orientation_deg": 90,
                                   "grasp": [[-0.02, -0.01], [0.02, -0.03], [0.0, -0.24]],
                                   "hand": {"finger_friction": 0.6}}})
    assert sf.task.duration == 2.0 and sf.task.force == 2.5 and sf.hand.finger_friction == 0.6
    np.testing.assert_array_equal(sf.grasp, [[-0.02, -0.01], [0.02, -0.03], [0.0, -0.24]])
    with pytest.raises(TaskFileError, match="unknown key durration"):
        from_dict({"simulation": {"durration": 2.0}})
    with pytest.raises(TaskFileError, match=r"\[simulation.hand\]: unknown key mu"):
        from_dict({"simulation": {"hand": {"mu": 0.5}}})
    with pytest.raises(TaskFileError, match="simulation.stiffness must be 3 x 3"):
        from_dict({"simulation": {"stiffness": [[1, 0], [0, 1]]}})
    with pytest.raises(TaskFileError, match="not positive definite"):
        from_dict({"simulation": {"stiffness": with_k(2, 2, 4.0)}})
    # A [problem] without a grasp: the grasp is planned from it.
    regions = [{"start": r.start.tolist(), "end": r.end.tolist()}
               for r in gi.scenarios.block_on_wall()[0].regions]
    sf = from_dict({"problem": {"samples": 5, "regions": regions},
                    "task": {"preset": "hybrid"}})
    best = gi.plan(*gi.scenarios.block_on_wall(samples=5)).best
    np.testing.assert_array_equal(sf.grasp, best.positions)


def test_spearman_against_hand_computed_values():
    assert spearman([1, 2, 3, 4], [10, 20, 30, 40]) == pytest.approx(1.0)
    assert spearman([1, 2, 3, 4], [4, 3, 2, 1]) == pytest.approx(-1.0)
    # 1 - 6 sum d^2 / (n (n^2 - 1)) with d = (0, 1, -1, 0): 1 - 12 / 60.
    assert spearman([1, 2, 3, 4], [1, 3, 2, 4]) == pytest.approx(0.8)
    # Ties take average ranks: x ranks (1, 2.5, 2.5, 4) against y = (1, 2, 3, 4).
    assert spearman([1, 2, 2, 3], [1, 2, 3, 4]) == pytest.approx(4.5 / math.sqrt(4.5 * 5))
    assert math.isnan(spearman([1, 1, 1], [1, 2, 3]))


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "graspidx", "simulate", *args],
                          capture_output=True, text=True, timeout=300)


def test_cli_json():
    out = run_cli("--json", "--duration", "5")
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    assert doc["samples"] == 5000 and doc["task"]["duration"] == 5.0
    m = doc["metrics"]
    assert abs(m["wall_force_mean"] - 3.0) < 0.15 and m["max_friction_cone_use"] < 1
    np.testing.assert_array_equal(doc["grasp"], default_grasp())


def test_cli_compare(tmp_path):
    out = run_cli("--compare", "2", "--duration", "3", "--plot", str(tmp_path))
    assert out.returncode == 0, out.stderr
    text = out.stdout
    assert "wall force mean" in text and "grasp comparison" in text
    assert "Spearman" in text and "verdict:" in text
    table = [ln for ln in text.splitlines() if ln.strip()[:1].isdigit() and "." in ln[:12]]
    assert len(table) == 3, text
    composites = [float(ln.split()[2]) for ln in table]
    assert composites == sorted(composites, reverse=True) and composites[0] > composites[-1]
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "motor_currents.png", "trajectory.png", "wall_force.png"]


def test_cli_bad_input_exits_with_the_message(tmp_path):
    out = run_cli("--duration", "-1")
    assert out.returncode == 2 and "duration must be > 0" in out.stderr
    bad = tmp_path / "bad.toml"
    bad.write_text("[simulation]\nfrictoin = 0.5\n")
    out = run_cli(str(bad))
    assert out.returncode == 2 and "unknown key frictoin" in out.stderr
