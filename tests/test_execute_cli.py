"""``graspidx execute``: output, JSON, --compare, --plot and errors (MuJoCo needed)."""

import json
from pathlib import Path

import pytest

from graspidx.cli import main
from mujoco_required import needs_mujoco

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


@needs_mujoco
def test_execute_prints_the_optimum_and_its_resisted_wrench(capsys):
    assert main(["execute", str(EXAMPLES / "block_on_wall.toml")]) == 0
    out = capsys.readouterr().out
    assert "rank 1: candidate 189" in out and "held yes" in out
    # a planar problem: the six in-plane directions only
    assert "+tz" in out and "+fz" not in out


@needs_mujoco
def test_execute_json_and_compare_and_plot(capsys, tmp_path):
    code = main(["execute", str(EXAMPLES / "block_on_wall.toml"), "--compare", "3", "--json",
                 "--plot", str(tmp_path)])
    assert code == 0
    doc = json.loads(capsys.readouterr().out)
    rows = doc["compare"]["rows"]
    assert len(rows) == 3 and rows[-1]["quantile"] == 1.0
    assert rows[-1]["index"] == doc["executions"][0]["index"]
    assert set(doc["compare"]["spearman"]) >= {"composite", "epsilon_l1", "stability"}
    for p in doc["plots"]:
        assert Path(p).stat().st_size > 1000


@needs_mujoco
def test_bad_options_are_one_error_line(capsys):
    with pytest.raises(SystemExit) as exc:  # a usage error: argparse exits with status 2
        main(["execute", str(EXAMPLES / "block_on_wall.toml"), "--compare", "1"])
    assert exc.value.code == 2
    assert main(["execute", str(EXAMPLES / "block_on_wall.toml"), "--friction", "-1"]) == 2
    err = capsys.readouterr().err
    assert "--compare" in err and "friction" in err and "Traceback" not in err
