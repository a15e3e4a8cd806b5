"""``execute``: one grasp run in MuJoCo -- held under gravity, then the disturbance ramps."""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from .._checks import as_float, as_int, as_positive, numeric_array, show
from ..emulator.hand import Hand
from ..exceptions import InvalidArgumentError, InvalidProblemError, SimulationError
from ..problem.regions import Problem
from .forces import check_squeeze, grasp_matrix, internal_forces, rifds
from .objects import SceneObject, check_contacts, object_for
from .scene import SOLIMP, SOLREF, SOLVER, TIP_MASS, TIP_RADIUS, build_xml, require_mujoco

if TYPE_CHECKING:
    from ..planning.results import Grasp
    from ..problem.mesh import Mesh

__all__ = ["Execution", "execute", "disturbance_directions", "SLIP_TOLERANCE", "HOLD_SLIP",
           "HOLD_TOLERANCE", "HOLD_ROTATION_DEG", "TIP_STIFFNESS", "CHECK_PERIOD",
           "DEFAULT_TIMESTEP", "MIN_NORMAL_FORCE", "CONE_SAFETY", "PATCH_RADIUS"]

#: A disturbance is resisted while no fingertip moves more than this (m) over the object's
#: surface from where it was when the ramp began (docs/mujoco.md: small, because once a
#: contact slips the ramp keeps accelerating the object and the value overshoots).
SLIP_TOLERANCE = 2e-4
#: Held under gravity also needs every fingertip's slip during the hold below this (m).
HOLD_SLIP = 1e-3
#: Held under gravity: the centre of mass moved at most this (m) ...
HOLD_TOLERANCE = 5e-3
#: ... the object turned at most this (degrees), and no fingertip slipped more than
#: :data:`HOLD_SLIP`.
HOLD_ROTATION_DEG = 5.0
#: Fingertip stiffness per axis, N/m, where RIFDS does not set it (spatial problems).
TIP_STIFFNESS = 3000.0
#: Damping ratio of each fingertip with its share of the object's mass.
DAMPING_RATIO = 0.7
#: Slip is checked, the ramp updated and the histories sampled every this many seconds.
CHECK_PERIOD = 0.005
#: The internal forces ramp in over the first half of this time (s), without gravity.
SQUEEZE_TIME = 0.1
#: Default MuJoCo timestep, s.
DEFAULT_TIMESTEP = 1e-3
#: The emulator's (``Hand``'s defaults): smallest planned normal force (N) and
#: friction-cone safety factor.
MIN_NORMAL_FORCE: float = Hand.min_normal_force
CONE_SAFETY: float = Hand.cone_safety
#: Radius (m) of the soft finger's contact patch: torsional friction ``(3 pi / 16) mu a``.
PATCH_RADIUS = 0.002
#: MJCF ``condim`` of each contact model.
CONDIM = {"point_friction": 3, "soft_finger": 4, "frictionless": 1}
_AXES = ("fx", "fy", "fz", "tx", "ty", "tz")


