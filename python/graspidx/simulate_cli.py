"""Compatibility module: ``graspidx simulate`` lives in :mod:`graspidx.cli.simulate`, its
task files in :mod:`graspidx.simfile` and the grasp comparison in :mod:`graspidx.compare`."""

from __future__ import annotations

from .cli.simulate import cmd_simulate, register
from .compare import TRACKING, compare, spearman
from .simfile import SimulationFile, from_dict, load_simulation

__all__ = ["register", "cmd_simulate", "SimulationFile", "from_dict", "load_simulation",
           "compare", "spearman", "TRACKING"]
