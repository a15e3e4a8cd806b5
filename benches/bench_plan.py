"""graspidx.plan (keep="best") against a vectorized NumPy reference, in one run.

Every measurement runs in its own fresh subprocess, so the peak-memory column is that
measurement's alone: the increase of ``ru_maxrss`` over the worker's baseline taken after
imports and problem setup, just before the timed call.

Usage::

    python benches/bench_plan.py            # full run (well under 3 minutes on 2 cores)
    python benches/bench_plan.py --quick    # small problems, a few seconds
    python benches/bench_plan.py --billion  # 1e9 planar candidates, bounded memory, progress

The NumPy reference is timed on the first ``--numpy-limit`` candidates of the large
problems and its rate extrapolated to the whole problem (marked ``*`` in the table).
Before timing, both implementations must return the same best index on small problems.
``graspidx`` rows are the default pruned search; ``no-prune`` visits every candidate
(``prune=False``; same plan, bit for bit).
"""

from __future__ import annotations

import argparse
import json
import math
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

SEED_A = [((-0.03, -0.07), (-0.03, -0.03)), ((0.03, -0.07), (0.03, -0.04)),
          ((-0.02, -0.1), (0.02, -0.1))]
SEED_W = (1.0, 1.5, 1.0, 1.0, 1.0)
# four segments around a 0.08 m x 0.06 m box, one per side, each covering part of its side
# (deliberately asymmetric: a symmetric layout has exactly tied optima)
BOX = [((-0.03, -0.03), (0.037, -0.03)), ((0.04, -0.022), (0.04, 0.027)),
       ((0.033, 0.03), (-0.036, 0.03)), ((-0.04, 0.024), (-0.04, -0.019))]
BOX_W = (1.0, 1.0, 2.0, 1.0, 0.5)
# three segments on faces of a 0.1 m cube (spatial), asymmetric for the same reason
CUBE = [((-0.05, -0.03, -0.02), (-0.05, 0.031, 0.017)),
        ((0.05, -0.026, 0.02), (0.05, 0.03, -0.013)),
        ((-0.018, 0.05, -0.03), (0.024, 0.05, 0.029))]
CUBE_W = (1.0, 1.0, 1.0, 1.0, 1.0)
# four segments on four faces of the cube (spatial, point contacts with friction)
CUBE4 = CUBE + [((0.02, -0.05, -0.027), (-0.021, -0.05, 0.026))]

PROBLEMS = {
    "seed peg-in-hole 3f": (SEED_A, SEED_W),
    "box 4f": (BOX, BOX_W),
    "cube 3f spatial": (CUBE, CUBE_W),
    "cube 4f spatial": (CUBE4, CUBE_W),
}


def maxrss_bytes() -> int:
    r = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return r if sys.platform == "darwin" else r * 1024


# --------------------------------------------------------------------------- worker
def worker(spec: dict) -> dict:
    segs, weights = PROBLEMS[spec["problem"]]
    samples = spec["samples"]
    repeat = spec.get("repeat", 1)
    if spec["impl"] == "numpy":
        from numpy_reference import plan_numpy

        arrays = [np.array(s, dtype=float) for s in segs]
        limit = spec.get("limit")
        plan_numpy(arrays, 3, weights)  # warm-up on a tiny problem
        base = maxrss_bytes()
        times = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            best, comp, _ = plan_numpy(arrays, samples, weights, limit=limit)
            times.append(time.perf_counter() - t0)
        total = samples ** len(segs)
        timed = total if limit is None else min(limit, total)
        return dict(seconds=min(times), timed=timed, best=best, composite=comp,
                    peak=maxrss_bytes() - base)
    import graspidx as gi

    problem = gi.Problem(regions=[gi.Segment(s, e) for s, e in segs], samples=samples)
    task = gi.Task(weights=weights)
    gi.plan(gi.Problem(regions=problem.regions, samples=3), task, keep="best")  # warm-up
    base = maxrss_bytes()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        res = gi.plan(problem, task, keep="best", top=10, threads=spec.get("threads"),
                      progress=spec.get("progress"), prune=spec.get("prune", True))
        times.append(time.perf_counter() - t0)
    return dict(seconds=min(times), timed=res.count, best=res.best.index,
                composite=res.best.composite, peak=maxrss_bytes() - base,
                peak_total=maxrss_bytes())