@dataclass(eq=False)
class Execution:
    """The outcome of :func:`execute`.

    Attributes:
        held: the object stayed in the grasp under gravity (:data:`HOLD_TOLERANCE`,
            :data:`HOLD_ROTATION_DEG`, :data:`HOLD_SLIP`).
        slip: displacement of the centre of mass after the hold, m.
        rotation_deg: rotation of the object after the hold, degrees.
        finger_slip: per finger, how far its fingertip moved in the object's frame during the
            hold, m ``(nf,)``.
        directions: the disturbance directions ``(k, 6)``, unit vectors in the scaled wrench
            space ``(fx, fy, fz, tx s, ty s, tz s)`` (``s`` the torque scale, 1/m).
        direction_names: ``"+fx"``, ``"-tz"``, ... (``"d3"`` for a given or random one).
        resisted_per_direction: the largest disturbance resisted along each direction, in
            scaled wrench units (N: a torque ``tau`` counts ``tau s``) ``(k,)``; 0 when not held.
        saturated: the ramp reached ``max_wrench`` without slip (a lower bound) ``(k,)``.
        resisted: the minimum over the directions, N.
        disturbance_slip: per direction and finger, the fingertip's slip when the ramp ended,
            m ``(k, nf)``.
        t: hold-phase sample times, s ``(T,)``; ``contact_forces``: the force of each
            fingertip on the object, world axes, N ``(T, nf, 3)``; ``object_position``: the
            centre of mass, m ``(T, 3)``.
        internal_forces: the planned internal forces (times ``squeeze``), N ``(nf, dim)``;
            ``internal_force_mode``: ``"cone"``, ``"normal_only"`` or ``"none"``
            (:func:`graspidx.execution.forces.internal_forces`).
        fingertip_stiffness: N/m per slide axis ``(nf, dim)``; ``stiffness_mode``:
            ``"rifds"`` or ``"uniform"``.
        collision: which geometry of the object collides.
        mass: kg; ``torque_scale``: 1/m; ``settings``: timestep, solver, tolerances.
    """

    held: bool
    slip: float
    rotation_deg: float
    finger_slip: np.ndarray
    directions: np.ndarray
    direction_names: tuple[str, ...]
    resisted_per_direction: np.ndarray
    saturated: np.ndarray
    disturbance_slip: np.ndarray
    t: np.ndarray
    contact_forces: np.ndarray
    object_position: np.ndarray
    internal_forces: np.ndarray
    internal_force_mode: str
    fingertip_stiffness: np.ndarray
    stiffness_mode: str
    positions: np.ndarray
    collision: str
    mass: float
    torque_scale: float
    contact: str
    friction: float
    squeeze: float
    settings: dict[str, Any] = field(default_factory=dict)
    elapsed: float = 0.0

    @property
    def resisted(self) -> float:
        """The smallest disturbance resisted over the directions, N (scaled wrench units)."""
        return float(self.resisted_per_direction.min()) if self.held else 0.0

    def to_dict(self) -> dict[str, Any]:
        """A plain-Python summary (no histories), for JSON."""
        return {
            "held": self.held, "slip_m": self.slip, "rotation_deg": self.rotation_deg,
            "finger_slip_m": self.finger_slip.tolist(), "resisted_N": self.resisted,
            "resisted_per_direction_N": dict(zip(self.direction_names,
                                                 self.resisted_per_direction.tolist(),
                                                 strict=True)),
            "saturated": self.saturated.tolist(), "positions": self.positions.tolist(),
            "internal_forces_N": self.internal_forces.tolist(),
            "internal_force_mode": self.internal_force_mode,
            "fingertip_stiffness_N_per_m": self.fingertip_stiffness.tolist(),
            "stiffness_mode": self.stiffness_mode, "collision": self.collision,
            "mass_kg": self.mass, "torque_scale_per_m": self.torque_scale,
            "contact": self.contact, "friction": self.friction, "squeeze": self.squeeze,
            "settings": self.settings, "elapsed_s": self.elapsed,
        }


