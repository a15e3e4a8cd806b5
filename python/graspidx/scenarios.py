"""Built-in problems from the seed paper, and an example mug for planning on a mesh."""

from __future__ import annotations

import math
from typing import TypedDict

import numpy as np

from ._checks import as_int
from .exceptions import InvalidProblemError, SimulationError
from .problem.mesh import Mesh
from .problem.regions import Patch, Problem, Segment
from .problem.tasks import Task

__all__ = ["peg_in_hole", "PEG_IN_HOLE_EXPECTED", "block_on_wall", "mug", "mug_mesh"]

#: The seed's published optima of Section 4.1 (metres) and composite of Fig. 6(a).
class ExpectedOptimum(TypedDict, total=False):
    """A published optimum: the contact positions (metres), and where published its
    composite and flat candidate index."""

    positions: list[tuple[float, float]]
    composite: float
    index: int


PEG_IN_HOLE_EXPECTED: dict[str, ExpectedOptimum] = {
    "a": {"positions": [(-0.03, -0.034), (0.03, -0.055), (0.0, -0.1)], "composite": 0.628,
          "index": 1149},
    "b": {"positions": [(-0.03, -0.043), (0.03, -0.06), (0.0, -0.1)]},
}


def peg_in_hole(case: str = "a", samples: int = 11) -> tuple[Problem, Task]:
    """The seed's peg-in-hole task (Section 4.1, Table 1): three fingers on three sides of
    the peg, weights (1, 1.5, 1, 1, 1), 11 samples per finger.

    ``case="a"`` is Fig. 6(a), the start of the insertion; ``"b"`` is Fig. 6(b), where the
    hole has taken more of the peg and fingers 1 and 2 have less room.
    """
    if case == "a":
        f1, f2 = -0.03, -0.04
    elif case == "b":
        f1, f2 = -0.04, -0.05
    else:
        raise InvalidProblemError(f'peg_in_hole case must be "a" or "b", got {case!r}')
    problem = Problem(
        regions=[
            Segment((-0.03, -0.07), (-0.03, f1)),
            Segment((0.03, -0.07), (0.03, f2)),
            # Table 1's x-range for finger 3 is garbled in the text; this reading matches
            # the published optimum p3 = (0, -0.1).
            Segment((-0.02, -0.1), (0.02, -0.1)),
        ],
        samples=samples,
    )
    return problem, Task.preset("peg_in_hole")


def block_on_wall(samples: int = 11, fingers: int = 3) -> tuple[Problem, Task]:
    """The seed's hybrid-control experiment (Section 5, Fig. 11): a block pushed along a
    wall by three fingers (or, ``fingers=4``, by the four-fingered hand of its Fig. 14),
    planned with ``Task.preset("hybrid")``.

    The block is the hand emulator's default object, a 0.04 m x 0.24 m bar (the seed's
    operational stiffness, eq. 26, needs contacts spread that far; see
    :class:`graspidx.emulator.Block`), and the regions are the emulator's suggested ones, in
    the block's operational frame (origin at the centre of the wall-side face, metres):
    finger 1 on the left face 5-15 mm from the wall, finger 2 on the right face 25-50 mm
    from the wall, finger 3 across the middle of the far face, and with four fingers finger 4
    on the left face 100-140 mm from the wall. Every grasp of these regions can realize
    eq. (26) with positive fingertip stiffnesses. Other finger counts raise
    :class:`~graspidx.exceptions.SimulationError`.
    """
    from . import _core  # noqa: PLC0415

    regions = _core.default_block(as_int("fingers", fingers, SimulationError))["regions"]
    problem = Problem(
        regions=[Segment(r[0][:2].tolist(), r[1][:2].tolist()) for r in regions],
        samples=samples,
    )
    return problem, Task.preset("hybrid")


