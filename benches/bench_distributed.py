"""Planning on Dask: candidates/s locally and on a LocalCluster with 1 and 2 workers, and the
overhead per chunk.

    python benches/bench_distributed.py                   # 2e7 candidates (a minute or so)
    python benches/bench_distributed.py --candidates 1e8  # scaled to ~1e8
    python benches/bench_distributed.py --full            # the 1e9 run (peg-in-hole,
                                                          # 1001 samples per finger)
    python benches/bench_distributed.py --rows            # the cube (4.1e6) and the 1e9
                                                          # peg: local 2 threads against
                                                          # 2 workers, in one run

The problem is the seed's peg-in-hole (Fig. 6(a)) with ``round(N ** (1/3))`` samples per
finger. Every configuration's answer is checked against the local plan (bit-identical top
list and bounds). Workers are ``LocalCluster(n_workers=w, threads_per_worker=1)`` processes;
each Dask task runs the core on one thread.

Overhead per chunk: the same problem is planned on one worker with 1, 4, 16, 64 and 256
chunks; a least-squares line ``T = T0 + c * chunks`` gives ``c``, the cost of one chunk's two
Dask tasks beyond their computation. With ``r`` the single-thread rate (candidates/s for both
passes), a chunk of ``n`` candidates spends the fraction ``c / (c + n / r)`` on overhead,
under 5% once ``n >= 19 c r``.

Scaling model (with 1 among ``--workers``): after each cluster run, the cut it made is run
again without Dask, chunk after chunk on one thread, and ``T(w) = a + max(max_i t_i,
sum_i t_i / p)`` from those chunk works ``t_i``, the client's seeds and floor and two task
overheads ``a``, is compared with that run's cluster time; the median of those ratios is
printed (docs/distributed.md, section 2).
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import os
import sys
import time

import numpy as np

import graspidx as gi
from graspidx import _core
from graspidx.planning.distributed import (
    _bounds_chunk,
    _merge_summaries,
    _ranges,
    _top_chunk,
    plan_distributed,
)

#: Back-to-back pairs of runs (local, then 2 workers) per problem in ``--rows``.
REPEATS = 7


def same(a: gi.Result, b: gi.Result) -> bool:
    return a.top() == b.top() and np.array_equal(a.bounds, b.bounds, equal_nan=True)


def cluster(workers: int):
    from dask.distributed import Client, LocalCluster

    cl = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                      dashboard_address=None, silence_logs=logging.ERROR)
    client = Client(cl)
    client.wait_for_workers(workers)
    # Warm up: import graspidx on every worker.
    small, task = gi.scenarios.peg_in_hole("a")
    plan_distributed(small, task, client, chunk=200)
    return cl, client


def timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0


def best_timed(fn, repeats: int):
    """``fn()``'s result and its best time of ``repeats`` runs."""
    runs = [timed(fn) for _ in range(max(1, repeats))]
    return runs[0][0], min(t for _, t in runs)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--candidates", type=float, default=2e7,
                    help="about how many candidates (default 2e7)")
    ap.add_argument("--full", action="store_true", help="the 1e9 run (1001 samples per finger)")
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2],
                    help="LocalCluster sizes to time (default: 1 2)")
    ap.add_argument("--overhead-candidates", type=float, default=4e6,
                    help="problem size of the overhead fit (default 4e6)")
    ap.add_argument("--repeats", type=int, default=3,
                    help="timed runs of each configuration, the best reported (default 3)")
    ap.add_argument("--json", action="store_true", help="print the figures as JSON too")
    ap.add_argument("--rows", action="store_true",
                    help="only the two-row table: a spatial cube (4 segments, 45 samples, "
                         "4.1e6 candidates) and the 1e9 planar peg-in-hole, the local plan "
                         "on 2 threads against LocalCluster(n_workers=2, threads_per_worker=1)")
    args = ap.parse_args(argv)
    if args.rows:
        return rows_table()

    samples = 1001 if args.full else max(2, round(args.candidates ** (1 / 3)))
    problem, task = gi.scenarios.peg_in_hole("a", samples=samples)
    n = problem.count
    print(f"peg-in-hole, {samples} samples per finger: {n:.4g} candidates")
    rows = []

    local1, t = best_timed(lambda: gi.plan(problem, task, threads=1), args.repeats)
    rows.append(("local, 1 thread", t))
    rate1 = n / t
    local, t = best_timed(lambda: gi.plan(problem, task), args.repeats)
    rows.append(("local, all cores", t))
    assert same(local, local1)

    overhead = None
    seeds = _core.seed_summary(problem._native(), gi.planning.distributed.SEEDS)
    # Per worker count: (cluster time, the chunks' works timed without Dask) back to back, so
    # that the model is checked against the cluster under the same load.
    pairs: dict[int, list[tuple[float, list[float]]]] = {}
    for w in args.workers:
        cl, client = cluster(w)
        try:
            pairs[w] = []
            for _ in range(max(1, args.repeats)):
                res, t = timed(lambda client=client: plan_distributed(problem, task, client))
                pairs[w].append((t, chunk_times(problem, task, seeds, w)))
            t = min(tw for tw, _ in pairs[w])
            if not same(res, local) or res.scored + res.excluded != n:
                print(f"MISMATCH with {w} workers", file=sys.stderr)
                return 1
            chunks = math.ceil(n / gi.planning.distributed.wave_chunk(n, w))
            rows.append((f"LocalCluster {w} worker{'s' if w > 1 else ''} ({chunks} chunks)", t))
            if w == 1:
                overhead = measure_overhead(client, args.overhead_candidates)
        finally:
            client.close()
            cl.close()

    print(f"\n{'configuration':<36}{'time (s)':>10}{'candidates/s':>16}{'vs local 1 thr':>16}")
    for name, t in rows:
        print(f"{name:<36}{t:>10.2f}{n / t:>16.4g}{rows[0][1] / t:>15.2f}x")
    figures = {"candidates": n, "samples": samples,
               "configurations": {name: {"seconds": t, "candidates_per_s": n / t}
                                  for name, t in rows}}
    if overhead is not None:
        c, t0, latency, fit = overhead
        n5 = 19 * c * rate1
        print(f"\noverhead fit on 1 worker ({fit['candidates']:.3g} candidates):")
        for k, tk in zip(fit["chunks"], fit["seconds"], strict=True):
            print(f"  {k:>4} chunks: {tk:.3f} s")
        print(f"overhead per chunk (two Dask tasks): {1e3 * c:.2f} ms  (fit T = {t0:.3f} s + "
              f"{1e3 * c:.2f} ms x chunks)")
        print(f"round trip of one empty-ish task (1-candidate chunk): {1e3 * latency:.2f} ms")
        print(f"single-thread rate {rate1:.4g} candidates/s: overhead under 5% for chunks of "
              f">= {n5:.3g} candidates (under 1%: >= {99 * c * rate1:.3g})")
        figures["overhead"] = {"per_chunk_s": c, "empty_task_s": latency,
                               "chunk_for_5pct": n5, "chunk_for_1pct": 99 * c * rate1, **fit}
        figures["model"] = scaling_model(problem, task, local, pairs, c)
    if args.json:
        print(json.dumps(figures, indent=2))
    return 0


