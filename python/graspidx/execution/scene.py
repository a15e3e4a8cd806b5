"""The MuJoCo scene (MJCF) of an execution: the object as a free body (planar: slide x, slide
y, hinge z), one fingertip sphere per contact on slide joints driven by position actuators
(the fingertip compliance law), and the solver settings."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..exceptions import import_optional
from .objects import SceneObject

__all__ = ["require_mujoco", "build_xml", "SOLVER", "TIP_RADIUS", "TIP_MASS", "SOLREF",
           "SOLIMP", "MUJOCO_HINT"]

#: What to install for the MuJoCo executions.
MUJOCO_HINT = 'pip install mujoco  (from an index, also: pip install "graspidx[mujoco]")'
#: Fingertip sphere radius, m (the emulator's fingertip disc).
TIP_RADIUS = 0.004
#: Fingertip mass, kg (gravity-compensated).
TIP_MASS = 0.02
#: Contact softness: a 4 ms time constant, critically damped (MuJoCo's default is 20 ms);
#: it needs a timestep of at most 2 ms.
SOLREF = (0.004, 1.0)
#: Impedance: MuJoCo's default shape with ``dmax`` 0.99 (default 0.95), so that a contact
#: pressed with 50 N sinks about 0.4 mm rather than 2 mm.
SOLIMP = (0.95, 0.99, 0.001, 0.5, 2.0)
#: The solver settings (MJCF ``<option>``).
SOLVER: dict[str, str] = {
    "integrator": "implicitfast",
    "cone": "elliptic",
    "impratio": "10",
    "solver": "Newton",
    "iterations": "100",
    "ls_iterations": "50",
    "tolerance": "1e-10",
    "noslip_iterations": "20",
}


def require_mujoco() -> Any:
    """The ``mujoco`` module, or a :class:`MissingDependencyError` naming the extra."""
    return import_optional("mujoco", "executing grasps in a physics engine needs", MUJOCO_HINT)


def _f(v: Any) -> str:
    return " ".join(f"{x:.12g}" for x in np.ravel(v))


def build_xml(obj: SceneObject, tips: np.ndarray, *, planar: bool, friction: float,
              condim: int, torsion: float, stiffness: np.ndarray, damping: np.ndarray,
              timestep: float, gravity: np.ndarray, extra_world: str = "",
              object_pos: np.ndarray | None = None) -> str:
    """The MJCF of the scene: ``tips (nf, 3)`` fingertip centres at ``t = 0``; ``stiffness``
    and ``damping`` ``(nf, 3)`` per slide axis (N/m, N s/m)."""
    opts = " ".join(f'{k}="{v}"' for k, v in SOLVER.items())
    axes = ("x", "y") if planar else ("x", "y", "z")
    unit = {"x": "1 0 0", "y": "0 1 0", "z": "0 0 1"}
    i = obj.inertia
    full = _f([i[0, 0], i[1, 1], i[2, 2], i[0, 1], i[0, 2], i[1, 2]])
    if planar:
        joints = ('<joint name="ox" type="slide" axis="1 0 0" damping="0"/>'
                  '<joint name="oy" type="slide" axis="0 1 0"/>'
                  '<joint name="oz" type="hinge" axis="0 0 1"/>')
    else:
        joints = '<freejoint name="object"/>'
    pos = np.zeros(3) if object_pos is None else object_pos
    body = (f'<body name="object" pos="{_f(pos)}">{joints}'
            f'<inertial pos="{_f(obj.com)}" mass="{obj.mass:.12g}" fullinertia="{full}"/>'
            + "".join(obj.geoms) + "</body>")
    tip_bodies, actuators = [], []
    tip_inertia = 0.4 * TIP_MASS * TIP_RADIUS**2
    for f, p in enumerate(tips):
        js = "".join(f'<joint name="f{f}{a}" type="slide" axis="{unit[a]}"/>' for a in axes)
        tip_bodies.append(
            f'<body name="tip{f}" pos="{_f(p)}" gravcomp="1">{js}'
            f'<inertial pos="0 0 0" mass="{TIP_MASS}" diaginertia="{_f([tip_inertia] * 3)}"/>'
            f'<geom name="tip{f}" type="sphere" size="{TIP_RADIUS}" '
            f'friction="{friction:.12g} {torsion:.12g} 0" condim="{condim}" contype="2" '
            f'conaffinity="1" rgba="0.2 0.4 0.9 1"/></body>')
        for k, a in enumerate(axes):
            actuators.append(
                f'<position name="a{f}{a}" joint="f{f}{a}" kp="{stiffness[f, k]:.12g}" '
                f'kv="{damping[f, k]:.12g}" ctrllimited="false" forcelimited="false"/>')
    return (
        '<mujoco model="graspidx-execute">'
        '<compiler angle="radian" inertiafromgeom="false"/>'
        f'<option timestep="{timestep:.12g}" gravity="{_f(gravity)}" {opts}/>'
        f'<default><geom solref="{_f(SOLREF)}" solimp="{_f(SOLIMP)}"/></default>'
        f'<asset>{"".join(obj.assets)}</asset>'
        f'<worldbody>{extra_world}{body}{"".join(tip_bodies)}</worldbody>'
        f'<actuator>{"".join(actuators)}</actuator>'
        '</mujoco>'
    )
