"""Planning on Dask: a real LocalCluster with two worker processes.

The chunked plan must equal the local plan bit for bit (top list and bounds), survive a
worker killed mid-run, and batches must keep input order and report errors per problem.
"""

import json
import logging
import os
import signal
import sys

import numpy as np
import pytest

import graspidx as gi
from graspidx import _core, cli
from graspidx.exceptions import (
    InvalidArgumentError,
    InvalidProblemError,
    InvalidTaskError,
    MissingDependencyError,
)
from graspidx.planning.distributed import MIN_CHUNK, chunk_size, plan_distributed


@pytest.fixture(scope="module")
def cluster():
    dd = pytest.importorskip("dask.distributed")
    with dd.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        dashboard_address=None,
        silence_logs=logging.ERROR,
    ) as cl, dd.Client(cl) as client:
        client.wait_for_workers(2, timeout=60)
        yield cl, client


def box_problem(samples=(9, 8, 7), contact="point_friction"):
    """Three fingers on three faces of a 10 cm box (spatial); inward normals."""
    h = 0.05
    normals = [(1, 0, 0), (-1, 0, 0), (0, 1, 0)] if contact != "point_friction" else [None] * 3
    return gi.Problem(
        [
            gi.Segment((-h, -0.03, -0.02), (-h, 0.03, 0.02), normal=normals[0]),
            gi.Segment((h, 0.02, -0.03), (h, -0.02, 0.03), normal=normals[1]),
            gi.Segment((-0.03, -h, 0.01), (0.03, -h, -0.01), normal=normals[2]),
        ],
        samples=samples,
        contact=contact,
    )


def overlapping_problem():
    """Fingers 1 and 2 share a segment: the candidates where they coincide are excluded."""
    seg = gi.Segment((-0.03, -0.07), (-0.03, -0.03))
    return gi.Problem([seg, seg, gi.Segment((0.03, -0.07), (0.03, -0.03)),
                       gi.Segment((-0.02, -0.1), (0.02, -0.1))], samples=[6, 6, 5, 4])


def two_finger_problem():
    return gi.Problem([gi.Segment((0, 0), (0.1, 0)), gi.Segment((0, 0.1), (0.1, 0.1))], samples=5)


def all_excluded_problem():
    return gi.Problem([gi.Segment((0, 0), (0, 0)), gi.Segment((0, 0), (0, 0))], samples=1)


def assert_same(dist, local):
    assert dist.top() == local.top()
    assert np.array_equal(dist.bounds, local.bounds, equal_nan=True)
    assert (dist.count, dist.excluded, dist.scored) == (local.count, local.excluded, local.scored)
    assert dist.scored + dist.excluded == dist.count
    assert dist.keep == "best"


CASES = [
    ("peg_a", *gi.scenarios.peg_in_hole("a")),
    ("peg_b", *gi.scenarios.peg_in_hole("b", samples=9)),
    ("overlap", overlapping_problem(), gi.Task.preset("hybrid")),
    ("two_fingers", two_finger_problem(), gi.Task((1, 2, 1, 0.5, 1))),
    ("box_3d", box_problem(), gi.Task.preset("force")),
    ("box_3d_soft", box_problem((6, 7, 5), contact="soft_finger"), gi.Task.preset("hybrid")),
]