def disturbance_directions(spec: object, dim: int, seed: int = 0
                           ) -> tuple[np.ndarray, tuple[str, ...]]:
    """The unit disturbance directions ``(k, 6)`` and their names: ``"wrench12"`` (plus and
    minus each force and torque axis; in the plane the 6 of ``fx, fy, tz``), ``"forces"``
    (the force axes only), ``"randomK"`` (``K`` random unit directions, from ``seed``) or an
    array ``(k, 6)`` (``(k, 3)`` ``(fx, fy, tz)`` in the plane) of directions."""
    used = (0, 1, 5) if dim == 2 else tuple(range(6))
    if isinstance(spec, str):
        if spec in ("wrench12", "forces"):
            axes = [a for a in used if spec == "wrench12" or a < 3]
            dirs, names = [], []
            for a in axes:
                for sign in (1.0, -1.0):
                    v = np.zeros(6)
                    v[a] = sign
                    dirs.append(v)
                    names.append(("+" if sign > 0 else "-") + _AXES[a])
            return np.array(dirs), tuple(names)
        if spec.startswith("random") and spec[6:].isdigit() and 1 <= int(spec[6:]) <= 1000:
            rng = np.random.default_rng(seed)
            v = np.zeros((int(spec[6:]), 6))
            v[:, list(used)] = rng.standard_normal((len(v), len(used)))
            v /= np.linalg.norm(v, axis=1, keepdims=True)
            return v, tuple(f"d{j}" for j in range(len(v)))
        raise InvalidArgumentError(
            f'disturbances must be "wrench12", "forces", "randomK" (1 <= K <= 1000) or an '
            f"array of directions, got {spec!r}")
    arr = numeric_array(spec, "disturbances")
    width = len(used)
    if arr.ndim != 2 or arr.shape[1] != width or len(arr) == 0 or len(arr) > 1000:
        raise InvalidArgumentError(
            f"disturbances must have shape (k, {width}) with 1 <= k <= 1000"
            f"{' (fx, fy, tz)' if dim == 2 else ''}, got {arr.shape}")
    norms = np.linalg.norm(arr, axis=1)
    if not np.all(np.isfinite(arr)) or np.any(norms == 0):
        raise InvalidArgumentError("disturbances must be finite, non-zero directions")
    v = np.zeros((len(arr), 6))
    v[:, list(used)] = arr / norms[:, None]
    return v, tuple(f"d{j}" for j in range(len(v)))


def _grasp_positions(grasp: object, problem: Problem) -> np.ndarray:
    from ..planning.results import Grasp

    if isinstance(grasp, Grasp):
        grasp = grasp.positions
    g = numeric_array(grasp, "grasp", InvalidProblemError)
    if g.shape != (problem.fingers, problem.dim):
        raise InvalidProblemError(
            f"grasp must have shape ({problem.fingers}, {problem.dim}) for this problem, got "
            f"{g.shape}")
    if not np.all(np.isfinite(g)):
        raise InvalidProblemError(f"grasp has a non-finite coordinate: {show(g.tolist())}")
    return np.array(g, dtype=float)


def _stiffness(stiffness: object, pos: np.ndarray) -> tuple[np.ndarray, str]:
    nf, dim = pos.shape
    if stiffness is not None and not isinstance(stiffness, (np.ndarray, list, tuple)):
        k = as_positive("stiffness", stiffness)
        return np.full((nf, dim), k), "uniform"
    if dim == 2 and nf == 3:
        from ..emulator.hand import SEED_STIFFNESS, check_stiffness

        explicit = stiffness is not None
        try:
            k_o = check_stiffness(SEED_STIFFNESS if stiffness is None else stiffness)
            return rifds(pos, k_o), "rifds"
        except SimulationError as exc:
            if explicit:
                raise InvalidArgumentError(f"stiffness: {exc}") from None
    elif stiffness is not None:
        raise InvalidArgumentError(
            "stiffness must be a number (a uniform fingertip stiffness, N/m); a K_o matrix "
            "(3 x 3, resolved by RIFDS) needs a planar three-finger grasp")
    return np.full((nf, dim), TIP_STIFFNESS), "uniform"


def _vec3(name: str, value: object) -> np.ndarray:
    v = numeric_array(value, name)
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise InvalidArgumentError(f"{name} must be 3 finite numbers (m/s^2), got {show(value)}")
    return v


def _bounded(name: str, value: object, lo: float, hi: float) -> float:
    x = as_float(name, value)
    if not (math.isfinite(x) and lo < x <= hi):
        raise InvalidArgumentError(f"{name} must be in ({lo:g}, {hi:g}], got {show(value)}")
    return x


