"""Type stubs of the native module ``graspidx._core`` (private: use ``graspidx``).

Written from the ``#[pyfunction]`` signatures in ``crates/graspidx-py/src/*.rs``; checked by
``python -m mypy.stubtest graspidx._core``.
"""

from collections.abc import Callable, Sequence
from typing import Any, TypeAlias, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "Problem",
    "Task",
    "check_hand",
    "check_hybrid_task",
    "check_region",
    "sample_region",
    "evaluate_measures",
    "measures_need_normals",
    "assemble",
    "bounds_range",
    "climbed_floor",
    "seed_floor",
    "seed_summary",
    "top_range",
    "evaluate",
    "plan",
    "default_block",
    "rifds",
    "simulate",
    "grasp_matrix",
    "internal_forces",
    "region_sample_count",
    "INDEX_NAMES",
    "INDEX_DIRECTIONS",
    "MEASURE_NAMES",
    "MEASURE_DIRECTIONS",
    "WRENCH_MEASURES",
    "REGION_KINDS",
    "MAX_FINGERS",
    "COINCIDENCE_TOLERANCE",
    "CONSTANT_RTOL",
    "SEED_STIFFNESS",
    "CHUNK",
    "MAX_COORDINATE",
    "MAX_REGION_SAMPLES",
    "BYTES_PER_SAMPLE",
    "MAX_THREADS",
    "MAX_CONE_EDGES",
    "MAX_HULL_POINTS",
    "MAX_FRICTION",
    "MAX_TORQUE_SCALE",
    "MAX_SUBSTEPS",
    "MAX_EMULATED_FINGERS",
    "MAX_PHYSICS_STEPS",
    "MAX_SAMPLES",
    "MAX_LOAD_CASES",
    "__version__",
]

INDEX_NAMES: list[str]
INDEX_DIRECTIONS: list[str]
MEASURE_NAMES: list[str]
MEASURE_DIRECTIONS: list[str]
WRENCH_MEASURES: list[str]
#: The registry of region kinds (``graspcore::model::regions::KINDS``): name -> ``{"doc":
#: str, "spatial_only": bool, "form": "curve" | "surface" | "set", "parameters": [{"name":
#: str, "shape": "point" | "points" | "number" | "positive" | "count" | "choice", "required":
#: bool, "with": str | None, "doc": str, "choices": list[str] | None}, ...]}``.
REGION_KINDS: dict[str, dict[str, Any]]
MAX_FINGERS: int
COINCIDENCE_TOLERANCE: float
CONSTANT_RTOL: float
SEED_STIFFNESS: list[list[float]]
CHUNK: int
MAX_COORDINATE: float
MAX_REGION_SAMPLES: int
BYTES_PER_SAMPLE: int
MAX_THREADS: int
MAX_CONE_EDGES: int
MAX_HULL_POINTS: int
MAX_FRICTION: float
MAX_TORQUE_SCALE: float
MAX_SUBSTEPS: int
MAX_EMULATED_FINGERS: int
MAX_PHYSICS_STEPS: int
MAX_SAMPLES: int
MAX_LOAD_CASES: int
__version__: str

#: One region as the Python layer sends it (``convert::RegionSpec``): its kind's name (a key
#: of ``REGION_KINDS``) and its parameters by name (None: the parameter's default).
#: Stub-only (private: not in the module).
_RegionSpec: TypeAlias = tuple[str, dict[str, Any]]

@final
class Problem:
    """A core problem, validated once (``crates/graspidx-py/src/problem.rs``)."""

    def __new__(
        cls,
        dim: int,
        regions: list[_RegionSpec],
        samples: list[int],
        uncertainty: str = "relative",
        contact: str = "point_friction",
    ) -> Problem: ...
    @property
    def dim(self) -> int: ...
    @property
    def fingers(self) -> int: ...
    @property
    def samples(self) -> list[int]: ...
    @property
    def sample_counts(self) -> list[int]: ...
    @property
    def count(self) -> int: ...
    @property
    def uncertainty(self) -> str: ...
    @property
    def contact(self) -> str: ...
    def __reduce__(
        self,
    ) -> tuple[type[Problem], tuple[int, list[_RegionSpec], list[int], str, str]]: ...

