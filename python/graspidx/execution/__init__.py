"""Execute planned grasps in MuJoCo (an optional dependency: ``pip install
"graspidx[mujoco]"``): does the grasp hold the object under gravity, and how large a wrench
does it resist in each direction? docs/mujoco.md has the scene, the controller, the
tolerances and what came out.

- :func:`execute` -> :class:`Execution`: one grasp (:mod:`.run`; the scene :mod:`.scene`, the
  object :mod:`.objects`, stiffness and internal forces :mod:`.forces`).
- :func:`compare_execution`: grasps over the composite's range, resisted wrench against the
  composite, ``epsilon_l1`` and the indices (:mod:`.compare`).
- :func:`cross_check`: the seed's block-on-wall task in MuJoCo beside the hand emulator
  (:mod:`.crosscheck`).

Importing this module does not import ``mujoco``; each call does.
"""

from __future__ import annotations

from .compare import compare_execution
from .crosscheck import CrossCheck, cross_check
from .run import Execution, disturbance_directions, execute

__all__ = ["execute", "Execution", "disturbance_directions", "compare_execution",
           "cross_check", "CrossCheck"]