class _Sim:
    """The compiled scene and what the loops read from it."""

    def __init__(self, mj: Any, xml: str, nf: int) -> None:
        self.mj = mj
        try:
            self.m = mj.MjModel.from_xml_string(xml)
        except ValueError as exc:  # pragma: no cover - a bug in the generated MJCF
            raise SimulationError(f"MuJoCo rejected the scene: {exc}") from exc
        self.d = mj.MjData(self.m)
        self.obj = mj.mj_name2id(self.m, mj.mjtObj.mjOBJ_BODY, "object")
        self.tips = [mj.mj_name2id(self.m, mj.mjtObj.mjOBJ_BODY, f"tip{f}") for f in range(nf)]
        self.geom_tip = np.full(self.m.ngeom, -1)
        for f in range(nf):
            self.geom_tip[mj.mj_name2id(self.m, mj.mjtObj.mjOBJ_GEOM, f"tip{f}")] = f
        self.geom_body = np.asarray(self.m.geom_bodyid)
        self.nf = nf
        self._f6 = np.zeros(6)
        self.normals = np.zeros((nf, 3))  # outward contact normals, object frame

    def slip(self, rel0: np.ndarray) -> np.ndarray:
        """Per finger, how far its fingertip moved over the object's surface since ``rel0``
        (its position in the object frame then), m: the tangential motion and any lift-off
        along the outward normal (pressing further in does not count)."""
        disp = self.tips_in_object() - rel0
        normal = np.einsum("ij,ij->i", disp, self.normals)
        tang = disp - normal[:, None] * self.normals
        return np.sqrt(np.einsum("ij,ij->i", tang, tang) + np.maximum(normal, 0.0) ** 2)

    def tips_in_object(self) -> np.ndarray:
        d = self.d
        r = d.xmat[self.obj].reshape(3, 3)
        return np.asarray((d.xpos[self.tips] - d.xpos[self.obj]) @ r)

    def rotation_deg(self) -> float:
        r = self.d.xmat[self.obj].reshape(3, 3)
        return math.degrees(math.acos(max(-1.0, min(1.0, 0.5 * (np.trace(r) - 1.0)))))

    def contact_forces(self, other_body: int | None = None) -> np.ndarray:
        """Per finger the force of its tip on the object, world axes ``(nf, 3)``; with
        ``other_body``, instead the force of that body on the object ``(1, 3)``."""
        mj, m, d = self.mj, self.m, self.d
        out = np.zeros((1 if other_body is not None else self.nf, 3))
        for c in range(d.ncon):
            con = d.contact[c]
            g1, g2 = int(con.geom1), int(con.geom2)
            b1, b2 = self.geom_body[g1], self.geom_body[g2]
            if b2 == self.obj:
                sign, other = 1.0, g1
            elif b1 == self.obj:
                sign, other = -1.0, g2
            else:
                continue
            if other_body is not None:
                if self.geom_body[other] != other_body:
                    continue
                row = 0
            else:
                row = int(self.geom_tip[other])
                if row < 0:
                    continue
            mj.mj_contactForce(m, d, c, self._f6)
            frame = np.asarray(con.frame).reshape(3, 3)
            out[row] += sign * (frame.T @ self._f6[:3])
        return out


