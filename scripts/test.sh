#!/usr/bin/env bash
# Installs everything the tests need into ./.venv and runs every check: rustfmt, clippy,
# the Rust tests, the Python lint and typing gate (ruff, mypy, stubtest of the native
# module) and the Python tests. Exits non-zero on the first failure.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m venv .venv
.venv/bin/pip install --quiet --upgrade pip
.venv/bin/pip install --quiet "maturin>=1.7,<2" "numpy>=1.23" "matplotlib>=3.6" "scipy>=1.9" "pytest>=7" "mpmath>=1.3" "dask[distributed]>=2023.1" "trimesh>=4" \
    "mypy==2.4.1" "ruff==0.17.7" "hypothesis==6.173.3"
echo "== cargo fmt --check"
cargo fmt --all --check
echo "== cargo clippy"
cargo clippy --workspace --all-targets --quiet -- -D warnings
echo "== cargo test (release: the numeric tests are slow unoptimized)"
cargo test --workspace --release --quiet
echo "== build the extension (maturin develop --release)"
VIRTUAL_ENV="$PWD/.venv" PATH="$PWD/.venv/bin:$PATH" .venv/bin/maturin develop --release --quiet
echo "== ruff check (python, tests, benches; [tool.ruff] in pyproject.toml)"
.venv/bin/ruff check
echo "== mypy (python/graspidx; [tool.mypy] in pyproject.toml)"
.venv/bin/mypy
echo "== stubtest graspidx._core (python/graspidx/_core.pyi against the built extension)"
.venv/bin/python -m mypy.stubtest graspidx._core
echo "== pytest"
.venv/bin/python -m pytest -q
