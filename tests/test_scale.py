"""Long searches: progress reporting, Ctrl-C, memory refusal, thread-count independence."""

import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import graspidx as gi
from graspidx.exceptions import InvalidArgumentError, ResultTooLargeError


def big_problem(samples: int) -> gi.Problem:
    problem, _ = gi.scenarios.peg_in_hole("a", samples=samples)
    return problem


def test_progress_callback_sees_monotone_progress_to_the_end():
    seen = []
    res = gi.plan(big_problem(61), gi.Task.preset("peg_in_hole"),
                  progress=lambda done, total: seen.append((done, total)))
    assert seen, "progress was never called"
    dones = [d for d, _ in seen]
    assert dones == sorted(dones)
    # Candidates, not pass units: both passes within one total of the count.
    assert {t for _, t in seen} == {res.count}
    assert seen[-1] == (res.count, res.count)


def test_progress_errors_propagate_and_stop_the_search():
    def boom(done, total):
        raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        gi.plan(big_problem(301), gi.Task.preset("equal"), progress=boom)


def test_progress_must_be_callable():
    with pytest.raises(InvalidArgumentError):
        gi.plan(big_problem(3), progress="yes")  # type: ignore[arg-type]


def test_keep_all_refuses_what_would_not_fit():
    with pytest.raises(ResultTooLargeError, match="needs .* GB"):
        gi.plan(big_problem(1001), keep="all")  # 1e9 candidates, 88 GB
    with pytest.raises(ResultTooLargeError):
        gi.plan(big_problem(11), keep="all", max_all_bytes=1000)


def test_results_identical_across_thread_counts():
    problem = big_problem(41)
    task = gi.Task((1.0, 2.0, 0.5, 1.0, 3.0))
    runs = [gi.plan(problem, task, top=20, threads=t) for t in (1, 2, 3)]
    for r in runs[1:]:
        assert r.top() == runs[0].top()
        np.testing.assert_array_equal(r.bounds, runs[0].bounds)
    all1 = gi.plan(problem, task, keep="all", top=20, threads=1)
    all2 = gi.plan(problem, task, keep="all", top=20, threads=2)
    for name in ("raw", "normalized", "composite"):
        np.testing.assert_array_equal(getattr(all1, name), getattr(all2, name))
    assert all1.top(20) == runs[0].top()


def test_ctrl_c_stops_a_long_search_and_leaves_the_interpreter_usable():
    script = textwrap.dedent(
        """
        import sys, time
        import graspidx as gi
        problem, task = gi.scenarios.peg_in_hole("a", samples=1001)   # 1e9 candidates
        print("ready", flush=True)
        t0 = time.perf_counter()
        try:
            gi.plan(problem, task, prune=False)   # every candidate: minutes
            print("finished?!", flush=True)
        except KeyboardInterrupt:
            print(f"interrupted after {time.perf_counter() - t0:.2f}", flush=True)
        small, task = gi.scenarios.peg_in_hole("a")
        print("after", gi.plan(small, task).best.index, flush=True)
        """
    )
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    assert proc.stdout is not None
    assert proc.stdout.readline().strip() == "ready"
    time.sleep(1.0)
    sent = time.perf_counter()
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    stopped_after = time.perf_counter() - sent
    assert "interrupted after" in out, out + err
    assert "after 1149" in out
    assert stopped_after < 5.0  # includes interpreter shutdown; the search itself stops < 1 s
    assert proc.returncode == 0


def test_bad_thread_counts():
    with pytest.raises(InvalidArgumentError):
        gi.plan(big_problem(3), threads=0)


def test_graspidx_threads_environment_variable(monkeypatch):
    problem = big_problem(9)
    monkeypatch.setenv("GRASPIDX_THREADS", "1")
    one = gi.plan(problem)
    monkeypatch.setenv("GRASPIDX_THREADS", "lots")
    with pytest.raises(InvalidArgumentError, match="GRASPIDX_THREADS"):
        gi.plan(problem)
    monkeypatch.delenv("GRASPIDX_THREADS")
    assert gi.plan(problem).top() == one.top()
