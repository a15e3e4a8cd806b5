"""Issue 15's reproducers for the Python layer and the command line, one regression test
each: the CLI never prints a traceback (one ``error:`` line, a documented exit status),
``--json`` is strict JSON, task files parse strictly, ``simulate --compare`` takes the
regions' own sample counts, and the Python API refuses wrong *types* with a ``GraspError``
naming the argument (value ranges are the core's)."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

import graspidx as gi
from graspidx.emulator.hand import Block
from graspidx.emulator.ranking import compare
from graspidx.exceptions import GraspError, TaskFileError
from graspidx.problem import taskfile

THREE = """\
[problem]
samples = 3
[[problem.regions]]
start = [-1.0, 0.0]
end = [1.0, 0.0]
[[problem.regions]]
start = [-1.0, 1.0]
end = [1.0, 1.0]
[[problem.regions]]
start = [-1.0, -1.0]
end = [1.0, -1.0]
"""

TWO = """\
[problem]
samples = 5
[[problem.regions]]
start = [-1.0, 0.0]
end = [1.0, 0.0]
[[problem.regions]]
start = [-1.0, 1.0]
end = [1.0, 1.0]
"""


def run_cli(*args: str, **kw) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "graspidx", *args], capture_output=True,
                          text=True, timeout=120, **kw)


def assert_one_error_line(out: subprocess.CompletedProcess, code: int, *words: str) -> None:
    assert out.returncode == code, (out.returncode, out.stderr)
    assert "Traceback" not in out.stderr, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), out.stderr
    for w in words:
        assert w in lines[0], out.stderr


def _strict_json(text: str):
    def refuse(name: str):
        raise ValueError(f"not strict JSON: {name}")

    return json.loads(text, parse_constant=refuse)


@pytest.fixture
def problem() -> gi.Problem:
    return gi.Problem([gi.Segment((-1, 0), (1, 0)), gi.Segment((0, 1), (1, 1)),
                       gi.Segment((0, -1), (1, -1))], samples=3)


# --- the command line --------------------------------------------------------------------

@pytest.mark.parametrize("value", ['"abc"', "inf", "nan", "[1]", "1979-05-27", "2.7", "true",
                                   "{ a = 1 }"])
def test_search_top_of_the_wrong_type_is_a_task_file_error(tmp_path, value):
    path = tmp_path / "t.toml"
    path.write_text(THREE + f"[search]\ntop = {value}\n")
    with pytest.raises(TaskFileError, match="search.top"):
        taskfile.load(path)
    assert_one_error_line(run_cli("plan", str(path)), 2, "TaskFileError", "search.top")


@pytest.mark.parametrize("key,value", [("threads", "2.0"), ("threads", "false"),
                                       ("keep", "1"), ("keep", '["all"]')])
def test_search_threads_and_keep_of_the_wrong_type(key, value):
    with pytest.raises(TaskFileError, match=f"search.{key}"):
        taskfile.loads(THREE + f"[search]\n{key} = {value}\n")


def test_search_top_negative_names_the_key(tmp_path):
    path = tmp_path / "t.toml"
    path.write_text(THREE + "[search]\ntop = -1\n")
    assert_one_error_line(run_cli("plan", str(path)), 2, "search.top")


def test_unhashable_region_kind_is_a_task_file_error():
    text = THREE.replace('[[problem.regions]]\nstart = [-1.0, 0.0]',
                         '[[problem.regions]]\nkind = ["a"]\nstart = [-1.0, 0.0]', 1)
    with pytest.raises(TaskFileError, match=r"regions\[0\].kind"):
        taskfile.loads(text)


@pytest.mark.parametrize("nested", ["[" * 100_000 + "]" * 100_000,
                                    "{a = " * 100_000 + "1" + "}" * 100_000])
@pytest.mark.parametrize("command", ["plan", "simulate"])
def test_deeply_nested_toml_is_a_task_file_error(tmp_path, nested, command):
    path = tmp_path / "deep.toml"
    path.write_text(f"[problem]\nx = {nested}\n")
    with pytest.raises(TaskFileError, match="nested too deeply"):
        taskfile.loads(path.read_text())
    assert_one_error_line(run_cli(command, str(path)), 2, "TaskFileError", "nested too deeply")


def test_plan_json_is_strict_for_two_fingers(tmp_path):
    path = tmp_path / "two.toml"
    path.write_text(TWO)
    out = run_cli("plan", str(path), "--json")
    assert out.returncode == 0, out.stderr
    doc = _strict_json(out.stdout)
    assert doc["bounds"]["stability"] == {"min": None, "max": None}


def test_plan_many_json_is_strict(tmp_path):
    (tmp_path / "two.toml").write_text(TWO)
    (tmp_path / "bad.toml").write_text("[problem]\nsamples = true\n")
    out = run_cli("plan-many", str(tmp_path), "--json")
    assert out.returncode == 1, out.stderr
    doc = _strict_json(out.stdout)
    assert doc["planned"] == 1 and doc["failed"] == 1


@pytest.mark.parametrize("command", [["plan"], ["plan-many", "DIR"]])
def test_a_broken_pipe_ends_quietly(tmp_path, command):
    for i in range(3):
        (tmp_path / f"t{i}.toml").write_text(TWO)
    argv = [str(tmp_path) if a == "DIR" else a for a in command] + ["--json"]
    proc = subprocess.Popen([sys.executable, "-m", "graspidx", *argv], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    assert proc.stdout is not None and proc.stderr is not None
    proc.stdout.close()  # the reader is gone before the first line (| head -0)
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == 141, err
    assert err == "", err


@pytest.mark.parametrize("option,value", [("--top", "-1"), ("--top", "x"), ("--top", "2.5"),
                                          ("--threads", "0")])
def test_bad_options_name_the_option(option, value):
    assert_one_error_line(run_cli("plan", option, value), 2, option)


def test_plan_many_top_zero_names_the_option(tmp_path):
    assert_one_error_line(run_cli("plan-many", str(tmp_path), "--top", "0"), 2, "--top")


def test_help_documents_the_exit_codes():
    out = run_cli("--help")
    assert out.returncode == 0
    for code in ("0", "1", "2", "3", "130", "141"):
        assert f"\n  {code} " in out.stdout, out.stdout


def test_an_internal_error_is_one_line_with_its_type(monkeypatch, capsys):
    from graspidx import cli
    from graspidx.cli import plan as plan_cmd

    def boom(*_a, **_k):
        raise ZeroDivisionError("boom")

    monkeypatch.setattr(plan_cmd, "peg_in_hole", boom)
    assert cli.main(["plan"]) == 3
    err = capsys.readouterr().err
    assert err.startswith("error: internal error: ZeroDivisionError: boom") and \
        err.count("\n") == 1


def test_ctrl_c_is_exit_130(monkeypatch, capsys):
    from graspidx import cli
    from graspidx.cli import plan as plan_cmd

    def interrupted(*_a, **_k):
        raise KeyboardInterrupt

    monkeypatch.setattr(plan_cmd, "peg_in_hole", interrupted)
    assert cli.main(["plan"]) == 130
    assert capsys.readouterr().err == "error: interrupted\n"


def test_a_grasp_error_message_is_one_line(monkeypatch, capsys):
    from graspidx import cli
    from graspidx.cli import plan as plan_cmd

    def bad(*_a, **_k):
        raise TaskFileError("line one\nline two")

    monkeypatch.setattr(plan_cmd, "peg_in_hole", bad)
    assert cli.main(["plan"]) == 2
    assert capsys.readouterr().err == "error: TaskFileError: line one line two\n"


# --- simulate --compare with point sets ---------------------------------------------------

def test_compare_takes_the_regions_own_sample_counts():
    p0, task = gi.scenarios.block_on_wall(5)
    problem = gi.Problem([gi.Points(pts) for pts in p0.sample_points()], samples=2)
    assert problem.samples == (2, 2, 2) and problem.sample_counts == (5, 5, 5)
    out = compare(2, problem, task, task=gi.HybridTask(duration=0.3))
    assert len(out["rows"]) + len(out["skipped"]) >= 2
    assert any(r["index"] >= 8 for r in out["rows"] + out["skipped"])  # beyond 2**3
    for r in out["rows"]:
        assert r["positions"] == problem.positions_of(r["index"]).tolist()


# --- the Python API: wrong types are GraspErrors naming the argument ---------------------

def _normals_problem() -> gi.Problem:
    return gi.Problem([gi.Segment((-1, 0), (1, 0), normal=(0, 1)),
                       gi.Segment((-1, 1), (1, 1), normal=(0, -1)),
                       gi.Segment((-1, -1), (1, -1), normal=(0, 1))], samples=3)


@pytest.mark.parametrize("call,error,word", [
    (lambda p: gi.Task("11111"), gi.exceptions.InvalidTaskError, "weights"),
    (lambda p: gi.Task(b"11111"), gi.exceptions.InvalidTaskError, "weights"),
    (lambda p: gi.Task([1, 1, 1, 1, True]), gi.exceptions.InvalidTaskError, "weights"),
    (lambda p: gi.Task([1, 1, 1, 1, "1"]), gi.exceptions.InvalidTaskError, "weights"),
    (lambda p: gi.Task({"a": 1}), gi.exceptions.InvalidTaskError, "weights"),
    (lambda p: gi.Task([1, 1, 1, 1, 1], name=5), gi.exceptions.InvalidTaskError, "name"),
    (lambda p: gi.Task.describe(["x"]), gi.exceptions.InvalidTaskError, "preset"),
    (lambda p: p.positions_of(1.5), gi.exceptions.InvalidProblemError, "index"),
    (lambda p: p.positions_of(True), gi.exceptions.InvalidProblemError, "index"),
    (lambda p: p.positions_of("1"), gi.exceptions.InvalidProblemError, "index"),
    (lambda p: gi.Problem(None), gi.exceptions.InvalidProblemError, "regions"),
    (lambda p: gi.Problem(5), gi.exceptions.InvalidProblemError, "regions"),
    (lambda p: gi.Problem(gi.Segment((0, 0), (1, 0))), gi.exceptions.InvalidProblemError,
     "regions"),
    (lambda p: gi.Segment("ab", "cd"), gi.exceptions.InvalidProblemError, "start"),
    (lambda p: gi.Segment((True, 0), (1, 0)), gi.exceptions.InvalidProblemError, "start"),
    (lambda p: gi.Polyline([["1", "2"], ["3", "4"]]), gi.exceptions.InvalidProblemError,
     "points"),
    (lambda p: gi.Points("abc"), gi.exceptions.InvalidProblemError, "points"),
    (lambda p: gi.Segment((0, 0), (1, 0)).points(1.5), gi.exceptions.InvalidProblemError, "n"),
    (lambda p: gi.Segment((0, 0), (1, 0)).points("3"), gi.exceptions.InvalidProblemError, "n"),
    (lambda p: gi.Segment((0, 0), (1, 0)).points(True), gi.exceptions.InvalidProblemError, "n"),
    (lambda p: gi.evaluate(p, [[["1", "2"]] * 3]), gi.exceptions.InvalidProblemError,
     "positions"),
    (lambda p: gi.evaluate(p, [[[True, False]] * 3]), gi.exceptions.InvalidProblemError,
     "positions"),
    (lambda p: gi.evaluate(p, "abc"), gi.exceptions.InvalidProblemError, "positions"),
    (lambda p: gi.evaluate_measures(p, p.positions_of(0), centre="ab"),
     gi.exceptions.InvalidArgumentError, "centre"),
    (lambda p: gi.evaluate_measures(p, p.positions_of(0), threads=True),
     gi.exceptions.InvalidArgumentError, "threads"),
    (lambda p: gi.evaluate_measures(p, p.positions_of(0), threads=1.5),
     gi.exceptions.InvalidArgumentError, "threads"),
    (lambda p: gi.evaluate_measures(p, p.positions_of(0), threads=-1),
     gi.exceptions.InvalidArgumentError, "threads"),
    (lambda p: gi.plan(p, max_all_bytes="1"), gi.exceptions.InvalidArgumentError,
     "max_all_bytes"),
    (lambda p: gi.plan(p, max_all_bytes=1e9), gi.exceptions.InvalidArgumentError,
     "max_all_bytes"),
    (lambda p: gi.plan(p, max_all_bytes=True), gi.exceptions.InvalidArgumentError,
     "max_all_bytes"),
    (lambda p: Block("a", 1, 1, 1), gi.exceptions.SimulationError, "width"),
    (lambda p: Block(0.04, True, 1, 1), gi.exceptions.SimulationError, "height"),
    (lambda p: gi.HybridTask(speed="1"), gi.exceptions.SimulationError, "speed"),
    (lambda p: gi.HybridTask(stiffness="abc"), gi.exceptions.SimulationError, "stiffness"),
    (lambda p: gi.Hand(resistance="7"), gi.exceptions.SimulationError, "resistance"),
    (lambda p: gi.simulate(duration="1"), gi.exceptions.SimulationError, "duration"),
    (lambda p: gi.simulate("abcdef"), gi.exceptions.SimulationError, "grasp"),
])
def test_wrong_types_are_grasp_errors_naming_the_argument(call, error, word):
    with pytest.raises(error, match=word):
        call(_normals_problem())


def test_conversions_that_stay_accepted():
    p = _normals_problem()
    assert p.positions_of(np.int64(4)).shape == (3, 2)
    assert gi.Task(np.array([1.0, 2, 3, 4, 5])).weights == (1.0, 2.0, 3.0, 4.0, 5.0)
    assert gi.Task((1, 1, 1, 1, np.float32(0.5))).weights[-1] == 0.5
    assert gi.Segment(np.array([0, 0]), [1, 0.5]).dim == 2
    out = gi.evaluate_measures(p, p.positions_of(0), ["centroid_distance"], centre=(0, 0))
    assert math.isfinite(out["centroid_distance"])
    assert gi.plan(p, max_all_bytes=np.int64(10**9), keep="all").count == p.count


def test_every_wrong_type_error_is_a_grasp_error():
    for cls in (gi.exceptions.InvalidTaskError, gi.exceptions.InvalidProblemError,
                gi.exceptions.InvalidArgumentError, gi.exceptions.SimulationError):
        assert issubclass(cls, GraspError)


def test_cli_simulate_compare_with_point_sets(tmp_path):
    p0, task = gi.scenarios.block_on_wall(5)
    problem = gi.Problem([gi.Points(pts) for pts in p0.sample_points()], samples=2)
    path = tmp_path / "points.toml"
    path.write_text(taskfile.dumps(problem, task))
    out = run_cli("simulate", str(path), "--compare", "2", "--duration", "0.2", "--json")
    assert out.returncode == 0, out.stderr
    rows = _strict_json(out.stdout)["compare"]["rows"]
    assert rows
    for r in rows:
        assert r["positions"] == problem.positions_of(r["index"]).tolist()
