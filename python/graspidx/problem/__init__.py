"""What a plan is asked to solve: the object's contact regions and the problem
(:mod:`~graspidx.problem.regions`), triangle meshes and their regions
(:mod:`~graspidx.problem.mesh`), tasks (:mod:`~graspidx.problem.tasks`) and TOML task files
(:mod:`~graspidx.problem.taskfile`).

The package re-exports the regions and the problem (``graspidx.problem`` was their module).
"""

from __future__ import annotations

import sys

from .. import _moved
from .regions import CONTACT_MODELS, Patch, Points, Polyline, Problem, Region, Segment

__all__ = ["Segment", "Polyline", "Patch", "Points", "Region", "Problem", "CONTACT_MODELS"]

_moved.install(sys.modules[__name__])
