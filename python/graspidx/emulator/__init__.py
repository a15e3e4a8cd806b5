"""The hand emulator's Python side: the hybrid task, the hand and a run
(:mod:`~graspidx.emulator.hand`, re-exported here), the task files of ``graspidx simulate``
(:mod:`~graspidx.emulator.files`) and the planner's ranking against the emulated runs
(:mod:`~graspidx.emulator.ranking`).
"""

from __future__ import annotations

from .hand import (
    MAX_EMULATED_FINGERS,
    SEED_STIFFNESS,
    Block,
    Hand,
    HybridTask,
    Simulation,
    default_grasp,
    simulate,
)

__all__ = ["Block", "HybridTask", "Hand", "Simulation", "simulate", "default_grasp",
           "SEED_STIFFNESS", "MAX_EMULATED_FINGERS"]
