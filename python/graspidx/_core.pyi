"""Type stubs of the native module ``graspidx._core`` (private: use ``graspidx``).

Written from the ``#[pyfunction]`` signatures in ``crates/graspidx-py/src/*.rs``; checked by
``python -m mypy.stubtest graspidx._core``.
"""

from collections.abc import Callable
from typing import Any, TypeAlias

import numpy as np
import numpy.typing as npt

__all__ = [
    "sample_region",
    "evaluate_measures",
    "assemble",
    "bounds_range",
    "top_range",
    "evaluate",
    "plan",
    "default_block",
    "simulate",
    "INDEX_NAMES",
    "CHUNK",
    "__version__",
]

INDEX_NAMES: list[str]
CHUNK: int
__version__: str

#: One region as the Python layer sends it (``convert::RegionSpec``): a kind (``"segment"``,
#: ``"polyline"``, ``"rectangle"``, ``"disc"`` or ``"points"``), its defining points and its
#: normals (or None). Stub-only (private: not in the module).
_RegionSpec: TypeAlias = tuple[str, list[list[float]], list[list[float]] | None]

def sample_region(
    dim: int, spec: _RegionSpec, n: int
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64] | None]: ...
def plan(
    dim: int,
    regions: list[_RegionSpec],
    samples: list[int],
    weights: list[float],
    *,
    uncertainty: str = "relative",
    contact: str = "point_friction",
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
    regions: list[_RegionSpec],
    samples: list[int],
    positions: npt.NDArray[np.float64],
    *,
    uncertainty: str = "relative",
    contact: str = "point_friction",
    normals: npt.NDArray[np.float64] | None = None,
    threads: int | None = None,
) -> npt.NDArray[np.float64]: ...
def bounds_range(
    dim: int,
    regions: list[_RegionSpec],
    samples: list[int],
    start: int,
    end: int,
    *,
    uncertainty: str = "relative",
    contact: str = "point_friction",
    threads: int | None = None,
) -> dict[str, Any]: ...
def top_range(
    dim: int,
    regions: list[_RegionSpec],
    samples: list[int],
    weights: list[float],
    bounds: npt.NDArray[np.float64],
    start: int,
    end: int,
    top: int,
    *,
    uncertainty: str = "relative",
    contact: str = "point_friction",
    threads: int | None = None,
) -> dict[str, Any]: ...
def assemble(
    dim: int,
    regions: list[_RegionSpec],
    samples: list[int],
    weights: list[float],
    bounds: npt.NDArray[np.float64],
    excluded: int,
    scores: list[float],
    indices: list[int],
    top: int,
    *,
    uncertainty: str = "relative",
    contact: str = "point_friction",
) -> dict[str, Any]: ...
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
    regions: list[_RegionSpec],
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
