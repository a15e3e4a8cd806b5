"""Planning: :func:`plan` and :func:`evaluate` (:mod:`~graspidx.planning.planner`, re-exported
here and by :mod:`graspidx`) check their arguments and hand the work to the core, on this
machine (:mod:`~graspidx.planning.local`) or on a Dask cluster
(:mod:`~graspidx.planning.distributed`); :mod:`~graspidx.planning.results` holds what a plan
returns.
"""

from __future__ import annotations

import sys

from .. import _moved
from .planner import evaluate, plan

__all__ = ["plan", "evaluate"]

_moved.install(sys.modules[__name__])
