#!/usr/bin/env bash
# Installs graspidx into ./.venv (building the Rust core) and plans the seed's peg-in-hole.
# Extra arguments go to `graspidx plan` (e.g. `bash scripts/run.sh --json`).
set -euo pipefail
cd "$(dirname "$0")/.."
step() { printf '\n== %s\n' "$*"; }
step "1/3 create the virtual environment ./.venv ($(python3 --version))"
python3 -m venv .venv
.venv/bin/pip install --quiet --upgrade pip
step "2/3 build and install graspidx: compiles the Rust core in release mode" \
     "(about 2 minutes on 2 cores the first time; pip shows a spinner)"
.venv/bin/pip install --progress-bar off .
step "3/3 graspidx plan $* (no task file: the seed's Fig. 6(a) peg-in-hole)"
.venv/bin/graspidx plan "$@"
