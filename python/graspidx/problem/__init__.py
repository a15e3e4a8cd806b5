"""What a plan is asked to solve: the object's contact regions and the problem
(:mod:`~graspidx.problem.regions`), triangle meshes and their regions
(:mod:`~graspidx.problem.mesh`), tasks (:mod:`~graspidx.problem.tasks`) and TOML task files
(:mod:`~graspidx.problem.taskfile`).

The package re-exports the regions and the problem (``graspidx.problem`` was their module).
"""

from __future__ import annotations

import sys

from .. import _moved
from . import regions
from .regions import *  # noqa: F403 - the regions and the problem, by regions.__all__

__all__ = regions.__all__

_moved.install(sys.modules[__name__])
