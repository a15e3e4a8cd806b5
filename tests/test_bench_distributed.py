"""``benches/bench_distributed.py`` on a small problem: the scaling model of
docs/distributed.md, from chunk works timed without Dask, is printed against every measured
worker count (the run's answers are checked against the local plan inside)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

pytest.importorskip("dask.distributed")

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benches"))
import bench_distributed  # noqa: E402


def test_the_scaling_model_is_checked_on_every_worker_count(capsys):
    # 4e5 candidates: 3 workers get 3 chunks (a plan cuts at least 1e5 per worker thread).
    args = ["--candidates", "4e5", "--workers", "1", "3", "--overhead-candidates", "1e4",
            "--repeats", "1", "--json"]
    assert bench_distributed.main(args) == 0
    out = capsys.readouterr().out
    assert "scaling model T(w) = a + max(max_i t_i, sum_i t_i / p)" in out
    figures = json.loads(out[out.index("\n{") + 1:])
    model = figures["model"]
    assert set(model["measured"]) == set(model["predicted"]) == {"1", "3"}
    assert [len(model["chunk_works"][w]) for w in ("1", "3")] == [1, 3]
    assert model["e"] >= 0 and model["a"] > 0 and model["W1"] > 0
    assert set(model["predicted_cores"]) == {"8", "64", "512"}
    # Every row is a prediction from work timed without Dask: none is fitted to its row.
    assert "model/measured" in out and "(fitted)" not in out
