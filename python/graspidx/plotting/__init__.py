"""Figures of a grasp plan: the seed's Figs. 7, 8 and 9, drawn with matplotlib.

Every function draws with matplotlib's object API (:class:`matplotlib.figure.Figure`), so no
pyplot state is touched and any backend, including ``Agg`` on a headless machine, works.
Every function returns the :class:`~matplotlib.figure.Figure` it drew on and saves it when
``path`` is given (the format follows the file suffix: ``.png``, ``.svg``, ``.pdf``, ...).
Functions that draw into a single axes take an optional ``ax`` to draw into instead of a new
figure.

- :func:`plot_grasp`: feasible grasp regions, sample points, the contacts and the grasp polygon
  (seed Fig. 8); planar problems in a 2-D axes, spatial ones in a 3-D axes.
- :func:`grasp_html`: a spatial plan as a self-contained interactive web page (plotly, an
  optional dependency: ``pip install "graspidx[viz]"``): the mesh, the samples coloured by
  the best composite they reach, the top grasps selectable; :func:`grasp_figure` is its
  plotly figure.
- :func:`plot_composite`: the composite index ``I_G`` over the flat candidate index, with the
  optimum marked (seed Fig. 7); needs a plan made with ``keep="all"``.
- :func:`plot_radar`: the five normalized indices of several grasps on a radar chart (seed Fig. 9).
- :func:`plot_report`: all of the above as PNG files in one directory (the CLI's ``--plot DIR``).
- :func:`plot_trajectory`, :func:`plot_wall_force`, :func:`plot_motor_currents`,
  :func:`plot_simulation_report`: a hand-emulator run (the seed's Figs. 18 and 19; the CLI's
  ``graspidx simulate --plot DIR``).
- :func:`plot_resisted`, :func:`plot_composite_vs_resisted`, :func:`plot_execution_report`:
  MuJoCo executions (the wrench resisted per direction; composite against resisted; the CLI's
  ``graspidx execute --plot DIR``).

Coordinates are in metres, measured from the object frame ``O_o``.

The modules: :mod:`._common` (matplotlib, saving, axes helpers), :mod:`.grasp` (Fig. 8),
:mod:`.html` (the web page), :mod:`._spatial` (what the 3-D pictures share),
:mod:`.indices` (Figs. 7 and 9), :mod:`.report` (a plan's figures in a directory) and
:mod:`.simulation` (a hand-emulator run).
"""

from __future__ import annotations

from ._common import PathLike as PathLike
from .emulator import GID_ACTUAL as GID_ACTUAL
from .emulator import GID_CURRENT as GID_CURRENT
from .emulator import GID_CURRENT_LIMIT as GID_CURRENT_LIMIT
from .emulator import GID_TARGET as GID_TARGET
from .emulator import GID_VIRTUAL as GID_VIRTUAL
from .emulator import GID_WALL as GID_WALL
from .emulator import GID_WALL_FORCE as GID_WALL_FORCE
from .emulator import (
    plot_motor_currents,
    plot_simulation_report,
    plot_trajectory,
    plot_wall_force,
)
from .execution import plot_composite_vs_resisted, plot_execution_report, plot_resisted
from .grasp import GID_CONE as GID_CONE
from .grasp import GID_CONTACT as GID_CONTACT
from .grasp import GID_MESH as GID_MESH
from .grasp import GID_NORMAL as GID_NORMAL
from .grasp import GID_OBJECT as GID_OBJECT
from .grasp import GID_ORIGIN as GID_ORIGIN
from .grasp import GID_POLYGON as GID_POLYGON
from .grasp import GID_REGION as GID_REGION
from .grasp import GID_SAMPLES as GID_SAMPLES
from .grasp import GID_TORSION as GID_TORSION
from .grasp import plot_grasp
from .html import grasp_figure, grasp_html
from .indices import GID_COMPOSITE as GID_COMPOSITE
from .indices import GID_OPTIMUM as GID_OPTIMUM
from .indices import GID_RADAR as GID_RADAR
from .indices import plot_composite, plot_radar
from .report import plot_report

__all__ = ["plot_grasp", "grasp_html", "grasp_figure", "plot_composite", "plot_radar",
           "plot_report",
           "plot_trajectory", "plot_wall_force", "plot_motor_currents",
           "plot_simulation_report", "plot_resisted", "plot_composite_vs_resisted",
           "plot_execution_report"]
