"""A fingerprint of graspidx's plans: 240 plans of seeded random problems, each hashed to the
bit, so that a restructuring of the code can be shown to change no result.

Every case is a random problem (planar or spatial; segments, polylines, rectangle and disc
patches, point sets; every contact model; both uncertainty modes; 2 to 5 fingers), a task
(random weights, presets, classical measures, ``require_force_closure``) and two plans:
``keep="all"`` (every array hashed) and a pruned ``keep="best"``. The plans' counts, bounds,
top grasps (indices, positions, raw, normalized, composite, measures) and arrays go into one
SHA-256 per case, as the float64 bytes.

``python tests/fingerprint.py --write`` records ``tests/data/fingerprint.json`` (do that only
when a change is meant to change results, and say so in the commit);
``tests/test_fingerprint.py`` recomputes every case and compares.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

import graspidx as gi

PATH = Path(__file__).with_name("data") / "fingerprint.json"
CASES = 120
MEASURES = ("force_closure", "epsilon_l1", "epsilon_linf", "gws_volume", "min_singular",
            "ellipsoid_volume", "polygon_area", "centroid_distance")


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def _region(rng: np.random.Generator, dim: int, angle: float, need_normal: bool) -> Any:
    """A region on the side of the object at ``angle``, its normal pointing inward."""
    r = rng.uniform(0.03, 0.08)
    if dim == 2:
        out = np.array([np.cos(angle), np.sin(angle)])
        tangent = np.array([-out[1], out[0]])
        centre = r * out
        kinds = ["segment", "segment_n", "polyline", "points"]
        if need_normal:
            kinds = ["segment", "segment_n", "points"]
        kind = kinds[rng.integers(len(kinds))]
        half = rng.uniform(0.005, 0.03)
        if kind in ("segment", "segment_n"):
            a, b = centre - half * tangent, centre + half * tangent
            normal = tuple(-out) if kind == "segment_n" else None
            return gi.Segment(tuple(a), tuple(b), normal=normal)
        if kind == "polyline":
            bend = rng.uniform(-0.01, 0.01)
            pts = [centre - half * tangent, centre + bend * out, centre + half * tangent]
            return gi.Polyline([tuple(p) for p in pts])
        k = int(rng.integers(3, 9))
        pts = centre + np.outer(rng.uniform(-half, half, k), tangent)
        return gi.Points(pts, normals=np.tile(-out, (k, 1)))
    elevation = rng.uniform(-0.6, 0.6)
    out = np.array([np.cos(angle) * np.cos(elevation), np.sin(angle) * np.cos(elevation),
                    np.sin(elevation)])
    u = _unit(np.cross(out, [0.0, 0.0, 1.0]))
    v = np.cross(out, u)
    centre = r * out
    kinds = ["segment", "rectangle", "disc", "points", "polyline"]
    kind = kinds[rng.integers(4 if need_normal else 5)]
    a, b = rng.uniform(0.004, 0.02, 2)
    if kind == "segment":
        return gi.Segment(tuple(centre - a * u), tuple(centre + a * u), normal=tuple(-out))
    if kind == "rectangle":
        return gi.Patch.rectangle(tuple(centre), tuple(a * u), tuple(b * v), normal=tuple(-out))
    if kind == "disc":
        return gi.Patch.disc(tuple(centre), tuple(a * u), tuple(a * v), normal=tuple(-out))
    if kind == "points":
        k = int(rng.integers(3, 8))
        pts = centre + np.outer(rng.uniform(-a, a, k), u) + np.outer(rng.uniform(-b, b, k), v)
        normals = np.array([_unit(-out + rng.uniform(-0.2, 0.2, 3)) for _ in range(k)])
        return gi.Points(pts, normals=normals)
    pts = [centre - a * u, centre + b * v, centre + a * u]
    return gi.Polyline([tuple(p) for p in pts])


def make_case(seed: int) -> tuple[gi.Problem, gi.Task]:
    """The problem and task of case ``seed``."""
    rng = np.random.default_rng(seed)
    dim = 2 if seed % 2 == 0 else 3
    contacts = ["point_friction", "frictionless"] + (["soft_finger"] if dim == 3 else [])
    contact = contacts[rng.integers(len(contacts))]
    use_measures = rng.random() < 0.35
    need_normal = contact != "point_friction" or use_measures
    nf = int(rng.choice([2, 3, 3, 3, 4, 4, 5]))
    angles = np.linspace(0, 2 * np.pi, nf, endpoint=False) + rng.uniform(-0.6, 0.6, nf)
    regions = [_region(rng, dim, float(a), need_normal) for a in angles]
    budget = 2500 if not use_measures else (600 if dim == 2 else 200)
    samples = [int(rng.integers(2, 12)) for _ in range(nf)]
    while np.prod([r.sample_count(n) for r, n in zip(regions, samples, strict=True)]) > budget:
        f = int(np.argmax([r.sample_count(n) for r, n in zip(regions, samples, strict=True)]))
        if samples[f] <= 1:
            break
        samples[f] -= 1
    uncertainty = "absolute" if rng.random() < 0.25 else "relative"
    problem = gi.Problem(regions, samples=samples, uncertainty=uncertainty, contact=contact)
    if rng.random() < 0.2:
        task = gi.Task.preset(str(rng.choice(["equal", "peg_in_hole", "trajectory", "force",
                                               "hybrid"])))
    else:
        weights = rng.choice([0.0, 0.5, 1.0, 1.5, 3.0, 6.0], 5)
        if not weights.any():
            weights[1] = 1.0
        task = gi.Task(tuple(float(w) for w in weights))
    if use_measures:
        names = rng.choice(MEASURES, int(rng.integers(1, 4)), replace=False)
        task = gi.Task(task.weights, measures={str(n): float(rng.choice([0.5, 1.0, 2.0]))
                                               for n in names},
                       friction=float(rng.choice([0.3, 0.5, 0.8])),
                       cone_edges=int(rng.choice([4, 6, 8])),
                       require_force_closure=bool(rng.random() < 0.3))
    return problem, task


def _feed(h: Any, value: Any) -> None:
    arr = np.ascontiguousarray(np.asarray(value, dtype=np.float64))
    h.update(str(arr.shape).encode())
    h.update(arr.tobytes())


def _plan_digest(h: Any, result: gi.Result) -> None:
    h.update(f"{result.count} {result.excluded} {result.scored}".encode())
    _feed(h, result.bounds)
    for g in result.top():
        h.update(f"{g.index} {g.samples}".encode())
        _feed(h, g.positions)
        _feed(h, g.raw)
        _feed(h, g.normalized)
        _feed(h, g.composite)
        for name in sorted(g.measures or {}):
            _feed(h, (g.measures or {})[name])
            _feed(h, (g.measures_normalized or {})[name])


def fingerprint(seed: int, plan: Callable[..., gi.Result] = gi.plan) -> str:
    """The SHA-256 of case ``seed``'s two plans (or of the error it raises)."""
    problem, task = make_case(seed)
    h = hashlib.sha256()
    for keep in ("all", "best"):
        try:
            result = plan(problem, task, keep=keep, top=7)
        except gi.exceptions.GraspError as exc:
            h.update(f"error {type(exc).__name__}".encode())
            continue
        _plan_digest(h, result)
        if keep == "all":
            _feed(h, result.raw)
            _feed(h, result.normalized)
            _feed(h, result.composite)
            if result.measure_names:
                for _, values in sorted(result.measures.items()):
                    _feed(h, values)
    return h.hexdigest()


def compute() -> dict[str, str]:
    """Every case's fingerprint, by seed."""
    return {str(seed): fingerprint(seed) for seed in range(CASES)}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--write", action="store_true", help=f"record {PATH}")
    args = parser.parse_args()
    prints = compute()
    if args.write:
        PATH.parent.mkdir(exist_ok=True)
        PATH.write_text(json.dumps(prints, indent=1) + "\n")
        print(f"wrote {len(prints)} cases to {PATH}")
        return 0
    stored = json.loads(PATH.read_text())
    bad = [k for k in prints if stored.get(k) != prints[k]]
    print(f"{len(prints) - len(bad)} of {len(prints)} cases match; differ: {bad}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