def execute(
    grasp: Grasp | npt.ArrayLike,
    problem: Problem,
    *,
    mesh: Mesh | None = None,
    friction: float = 0.5,
    squeeze: float | None = None,
    gravity: Sequence[float] = (0.0, 0.0, -9.81),
    mass: float | None = None,
    contact: str | None = None,
    duration: float = 0.5,
    disturbances: str | npt.ArrayLike = "wrench12",
    seed: int = 0,
    stiffness: float | npt.ArrayLike | None = None,
    box: npt.ArrayLike | None = None,
    collision: str | None = None,
    timestep: float = DEFAULT_TIMESTEP,
    max_wrench: float = 40.0,
    ramp_rate: float = 20.0,
    torque_scale: float | None = None,
    planning_friction: float = 0.5,
) -> Execution:
    """Execute ``grasp`` on ``problem``'s object in MuJoCo (docs/mujoco.md).

    The object (``mesh``, else the box -- planar: block -- the regions lie on, or ``box =
    [[lo...], [hi...]]`` m) hangs in the fingertips, one sphere per contact on slide joints,
    driven by the fingertip compliance law ``f_i = K_i (p_d,i - p_i) - D_i v_i + f_int,i``;
    it is held under ``gravity`` (m/s^2; a planar problem lies in a horizontal plane and feels
    only gravity's x and y) for ``duration`` s, then each disturbance direction ramps a wrench
    at the centre of mass at ``ramp_rate`` (N/s) up to ``max_wrench`` (N) until a fingertip
    slips by :data:`SLIP_TOLERANCE`.

    Args:
        grasp: a :class:`~graspidx.Grasp` or contact positions ``(nf, dim)``, m, object frame.
        problem: the problem the grasp is of (its contact model, dimension, torque scale).
        mesh: the object as a :class:`~graspidx.Mesh` (collision ``"shell"`` or ``"hull"``).
        friction: Coulomb coefficient of the fingertips (>= 0).
        squeeze: factor on the planned internal forces (default 1).
        mass: kg (default: density 1000 kg/m^3; the seed's block: 0.1728 kg).
        contact: ``"point_friction"``, ``"soft_finger"`` or ``"frictionless"`` (default: the
            problem's); MJCF condim 3, 4 (torsional friction) or 1.
        disturbances: see :func:`disturbance_directions`.
        seed: for random disturbance directions (the physics has no randomness).
        stiffness: a uniform fingertip stiffness (N/m), or a planar ``K_o`` (3 x 3) resolved by
            RIFDS; default RIFDS of the seed's eq. (26) for three planar fingers, else
            :data:`TIP_STIFFNESS`.
        timestep: MuJoCo's timestep, s (at most 2 ms).
        torque_scale: 1/m (default ``1 / L`` as the measures).
        planning_friction: the friction coefficient the controller sizes the internal forces
            with (the emulator's fingertip friction, 0.5), whatever the physical ``friction``;
            a frictionless contact model sizes them with the normal forces alone.

    Raises:
        MissingDependencyError: ``mujoco`` is not installed (``pip install graspidx[mujoco]``).
        InvalidProblemError: a grasp of the wrong shape or a contact off the object.
        InvalidArgumentError: any other bad argument, naming it.
    """
    mj = require_mujoco()
    t_start = time.perf_counter()
    if not isinstance(problem, Problem):
        raise InvalidProblemError(
            f"problem must be a graspidx.Problem, got {type(problem).__name__}")
    pos = _grasp_positions(grasp, problem)
    nf, dim = pos.shape
    planar = dim == 2
    mu = as_float("friction", friction)
    if not (math.isfinite(mu) and 0.0 <= mu <= 10.0):
        raise InvalidArgumentError(f"friction must be in [0, 10], got {show(friction)}")
    squeeze_f = check_squeeze(squeeze)
    g = _vec3("gravity", gravity)
    if mass is not None:
        mass = as_positive("mass", mass)
    model = problem.contact if contact is None else contact
    if not isinstance(model, str) or model not in CONDIM:
        raise InvalidArgumentError(f"contact must be one of {tuple(CONDIM)}, got {show(contact)}")
    if planar and model == "soft_finger":
        raise InvalidArgumentError('contact "soft_finger" needs a spatial problem')
    hold = _bounded("duration", duration, 0.0, 60.0)
    dt = _bounded("timestep", timestep, 0.0, 2e-3)
    w_max = _bounded("max_wrench", max_wrench, 0.0, 1e4)
    rate = as_positive("ramp_rate", ramp_rate)
    if w_max / rate > 60.0:
        raise InvalidArgumentError(
            f"max_wrench / ramp_rate = {w_max / rate:g} s: at most 60 s of ramp per direction")
    seed_i = as_int("seed", seed)
    dirs, names = disturbance_directions(disturbances, dim, seed_i)
    if torque_scale is None:
        from ..measures import default_torque_scale

        scale = default_torque_scale(problem)
    else:
        scale = as_positive("torque_scale", torque_scale)
    mu_eff = 0.0 if model == "frictionless" else mu
    mu_plan = as_float("planning_friction", planning_friction)
    if not (math.isfinite(mu_plan) and 0.0 <= mu_plan <= 10.0):
        raise InvalidArgumentError(
            f"planning_friction must be in [0, 10], got {show(planning_friction)}")
    if model == "frictionless":
        mu_plan = 0.0
    condim = CONDIM[model] if mu_eff > 0 else 1
    torsion = (3.0 * math.pi / 16.0) * mu_eff * PATCH_RADIUS

    contacts = np.hstack([pos, np.zeros((nf, 1))]) if planar else pos
    obj = object_for(problem, contacts, mesh=mesh, box=box, mass=mass, collision=collision,
                     friction=mu_eff, condim=condim, torsion=torsion)
    outward = check_contacts(obj, contacts)
    k_tip, k_mode = _stiffness(stiffness, pos)
    damping = 2.0 * DAMPING_RATIO * np.sqrt(k_tip * (TIP_MASS + obj.mass / nf))
    g_eff = np.array([g[0], g[1], 0.0]) if planar else g
    f_int, f_mode = _plan_internal(pos, outward[:, :dim], obj, k_tip, g_eff, mu_plan)
    f_int = f_int * squeeze_f
    tips0 = contacts + TIP_RADIUS * outward
    xml = build_xml(obj, tips0, planar=planar, friction=mu_eff, condim=condim, torsion=torsion,
                    stiffness=k_tip, damping=damping, timestep=dt, gravity=g_eff)
    sim = _Sim(mj, xml, nf)
    sim.normals = outward
    # The position actuators' set points: the rest position offset by K^-1 f_int (seed
    # eqs. 22-25): at the initial pose each fingertip pushes with its internal force.
    steps = max(1, round(CHECK_PERIOD / dt))
    d = sim.d
    # The grasp closes first: the internal forces ramp in over SQUEEZE_TIME without gravity
    # (the object on its support), then gravity acts for the hold.
    n_squeeze = max(1, round(SQUEEZE_TIME / (steps * dt)))
    sim.m.opt.gravity[:] = 0.0
    for k in range(1, n_squeeze + 1):
        d.ctrl[:] = (f_int / k_tip).ravel() * min(1.0, 2.0 * k / n_squeeze)
        mj.mj_step(sim.m, d, nstep=steps)
    sim.m.opt.gravity[:] = g_eff
    d.qvel[:] = 0.0
    mj.mj_forward(sim.m, d)
    com0 = d.xipos[sim.obj].copy()
    rel0 = sim.tips_in_object()
    n_hold = max(1, math.ceil(hold / (steps * dt)))
    ts, forces, coms = [0.0], [sim.contact_forces()], [com0.copy()]
    for _ in range(n_hold):
        mj.mj_step(sim.m, d, nstep=steps)
        ts.append(float(d.time))
        forces.append(sim.contact_forces())
        coms.append(d.xipos[sim.obj].copy())
    if not np.all(np.isfinite(d.qpos)):
        raise SimulationError("the simulation went unstable (non-finite state)")
    slip = float(np.linalg.norm(d.xipos[sim.obj] - com0))
    rot = sim.rotation_deg()
    finger_slip = sim.slip(rel0)
    held = bool(slip <= HOLD_TOLERANCE and rot <= HOLD_ROTATION_DEG
                and finger_slip.max() <= HOLD_SLIP)
    resisted = np.zeros(len(dirs))
    saturated = np.zeros(len(dirs), dtype=bool)
    dist_slip = np.full((len(dirs), nf), np.nan)
    if held:
        settled = mj.MjData(sim.m)
        mj.mj_copyData(settled, sim.m, d)
        for j, direction in enumerate(dirs):
            mj.mj_copyData(d, sim.m, settled)
            resisted[j], saturated[j], dist_slip[j] = _ramp(sim, direction, scale, w_max, rate,
                                                            steps)
        mj.mj_copyData(d, sim.m, settled)
    settings = {
        "timestep_s": dt, "check_period_s": steps * dt, "squeeze_s": n_squeeze * steps * dt,
        "hold_s": n_hold * steps * dt,
        "ramp_rate_N_per_s": rate, "max_wrench_N": w_max, "solref": list(SOLREF),
        "solimp": list(SOLIMP), **SOLVER, "condim": condim, "torsional_friction_m": torsion,
        "planning_friction": mu_plan,
        "tip_radius_m": TIP_RADIUS, "tip_mass_kg": TIP_MASS,
        "slip_tolerance_m": SLIP_TOLERANCE, "hold_slip_m": HOLD_SLIP,
        "hold_tolerance_m": HOLD_TOLERANCE,
        "hold_rotation_deg": HOLD_ROTATION_DEG, "gravity": g_eff.tolist(),
        "mujoco": str(getattr(mj, "__version__", "?")),
    }
    return Execution(
        held=held, slip=slip, rotation_deg=rot, finger_slip=finger_slip, directions=dirs,
        direction_names=names, resisted_per_direction=resisted, saturated=saturated,
        disturbance_slip=dist_slip, t=np.array(ts), contact_forces=np.array(forces),
        object_position=np.array(coms), internal_forces=f_int, internal_force_mode=f_mode,
        fingertip_stiffness=k_tip, stiffness_mode=k_mode, positions=pos,
        collision=obj.collision, mass=obj.mass, torque_scale=scale, contact=model,
        friction=mu_eff, squeeze=squeeze_f, settings=settings,
        elapsed=time.perf_counter() - t_start)


