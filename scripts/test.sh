#!/usr/bin/env bash
# Installs everything the tests need into ./.venv and runs every check, saying which stage
# runs: rustfmt, clippy, the Rust tests, the Python lint and typing gate (ruff, mypy,
# stubtest of the native module), the documentation site (mkdocs --strict), pytest (with
# every README and docs snippet), and the portable wheel in fresh Python 3.10 and 3.13
# venvs. Exits non-zero on the first failure. Arguments go to pytest
# (e.g. `bash scripts/test.sh --durations=10` or `-k mesh`).
set -euo pipefail
cd "$(dirname "$0")/.."
start=$SECONDS
step() { printf '\n== [%s] %s\n' "$(date -u -d "@$((SECONDS - start))" +%M:%S)" "$*"; }
# Headless Chromium for tests/test_plot_html.py (the interactive grasp page in a real
# browser): Debian's chromium package, installed when run as root and none is on PATH;
# otherwise that test is skipped (or fails, with GRASPIDX_REQUIRE_BROWSER set, as in CI).
if ! command -v chromium >/dev/null 2>&1 && ! command -v chromium-browser >/dev/null 2>&1; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
        step "apt-get install chromium (for tests/test_plot_html.py; about a minute)"
        export DEBIAN_FRONTEND=noninteractive
        apt-get update -qq
        apt-get install -y -qq --no-install-recommends chromium >/dev/null
    else
        echo "note: no chromium on PATH and not root with apt-get: tests/test_plot_html.py" \
             "will be skipped (install Debian's chromium package to run it)" >&2
    fi
fi
step "create ./.venv and install the test tools (pip, quiet)"
python3 -m venv .venv
.venv/bin/pip install --quiet --upgrade pip
.venv/bin/pip install --quiet "maturin>=1.9,<2" "numpy>=1.23" "matplotlib>=3.6" "scipy>=1.9" \
    "pytest>=7" "mpmath>=1.3" "dask[distributed]>=2023.1" "trimesh>=4" "plotly>=5" \
    "mujoco>=3.2" "tomli>=1.1" "mypy==2.4.1" "ruff==0.17.7" "hypothesis==6.173.3" \
    "mkdocs==1.6.1" "mkdocs-material==9.8.3" "mkdocstrings-python==2.0.11" \
    "ziglang==0.17.1" "auditwheel==6.8.2"
step "cargo fmt --check"
cargo fmt --all --check
step "cargo clippy -D warnings (compiles the workspace: a few minutes the first time)"
cargo clippy --workspace --all-targets -- -D warnings
step "cargo test --release: compile"
cargo test --workspace --release --no-run
step "cargo test --release: run (with tests/layers.rs, the core's import order)"
cargo test --workspace --release --quiet
step "build the extension into .venv (maturin develop --release)"
VIRTUAL_ENV="$PWD/.venv" PATH="$PWD/.venv/bin:$PATH" .venv/bin/maturin develop --release --quiet
step "ruff check (python, tests, benches; [tool.ruff] in pyproject.toml)"
.venv/bin/ruff check
step "mypy (python/graspidx; [tool.mypy] in pyproject.toml)"
.venv/bin/mypy
step "stubtest graspidx._core (python/graspidx/_core.pyi against the built extension)"
.venv/bin/python -m mypy.stubtest graspidx._core
step "mkdocs build --strict (the documentation site, warnings as errors, into site/)"
NO_MKDOCS_2_WARNING=1 .venv/bin/mkdocs build --strict --quiet --site-dir site
step "pytest $* (every README and docs snippet included: tests/test_snippets.py)"
.venv/bin/python -m pytest -q "$@"
step "build the portable wheel and the sdist into dist/ (scripts/build-wheel.sh: abi3," \
     "manylinux2014 through zig, stripped; a second release build, about 2 minutes)"
bash scripts/build-wheel.sh dist
step "smoke-test the wheel in fresh CPython 3.10 and 3.13 venvs, no compiler on PATH" \
     "(scripts/smoke-wheel.sh)"
GRASPIDX_SMOKE_REQUIRE=1 bash scripts/smoke-wheel.sh dist/graspidx-*.whl
step "all checks passed"