def run(spec: dict, timeout: float = 170, show_stderr: bool = False) -> dict:
    proc = subprocess.run([sys.executable, __file__, "--worker", json.dumps(spec)],
                          stdout=subprocess.PIPE, stderr=None if show_stderr else subprocess.PIPE,
                          text=True, timeout=timeout)
    if proc.returncode != 0:
        raise RuntimeError(f"worker {spec} failed:\n{(proc.stderr or '')[-3000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


# --------------------------------------------------------------------------- checks
def check_same_best() -> list[str]:
    """Both implementations agree on the optimum of small problems (in this process)."""
    import graspidx as gi
    from numpy_reference import plan_numpy

    lines = []
    for name, samples in (("seed peg-in-hole 3f", 11), ("box 4f", 7), ("cube 3f spatial", 9)):
        segs, weights = PROBLEMS[name]
        problem = gi.Problem(regions=[gi.Segment(s, e) for s, e in segs], samples=samples)
        res = gi.plan(problem, gi.Task(weights=weights), keep="best")
        best, comp, bounds = plan_numpy([np.array(s) for s in segs], samples, weights)
        ok = best == res.best.index and math.isclose(comp, res.best.composite, rel_tol=1e-9)
        ok = ok and np.allclose(bounds, np.asarray(res.bounds), rtol=1e-9, equal_nan=True)
        lines.append(f"  {name:22s} {samples}^{len(segs)} = {res.count:>7d} candidates: "
                     f"graspidx best {res.best.index} ({res.best.composite:.6f}), "
                     f"numpy best {best} ({comp:.6f})  {'OK' if ok else 'MISMATCH'}")
        if not ok:
            raise SystemExit("\n".join(lines) + "\nthe implementations disagree")
    return lines


# --------------------------------------------------------------------------- main
def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small problems, a few seconds")
    ap.add_argument("--numpy-limit", type=int, default=None,
                    help="candidates the NumPy reference is timed on (default 200000; "
                         "quick: all)")
    ap.add_argument("--billion", action="store_true",
                    help="only the scale run: 1001^3 ~ 1e9 planar candidates, keep='best', "
                         "with the progress bar (several minutes)")
    ap.add_argument("--worker", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        print(json.dumps(worker(json.loads(args.worker))))
        return
    if args.billion:
        r = run(dict(impl="graspidx", problem="seed peg-in-hole 3f", samples=1001,
                     progress=True), timeout=3600, show_stderr=True)
        print(f"1001^3 = {r['timed']} candidates in {r['seconds']:.1f} s: "
              f"{r['timed'] / r['seconds']:.3g} candidates/s, best {r['best']} "
              f"(I_G {r['composite']:.6f}), peak memory increase {r['peak'] / 2**20:.1f} MiB "
              f"(whole process {r['peak_total'] / 2**20:.1f} MiB)")
        return

    if args.quick:
        sizes = [("seed peg-in-hole 3f", 31), ("box 4f", 11), ("cube 3f spatial", 15),
                 ("cube 4f spatial", 7)]
        limit, repeat = args.numpy_limit, 1
    else:
        sizes = [("seed peg-in-hole 3f", 101), ("box 4f", 31), ("cube 3f spatial", 41),
                 ("cube 4f spatial", 15), ("cube 4f spatial", 31)]
        # Both implementations best of several runs (this kind of shared machine varies by
        # 10-30 % from one run to the next).
        limit, repeat = args.numpy_limit or 200_000, 5

    import graspidx as gi

    print(f"graspidx {getattr(gi, '__version__', '?')}, numpy {np.__version__}, "
          f"python {sys.version.split()[0]}")
    print("same optimum on small problems:")
    print("\n".join(check_same_best()))
    print()

    header = (f"{'problem':22s} {'candidates':>11s} {'impl':14s} {'seconds':>9s} "
              f"{'cand/s':>11s} {'gi/numpy':>9s} {'peak MiB':>9s}")
    print(header)
    print("-" * len(header))
    extrapolated = False
    for name, samples in sizes:
        nf = len(PROBLEMS[name][0])
        total = samples ** nf
        np_res = run(dict(impl="numpy", problem=name, samples=samples, limit=limit,
                          repeat=min(repeat, 3)))
        np_rate = np_res["timed"] / np_res["seconds"]
        np_secs = total / np_rate
        star = "*" if np_res["timed"] < total else " "
        extrapolated |= star == "*"
        rows = [("numpy" + star, np_secs, np_rate, np_res["peak"], None)]
        gi_best = None
        variants = (("graspidx", None, True), ("graspidx t=1", 1, True),
                    ("graspidx t=2", 2, True), ("no-prune t=2", 2, False))
        for label, threads, prune in variants:
            r = run(dict(impl="graspidx", problem=name, samples=samples, threads=threads,
                         repeat=repeat, prune=prune))
            rate = r["timed"] / r["seconds"]
            rows.append((label, r["seconds"], rate, r["peak"], rate / np_rate))
            if gi_best is None:
                gi_best = r["best"]
            assert r["best"] == gi_best, "graspidx's optimum depends on the thread count"
        if star == " ":
            assert np_res["best"] == gi_best, (name, np_res["best"], gi_best)
        for label, secs, rate, peak, ratio in rows:
            ratio_s = "" if ratio is None else f"{ratio:8.1f}x"
            print(f"{name:22s} {total:>11d} {label:14s} {secs:9.3f} {rate:11.3g} "
                  f"{ratio_s:>9s} {peak / 2**20:9.1f}")
        print()
    if extrapolated:
        print(f"* NumPy timed on the first {limit} candidates only; its seconds are the "
              "whole problem extrapolated from that rate, and its peak memory is that of the "
              "subset (it keeps 40 bytes of raw indices per candidate).")
    print("gi/numpy: candidates per second of graspidx over those of NumPy (higher = faster). "
          "peak MiB: increase of maxrss during the call, each in a fresh process.")


if __name__ == "__main__":
    main()
