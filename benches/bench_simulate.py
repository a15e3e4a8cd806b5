"""gi.simulate: the seed's 43 s hybrid experiment at the default steps (1 ms control
period, 0.1 ms physics step), timed from Python.

Prints, from the same run: the wall-clock time of a few repeats (best and median), the
real-time factor (task seconds per wall-clock second, at least 100x is the target), the time
per physics step, and the cost of the Python layer (``gi.simulate`` against a bare
``_core.simulate`` call with the same inputs).

Usage::

    python benches/bench_simulate.py              # 5 repeats of the 43 s experiment
    python benches/bench_simulate.py --repeats 2 --duration 10
"""

from __future__ import annotations

import argparse
import statistics
import time

import graspidx as gi
from graspidx import _core
from graspidx.emulator.hand import default_grasp


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--duration", type=float, default=43.0, help="task time, s")
    args = ap.parse_args()

    grasp = default_grasp()
    task = gi.HybridTask(duration=args.duration)
    hand = gi.Hand()
    steps = round(args.duration / hand.control_period) * hand.substeps
    gi.simulate(grasp, task, hand, duration=min(args.duration, 1.0))  # warm-up

    def timed(fn) -> list[float]:
        out = []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            fn()
            out.append(time.perf_counter() - t0)
        return out

    full = timed(lambda: gi.simulate(grasp, task, hand))
    native = hand.to_dict()
    bare = timed(lambda: _core.simulate(grasp, hand=native, **task._native()))
    sim = gi.simulate(grasp, task, hand)

    print(f"gi.simulate: {args.duration:g} s of task time, {len(sim)} samples, "
          f"{steps} physics steps ({hand.physics_step * 1e3:g} ms), {args.repeats} repeats")
    print(f"grasp (m): {grasp.tolist()}")
    print(f"{'':22}{'best s':>10}{'median s':>10}{'real-time x':>13}{'ns/step':>10}")
    for name, times in (("gi.simulate", full), ("_core.simulate (bare)", bare)):
        best, med = min(times), statistics.median(times)
        print(f"{name:22}{best:>10.4f}{med:>10.4f}{args.duration / med:>13.0f}"
              f"{med * 1e9 / steps:>10.0f}")
    overhead = statistics.median(full) - statistics.median(bare)
    print(f"Python layer overhead (median): {overhead * 1e3:.1f} ms per run")
    rtf = args.duration / statistics.median(full)
    print(f"real-time factor {rtf:.0f}x (at least 100x is the target): "
          f"{'met' if rtf >= 100 else 'NOT met'}")
    m = sim.metrics
    print(f"mean wall force {m['wall_force_mean']:.4f} N, RMS error "
          f"{m['wall_force_rms_error']:.4f} N, x RMS error {m['x_rms_error'] * 1e3:.3f} mm")


if __name__ == "__main__":
    main()