@final
class Task:
    """A core task, validated once (``crates/graspidx-py/src/task.rs``)."""

    def __new__(
        cls,
        weights: list[float],
        measures: list[tuple[str, float]] = ...,
        friction: float = 0.5,
        cone_edges: int = 8,
        torque_scale: float | None = None,
        require_force_closure: bool = False,
    ) -> Task: ...
    @property
    def uses_measures(self) -> bool: ...
    def __reduce__(
        self,
    ) -> tuple[
        type[Task], tuple[list[float], list[tuple[str, float]], float, int, float | None, bool]
    ]: ...

def check_hand(hand: dict[str, Any]) -> None: ...
def check_hybrid_task(task: dict[str, Any]) -> None: ...
def check_region(dim: int, spec: _RegionSpec) -> None: ...
def sample_region(
    dim: int, spec: _RegionSpec, n: int
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64] | None]: ...
def region_sample_count(dim: int, spec: _RegionSpec, n: int) -> int: ...
def plan(
    problem: Problem,
    task: Task,
    *,
    keep: str = "best",
    top: int = 10,
    threads: int | None = None,
    progress: Callable[[int, int], object] | None = None,
    poll: float = 0.05,
    max_all_bytes: int | None = None,
    prune: bool = True,
) -> dict[str, Any]: ...
def evaluate(
    problem: Problem,
    positions: npt.NDArray[np.float64],
    *,
    normals: npt.NDArray[np.float64] | None = None,
    threads: int | None = None,
) -> npt.NDArray[np.float64]: ...
def bounds_range(
    problem: Problem,
    task: Task,
    start: int,
    end: int,
    *,
    threads: int | None = None,
    seeds: dict[str, Any] | None = None,
) -> dict[str, Any]: ...
def top_range(
    problem: Problem,
    task: Task,
    summary: dict[str, Any],
    start: int,
    end: int,
    top: int,
    *,
    threads: int | None = None,
    floor: float | None = None,
) -> dict[str, Any]: ...
def seed_summary(problem: Problem, n: int) -> dict[str, Any]: ...
def seed_floor(
    problem: Problem,
    task: Task,
    summary: dict[str, Any],
    raw: npt.NDArray[np.float64],
    top: int,
) -> float: ...
def climbed_floor(
    problem: Problem,
    task: Task,
    summary: dict[str, Any],
    indices: npt.NDArray[np.uint64],
    raw: npt.NDArray[np.float64],
    top: int,
    *,
    threads: int | None = None,
) -> float: ...
def assemble(
    problem: Problem,
    task: Task,
    summary: dict[str, Any],
    scores: list[float],
    indices: list[int],
    top: int,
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
def default_block(fingers: int = 3) -> dict[str, Any]: ...
def rifds(
    grasp: npt.NDArray[np.float64], k_o: Sequence[Sequence[float]]
) -> npt.NDArray[np.float64]: ...
def grasp_matrix(positions: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...
def internal_forces(
    positions: npt.NDArray[np.float64],
    inward: npt.NDArray[np.float64],
    loads: npt.NDArray[np.float64],
    mu: float,
    cone_safety: float,
    min_normal_force: float,
    cone_edges: object,
) -> tuple[npt.NDArray[np.float64], str]: ...
def evaluate_measures(
    problem: Problem,
    positions: npt.NDArray[np.float64],
    measures: list[str],
    *,
    normals: npt.NDArray[np.float64] | None = None,
    friction: float = 0.5,
    cone_edges: int = 8,
    torque_scale: float | None = None,
    centre: list[float] | None = None,
    threads: int | None = None,
) -> tuple[dict[str, npt.NDArray[np.float64]], float]: ...
def measures_need_normals(measures: list[str], contact: str = "point_friction") -> bool: ...
