#!/usr/bin/env bash
# Installs graspidx into ./.venv (building the Rust core) and plans the seed's peg-in-hole.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m venv .venv
.venv/bin/pip install --quiet --upgrade pip
.venv/bin/pip install --quiet .
.venv/bin/graspidx plan "$@"
