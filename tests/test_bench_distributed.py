"""``benches/bench_distributed.py`` on a small problem: the scaling model of
docs/distributed.md is fitted from the run's own figures and printed against every
measured worker count (the run's answers are checked against the local plan inside)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

pytest.importorskip("dask.distributed")

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benches"))
import bench_distributed  # noqa: E402


def test_the_scaling_model_is_fitted_and_checked_on_every_worker_count(capsys):
    args = ["--candidates", "1e5", "--workers", "1", "3", "--overhead-candidates", "1e4",
            "--repeats", "1", "--json"]
    assert bench_distributed.main(args) == 0
    out = capsys.readouterr().out
    assert "scaling model T(w) = a + (W1 + e (w - 1)) / min(w, p)" in out
    figures = json.loads(out[out.index("\n{") + 1:])
    model = figures["model"]
    assert set(model["measured"]) == set(model["predicted"]) == {"1", "3"}
    assert model["e"] >= 0 and model["a"] > 0 and model["W1"] > 0
    # The fitted worker count is reproduced exactly; the others are predictions.
    assert model["predicted"]["3"] == pytest.approx(model["measured"]["3"])
    assert set(model["predicted_cores"]) == {"8", "64", "512"}


def test_no_model_without_a_worker_count_to_fit_it(capsys):
    assert bench_distributed.scaling_model(None, None, None, [], [1, 2], 0.01) is None