def chunk_times(problem: gi.Problem, task: gi.Task, seeds: dict, workers: int) -> list[float]:
    """The work of each chunk of the cut a plan on ``workers`` worker threads makes
    (:func:`~graspidx.planning.distributed.wave_chunk`): both passes, the Dask tasks' own functions
    with the global ``seeds`` (``_core.seed_summary``) and the climbed floor, timed one
    after the other on one thread of this process, without Dask."""
    native, nt = problem._native(), task._native()
    ranges = _ranges(problem.count, gi.planning.distributed.wave_chunk(problem.count, workers))
    times, parts = [], []
    for s, e in ranges:
        r, t = timed(lambda s=s, e=e: _bounds_chunk(native, nt, s, e, 1,
                                                   {"bounds": seeds["bounds"]}))
        parts.append(r)
        times.append(t)
    summary = _merge_summaries(parts)
    floor = _core.climbed_floor(native, nt, summary, seeds["indices"], seeds["raw"], 10)
    for i, (s, e) in enumerate(ranges):
        times[i] += timed(lambda s=s, e=e: _top_chunk(native, nt, summary, s, e, 10, 1,
                                                     floor))[1]
    return times


def scaling_model(problem: gi.Problem, task: gi.Task, local: gi.Result,
                  pairs: dict[int, list[tuple[float, list[float]]]], c: float) -> dict:
    """The scaling model of docs/distributed.md, from measurements without Dask, against the
    cluster: ``T(w) = a + max(max_i t_i, sum_i t_i / p)`` for the cut a plan on ``w`` worker
    threads makes, whose chunks' works are ``t_i`` (:func:`chunk_times`), on ``p`` cores;
    ``a`` is the client's seeds and floor (timed here) plus one chunk's two Dask tasks
    (``2 c``, the overhead fit). ``pairs[w]`` holds back-to-back (cluster time, chunk
    works) runs: each run's prediction is compared with its own cluster time, and the
    median of those ratios is the check. Beyond the measured cuts, for 8, 64 and 512 cores,
    the chunks' works (the best of the runs, chunk by chunk) are extrapolated from a line
    ``sum_i t_i = W1 + e (chunks - 1)`` fitted to the measured cuts (``e``: each further
    chunk's own pruning start-up) and split evenly."""
    native = problem._native()
    t0 = time.perf_counter()
    seeds = _core.seed_summary(native, gi.planning.distributed.SEEDS)
    summary = {"bounds": np.ascontiguousarray(local.bounds), "excluded": local.excluded}
    _core.climbed_floor(native, task._native(), summary, seeds["indices"], seeds["raw"], 10)
    client_s = time.perf_counter() - t0
    p = os.cpu_count() or 1
    a = client_s + 2 * c

    def model(ts: list[float], cores: int) -> float:
        return a + max(max(ts), sum(ts) / cores)

    works = {w: [min(ts) for ts in zip(*(wk for _, wk in runs), strict=True)]
             for w, runs in pairs.items()}
    totals = {w: sum(t) for w, t in works.items()}
    pieces = sorted({len(works[w]): totals[w] for w in works}.items())  # chunks -> sum t_i
    if len(pieces) > 1:
        e, w1 = np.polyfit([k - 1.0 for k, _ in pieces], [t for _, t in pieces], 1)
        e, w1 = max(0.0, float(e)), float(w1)
    else:
        e, w1 = 0.0, pieces[0][1]

    def chunks_on(cores: int) -> int:
        return math.ceil(problem.count / gi.planning.distributed.wave_chunk(problem.count, cores))

    ratios = {w: sorted(model(wk, p) / t for t, wk in runs) for w, runs in pairs.items()}
    measured = {w: float(np.median([t for t, _ in runs])) for w, runs in pairs.items()}
    predicted = {w: float(np.median([model(wk, p) for _, wk in runs]))
                 for w, runs in pairs.items()}
    print(f"\nscaling model T(w) = a + max(max_i t_i, sum_i t_i / p), p = {p} cores, t_i the "
          f"chunks' works timed without Dask; a = {a:.3f} s (seeds and floor "
          f"{client_s:.3f} s + 2 x {1e3 * c:.2f} ms)")
    print(f"{'workers':>8}{'sum t_i (s)':>13}{'max t_i (s)':>13}{'measured (s)':>14}"
          f"{'model (s)':>11}{'model/measured':>16}{'pairs':>13}")
    for w in pairs:
        r = ratios[w]
        print(f"{w:>8}{totals[w]:>13.3f}{max(works[w]):>13.3f}{measured[w]:>14.3f}"
              f"{predicted[w]:>11.3f}{float(np.median(r)):>16.2f}"
              f"{f'{r[0]:.2f}-{r[-1]:.2f}':>13}")
    print(f"(t_i: the best of {len(next(iter(pairs.values())))} runs; measured and model: "
          "medians; model/measured: the median over back-to-back runs, pairs: their range)")
    at_cores = {k: model([(w1 + e * (m - 1)) / m] * m, k)
                for k in (8, 64, 512) for m in [chunks_on(k)]}
    print(f"fit sum t_i = W1 + e (chunks - 1): W1 = {w1:.3f} s, e = {e:.4f} s; predicted on "
          + ", ".join(f"{k} cores {v:.3g} s" for k, v in at_cores.items()))
    return {"a": a, "W1": w1, "e": e, "cores": p, "chunk_works": works,
            "measured": measured, "predicted": predicted,
            "ratios": {w: float(np.median(r)) for w, r in ratios.items()},
            "predicted_cores": at_cores}


