"""The hand emulator: execute a grasp on the seed's hybrid position/force task.

The seed (Section 5, Figs. 11 and 15-19) validates its planner on a three-fingered planar hand
pushing a block along a wall (and plans the same task for a four-fingered hand, Fig. 14): the
block moves along the wall (``x``) at 0.000417 m/s while pressing 3.0 N into it (``y``), its
orientation held at 90 degrees, under compliance control with the operational stiffness
``K_o`` of eq. (26). graspidx emulates that hand in Rust (``graspcore::emulator``): two
MicroMo 2342-024CR DC motors per finger (windings with ``R``, ``L`` and back-EMF, rotor
inertia, viscous and Coulomb friction) behind 66:1 gearheads and a 24 V, current-limited
amplifier; HEDM-5500B encoders (4000 edges per revolution) the controller reads; two-joint
fingers, three by default and 2 to 5 with ``Hand(fingers=...)``; compliant contacts with
Coulomb friction (fingertip-block and block-wall).

- :class:`HybridTask`: what the hand is asked to do (defaults: the seed's experiment).
- :class:`Hand`: the hardware and controller settings (defaults: the seed's hardware).
- :func:`simulate`: run a grasp (a :class:`~graspidx.Grasp`, an ``(nf, 2)`` array, or ``None``
  for the planner's optimum on :func:`graspidx.scenarios.block_on_wall`) and get a
  :class:`Simulation`: time series sampled at the control period, and the run's metrics.

Numerics: a fixed physics step (0.1 ms) with semi-implicit (symplectic) Euler for the
mechanics and the exact solution of each winding's RL circuit over the step (``L/R = 37 us``
is below the step, where explicit Euler diverges); the controller runs every control period
(1 ms) with zero-order hold. Runs are deterministic: the same inputs give bitwise-identical
arrays.

Frames: world ``x`` along the wall, ``y`` into it (the wall is the line ``y = wall_y``);
grasp positions are in the block's operational frame, whose origin is the centre of the
block's wall-side face, as everywhere in graspidx. Units: metres, newtons, seconds, radians
(angles in degrees only where a name says ``_deg``).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import _core
from .._checks import as_float, numeric_array
from ..exceptions import SimulationError
from ..planning.local import plan_local
from ..scenarios import block_on_wall

if TYPE_CHECKING:
    from ..planning.results import Grasp

__all__ = ["Block", "HybridTask", "Hand", "Simulation", "simulate", "default_grasp",
           "SEED_STIFFNESS", "MAX_EMULATED_FINGERS"]

#: The seed's operational stiffness, eq. (26): rows/columns ``(x, y, rotation)`` in N/m,
#: N/rad and N m/rad.
SEED_STIFFNESS: tuple[tuple[float, ...], ...] = tuple(
    tuple(row) for row in _core.SEED_STIFFNESS
)

#: The default hand's finger count (the seed's hand; ``Hand(fingers=...)`` takes 2 to
#: :data:`MAX_EMULATED_FINGERS`).
FINGERS = 3

#: Most fingers the emulated hand has (the core's limit).
MAX_EMULATED_FINGERS: int = _core.MAX_EMULATED_FINGERS


def _number(name: str, value: Any) -> float:
    """``value`` as a float (a type conversion: the values are checked by the core); a
    string or a bool is refused."""
    return as_float(name, value, SimulationError)


def _matrix3(stiffness: object) -> np.ndarray:
    """``K_o`` as a 3 x 3 float array (a type conversion)."""
    k = numeric_array(stiffness, "K_o (stiffness)", SimulationError)
    if k.shape != (3, 3):
        raise SimulationError(
            f"K_o must be a 3 x 3 matrix (rows/columns x, y, rotation), got shape {k.shape}"
        )
    return k


def check_stiffness(stiffness: object) -> np.ndarray:
    """``K_o`` as a 3 x 3 array after the emulator's own checks (the core's): finite,
    symmetric, positive definite, and ``Kxy = 0`` (not achievable with diagonal fingertip
    stiffness).

    Raises:
        SimulationError: naming the problem.
    """
    k = _matrix3(stiffness)
    _core.check_hybrid_task({"stiffness": k.tolist()})
    return k


@dataclass(frozen=True)
class Block:
    """A rectangular block: ``width`` along the wall and ``height`` away from it (metres),
    ``mass`` (kg), ``inertia`` about the centre of mass (kg m^2). In the operational frame it
    spans ``x`` in ``[-width/2, width/2]`` and ``y`` in ``[-height, 0]``."""

    width: float
    height: float
    mass: float
    inertia: float

    def __post_init__(self) -> None:
        for name in ("width", "height", "mass", "inertia"):  # the core checks the values
            object.__setattr__(self, name, _number(f"block {name}", getattr(self, name)))

    @classmethod
    def default(cls) -> Block:
        """The default object (seed Fig. 11): a 0.04 m x 0.24 m wooden bar, 0.1728 kg."""
        d = _core.default_block()
        return cls(float(d["width"]), float(d["height"]), float(d["mass"]), float(d["inertia"]))

    @classmethod
    def uniform(cls, width: float, height: float, mass: float) -> Block:
        """A uniform block, ``inertia = m (w^2 + h^2) / 12``."""
        return cls(width, height, mass, mass * (width**2 + height**2) / 12.0)


@dataclass(frozen=True)
class HybridTask:
    """The seed's hybrid position/force task (Section 5, docs/model.md section 7).

    The virtual trajectory of the operational frame is ``x_v(t) = start_x + speed * t``,
    ``y_v = wall_y + force / Kyy`` (inside the wall: the compliance turns that depth into the
    force), angle ``orientation``. Every default is the seed's experiment.

    Attributes:
        speed: along the wall, m/s (0.000417).
        force: into the wall, N (3.0).
        stiffness: operational stiffness ``K_o``, 3 x 3, rows/columns ``(x, y, rotation)``,
            N/m, N/rad, N m/rad (eq. 26). Must be symmetric, positive definite, with
            ``Kxy = 0``.
        orientation: object angle, radians (pi/2: upright, pointing at the wall);
            see :meth:`with_orientation_deg` and :attr:`orientation_deg`.
        duration: task time, s (43).
        start_x: ``x`` of the operational frame at ``t = 0``, m (0.088; Fig. 18 spans
            0.088 ... 0.106 m).
        wall_y: ``y`` of the wall, m (0.110).
        transient: start-up time left out of the wall-force metrics, s (2).
        block: the grasped object (``None``: :meth:`Block.default`, the bar of Fig. 11).
    """

    speed: float = 0.000417
    force: float = 3.0
    stiffness: tuple[tuple[float, ...], ...] = SEED_STIFFNESS
    orientation: float = math.pi / 2
    duration: float = 43.0
    start_x: float = 0.088
    wall_y: float = 0.110
    transient: float = 2.0
    block: Block | None = None

    def __post_init__(self) -> None:
        k = _matrix3(self.stiffness)
        object.__setattr__(self, "stiffness", tuple(tuple(float(v) for v in row) for row in k))
        for name in ("speed", "force", "orientation", "duration", "start_x", "wall_y",
                     "transient"):
            object.__setattr__(self, name, _number(name, getattr(self, name)))
        if self.block is not None and not isinstance(self.block, Block):
            raise SimulationError(
                f"block must be a graspidx.emulator.Block, got {type(self.block).__name__}"
            )
        _core.check_hybrid_task(self._native())  # every value check is the core's

    @classmethod
    def from_degrees(cls, orientation_deg: float = 90.0, **kwargs: Any) -> HybridTask:
        """A task with its orientation given in degrees (other fields as keywords)."""
        return cls(orientation=math.radians(_number("orientation_deg", orientation_deg)),
                   **kwargs)

    def with_orientation_deg(self, degrees: float) -> HybridTask:
        """A copy with the orientation set in degrees."""
        return replace(self, orientation=math.radians(_number("orientation_deg", degrees)))

    @property
    def orientation_deg(self) -> float:
        """The orientation in degrees."""
        return math.degrees(self.orientation)

    @property
    def virtual_depth(self) -> float:
        """How far the virtual trajectory sits inside the wall, ``force / Kyy``, m."""
        return self.force / self.stiffness[1][1]

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python form (for JSON)."""
        d = asdict(self)
        d["stiffness"] = [list(r) for r in self.stiffness]
        d["orientation_deg"] = self.orientation_deg
        return d

    def _native(self) -> dict[str, Any]:
        kw: dict[str, Any] = {
            "speed": self.speed,
            "force": self.force,
            "stiffness": [list(r) for r in self.stiffness],
            "orientation": self.orientation,
            "duration": self.duration,
            "start_x": self.start_x,
            "wall_y": self.wall_y,
            "transient": self.transient,
        }
        if self.block is not None:
            b = self.block
            kw["block"] = (float(b.width), float(b.height), float(b.mass), float(b.inertia))
        return kw