@pytest.mark.parametrize("name,problem,task", CASES, ids=[c[0] for c in CASES])
def test_chunked_plan_equals_local_plan(cluster, name, problem, task):
    _, client = cluster
    local = gi.plan(problem, task, top=10)
    if name == "overlap":
        assert local.excluded > 0
    for chunk in (problem.count // 13 + 1, 97, None):
        assert_same(plan_distributed(problem, task, client, top=10, chunk=chunk), local)
    # gi.plan delegates when given a client.
    assert_same(gi.plan(problem, task, top=10, client=client), local)


def test_progress_reports_chunks_as_they_finish(cluster):
    _, client = cluster
    problem, task = gi.scenarios.peg_in_hole("a")
    calls = []
    res = plan_distributed(problem, task, client, chunk=100,
                           progress=lambda d, t: calls.append((d, t)))
    assert len(calls) == 2 * 14  # 14 chunks, both passes
    # Candidates: both passes within one total of the count, as the local plan reports.
    assert all(t == problem.count for _, t in calls)
    done = [d for d, _ in calls]
    assert done == sorted(done) and done[-1] == problem.count
    assert res.best.index == 1149


def test_default_chunks_are_one_wave():
    # A chunk per worker thread; one chunk below MIN_SHARED candidates per thread.
    from graspidx.planning.distributed import MIN_SHARED, wave_chunk
    assert wave_chunk(10**9, 2) == 500_000_000
    assert wave_chunk(4_100_625, 2) == 2_050_313
    assert wave_chunk(1331, 2) == 1331
    assert wave_chunk(MIN_SHARED * 3 - 1, 3) == MIN_SHARED * 3 - 1
    assert wave_chunk(MIN_SHARED * 3, 3) == MIN_SHARED
    assert wave_chunk(10**6, 0) == 10**6


def test_seeds_and_floor_keep_the_answer(cluster):
    # The chunks prune against the global seeds (bounds and the top-th best composite): the
    # answer is the local one for cuts that leave chunks without any top candidate.
    _, client = cluster
    problem, task = gi.scenarios.peg_in_hole("a")
    native, nt = problem._native(), task._native()
    seeds = _core.seed_summary(native, 64)
    assert len(seeds["indices"]) == 64 and seeds["bounds"].shape == (2, 5)
    raw = seeds["raw"]  # no candidate of the peg is excluded: one row per seed
    assert raw.shape == (64, 5)
    finite = np.where(np.isfinite(raw), raw, np.nan)
    assert np.array_equal(seeds["bounds"], np.stack([np.nanmin(finite, 0), np.nanmax(finite, 0)]))
    local = gi.plan(problem, task, top=3)
    floor = _core.seed_floor(native, nt, {"bounds": local.bounds, "excluded": 0},
                             seeds["raw"], 3)
    assert floor <= local.top()[-1].composite
    # The local search from the best seeds raises the floor, never past the 3rd best.
    summary = {"bounds": local.bounds, "excluded": 0}
    climbed = _core.climbed_floor(native, nt, summary, seeds["indices"], raw, 3)
    assert floor < climbed <= local.top()[-1].composite
    assert climbed == _core.climbed_floor(native, nt, summary, seeds["indices"], raw, 3,
                                          threads=1)
    with pytest.raises(gi.InvalidArgumentError, match="64 seed indices for 63 raw rows"):
        _core.climbed_floor(native, nt, summary, seeds["indices"], raw[:-1], 3)
    with pytest.raises(gi.InvalidArgumentError, match="outside"):
        _core.climbed_floor(native, nt, summary, seeds["indices"] + np.uint64(problem.count),
                            raw, 3)
    for top in (1, 3, 25):
        assert_same(plan_distributed(problem, task, client, top=top, chunk=37),
                    gi.plan(problem, task, top=top))
    with pytest.raises(gi.InvalidArgumentError, match="floor"):
        _core.top_range(native, nt, {"bounds": local.bounds, "excluded": 0}, 0, 10, 3,
                        floor=float("nan"))


def test_default_chunk_size():
    assert chunk_size(1331, 2) == 1331  # small problems: one chunk
    assert chunk_size(10**9, 2) == 62_500_000  # 8 chunks per thread
    assert chunk_size(10**9, 1000) == MIN_CHUNK  # never below MIN_CHUNK
    assert chunk_size(1, 4) == 1


def test_bad_arguments_with_a_client(cluster):
    _, client = cluster
    problem, task = gi.scenarios.peg_in_hole("a")
    with pytest.raises(InvalidArgumentError, match='keep="all"'):
        gi.plan(problem, task, keep="all", client=client)
    with pytest.raises(InvalidArgumentError, match="dask.distributed.Client"):
        gi.plan(problem, task, client="tcp://localhost:8786")
    with pytest.raises(InvalidArgumentError, match="chunk"):
        plan_distributed(problem, task, client, chunk=0)


def test_errors_inside_chunks_are_raised_not_retried(cluster):
    _, client = cluster
    with pytest.raises(InvalidTaskError, match="two fingers"):
        gi.plan(two_finger_problem(), gi.Task((1, 0, 0, 0, 0)), client=client)
    with pytest.raises(InvalidProblemError, match="coinciding"):
        gi.plan(all_excluded_problem(), client=client)


def batch():
    problems, tasks = [], []
    presets = list(gi.PRESETS)
    for i in range(50):
        problem, _ = gi.scenarios.peg_in_hole("ab"[i % 2], samples=5 + i % 4)
        problems.append(problem)
        tasks.append(gi.Task.preset(presets[i % len(presets)]) if i % 3 else
                     gi.Task((1, 1 + i / 10, 1, 0.5, 2)))
    return problems, tasks


def check_batch(items, problems, tasks, indices=None):
    assert [it.index for it in items] == (indices or list(range(len(problems))))
    for it, p, t in zip(items, problems, tasks, strict=True):
        assert it.ok, it
        local = gi.plan(p, t, top=5)
        assert it.result.top() == local.top()
        assert np.array_equal(it.result.bounds, local.bounds, equal_nan=True)
        assert it.result.problem == p and it.result.task == t


def test_plan_many_local_threads_equals_local_plans():
    problems, tasks = batch()
    check_batch(gi.plan_many(problems, tasks, top=5, threads=2), problems, tasks)
    # One task for all.
    task = gi.Task.preset("peg_in_hole")
    items = gi.plan_many(problems[:6], task, top=5)
    check_batch(items, problems[:6], [task] * 6)


def test_plan_many_on_dask_equals_local_plans(cluster):
    _, client = cluster
    problems, tasks = batch()
    done = []
    items = gi.plan_many(problems, tasks, client=client, top=5,
                         progress=lambda d, t: done.append((d, t)))
    check_batch(items, problems, tasks)
    assert done[-1] == (50, 50) and len(done) == 50


@pytest.mark.parametrize("mode", ["threads", "dask"])
def test_a_failing_problem_is_reported_with_its_index(cluster, mode):
    client = cluster[1] if mode == "dask" else None
    problems, tasks = batch()
    problems, tasks = problems[:10], tasks[:10]
    problems[3], tasks[3] = two_finger_problem(), gi.Task((1, 0, 0, 0, 0))
    problems[7] = all_excluded_problem()
    items = gi.plan_many(problems, tasks, client=client, top=5)
    assert len(items) == 10
    assert not items[3].ok and isinstance(items[3].error, InvalidTaskError)
    assert items[3].index == 3 and "two fingers" in str(items[3].error)
    assert not items[7].ok and isinstance(items[7].error, InvalidProblemError)
    with pytest.raises(InvalidProblemError):
        items[7].unwrap()
    good = [i for i in range(10) if i not in (3, 7)]
    check_batch([items[i] for i in good], [problems[i] for i in good], [tasks[i] for i in good],
                good)


def test_plan_many_checks_its_tasks():
    problems, _ = batch()
    with pytest.raises(InvalidArgumentError, match="one per problem"):
        gi.plan_many(problems[:3], [gi.Task.preset("equal")] * 2)
    assert gi.plan_many([], None) == []


def test_cli_plan_on_a_scheduler_and_plan_many(cluster, tmp_path, capsys):
    cl, _ = cluster
    assert cli.main(["plan", "--scheduler", cl.scheduler_address, "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["best"]["index"] == 1149 and doc["count"] == 1331
    from graspidx.problem import taskfile

    problems, tasks = batch()
    for i in (0, 1, 2):
        (tmp_path / f"p{i}.toml").write_text(taskfile.dumps(problems[i], tasks[i]))
    (tmp_path / "p9_bad.toml").write_text(taskfile.dumps(two_finger_problem(),
                                                         gi.Task((1, 0, 0, 0, 0))))
    for extra in ([], ["--scheduler", cl.scheduler_address]):
        assert cli.main(["plan-many", str(tmp_path), *extra]) == 1
        lines = capsys.readouterr().out.splitlines()
        assert [ln.split(":")[0] for ln in lines] == ["p0.toml", "p1.toml", "p2.toml",
                                                       "p9_bad.toml"]
        best = gi.plan(problems[1], tasks[1]).best
        assert f"optimum candidate {best.index}, I_G = {best.composite:.6f}" in lines[1]
        assert "error: InvalidTaskError" in lines[3]
    assert cli.main(["plan-many", str(tmp_path), "--json"]) == 1
    doc = json.loads(capsys.readouterr().out)
    assert doc["planned"] == 3 and doc["failed"] == 1
    assert [r["ok"] for r in doc["results"]] == [True, True, True, False]


def test_missing_dask_says_what_to_install(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "dask.distributed", None)
    monkeypatch.setitem(sys.modules, "distributed", None)
    problem, task = gi.scenarios.peg_in_hole("a")
    for call in (
        lambda: gi.plan(problem, task, client=object()),
        lambda: gi.plan_many([problem], task, client=object()),
        lambda: plan_distributed(problem, task, object()),
    ):
        with pytest.raises(MissingDependencyError,
                           match=r'pip install "dask\[distributed\]"') as e:
            call()
        assert isinstance(e.value, ImportError) and isinstance(e.value, gi.GraspError)
    # Local batches need no Dask.
    assert gi.plan_many([problem], task)[0].result.best.index == 1149
    assert cli.main(["plan", "--scheduler", "tcp://127.0.0.1:8786"]) == 2
    assert 'pip install "dask[distributed]"' in capsys.readouterr().err


def test_worker_killed_mid_run_still_gives_the_exact_answer(cluster):
    # Runs last: it leaves the cluster with a restarted worker.
    _, client = cluster
    client.wait_for_workers(2, timeout=60)
    problem, task = gi.scenarios.peg_in_hole("a", samples=161)  # 4.2e6 candidates
    local = gi.plan(problem, task, top=10)
    pids = client.run(os.getpid)
    victim = sorted(pids.values())[0]
    killed = []

    def progress(done, total):
        if not killed:  # the first chunk of pass 1 is back; the others are running
            os.kill(victim, signal.SIGKILL)
            killed.append(done)

    res = plan_distributed(problem, task, client, top=10, chunk=problem.count // 40 + 1,
                           progress=progress)
    assert killed and killed[0] < problem.count
    assert_same(res, local)
    # The nanny restarted the killed worker.
    client.wait_for_workers(2, timeout=60)
    assert victim not in client.run(os.getpid).values()