def _plan_internal(pos: np.ndarray, outward: np.ndarray, obj: SceneObject, k_tip: np.ndarray,
                   g: np.ndarray, mu: float) -> tuple[np.ndarray, str]:
    """Internal forces sized for the gravity load: the fingers' share ``-K_i G_i K_o^+ w_g``
    of the weight ``w_g`` (about ``O_o``), as the emulator sizes them for its task load."""
    nf, dim = pos.shape
    gm = grasp_matrix(pos)
    kdiag = np.diag(k_tip.ravel())
    k_o = gm.T @ kdiag @ gm
    weight = obj.mass * g
    if dim == 2:
        com = obj.com
        w_g = np.array([weight[0], weight[1], com[0] * weight[1] - com[1] * weight[0]])
    else:
        w_g = np.concatenate([weight, np.cross(obj.com, weight)])
    u = np.linalg.pinv(k_o) @ w_g
    load = -(kdiag @ gm @ u).reshape(nf, dim)
    return internal_forces(pos, -outward, load[None], mu=mu, cone_safety=CONE_SAFETY,
                           min_normal_force=MIN_NORMAL_FORCE)


def _ramp(sim: _Sim, direction: np.ndarray, scale: float, w_max: float, rate: float,
          steps: int) -> tuple[float, bool, np.ndarray]:
    """One disturbance ramp from the settled state: ``(resisted N, saturated, slip (nf,))``."""
    mj, m, d = sim.mj, sim.m, sim.d
    rel0 = sim.tips_in_object()
    t0 = float(d.time)
    wrench = np.concatenate([direction[:3], direction[3:] / scale])
    prev_s, prev_slip = 0.0, 0.0
    slip = np.zeros(sim.nf)
    while True:
        s = min(w_max, rate * (float(d.time) + steps * m.opt.timestep - t0))
        d.xfrc_applied[sim.obj] = s * wrench
        mj.mj_step(m, d, nstep=steps)
        slip = sim.slip(rel0)
        worst = float(slip.max())
        if not math.isfinite(worst) or worst > SLIP_TOLERANCE:
            d.xfrc_applied[sim.obj] = 0.0
            if not math.isfinite(worst):
                return prev_s, False, slip
            frac = (SLIP_TOLERANCE - prev_slip) / (worst - prev_slip)
            return prev_s + frac * (s - prev_s), False, slip
        if s >= w_max:
            d.xfrc_applied[sim.obj] = 0.0
            return w_max, True, slip
        prev_s, prev_slip = s, worst