def measure_overhead(client, candidates: float):
    samples = max(2, round(candidates ** (1 / 3)))
    problem, task = gi.scenarios.peg_in_hole("a", samples=samples)
    n = problem.count
    ks = [1, 4, 16, 64, 256]
    ts = []
    for k in ks:
        _, t = timed(lambda k=k: plan_distributed(problem, task, client, chunk=math.ceil(n / k)))
        ts.append(t)
    slope, intercept = np.polyfit(np.array(ks, float), np.array(ts), 1)
    # An empty-ish task: pass 1 of a one-candidate range, 200 of them, one at a time.
    native = problem._native()
    lat = []
    for i in range(200):
        t0 = time.perf_counter()
        client.submit(_bounds_chunk, native, task._native(), i, i + 1, 1, pure=False).result()
        lat.append(time.perf_counter() - t0)
    return (max(float(slope), 0.0), float(intercept), float(np.median(lat)),
            {"candidates": n, "chunks": ks, "seconds": ts})


def rows_table() -> int:
    """The local plan (2 threads) and ``plan_distributed`` on ``LocalCluster(n_workers=2,
    threads_per_worker=1)``, in one run, answers compared bit for bit: :data:`REPEATS`
    pairs of runs, each pair back to back, so that the ratio (the median of the pairs'
    ratios) compares the two under the same load of this shared machine; the best time of
    each, and the range of the pairs' ratios, are printed too."""
    sys.path.insert(0, str(__import__("pathlib").Path(__file__).parent))
    from bench_plan import CUBE4, CUBE_W

    cube = gi.Problem([gi.Segment(*s) if len(s) == 2 else gi.Segment(s[0], s[1], normal=s[2])
                       for s in CUBE4], samples=45)
    peg, peg_task = gi.scenarios.peg_in_hole("a", samples=1001)
    problems = [("cube, 4 segments, 45 samples", cube, gi.Task(weights=CUBE_W)),
                ("peg-in-hole, 1001 samples", peg, peg_task)]
    cl, client = cluster(2)
    try:
        print(f"{'problem':<30}{'candidates':>11}{'local 2 thr':>12}{'2 workers':>11}"
              f"{'ratio':>8}{'pairs':>13}{'chunks':>7}  same")
        for name, problem, task in problems:
            n = problem.count
            local = gi.plan(problem, task, threads=2)
            res = plan_distributed(problem, task, client)
            pairs = []
            for _ in range(REPEATS):
                t_local = timed(lambda p=problem, t=task: gi.plan(p, t, threads=2))[1]
                t_dist = timed(lambda p=problem, t=task: plan_distributed(p, t, client))[1]
                pairs.append((t_local, t_dist))
            ratios = sorted(d / lo for lo, d in pairs)
            chunk = gi.planning.distributed.wave_chunk(n, 2)
            ok = same(res, local) and res.scored + res.excluded == n
            print(f"{name:<30}{n:>11.3g}{min(p[0] for p in pairs):>11.3f}s"
                  f"{min(p[1] for p in pairs):>10.3f}s{float(np.median(ratios)):>7.2f}x"
                  f"{f'{ratios[0]:.2f}-{ratios[-1]:.2f}x':>13}{math.ceil(n / chunk):>7}"
                  f"  {'yes' if ok else 'NO'}")
            if not ok:
                return 1
    finally:
        client.close()
        cl.close()
    print(f"local 2 thr, 2 workers: best of {REPEATS} runs; ratio: the median over the "
          f"{REPEATS} back-to-back pairs of 2 workers' time over the local plan's; pairs: "
          "their range.")
    return 0


if __name__ == "__main__":
    sys.exit(main())
