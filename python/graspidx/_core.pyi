"""Type stubs of the native module ``graspidx._core`` (private: use ``graspidx``)."""

from collections.abc import Callable
from typing import Any

import numpy as np
import numpy.typing as npt

INDEX_NAMES: list[str]
CHUNK: int
__version__: str

RegionSpec = tuple[str, list[list[float]]]

def plan(
    dim: int,
    regions: list[RegionSpec],
    samples: list[int],
    weights: list[float],
    *,
    uncertainty: str = "relative",
    keep: str = "best",
    top: int = 10,
    threads: int | None = None,
    progress: Callable[[int, int], object] | None = None,
    poll: float = 0.05,
    max_all_bytes: int | None = None,
    prune: bool = True,
) -> dict[str, Any]: ...
def evaluate(
    dim: int,
    regions: list[RegionSpec],
    samples: list[int],
    positions: npt.NDArray[np.float64],
    *,
    uncertainty: str = "relative",
    threads: int | None = None,
) -> npt.NDArray[np.float64]: ...
def simulate(
    grasp: npt.NDArray[np.float64],
    *,
    speed: float | None = None,
    force: float | None = None,
    stiffness: list[list[float]] | None = None,
    orientation: float | None = None,
    duration: float | None = None,
    start_x: float | None = None,
    wall_y: float | None = None,
    transient: float | None = None,
    block: tuple[float, float, float, float] | None = None,
    hand: dict[str, Any] | None = None,
) -> dict[str, Any]: ...
def default_block() -> dict[str, Any]: ...
def evaluate_measures(
    dim: int,
    regions: list[RegionSpec],
    samples: list[int],
    positions: npt.NDArray[np.float64],
    measures: list[str],
    *,
    normals: npt.NDArray[np.float64] | None = None,
    friction: float = 0.5,
    cone_edges: int = 8,
    torque_scale: float | None = None,
    centre: list[float] | None = None,
    contact: str = "point_friction",
    threads: int | None = None,
) -> tuple[dict[str, npt.NDArray[np.float64]], float]: ...
def measures_need_normals(measures: list[str], contact: str = "point_friction") -> bool: ...
def plan_measured(
    dim: int,
    regions: list[RegionSpec],
    samples: list[int],
    weights: list[float],
    measures: list[tuple[str, float]],
    *,
    friction: float = 0.5,
    cone_edges: int = 8,
    torque_scale: float | None = None,
    require_force_closure: bool = False,
    uncertainty: str = "relative",
    contact: str = "point_friction",
    keep: str = "best",
    top: int = 10,
    threads: int | None = None,
    progress: Callable[[int, int], object] | None = None,
    poll: float = 0.05,
    max_all_bytes: int | None = None,
) -> dict[str, Any]: ...
def measured_bounds_range(
    dim: int,
    regions: list[RegionSpec],
    samples: list[int],
    weights: list[float],
    measures: list[tuple[str, float]],
    start: int,
    end: int,
    *,
    friction: float = 0.5,
    cone_edges: int = 8,
    torque_scale: float | None = None,
    require_force_closure: bool = False,
    uncertainty: str = "relative",
    contact: str = "point_friction",
    threads: int | None = None,
) -> dict[str, Any]: ...
def measured_top_range(
    dim: int,
    regions: list[RegionSpec],
    samples: list[int],
    weights: list[float],
    measures: list[tuple[str, float]],
    bounds: npt.NDArray[np.float64],
    measure_bounds: npt.NDArray[np.float64],
    excluded: int,
    not_force_closure: int,
    start: int,
    end: int,
    top: int,
    *,
    friction: float = 0.5,
    cone_edges: int = 8,
    torque_scale: float | None = None,
    require_force_closure: bool = False,
    uncertainty: str = "relative",
    contact: str = "point_friction",
    threads: int | None = None,
) -> dict[str, Any]: ...
def measured_assemble(
    dim: int,
    regions: list[RegionSpec],
    samples: list[int],
    weights: list[float],
    measures: list[tuple[str, float]],
    bounds: npt.NDArray[np.float64],
    measure_bounds: npt.NDArray[np.float64],
    excluded: int,
    not_force_closure: int,
    scores: list[float],
    indices: list[int],
    top: int,
    *,
    friction: float = 0.5,
    cone_edges: int = 8,
    torque_scale: float | None = None,
    require_force_closure: bool = False,
    uncertainty: str = "relative",
    contact: str = "point_friction",
) -> dict[str, Any]: ...