def four_finger_hybrid(samples: int = 9) -> tuple[Problem, Task]:
    """A four-finger planar grasp for hybrid position/force control, in the spirit of the
    seed's Fig. 14: a 0.08 m x 0.06 m block centred on ``O_o``, one finger on each face
    (the middle 60 % of it), planned with ``Task.preset("hybrid")``."""
    hx, hy = 0.04, 0.03
    problem = Problem(
        regions=[
            Segment((-hx, -0.6 * hy), (-hx, 0.6 * hy)),   # finger 1: left face
            Segment((-0.6 * hx, hy), (0.6 * hx, hy)),     # finger 2: top face
            Segment((hx, 0.6 * hy), (hx, -0.6 * hy)),     # finger 3: right face
            Segment((0.6 * hx, -hy), (-0.6 * hx, -hy)),   # finger 4: bottom face
        ],
        samples=samples,
    )
    return problem, Task.preset("hybrid")


#: Half-sizes (metres) of the box of :func:`box_grasp`.
BOX_HALF = (0.04, 0.03, 0.025)


def box_grasp(fingers: int = 3, samples: int = 4, contact: str = "point_friction"
              ) -> tuple[Problem, Task]:
    """A spatial grasp of a box (half-sizes :data:`BOX_HALF`, centred on ``O_o``) with 3 or 4
    fingers on different faces: +x, -x, +y (and -y). Each finger's region is the middle of its
    face, a rectangular :class:`Patch` sampled ``samples x samples``; normals point into the
    box. Planned with equal weights."""
    if fingers not in (3, 4):
        raise InvalidProblemError(f"box_grasp takes 3 or 4 fingers, got {fingers}")
    a, b, c = BOX_HALF
    faces = [
        Patch.rectangle((a, 0.0, 0.0), (0.0, 0.5 * b, 0.0), (0.0, 0.0, 0.5 * c)),
        Patch.rectangle((-a, 0.0, 0.0), (0.0, 0.5 * b, 0.0), (0.0, 0.0, 0.5 * c)),
        Patch.rectangle((0.0, b, 0.0), (0.5 * a, 0.0, 0.0), (0.0, 0.0, 0.5 * c)),
        Patch.rectangle((0.0, -b, 0.0), (0.5 * a, 0.0, 0.0), (0.0, 0.0, 0.5 * c)),
    ]
    problem = Problem(regions=faces[:fingers], samples=samples, contact=contact)
    return problem, Task.preset("equal")


#: The example mug of :func:`mug_mesh` (metres): outer radius, wall and bottom thickness,
#: height, and the segments around its axis.
MUG_SIZE = {"radius": 0.04, "wall": 0.004, "bottom": 0.006, "height": 0.08, "segments": 40}
#: Where :func:`mug` puts ``O_o`` in the mug's file frame: on its axis at mid-height.
MUG_ORIGIN = (0.0, 0.0, 0.04)


