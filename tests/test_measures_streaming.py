"""Classical measures in the core's streaming search: keep="best" equals
the keep="all" optimum, the thread count and a Dask cluster change nothing, and memory does
not grow with the candidate count."""

import json
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import graspidx as gi
from graspidx.planning.distributed import plan_distributed


def tasks(problem_task):
    _, task = problem_task
    return [
        gi.Task(task.weights, measures={"min_singular": 1.0, "polygon_area": 2.0}),
        gi.Task((0, 0.5, 0, 3, 0), measures={"epsilon_l1": 0.5, "centroid_distance": 1.5},
                friction=0.8, require_force_closure=True),
        gi.Task((0, 0, 0, 0, 0), measures={"gws_volume": 1.0, "epsilon_linf": 0.0}),
    ]


CASES = [(gi.scenarios.peg_in_hole("a", samples=9), i) for i in range(3)]


def same(a, b):
    assert (a.count, a.excluded, a.not_force_closure) == (b.count, b.excluded, b.not_force_closure)
    assert a.measure_names == b.measure_names
    np.testing.assert_array_equal(a.bounds, b.bounds)
    assert len(a.top()) == len(b.top())
    for g, h in zip(a.top(), b.top(), strict=True):
        assert g == h
        assert g.composite == h.composite
        assert g.measures_normalized == h.measures_normalized


@pytest.mark.parametrize("case", CASES, ids=["indices+sv", "fc-required", "measures-only"])
def test_best_equals_the_keep_all_optimum(case):
    (problem, base), i = case
    task = tasks((problem, base))[i]
    best = gi.plan(problem, task, top=8)
    everything = gi.plan(problem, task, keep="all", top=8)
    same(best, everything)
    comp = everything.composite
    kept = np.flatnonzero(np.isfinite(comp))
    order = kept[np.lexsort((kept, -comp[kept]))][:8]
    assert [g.index for g in best.top()] == order.tolist()
    assert [g.composite for g in best.top()] == comp[order].tolist()
    for name in best.measure_names:
        vals = everything.measures[name]
        assert [g.measures[name] for g in best.top()] == vals[order].tolist()
    assert best.scored == len(kept)


@pytest.mark.parametrize("case", CASES, ids=["indices+sv", "fc-required", "measures-only"])
def test_thread_count_changes_nothing(case):
    (problem, base), i = case
    task = tasks((problem, base))[i]
    same(gi.plan(problem, task, threads=1), gi.plan(problem, task, threads=2))
    a = gi.plan(problem, task, keep="all", threads=1)
    b = gi.plan(problem, task, keep="all", threads=2)
    for key in ("raw", "normalized", "composite"):
        np.testing.assert_array_equal(a._all[key], b._all[key])
    for key in ("measures", "measures_normalized"):
        for name in a._all[key]:
            np.testing.assert_array_equal(a._all[key][name], b._all[key][name])


def test_a_non_client_is_refused():
    problem, base = gi.scenarios.peg_in_hole("a", samples=5)
    task = tasks((problem, base))[0]
    with pytest.raises(gi.InvalidArgumentError, match="dask.distributed.Client"):
        gi.plan(problem, task, client=object())


@pytest.fixture(scope="module")
def client():
    dd = pytest.importorskip("dask.distributed")
    cluster = dd.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                              dashboard_address=None)
    with dd.Client(cluster) as c:
        yield c
    cluster.close()


def test_local_cluster_gives_the_local_answer(client):
    problem, base = gi.scenarios.peg_in_hole("a", samples=9)
    for task in tasks((problem, base)):
        local = gi.plan(problem, task, top=6)
        same(gi.plan(problem, task, top=6, client=client), local)
        for chunk in (1, 97, 250, problem.count):
            if problem.count // chunk > 200:
                continue
            same(plan_distributed(problem, task, client, top=6, chunk=chunk), local)


def test_local_cluster_reports_the_local_errors(client):
    problem, _ = gi.scenarios.peg_in_hole("a", samples=5)
    nothing = gi.Task((1, 1, 1, 1, 1), friction=0.0, require_force_closure=True)
    with pytest.raises(gi.InvalidTaskError, match="force closure"):
        gi.plan(problem, nothing, client=client)
    with pytest.raises(gi.InvalidArgumentError, match="keep"):
        gi.plan(problem, nothing, keep="all", client=client)


def test_the_normal_rule_is_the_cores():
    # A frictionless problem whose task weights only the polygon area needs no normals
    # (it used to fail with "the measures  need a contact normal").
    problem, base = gi.scenarios.peg_in_hole("a", samples=5)
    p = gi.Problem(problem.regions, samples=problem.samples, contact="frictionless")
    res = gi.plan(p, gi.Task(base.weights, measures={"polygon_area": 1.0}), top=3)
    assert res.best.measures["polygon_area"] > 0
    assert not gi._core.measures_need_normals(["polygon_area"], "soft_finger")
    assert gi._core.measures_need_normals(["min_singular"], "frictionless")
    assert not gi._core.measures_need_normals(["min_singular"], "point_friction")


MEMORY_SCRIPT = textwrap.dedent("""
    import json, resource, sys, time
    import graspidx as gi
    problem, task = gi.scenarios.peg_in_hole("a", samples=int(sys.argv[1]))
    task = gi.Task(task.weights, measures={"min_singular": 1, "polygon_area": 1})
    small, _ = gi.scenarios.peg_in_hole("a", samples=3)
    gi.plan(small, task)  # load everything first
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    t0 = time.perf_counter()
    res = gi.plan(problem, task, keep="best", top=10)
    elapsed = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    print(json.dumps({"count": problem.count, "growth_kib": after - before,
                      "elapsed": elapsed, "best": res.best.index}))
""")


def test_memory_does_not_grow_with_the_candidate_count():
    # 2.7e6 planar candidates; keep="all" would need over 300 MB. The 5e7-candidate run of
    # the acceptance is `python benches/bench_measures.py --big` (too slow for CI).
    out = subprocess.run([sys.executable, "-c", MEMORY_SCRIPT, "140"], capture_output=True,
                         text=True, timeout=900, check=True)
    got = json.loads(out.stdout.strip().splitlines()[-1])
    assert got["count"] == 140**3
    assert got["growth_kib"] < 100 * 1024, got


def test_progress_counts_candidates_over_both_passes_and_can_stop_the_plan():
    problem, base = gi.scenarios.peg_in_hole("a", samples=40)
    task = tasks((problem, base))[0]
    seen = []
    gi.plan(problem, task, progress=lambda done, total: seen.append((done, total)))
    # Both passes within one total of the candidate count.
    assert {t for _, t in seen} == {problem.count}
    assert seen[-1] == (problem.count, problem.count)

    def stop(done, total):
        if done:
            raise RuntimeError("stop")

    with pytest.raises(RuntimeError, match="stop"):
        gi.plan(gi.scenarios.peg_in_hole("a", samples=120)[0], task, progress=stop)
