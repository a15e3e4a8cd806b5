#!/usr/bin/env bash
# Installs everything the tests need into ./.venv and runs every check: rustfmt, clippy,
# the Rust tests, the Python lint and typing gate (ruff, mypy, stubtest of the native
# module) and the Python tests. Exits non-zero on the first failure.
set -euo pipefail
cd "$(dirname "$0")/.."
# Headless Chromium for tests/test_plot_html.py (the interactive grasp page in a real
# browser): Debian's chromium package, installed when run as root and none is on PATH;
# otherwise that test is skipped (or fails, with GRASPIDX_REQUIRE_BROWSER set, as in CI).
if ! command -v chromium >/dev/null 2>&1 && ! command -v chromium-browser >/dev/null 2>&1; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
        echo "== apt-get install chromium (for tests/test_plot_html.py)"
        export DEBIAN_FRONTEND=noninteractive
        apt-get update -qq
        apt-get install -y -qq --no-install-recommends chromium >/dev/null
    else
        echo "note: no chromium on PATH and not root with apt-get: tests/test_plot_html.py" \
             "will be skipped (install Debian's chromium package to run it)" >&2
    fi
fi
python3 -m venv .venv
.venv/bin/pip install --quiet --upgrade pip
.venv/bin/pip install --quiet "maturin>=1.7,<2" "numpy>=1.23" "matplotlib>=3.6" "scipy>=1.9" "pytest>=7" "mpmath>=1.3" "dask[distributed]>=2023.1" "trimesh>=4" "plotly>=5" \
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
