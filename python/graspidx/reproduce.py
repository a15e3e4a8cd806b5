"""The seed's Section 4.1 beside graspidx's numbers: Tables 2 and 3 and both optima."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import plan
from .scenarios import PEG_IN_HOLE_EXPECTED, peg_in_hole

#: Seed Table 3: normalized indices (I_S, I_U, I_F, I_T, I_SI) of the polygons p1 p2a..e p3.
TABLE3 = (
    (0.594, 0.600, 0.746, 0.671, 0.868),
    (0.647, 0.667, 0.755, 0.683, 0.831),
    (0.662, 0.733, 0.769, 0.698, 0.782),
    (0.682, 0.667, 0.785, 0.718, 0.723),
    (0.708, 0.600, 0.805, 0.743, 0.658),
)
#: Seed Table 2: composite I_G of the same polygons.
TABLE2 = (0.465, 0.544, 0.628, 0.544, 0.465)
#: Finger 2's y (metres) in each polygon: samples 3..7 of its Fig. 6(a) segment.
FINGER2_Y = (-0.061, -0.058, -0.055, -0.052, -0.049)
LABELS = ("p1 p2a p3", "p1 p2b p3", "p1 p2c p3", "p1 p2d p3", "p1 p2e p3")


@dataclass
class Check:
    """One published value against graspidx's."""

    what: str
    seed: object
    ours: object
    ok: bool


def _r3(v: float) -> float:
    return float(np.round(v, 3))


def run() -> list[Check]:
    """Every check of the reproduction, in print order."""
    checks: list[Check] = []
    problem, task = peg_in_hole("a")
    res = plan(problem, task, keep="all", top=5)
    n = problem.samples
    for row, j in enumerate(range(3, 8)):
        idx = (9 * n[1] + j) * n[2] + 5
        pos = problem.positions_of(idx)
        assert abs(pos[1, 1] - FINGER2_Y[row]) < 1e-12
        for k, name in enumerate(("I_S", "I_U", "I_F", "I_T", "I_SI")):
            v = _r3(res.normalized[idx, k])
            checks.append(Check(f"Table 3 {LABELS[row]} {name}", TABLE3[row][k], v,
                                v == TABLE3[row][k]))
        v = _r3(res.composite[idx])
        checks.append(Check(f"Table 2 {LABELS[row]} I_G", TABLE2[row], v, v == TABLE2[row]))
    exp = PEG_IN_HOLE_EXPECTED["a"]
    best = res.best
    checks.append(Check("Fig. 6(a) optimum index", exp["index"], best.index,
                        best.index == exp["index"]))
    ours = [tuple(_r3(c) for c in p) for p in best.positions]
    checks.append(Check("Fig. 6(a) optimum positions", exp["positions"], ours,
                        ours == [tuple(p) for p in exp["positions"]]))
    checks.append(Check("Fig. 6(a) optimum I_G", exp["composite"], _r3(best.composite),
                        _r3(best.composite) == exp["composite"]))
    problem_b, task_b = peg_in_hole("b")
    best_b = plan(problem_b, task_b).best
    ours_b = [tuple(_r3(c) for c in p) for p in best_b.positions]
    want_b = [tuple(p) for p in PEG_IN_HOLE_EXPECTED["b"]["positions"]]
    checks.append(Check("Fig. 6(b) optimum positions", want_b, ours_b, ours_b == want_b))
    return checks


def report(checks: list[Check]) -> str:
    """The checks as a text table."""
    w = max(len(c.what) for c in checks)
    lines = [f"{'check':<{w}}  {'seed':>10}  {'graspidx':>10}  ok", "-" * (w + 30)]
    for c in checks:
        if isinstance(c.seed, float):
            lines.append(f"{c.what:<{w}}  {c.seed:>10.3f}  {c.ours:>10.3f}  "
                         f"{'yes' if c.ok else 'NO'}")
        else:
            lines.append(f"{c.what:<{w}}  {str(c.seed):>10}  {str(c.ours):>10}  "
                         f"{'yes' if c.ok else 'NO'}")
    bad = sum(not c.ok for c in checks)
    lines.append(f"{len(checks) - bad} of {len(checks)} published values reproduced"
                 + ("" if not bad else f"; {bad} DIFFER"))
    return "\n".join(lines)
