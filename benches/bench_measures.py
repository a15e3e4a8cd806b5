"""graspidx's Ferrari-Canny epsilon (L1 grasp wrench space) against SciPy's qhull, one run.

    python benches/bench_measures.py [--grasps 10000] [--threads N]
    python benches/bench_measures.py --big [--samples 369] [--threads N]

For 3- and 4-contact spatial grasps (contacts on a 5 cm sphere, inward normals tilted at
random, friction 0.5, 8 cone edges, torque scale 20 /m), graspidx evaluates force closure
and epsilon for every grasp in one call (parallel Rust, wrenches built inside); SciPy builds
the same cone-edge wrenches with NumPy beforehand (not timed) and times only
``ConvexHull(wrenches)`` and the facet-offset epsilon ``min(-equations[:, -1])`` per grasp.
Prints the time per grasp of each, the ratio, how many force-closure decisions agree and the
largest epsilon difference (absolute and relative).

``--big`` instead times a large streaming plan with measures: the planar peg-in-hole problem with
``samples**3`` candidates (369: 5.02e7) and its task plus ``min_singular`` and
``polygon_area``, planned with ``keep="best"`` in a fresh subprocess, and prints the time and
the peak RSS growth (``ru_maxrss`` after minus before the plan; it should stay under 100 MiB).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import textwrap
import time

import numpy as np
from scipy.spatial import ConvexHull, QhullError

import graspidx as gi

MU, EDGES, SCALE = 0.5, 8, 20.0


def random_grasps(rng: np.random.Generator, m: int, nf: int) -> tuple[np.ndarray, np.ndarray]:
    d = rng.normal(size=(m, nf, 3))
    d /= np.linalg.norm(d, axis=2, keepdims=True)
    n = -d + 0.3 * rng.normal(size=d.shape)
    n /= np.linalg.norm(n, axis=2, keepdims=True)
    return 0.05 * d, n


def wrenches(pos: np.ndarray, nrm: np.ndarray) -> np.ndarray:
    """(m, nf * EDGES, 6) cone-edge wrenches, the formulas of graspcore::measures in NumPy."""
    m, nf, _ = nrm.shape
    axis = np.argmin(np.abs(nrm), axis=2)
    e = np.eye(3)[axis]
    t1 = np.cross(nrm, e)
    t1 /= np.linalg.norm(t1, axis=2, keepdims=True)
    t2 = np.cross(nrm, t1)
    phi = 2 * np.pi * np.arange(EDGES) / EDGES
    f = (nrm[:, :, None, :] + MU * (np.cos(phi)[None, None, :, None] * t1[:, :, None, :]
                                    + np.sin(phi)[None, None, :, None] * t2[:, :, None, :]))
    tau = SCALE * np.cross(np.broadcast_to(pos[:, :, None, :], f.shape), f)
    return np.concatenate([f, tau], axis=3).reshape(m, nf * EDGES, 6)


def scipy_epsilon(w: np.ndarray) -> float:
    try:
        h = ConvexHull(w)
    except QhullError:
        return 0.0
    eps = float(np.min(-h.equations[:, -1]))
    return eps if eps > 0 else 0.0


BIG = textwrap.dedent("""
    import json, resource, sys, time
    import graspidx as gi
    samples, threads = int(sys.argv[1]), (int(sys.argv[2]) or None)
    problem, task = gi.scenarios.peg_in_hole("a", samples=samples)
    task = gi.Task(task.weights, measures={"min_singular": 1, "polygon_area": 1})
    gi.plan(gi.scenarios.peg_in_hole("a", samples=3)[0], task)  # load everything first
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    t0 = time.perf_counter()
    res = gi.plan(problem, task, keep="best", top=10, threads=threads)
    elapsed = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    print(json.dumps({"count": problem.count, "elapsed_s": elapsed,
                      "rss_growth_mib": (after - before) / 1024, "best": res.best.index,
                      "composite": res.best.composite}))
""")


def big(samples: int, threads: int | None) -> None:
    """The 5e7-candidate streaming plan with measures: time and peak RSS growth."""
    out = subprocess.run([sys.executable, "-c", BIG, str(samples), str(threads or 0)],
                         capture_output=True, text=True, check=True)
    got = json.loads(out.stdout.strip().splitlines()[-1])
    print(f"{got['count']:.3g} candidates, keep=best, min_singular + polygon_area: "
          f"{got['elapsed_s']:.1f} s, peak RSS growth {got['rss_growth_mib']:.1f} MiB, "
          f"best {got['best']} ({got['composite']:.6f})")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grasps", type=int, default=10_000)
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("--big", action="store_true", help="the 5e7-candidate plan instead")
    ap.add_argument("--samples", type=int, default=369, help="samples per finger of --big")
    args = ap.parse_args()
    if args.big:
        big(args.samples, args.threads)
        return
    rng = np.random.default_rng(2024)
    cores = args.threads or os.cpu_count()
    print(f"{args.grasps} random spatial grasps per row, friction {MU}, {EDGES} cone edges, "
          f"torque scale {SCALE} /m; graspidx on {cores} thread(s), SciPy {ConvexHull.__module__} "
          "single-threaded")
    print(f"{'contacts':>8} {'graspidx us/grasp':>18} {'scipy us/grasp':>15} {'ratio':>7} "
          f"{'same FC':>12} {'FC':>6} {'max |d eps|':>12} {'max rel':>9}")
    for nf in (3, 4):
        pos, nrm = random_grasps(rng, args.grasps, nf)
        carrier = gi.Problem([gi.Points([[0.1, 0, 0]], normals=[[1, 0, 0]])] * nf, samples=1)
        # warm-up (thread pool, page faults), not timed
        gi.evaluate_measures(carrier, pos[:64], ["epsilon_l1"], friction=MU, cone_edges=EDGES,
                             torque_scale=SCALE, normals=nrm[:64], threads=args.threads)
        t0 = time.perf_counter()
        got = gi.evaluate_measures(carrier, pos, ["force_closure", "epsilon_l1"], friction=MU,
                                   cone_edges=EDGES, torque_scale=SCALE, normals=nrm,
                                   threads=args.threads)
        ours = (time.perf_counter() - t0) / args.grasps
        w = wrenches(pos, nrm)
        ref = np.empty(args.grasps)
        t0 = time.perf_counter()
        for i in range(args.grasps):
            ref[i] = scipy_epsilon(w[i])
        theirs = (time.perf_counter() - t0) / args.grasps
        fc_ref = ref > 1e-12
        same = int(np.count_nonzero((got["force_closure"] == 1.0) == fc_ref))
        diff = np.abs(got["epsilon_l1"] - ref)
        rel = float(np.max(diff[fc_ref] / ref[fc_ref])) if fc_ref.any() else 0.0
        print(f"{nf:>8} {ours * 1e6:>18.1f} {theirs * 1e6:>15.1f} {theirs / ours:>6.1f}x "
              f"{same:>6}/{args.grasps:<5} {int(fc_ref.sum()):>6} {diff.max():>12.3g} {rel:>9.2g}")


if __name__ == "__main__":
    main()
