"""Built-in problems from the seed paper."""

from __future__ import annotations

from typing import TypedDict

from .exceptions import InvalidProblemError
from .problem import Patch, Problem, Segment
from .tasks import Task

__all__ = ["peg_in_hole", "PEG_IN_HOLE_EXPECTED", "block_on_wall"]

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


def block_on_wall(samples: int = 11) -> tuple[Problem, Task]:
    """The seed's hybrid-control experiment (Section 5, Fig. 11): a block pushed along a
    wall by three fingers, planned with ``Task.preset("hybrid")``.

    The block is the hand emulator's default object, a 0.04 m x 0.24 m bar (the seed's
    operational stiffness, eq. 26, needs contacts spread that far; see
    :class:`graspidx.simulate.Block`), and the regions are the emulator's suggested ones, in
    the block's operational frame (origin at the centre of the wall-side face, metres):
    finger 1 on the left face 5-15 mm from the wall, finger 2 on the right face 25-50 mm
    from the wall, finger 3 across the middle of the far face. Every grasp of these regions
    can realize eq. (26) with positive fingertip stiffnesses.
    """
    from . import _core  # noqa: PLC0415

    regions = _core.default_block()["regions"]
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