def _mug_arrays() -> tuple[np.ndarray, np.ndarray]:
    """The mug's vertices and faces: a surface of revolution (bottom, outer wall, rim, inner
    wall, inner bottom) with two one-segment holes in the outer wall on the ``+x`` side, joined
    by a handle swept along a D-shaped path, so that the whole is one watertight surface."""
    r_out, wall, bottom, height = (MUG_SIZE[k] for k in ("radius", "wall", "bottom", "height"))
    n = int(MUG_SIZE["segments"])
    z1, z2, z3, z4 = 0.018, 0.026, 0.054, 0.062  # the handle's holes: z1..z2 and z3..z4
    profile = [(r_out, 0.0), (r_out, z1), (r_out, z2), (r_out, z3), (r_out, z4),
               (r_out, height), (r_out - wall, height), (r_out - wall, bottom)]
    theta = -math.pi / n + 2.0 * math.pi * np.arange(n) / n  # segment 0 is centred on +x
    verts = [np.zeros((1, 3))]
    for r, z in profile:
        verts.append(np.stack([r * np.cos(theta), r * np.sin(theta), np.full(n, z)], axis=1))
    verts.append(np.array([[0.0, 0.0, bottom]]))
    v = np.vstack(verts)
    last = len(v) - 1

    def ring(k: int, j: int) -> int:
        return 1 + k * n + j % n

    faces = [(0, ring(0, j + 1), ring(0, j)) for j in range(n)]
    for k in range(len(profile) - 1):
        for j in range(n):
            if j == 0 and k in (1, 3):
                continue  # the holes the handle joins
            a, b, c, d = ring(k, j), ring(k, j + 1), ring(k + 1, j + 1), ring(k + 1, j)
            faces += [(a, b, c), (a, c, d)]
    k = len(profile) - 1
    faces += [(ring(k, j), ring(k, j + 1), last) for j in range(n)]

    # The handle: a tube whose first ring is the lower hole (its corners in the order the
    # removed cell ran) and whose last is the upper hole, swept out along +x, round a half
    # circle and back.
    x0, half_w = r_out * math.cos(math.pi / n), r_out * math.sin(math.pi / n)
    half_h, reach = 0.5 * (z2 - z1), 0.012
    z_lo, z_hi = 0.5 * (z1 + z2), 0.5 * (z3 + z4)
    rho, z_mid = 0.5 * (z_hi - z_lo), 0.5 * (z_lo + z_hi)
    offsets = [(-half_w, -half_h), (half_w, -half_h), (half_w, half_h), (-half_w, half_h)]
    rings = [[ring(1, 0), ring(1, 1), ring(2, 1), ring(2, 0)]]
    new = []
    for phi in np.linspace(-0.5 * math.pi, 0.5 * math.pi, 25):
        centre = np.array([x0 + reach + rho * math.cos(phi), 0.0, z_mid + rho * math.sin(phi)])
        across = np.array([-math.cos(phi), 0.0, -math.sin(phi)])  # tangent x (0, 1, 0)
        ids = []
        for dy, db in offsets:
            new.append(centre + np.array([0.0, dy, 0.0]) + db * across)
            ids.append(len(v) + len(new) - 1)
        rings.append(ids)
    v = np.vstack([v, np.array(new)])
    upper = [ring(3, 0), ring(3, 1), ring(4, 1), ring(4, 0)]
    end = []
    for dy, db in offsets:  # the straight piece back to the wall, across = -z
        p = np.array([x0, dy, z_hi - db])
        end.append(upper[int(np.argmin(np.linalg.norm(v[upper] - p, axis=1)))])
    rings.append(end)
    for r0, r1 in zip(rings[:-1], rings[1:], strict=True):
        for i in range(4):
            a, b, c, d = r0[i], r0[(i + 1) % 4], r1[(i + 1) % 4], r1[i]
            faces += [(a, b, c), (a, c, d)]
    return v, np.array(faces, dtype=np.int64)


def mug_mesh(origin: str | tuple[float, float, float] = MUG_ORIGIN) -> Mesh:
    """The example mug as a :class:`~graspidx.Mesh` (built in memory; needs trimesh): 8 cm
    across and 8 cm tall, a 4 mm wall, a 6 mm bottom and a handle on the ``+x`` side, one
    watertight surface. In its file frame the bottom is at ``z = 0`` and the axis is the z
    axis; ``origin`` is as :class:`~graspidx.Mesh` takes it (default: on the axis at
    mid-height). ``examples/make_mug.py`` writes it to ``examples/mug.stl``."""
    v, f = _mug_arrays()
    return Mesh(v, f, origin=origin)


def mug(fingers: int = 3, samples: int | None = None, seed: int = 0) -> tuple[Problem, Task]:
    """A spatial grasp of the example mug (:func:`mug_mesh`, ``O_o`` on its axis at
    mid-height, the handle towards ``+x``), planned with equal weights: with 3 fingers, patches
    of radius 12 mm of the outer wall at mid-height opposite the handle and 60 degrees either
    side of it (``samples`` points each, default 46: about 1e5 candidates); with 4, patches at
    90, 180 and 270 degrees from the handle and the underside of the bottom (default 18 points
    each). The same problems as ``examples/mug_3f.toml`` and ``examples/mug_4f.toml``."""
    if fingers not in (3, 4):
        raise InvalidProblemError(f"mug takes 3 or 4 fingers, got {fingers}")
    n = samples if samples is not None else (46 if fingers == 3 else 18)
    mesh = mug_mesh()
    angles = (180.0, 60.0, -60.0) if fingers == 3 else (90.0, 180.0, 270.0)
    regions = [mesh.patch((0.1 * math.cos(math.radians(a)), 0.1 * math.sin(math.radians(a)),
                           0.0), 0.012, n, seed=seed) for a in angles]
    if fingers == 4:
        regions.append(mesh.faces_region(mesh.facing((0.0, 0.0, -1.0), 10.0), n, seed=seed))
    return Problem(regions), Task.preset("equal")