@dataclass(frozen=True)
class Hand:
    """The emulated hand and its controller. Every default is the seed's hardware
    (docs/model.md section 7) or graspidx's documented choice where the seed says nothing.

    Motor (MicroMo DC-Micromotor 2342-024CR): ``resistance`` 7.1 ohm, ``inductance``
    265e-6 H, ``torque_constant`` 0.0261 N m/A, ``back_emf_constant`` 0.0261 V s/rad
    (2.73 mV/rpm), ``rotor_inertia`` 5.8e-7 kg m^2, ``viscous_friction`` 5e-7 N m s/rad,
    ``coulomb_friction`` 0.6e-3 N m smoothed below ``friction_speed`` 0.5 rad/s (no-load
    current about 40 mA, no-load speed about 8680 rpm at 24 V).

    Drive: Faulhaber 23/1 planetary gearhead ``gear_ratio`` 66 at ``gear_efficiency`` 0.7; a
    PI current amplifier with ``supply_voltage`` 24 V, ``current_limit`` 1.0 A (below the
    3.4 A stall current) and ``current_integral_time`` 1e-3 s.

    Encoders (HEDM-5500B): ``encoder_edges`` 4000 per motor revolution (1000 counts,
    quadrature); velocities are filtered differences at ``velocity_cutoff`` 30 Hz.

    Fingers: ``fingers`` 3 (the seed's hand; 2 to :data:`MAX_EMULATED_FINGERS`, all alike),
    each of two links ``link1``, ``link2`` of 0.07 m and ``link1_mass``, ``link2_mass``
    0.02 kg, a fingertip disc of ``tip_radius`` 0.004 m; ``bases`` (one world-frame point per
    finger, m) ``None`` places the bases for each grasp.

    Contacts: compliant with Coulomb friction, fingertip ``finger_contact_stiffness`` 5e4 N/m
    and ``finger_contact_damping`` 40 N s/m, wall ``wall_contact_stiffness`` 1e5 N/m and
    ``wall_contact_damping`` 60 N s/m per block corner; friction coefficients
    ``finger_friction`` 0.5 (rubber fingertip on wood) and ``wall_friction`` 0.3 (wood on the
    wall).

    Controller: ``control_period`` 1e-3 s (zero-order hold) over a ``physics_step`` of 1e-4 s
    (must divide the period), fingertip impedance ``damping_ratio`` 0.7, internal forces sized
    with a friction-cone ``cone_safety`` factor 2 and at least ``min_normal_force`` 0.5 N per
    finger, motor-friction ``friction_feedforward`` on.
    """

    resistance: float = 7.1
    inductance: float = 265e-6
    torque_constant: float = 0.0261
    back_emf_constant: float = 0.0261
    rotor_inertia: float = 5.8e-7
    viscous_friction: float = 5e-7
    coulomb_friction: float = 0.6e-3
    friction_speed: float = 0.5
    gear_ratio: float = 66.0
    gear_efficiency: float = 0.7
    supply_voltage: float = 24.0
    current_limit: float = 1.0
    current_integral_time: float = 1e-3
    encoder_edges: int = 4000
    velocity_cutoff: float = 30.0
    link1: float = 0.07
    link2: float = 0.07
    link1_mass: float = 0.02
    link2_mass: float = 0.02
    tip_radius: float = 0.004
    finger_contact_stiffness: float = 5e4
    finger_contact_damping: float = 40.0
    wall_contact_stiffness: float = 1e5
    wall_contact_damping: float = 60.0
    bases: tuple[tuple[float, float], ...] | None = None
    finger_friction: float = 0.5
    wall_friction: float = 0.3
    control_period: float = 1e-3
    physics_step: float = 1e-4
    damping_ratio: float = 0.7
    cone_safety: float = 2.0
    min_normal_force: float = 0.5
    friction_feedforward: bool = True
    fingers: int = FINGERS

    def __post_init__(self) -> None:
        for f in fields(self):
            if f.name in ("bases", "friction_feedforward", "encoder_edges", "fingers"):
                continue
            object.__setattr__(self, f.name, _number(f"hand {f.name}", getattr(self, f.name)))
        for name, what in (("encoder_edges", "encoder edges per revolution must be an int >= 1"),
                           ("fingers", "hand fingers must be an int from 2 to "
                            f"MAX_EMULATED_FINGERS = {MAX_EMULATED_FINGERS}")):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
                raise SimulationError(f"{what}, got {value!r}")
            object.__setattr__(self, name, int(value))
        if not isinstance(self.friction_feedforward, (bool, np.bool_)):
            raise SimulationError(
                f"friction_feedforward must be a bool, got {self.friction_feedforward!r}"
            )
        object.__setattr__(self, "friction_feedforward", bool(self.friction_feedforward))
        if self.bases is not None:
            b = numeric_array(self.bases, "hand bases", SimulationError)
            if b.shape != (self.fingers, 2):
                raise SimulationError(
                    f"hand bases must be {self.fingers} finite (x, y) points in metres (one "
                    f"per finger), got {self.bases!r}"
                )
            object.__setattr__(self, "bases", tuple((float(x), float(y)) for x, y in b))
        _core.check_hand(self.to_dict())  # every value check is the core's

    @property
    def substeps(self) -> int:
        """Physics steps per control period."""
        return round(self.control_period / self.physics_step)

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python form (for JSON and for the native core)."""
        d = asdict(self)
        d["bases"] = None if self.bases is None else [list(p) for p in self.bases]
        return d


def default_grasp(fingers: int = FINGERS) -> np.ndarray:
    """The default grasp, ``(fingers, 2)`` metres: the optimum :func:`graspidx.plan` finds
    with ``Task.preset("hybrid")`` on :func:`graspidx.scenarios.block_on_wall` (3 fingers,
    the seed's hand, or 4, its Fig. 14 hand)."""
    problem, task = block_on_wall(fingers=fingers)
    return np.array(plan_local(problem, task).best.positions, dtype=float)


def _grasp_array(grasp: object, fingers: int = FINGERS) -> np.ndarray:
    from ..planning.results import Grasp  # noqa: PLC0415

    if grasp is None:
        return default_grasp(fingers)
    if isinstance(grasp, Grasp):
        grasp = grasp.positions
    g = np.array(numeric_array(grasp, "the grasp", SimulationError))
    if g.ndim != 2 or g.shape[0] != fingers or g.shape[1] not in (2, 3):
        raise SimulationError(
            f"the grasp must have shape ({fingers}, 2): the emulated hand has {fingers} planar "
            f"fingers; got shape {g.shape}"
        )
    if not np.all(np.isfinite(g)):
        raise SimulationError(f"the grasp has a non-finite coordinate (NaN or inf): {g.tolist()}")
    if g.shape[1] == 3:
        if np.any(g[:, 2] != 0):
            raise SimulationError(f"the grasp must be planar (z = 0), got {g.tolist()}")
        g = g[:, :2]
    return np.ascontiguousarray(g)


@dataclass(eq=False)
class Simulation:
    """The outcome of :func:`simulate`: time series sampled at the control period (``T``
    samples, ``t[k] = k * control_period``) and the run's figures.

    Attributes:
        t: sample times, s, ``(T,)``.
        object_pose: the block's operational frame ``(x, y, angle)`` in the world, m, m, rad,
            ``(T, 3)``.
        virtual_pose: the virtual trajectory ``(x, y, angle)``, ``(T, 3)``.
        wall_force: force of the block on the wall ``(normal +y, tangential +x)``, N,
            ``(T, 2)``.
        contact_forces: per finger ``(normal, tangential)`` contact force on the block, N,
            ``(T, nf, 2)`` (``nf`` the hand's ``fingers``, 3 by default).
        joint_angles: rad, finger-major ``(f1 q1, f1 q2, f2 q1, ...)``, ``(T, 2 nf)``.
        encoder_counts: the edges the controller read (int64), ``(T, 2 nf)``.
        motor_current: winding currents, A, ``(T, 2 nf)``.
        motor_voltage: amplifier output voltages, V, ``(T, 2 nf)``.
        metrics: the acceptance figures: ``wall_force_mean``, ``wall_force_rms_error`` (N,
            after ``transient``), ``wall_force_target``, ``x_rms_error`` (m),
            ``max_penetration`` (m, over every physics step), ``virtual_depth`` (m),
            ``max_orientation_error_deg``, ``max_friction_cone_use`` (1 means slipping,
            inf a contact that opened), ``max_motor_current`` and ``current_limit`` (A),
            ``transient`` (s).
        setup: the resolved grasp: RIFDS ``fingertip_stiffness`` (nf, 2) and the
            ``achieved_stiffness`` ``G^T K_f G`` (3, 3: the task's ``K_o`` with three fingers
            or more, its closest fit with two), ``fingertip_damping``, ``internal_forces``
            (nf, 2), ``contact_points``, ``contact_normals``, finger ``bases`` (nf, 2),
            ``elbows`` (nf,), ``initial_joint_angles`` (nf, 2), RIJDS ``joint_stiffness``
            (nf, 2, 2).
        grasp: the grasp positions that ran, ``(nf, 2)`` m.
        task, hand: what ran.
        elapsed: wall-clock time of the run, s.
    """

    t: np.ndarray
    object_pose: np.ndarray
    virtual_pose: np.ndarray
    wall_force: np.ndarray
    contact_forces: np.ndarray
    joint_angles: np.ndarray
    encoder_counts: np.ndarray
    motor_current: np.ndarray
    motor_voltage: np.ndarray
    metrics: dict[str, float]
    setup: dict[str, np.ndarray]
    grasp: np.ndarray
    task: HybridTask
    hand: Hand
    control_period: float
    elapsed: float = 0.0
    native_hand: dict[str, Any] = field(default_factory=dict, repr=False)

    #: The names of the time series.
    SERIES = ("t", "object_pose", "virtual_pose", "wall_force", "contact_forces",
              "joint_angles", "encoder_counts", "motor_current", "motor_voltage")

    def __len__(self) -> int:
        return int(self.t.shape[0])

    @property
    def duration(self) -> float:
        """Simulated task time, s."""
        return len(self) * self.control_period

    @property
    def real_time_factor(self) -> float:
        """Task seconds per wall-clock second of the run."""
        return self.duration / self.elapsed if self.elapsed > 0 else math.inf

    def metrics_dict(self) -> dict[str, float | None]:
        """The metrics with non-finite values as ``None`` (for JSON)."""
        return {k: (float(v) if math.isfinite(v) else None) for k, v in self.metrics.items()}

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python summary (grasp, task, hand, metrics; no time series), for JSON."""
        return {
            "grasp": self.grasp.tolist(),
            "task": self.task.to_dict(),
            "hand": self.hand.to_dict(),
            "samples": len(self),
            "control_period": self.control_period,
            "elapsed_s": self.elapsed,
            "metrics": self.metrics_dict(),
        }


def simulate(
    grasp: Grasp | np.ndarray | None = None,
    task: HybridTask | None = None,
    hand: Hand | None = None,
    duration: float | None = None,
) -> Simulation:
    """Execute a grasp on the hybrid task with the emulated hand.

    Args:
        grasp: a :class:`~graspidx.Grasp` (from :func:`graspidx.plan`), an ``(nf, 2)`` array
            of positions in the block's operational frame (m), one per finger of ``hand``, or
            ``None``: the optimum of :func:`graspidx.plan` with ``Task.preset("hybrid")`` on
            :func:`graspidx.scenarios.block_on_wall` for the hand's finger count
            (:func:`default_grasp`; 3 or 4 fingers).
        task: the task (default :class:`HybridTask()`, the seed's experiment).
        hand: the hand (default :class:`Hand()`, the seed's hardware).
        duration: task time, s; overrides ``task.duration`` (43 s by default) when given.

    Returns:
        The :class:`Simulation`.

    Raises:
        SimulationError: bad input (checked here first: grasp shape and values, ``K_o``,
            friction, steps, duration), then everything the core rejects (a grasp off the
            block's faces, a ``K_o`` the grasp cannot realize, an unreachable grasp, internal
            forces that cannot keep the contacts in their cones), and a run that goes
            unstable.
    """
    import time  # noqa: PLC0415

    if task is None:
        task = HybridTask()
    if not isinstance(task, HybridTask):
        raise SimulationError(f"task must be a graspidx.HybridTask, got {type(task).__name__}")
    if hand is None:
        hand = Hand()
    if not isinstance(hand, Hand):
        raise SimulationError(f"hand must be a graspidx.Hand, got {type(hand).__name__}")
    if duration is not None:
        task = replace(task, duration=_number("duration", duration))
    g = _grasp_array(grasp, hand.fingers)
    t0 = time.perf_counter()
    out = _core.simulate(g, hand=hand.to_dict(), **task._native())
    elapsed = time.perf_counter() - t0
    return Simulation(
        **{k: out[k] for k in Simulation.SERIES},
        metrics={k: float(v) for k, v in out["metrics"].items()},
        setup=dict(out["setup"]),
        grasp=g,
        task=task,
        hand=hand,
        control_period=float(out["control_period"]),
        elapsed=elapsed,
        native_hand=dict(out["hand"]),
    )
