"""The seed's block-on-wall task (Section 5) in MuJoCo beside the hand emulator
(:func:`graspidx.simulate`): the same grasp, RIFDS stiffness, damping and internal forces,
the fingertips ideal force sources instead of motor-driven two-link fingers."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._checks import as_positive
from ..exceptions import InvalidArgumentError
from ..scenarios import block_on_wall
from .objects import object_for
from .scene import TIP_RADIUS, build_xml, require_mujoco

__all__ = ["CrossCheck", "cross_check", "TOLERANCES"]

#: The documented agreement (docs/mujoco.md): wall-force mean within 0.1 N (3.3 % of 3 N),
#: x RMS tracking error within 0.1 mm.
TOLERANCES = {"wall_force_mean": 0.1, "x_rms_error": 1e-4}


@dataclass(eq=False)
class CrossCheck:
    """Both runs' figures: ``emulator`` and ``mujoco`` each hold ``wall_force_mean`` (N,
    after the transient), ``wall_force_rms_error`` (N), ``x_rms_error`` (m, object x against
    the virtual x over the run); ``differences`` MuJoCo minus emulator; ``within``: each
    difference inside :data:`TOLERANCES`; ``t``, ``wall_force`` (N) and ``x_error`` (m) the
    MuJoCo time series."""

    emulator: dict[str, float]
    mujoco: dict[str, float]
    differences: dict[str, float]
    within: dict[str, bool]
    t: np.ndarray
    wall_force: np.ndarray
    x_error: np.ndarray
    settings: dict[str, Any] = field(default_factory=dict)
    elapsed: float = 0.0

    @property
    def ok(self) -> bool:
        """Every figure within its tolerance."""
        return all(self.within.values())


def cross_check(grasp: Any = None, *, duration: float = 10.0, timestep: float = 1e-3,
                transient: float = 2.0) -> CrossCheck:
    """Run the seed's hybrid task (defaults of :class:`graspidx.HybridTask`, ``duration`` s)
    on the emulator and in MuJoCo with ``grasp`` (default: the emulator's default grasp) and
    compare the wall force and the x tracking."""
    from ..emulator.hand import Hand, HybridTask, simulate

    mj = require_mujoco()
    t0 = time.perf_counter()
    dur = as_positive("duration", duration)
    dt = as_positive("timestep", timestep)
    tr = as_positive("transient", transient)
    if dur > 60.0 or dt > 2e-3 or tr >= dur:
        raise InvalidArgumentError(
            "cross_check needs duration <= 60 s, timestep <= 2 ms and transient < duration, got "
            f"{dur:g} s, {dt:g} s, {tr:g} s")
    task, hand = HybridTask(duration=dur, transient=tr), Hand()
    emu = simulate(grasp, task=task, hand=hand)
    su = emu.setup
    pts = np.hstack([np.asarray(su["contact_points"]), np.zeros((3, 1))])
    out_n = np.hstack([np.asarray(su["contact_normals"]), np.zeros((3, 1))])
    k = np.asarray(su["fingertip_stiffness"], dtype=float)
    damp = np.asarray(su["fingertip_damping"], dtype=float)
    f_int = np.asarray(su["internal_forces"], dtype=float)
    if abs(task.orientation - math.pi / 2) > 1e-12:  # pragma: no cover - defaults only
        raise InvalidArgumentError("cross_check runs the seed's orientation, 90 degrees")
    problem, _ = block_on_wall()
    obj = object_for(problem, pts, mesh=None, box=None, mass=None, collision=None,
                     friction=hand.wall_friction, condim=3, torsion=0.0)
    start = np.array([task.start_x, task.wall_y, 0.0])
    wall = (f'<geom name="wall" type="box" pos="0 {task.wall_y + 0.01:.12g} 0" '
            f'size="1 0.01 0.05" friction="{hand.wall_friction:.12g} 0 0" condim="3" '
            'contype="4" conaffinity="0"/>')
    xml = build_xml(obj, start + pts + TIP_RADIUS * out_n, planar=True,
                    friction=hand.finger_friction, condim=3, torsion=0.0, stiffness=k,
                    damping=damp, timestep=dt, gravity=np.zeros(3), extra_world=wall,
                    object_pos=start)
    from .run import _Sim

    sim = _Sim(mj, xml, 3)
    wall_body = 0  # the world body holds the wall
    m, d = sim.m, sim.d
    depth = task.force / task.stiffness[1][1]
    v_d = np.array([task.speed, 0.0])
    steps = max(1, round(1e-3 / dt))
    n = int(round(dur / (steps * dt)))
    ts, wf, xe = np.empty(n), np.empty(n), np.empty(n)
    ox = mj.mj_name2id(m, mj.mjtObj.mjOBJ_JOINT, "ox")
    qadr = int(m.jnt_qposadr[ox])
    for i in range(n):
        t = float(d.time)
        shift = np.array([task.speed * t, depth])
        d.ctrl[:] = (shift[None, :] + (f_int + damp * v_d) / k).ravel()
        mj.mj_step(m, d, nstep=steps)
        ts[i] = float(d.time)
        wf[i] = -sim.contact_forces(other_body=wall_body)[0, 1]
        xe[i] = float(d.qpos[qadr]) - task.speed * float(d.time)
    after = ts >= tr
    mine = {"wall_force_mean": float(wf[after].mean()),
            "wall_force_rms_error": float(np.sqrt(np.mean((wf[after] - task.force) ** 2))),
            "x_rms_error": float(np.sqrt(np.mean(xe ** 2)))}
    theirs = {key: float(emu.metrics[key]) for key in mine}
    diff = {key: mine[key] - theirs[key] for key in mine}
    within = {key: abs(diff[key]) <= tol for key, tol in TOLERANCES.items()}
    return CrossCheck(theirs, mine, diff, within, ts, wf, xe,
                      settings={"timestep_s": dt, "duration_s": dur, "transient_s": tr},
                      elapsed=time.perf_counter() - t0)
