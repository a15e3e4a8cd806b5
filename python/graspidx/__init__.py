"""graspidx: optimal grasp planning for multi-fingered hands.

The seed method (Kim, Yi, Oh, Suh, Mechatronics 2004): five grasp indices (stability,
uncertainty, maximum force transmission ratio, task isotropy, stiffness-mapping isotropy),
normalized over every candidate grasp and combined as a weighted minimum; the optimum is
found by evaluating every candidate, in parallel, in a Rust core.

>>> import graspidx as gi
>>> problem, task = gi.scenarios.peg_in_hole("a")
>>> result = gi.plan(problem, task)
>>> result.best.index
1149
"""

from __future__ import annotations

import sys

from . import _core, _moved, exceptions, measures, scenarios
from .emulator.hand import Hand, HybridTask, Simulation, simulate
from .exceptions import (
    GraspError,
    GraspWarning,
    InvalidArgumentError,
    InvalidProblemError,
    InvalidTaskError,
    ResourceLimitError,
    ResultTooLargeError,
    SimulationError,
    TaskFileError,
    TooManyCandidatesError,
)
from .execution import Execution, execute
from .measures import MEASURE_NAMES, evaluate_measures
from .planning.distributed import BatchItem, plan_many
from .planning.planner import evaluate, plan
from .planning.results import Grasp, Result
from .problem import regions as _regions
from .problem.mesh import Mesh, Outline
from .problem.regions import *  # noqa: F403 - the regions and the problem (their __all__)
from .problem.tasks import INDEX_NAMES, PRESETS, Task
from .progress import ProgressBar

__version__ = _core.__version__

# The old module paths (graspidx.taskfile, graspidx.simulate, ...): see graspidx._moved.
_moved.install(sys.modules[__name__])

__all__ = [
    "INDEX_NAMES",
    "MEASURE_NAMES",
    "measures",
    "evaluate_measures",
    "PRESETS",
    "Mesh",
    "Outline",
    "Task",
    "Result",
    "Grasp",
    "plan",
    "evaluate",
    "plan_many",
    "BatchItem",
    "scenarios",
    "exceptions",
    "ProgressBar",
    "GraspError",
    "GraspWarning",
    "InvalidProblemError",
    "InvalidTaskError",
    "TaskFileError",
    "TooManyCandidatesError",
    "ResourceLimitError",
    "ResultTooLargeError",
    "InvalidArgumentError",
    "SimulationError",
    "Hand",
    "HybridTask",
    "Simulation",
    "simulate",
    "execute",
    "Execution",
]
__all__ += _regions.__all__
