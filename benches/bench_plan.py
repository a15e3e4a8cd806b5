"""graspidx.plan (keep="best") against a vectorized NumPy reference, in one run.

Every measurement runs in its own fresh subprocess, so the peak-memory column is that
measurement's alone: the increase of ``ru_maxrss`` over the worker's baseline taken after
imports and problem setup, just before the timed call.

Usage::

    python benches/bench_plan.py            # full run (well under 3 minutes on 2 cores)
    python benches/bench_plan.py --quick    # small problems, a few seconds
    python benches/bench_plan.py --billion  # 1e9 planar candidates, bounded memory, progress
    python benches/bench_plan.py --real     # the "real objects" table (patches, point
                                            # clouds, soft fingers, symmetric shapes)

The NumPy reference is timed on the first ``--numpy-limit`` candidates of the large
problems and its rate extrapolated to the whole problem (marked ``*`` in the table).
Before timing, both implementations must return the same best index on small problems.
``graspidx`` rows are the default pruned search; ``no-prune`` visits every candidate
(``prune=False``; same plan, bit for bit).

The real-objects table (``--real``) plans problems like users' objects with
``gi.Task.preset("equal")`` on 2 threads: rectangle patches on a box (axis-aligned normals:
a symmetric shape whose candidates tie), unordered point clouds on a sphere and on a mesh
(``trimesh.creation.capsule``, when trimesh is installed: points sampled by trimesh, and
graspidx's own ``Mesh.patch`` regions), with point contacts, soft fingers and frictionless
contacts. Each row is graspidx against the NumPy reference's
``plan_numpy_problem`` on the same problem (same contact model) in the same run, and checks
that ``prune=False`` gives the same optimum and bounds bit for bit. Its ratio is the median
of ``--pairs`` back-to-back pairs of runs (the reference, then graspidx), printed with
their range.
"""

from __future__ import annotations

import argparse
import json
import math
import resource
import statistics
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
def sphere_cap(rng: np.random.Generator, axis, k: int, radius: float = 0.04):
    """``k`` random points of the sphere of ``radius`` within ~25 degrees of ``axis``, inward
    normals, in no particular order (also the point clouds of tests/test_numpy_reference.py)."""
    import graspidx as gi

    c = np.asarray(axis, dtype=float)
    c /= np.linalg.norm(c)
    pts: list = []
    while len(pts) < k:
        d = rng.normal(size=3)
        d /= np.linalg.norm(d)
        if d @ c > 0.9:
            pts.append(radius * d)
    p = np.array(pts)
    return gi.Points(p, normals=-p / radius)


def _sphere_caps(k: int, seed: int = 7) -> list:
    """Four caps of ``k`` random points each on a sphere (:func:`sphere_cap`)."""
    rng = np.random.default_rng(seed)
    return [sphere_cap(rng, axis, k)
            for axis in ([1, 0, 0], [-1, 0.2, 0], [0, 1, 0.3], [0, -0.8, -1])]


def _mesh_caps(k: int, seed: int = 11) -> list:
    """Four patches of ``k`` points sampled from the surface of a capsule mesh (radius
    3 cm, 6 cm long), each with its face's inward normal: a mesh-like point cloud."""
    import trimesh

    import graspidx as gi

    mesh = trimesh.creation.capsule(height=0.06, radius=0.03, count=[24, 24])
    pts, faces = trimesh.sample.sample_surface(mesh, 40 * k, seed=seed)
    normals = -mesh.face_normals[faces]
    regions = []
    for axis in ([1, 0, 0.2], [-1, 0.1, -0.3], [0, 1, 0.8], [0.1, -1, -0.6]):
        c = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
        d = pts / np.linalg.norm(pts, axis=1)[:, None]
        pick = np.argsort(-(d @ c), kind="stable")[:k]
        rng = np.random.default_rng(seed)
        pick = rng.permutation(pick)  # no particular order
        regions.append(gi.Points(pts[pick], normals=normals[pick]))
    return regions


def _mesh_patches(k: int) -> list:
    """Four ``Mesh.patch`` regions of ``k`` points (graspidx's own mesh regions, as a user
    with a mesh file gets them: spread evenly over the surface within 15 mm of a point,
    with the faces' inward normals) on the capsule mesh of :func:`_mesh_caps`."""
    import trimesh

    import graspidx as gi

    mesh = gi.Mesh.from_trimesh(trimesh.creation.capsule(height=0.06, radius=0.03,
                                                         count=[24, 24]))
    regions = []
    for axis in ([1, 0, 0.2], [-1, 0.1, -0.3], [0, 1, 0.8], [0.1, -1, -0.6]):
        c = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
        regions.append(mesh.patch(0.06 * c, 0.015, k))
    return regions


def real_problem(name: str):
    """The problems of the real-objects table, by name: ``(problem, weights)``."""
    import graspidx as gi

    kind, _, contact = name.rpartition(" ")
    contact = {"point": "point_friction", "soft": "soft_finger",
               "frictionless": "frictionless"}[contact]
    if kind.startswith("box"):
        fingers, samples = {"box 4f n5": (4, 5), "box 4f n6": (4, 6), "box 3f n12": (3, 12),
                            "box 3f n10": (3, 10)}[kind]
        problem, _ = gi.scenarios.box_grasp(fingers, samples=samples, contact=contact)
    elif kind.startswith("sphere"):
        k = int(kind.split("x")[1])
        problem = gi.Problem(_sphere_caps(k), samples=1, contact=contact)
    elif kind.startswith("capsule"):
        k = int(kind.split("x")[1])
        problem = gi.Problem(_mesh_caps(k), samples=1, contact=contact)
    elif kind.startswith("mesh patches"):
        k = int(kind.split("x")[1])
        problem = gi.Problem(_mesh_patches(k), samples=1, contact=contact)
    else:
        raise KeyError(name)
    return problem, gi.Task.preset("equal").weights


