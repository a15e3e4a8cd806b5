"""keep="best" memory does not grow with the candidate count (docs/performance.md, section 8).

Each plan runs in a fresh subprocess, is stopped after a few seconds by a progress callback
that raises ``KeyboardInterrupt``, and reports its peak RSS growth (``ru_maxrss`` after the
plan minus before it). The problems are the hostile ones: 1e15 planar candidates (1e5
samples per finger) and a spatial four-patch grasp (40,000 samples per finger). A watchdog
in the child ends it early should its RSS run away, so a regression fails instead of
exhausting the machine.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

BOUND_MIB = 256

CHILD = r"""
import json, os, resource, sys, threading, time
import graspidx as gi

which, seconds, bound = sys.argv[1], float(sys.argv[2]), int(sys.argv[3])
if which == "peg":
    problem, task = gi.scenarios.peg_in_hole("a", samples=100000)
else:
    problem, task = gi.scenarios.box_grasp(4, samples=200)
base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # KiB on Linux

def watchdog():
    page = os.sysconf("SC_PAGE_SIZE")
    while True:
        time.sleep(0.05)
        try:
            with open("/proc/self/statm") as f:
                rss = int(f.read().split()[1]) * page
        except OSError:
            return
        if rss > base * 1024 + 4 * bound * 2**20:
            print(json.dumps({"runaway": rss / 2**20}), flush=True)
            os._exit(3)

threading.Thread(target=watchdog, daemon=True).start()
t0 = time.monotonic()
calls = 0

def progress(done, total):
    global calls
    calls += 1
    if time.monotonic() - t0 > seconds:
        raise KeyboardInterrupt

try:
    gi.plan(problem, task, keep="best", progress=progress)
    outcome = "finished"
except KeyboardInterrupt:
    outcome = "stopped"
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(json.dumps({"outcome": outcome, "calls": calls, "seconds": time.monotonic() - t0,
                  "growth_mib": (peak - base) / 1024}), flush=True)
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="ru_maxrss in KiB, /proc")
@pytest.mark.parametrize("which", ["peg", "box"])
def test_keep_best_memory_is_bounded(which: str) -> None:
    proc = subprocess.run([sys.executable, "-c", CHILD, which, "4", str(BOUND_MIB)],
                          capture_output=True, text=True, timeout=300)
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("{")]
    assert lines, f"no report (rc {proc.returncode}): {proc.stderr[-2000:]}"
    report = json.loads(lines[-1])
    assert "runaway" not in report, report
    assert proc.returncode == 0, proc.stderr[-2000:]
    # Stopped by the callback (reported from the start of the search), not finished.
    assert report["outcome"] == "stopped" and report["calls"] > 1, report
    assert report["seconds"] < 60, report
    assert report["growth_mib"] < BOUND_MIB, report
