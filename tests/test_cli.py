"""The ``graspidx`` command line."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from graspidx import cli

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"


def run(*args: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "graspidx", *args], capture_output=True,
                          text=True, timeout=300, env=env)


def test_plan_default_is_the_seed_peg_in_hole():
    out = run("plan")
    assert out.returncode == 0, out.stderr
    assert "peg-in-hole" in out.stdout
    assert "optimum: candidate 1149, composite I_G = 0.627989" in out.stdout
    assert "finger 2: (0.03, -0.055) m" in out.stdout
    assert "top 5:" in out.stdout and "candidates 1331, excluded 0" in out.stdout


def test_version_is_the_package_version():
    import graspidx as gi

    out = run("--version")
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == f"graspidx {gi.__version__}"
    # The installed distribution's metadata says the same version.
    from importlib.metadata import version

    assert version("graspidx") == gi.__version__


def test_plan_json_and_example_files():
    out = run("plan", str(EXAMPLES / "peg_in_hole_a.toml"), "--json")
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    assert doc["best"]["index"] == 1149 and doc["count"] == 1331
    assert len(doc["top"]) == 5
    assert doc["weights"]["uncertainty"] == 1.5
    b = json.loads(run("plan", str(EXAMPLES / "peg_in_hole_b.toml"), "--json").stdout)
    assert [[round(c, 3) for c in p] for p in b["best"]["positions"]] == [
        [-0.03, -0.043], [0.03, -0.06], [0.0, -0.1]]


def test_plan_writes_plots(tmp_path):
    out = run("plan", "--plot", str(tmp_path / "plots"))
    assert out.returncode == 0, out.stderr
    for name in ("grasp.png", "composite.png", "radar.png"):
        data = (tmp_path / "plots" / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n"


PNG = b"\x89PNG\r\n\x1a\n"


def _no_plotly_env(tmp_path: Path) -> dict[str, str]:
    """An environment in which ``import plotly`` fails (a package of that name that raises
    ImportError, first on the path)."""
    stub = tmp_path / "stub" / "plotly"
    stub.mkdir(parents=True)
    (stub / "__init__.py").write_text("raise ImportError('no plotly here (test stub)')\n")
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        [str(stub.parent), *([env["PYTHONPATH"]] if env.get("PYTHONPATH") else [])])
    return env


def test_plan_spatial_mesh_task_writes_png_and_html(tmp_path):
    pytest.importorskip("trimesh")
    pytest.importorskip("plotly")
    out = run("plan", str(EXAMPLES / "mug_3f.toml"), "--plot", str(tmp_path / "plots"),
              "--no-progress")
    assert out.returncode == 0, out.stderr
    plots = tmp_path / "plots"
    for name in ("grasp.png", "composite.png", "radar.png"):
        assert (plots / name).read_bytes()[:8] == PNG
    page = (plots / "grasp.html").read_text(encoding="utf-8")
    assert page.lstrip().lower().startswith("<!doctype html>") and "Plotly.newPlot" in page
    assert "Mesh3d".lower() in page.lower()  # the [object] mesh is drawn
    assert "grasp.html" in out.stdout and "needs plotly" not in out.stderr


def test_plan_spatial_without_plotly_writes_the_png_and_a_note(tmp_path):
    pytest.importorskip("trimesh")
    out = run("plan", str(EXAMPLES / "mug_3f.toml"), "--plot", str(tmp_path / "plots"),
              "--no-progress", env=_no_plotly_env(tmp_path))
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "plots" / "grasp.png").read_bytes()[:8] == PNG
    assert not (tmp_path / "plots" / "grasp.html").exists()
    notes = [line for line in out.stderr.splitlines() if "grasp.html" in line]
    assert len(notes) == 1 and "pip install plotly" in notes[0]


def test_plan_planar_writes_no_html(tmp_path):
    pytest.importorskip("trimesh")
    out = run("plan", str(EXAMPLES / "mug_section.toml"), "--plot", str(tmp_path / "plots"),
              "--no-progress", env=_no_plotly_env(tmp_path))
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "plots" / "grasp.png").read_bytes()[:8] == PNG
    assert not (tmp_path / "plots" / "grasp.html").exists()
    assert "plotly" not in out.stderr  # no note: a planar plan has no page


def test_reproduce_exit_code_and_json():
    out = run("reproduce")
    assert out.returncode == 0, out.stdout + out.stderr
    assert "34 of 34 published values reproduced" in out.stdout
    doc = json.loads(run("reproduce", "--json").stdout)
    assert doc["all_ok"] is True and len(doc["checks"]) == 34


@pytest.mark.parametrize(
    "text, key",
    [
        ("[problem]\nsamples = 3\n", "problem.regions"),
        ("[problem]\n[[problem.regions]]\nstart = [0, 0]\nend = [1, 'a']\n",
         "problem.regions[0].end"),
        ("[problem]\n[[problem.regions]]\nstart = [0, 0]\n", "problem.regions[0].end"),
        ("[problem]\nsamples = 3\n[[problem.regions]]\nstart = [0,0]\nend = [1,0]\n"
         "[[problem.regions]]\nstart = [0,1]\nend = [1,1]\n[task]\nweights = [1, 2]\n",
         "task.weights"),
        ("[problem]\nsamples = 3\n[[problem.regions]]\nstart = [0,0]\nend = [1,0]\n"
         "[[problem.regions]]\nstart = [0,1]\nend = [1,1]\n[task]\npreset = 'nope'\n",
         "task.preset"),
        ("[problem]\nsampels = 3\n", "sampels"),
        ("[problem\n", "not valid TOML"),
    ],
)
def test_malformed_task_file_names_the_key(tmp_path, text, key):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    out = run("plan", str(path))
    assert out.returncode == 2
    assert "TaskFileError" in out.stderr and key in out.stderr, out.stderr


def test_missing_file_is_a_clear_error(tmp_path):
    out = run("plan", str(tmp_path / "missing.toml"))
    assert out.returncode == 2 and "cannot read task file" in out.stderr


def test_progress_bar(capsys):
    assert cli.main(["plan", "--progress", "--top", "3"]) == 0
    err = capsys.readouterr().err
    assert "100.0%" in err and "/s" in err and "ETA" in err
    # The bar counts candidates: the default plan's 1331, not both passes' 2662.
    assert "1.33k/1.33k" in err and "2.66k" not in err