REAL = [
    "box 4f n5 point", "box 4f n6 point", "box 4f n6 soft", "box 4f n6 frictionless",
    "box 3f n12 point", "box 3f n10 soft",
    "sphere 4x30 point", "sphere 4x30 soft", "sphere 4x30 frictionless",
    "sphere 4x56 point",
    "capsule 4x30 point", "capsule 4x30 soft",
    "mesh patches 4x30 point", "mesh patches 4x30 soft",
]


def real_worker(spec: dict) -> dict:
    problem, weights = real_problem(spec["real"])
    repeat = spec.get("repeat", 1)
    if spec["impl"] == "numpy":
        from numpy_reference import plan_numpy_problem

        limit = spec.get("limit")
        plan_numpy_problem(problem, weights, limit=1000)  # warm-up
        base = maxrss_bytes()
        times = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            best, comp, _ = plan_numpy_problem(problem, weights, limit=limit)
            times.append(time.perf_counter() - t0)
        timed = problem.count if limit is None else min(limit, problem.count)
        return dict(seconds=min(times), timed=timed, best=best, composite=comp,
                    peak=maxrss_bytes() - base)
    import graspidx as gi

    task = gi.Task(weights=weights)
    gi.plan(problem, task, keep="best", threads=2, progress=False)  # warm-up
    base = maxrss_bytes()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        res = gi.plan(problem, task, keep="best", top=10, threads=spec.get("threads"),
                      prune=spec.get("prune", True))
        times.append(time.perf_counter() - t0)
    return dict(seconds=min(times), timed=res.count, best=res.best.index,
                composite=res.best.composite, bounds=np.asarray(res.bounds).tolist(),
                top=[g.index for g in res.top()], peak=maxrss_bytes() - base)


def real_table(limit: int, repeat: int, names: list[str], pairs: int) -> None:
    """The real-objects table: graspidx (pruned, and prune=False checked bit-identical)
    against the NumPy reference, 2 threads, one run. Each row times ``pairs`` back-to-back
    pairs (the NumPy reference, then graspidx, each in a fresh process) and reports the
    median of the pairs' ratios with their range: the load of a shared machine moves
    between one minute and the next, and a pair sees the same moment."""
    header = (f"{'problem':26s} {'candidates':>11s} {'numpy/s':>9s} {'gi/s':>9s} "
              f"{'gi/numpy':>9s} {'pairs':>13s} {'no-prune/s':>10s} {'ratio':>7s} "
              f"{'same':>5s}")
    print(header)
    print("-" * len(header))
    for name in names:
        np_rates, gi_rates = [], []
        fast: dict = {}
        for _ in range(pairs):
            try:
                np_res = run(dict(impl="numpy", real=name, limit=limit, repeat=1))
            except RuntimeError as err:
                if "No module named 'trimesh'" in str(err):
                    break
                raise
            fast = run(dict(impl="graspidx", real=name, threads=2, repeat=repeat))
            np_rates.append(np_res["timed"] / np_res["seconds"])
            gi_rates.append(fast["timed"] / fast["seconds"])
        if not np_rates:
            print(f"{name:26s} (skipped: needs trimesh)")
            continue
        full = run(dict(impl="graspidx", real=name, threads=2, repeat=1, prune=False))
        same = all(fast[k] == full[k] for k in ("best", "composite", "bounds", "top"))
        ratios = sorted(g / n for g, n in zip(gi_rates, np_rates, strict=True))
        np_rate, rate = statistics.median(np_rates), statistics.median(gi_rates)
        rate_full = full["timed"] / full["seconds"]
        spread = f"{ratios[0]:.1f}-{ratios[-1]:.1f}x"
        print(f"{name:26s} {fast['timed']:>11d} {np_rate:9.3g} {rate:9.3g} "
              f"{statistics.median(ratios):8.1f}x {spread:>13s} {rate_full:10.3g} "
              f"{rate_full / np_rate:6.1f}x {'yes' if same else 'NO':>5s}", flush=True)
        if not same:
            raise SystemExit(f"{name}: prune=False differs from the pruned plan")
    print(f"numpy/s: the NumPy reference (same problem and contact model) on the first {limit} "
          f"candidates; gi/s: graspidx, pruned (the default), best of {repeat} runs; both "
          f"medians over {pairs} back-to-back pairs, gi/numpy the median of the pairs' "
          "ratios (pairs: their range); no-prune: prune=False, once, compared with the "
          "pruned plan bit for bit (same), its ratio to the median NumPy rate.")


def worker(spec: dict) -> dict:
    if "real" in spec:
        return real_worker(spec)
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
                         "with the progress bar (about a second)")
    ap.add_argument("--real", nargs="*", metavar="NAME",
                    help="only the real-objects table (or the rows named: "
                         + ", ".join(REAL) + ")")
    ap.add_argument("--pairs", type=int, default=None,
                    help="real-objects table: back-to-back pairs of runs per row, the ratio "
                         "their median (default 3; quick: 1)")
    ap.add_argument("--worker", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        print(json.dumps(worker(json.loads(args.worker))))
        return
    if args.real is not None:
        import graspidx as gi

        print(f"graspidx {getattr(gi, '__version__', '?')}, numpy {np.__version__}, "
              f"python {sys.version.split()[0]}, 2 threads")
        real_table(args.numpy_limit or 100_000, 1 if args.quick else 3, args.real or REAL,
                   args.pairs or (1 if args.quick else 3))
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
