"""Built-in problems from the seed paper."""

from __future__ import annotations

from .exceptions import InvalidProblemError
from .problem import Problem, Segment
from .tasks import Task

__all__ = ["peg_in_hole", "PEG_IN_HOLE_EXPECTED"]

#: The seed's published optima of Section 4.1 (metres) and composite of Fig. 6(a).
PEG_IN_HOLE_EXPECTED = {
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
