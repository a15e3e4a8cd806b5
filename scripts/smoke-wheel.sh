#!/usr/bin/env bash
# Smoke test of a built wheel: scripts/smoke-wheel.sh WHEEL
#
# For the oldest and the newest supported CPython (3.10 and 3.13, from pyenv; override with
# GRASPIDX_SMOKE_PYTHONS="3.10 3.11 ..."), creates a fresh venv in a temporary directory,
# pip-installs WHEEL there (numpy, matplotlib and tomli from PyPI, binary wheels only), and
# runs, from a directory outside the repository with a PATH that holds no compiler (the
# venv's bin and a directory of links to the few tools the steps need; cc, gcc, cargo and
# rustc are checked to be absent) and no PYTHONPATH: the import, graspidx --version,
# graspidx reproduce, graspidx plan (the default problem, and a copy of
# examples/box_three_fingers.toml with its plots), graspidx simulate (a 2 s run).
# Prints each step and stops at the first failure (exit status non-zero). Without pyenv it
# prints why and exits 0, skipping the test (GRASPIDX_SMOKE_REQUIRE=1: exits 1 instead).
set -euo pipefail

if [ "$#" -ne 1 ]; then
    echo "usage: $0 WHEEL" >&2
    exit 2
fi
if [ ! -f "$1" ]; then
    echo "error: no wheel at $1" >&2
    exit 2
fi
wheel="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
repo="$(cd "$(dirname "$0")/.." && pwd)"
versions="${GRASPIDX_SMOKE_PYTHONS:-3.10 3.13}"
task_example="$repo/examples/box_three_fingers.toml"

if ! command -v pyenv >/dev/null 2>&1; then
    if [ "${GRASPIDX_SMOKE_REQUIRE:-0}" = 1 ]; then
        echo "error: smoke-wheel: pyenv is not on PATH (needed for CPython $versions)" >&2
        exit 1
    fi
    echo "SKIPPED smoke-wheel: pyenv is not on PATH, so no CPython $versions to test" \
         "$(basename "$wheel") with (install pyenv and those versions to run it)" >&2
    exit 0
fi

work="$(mktemp -d "${TMPDIR:-/tmp}/graspidx-smoke.XXXXXX")"
trap 'rm -rf "$work"' EXIT
echo "== smoke-wheel: $(basename "$wheel") (work directory $work)"

# The tools a step may call besides the venv's own: links in $work/tools. No compiler.
mkdir "$work/tools"
for tool in sh bash env cat ls uname; do
    if path="$(command -v "$tool")"; then
        ln -s "$path" "$work/tools/$tool"
    fi
done

current="setup"
trap 'echo "FAILED smoke-wheel (CPython ${version:-?}): $current" >&2' ERR
step() {  # step DESCRIPTION COMMAND...: print, then run (set -e stops at a failure)
    current="$1"
    echo "-- $1"
    shift
    "$@"
}

for version in $versions; do
    prefix="$(pyenv prefix "$version" 2>/dev/null || true)"
    if [ -z "$prefix" ] || [ ! -x "$prefix/bin/python3" ]; then
        echo "error: smoke-wheel: pyenv has no CPython $version (pyenv install $version)" >&2
        exit 1
    fi
    base_python="$prefix/bin/python3"
    venv="$work/venv-$version"
    run="$work/run-$version"
    mkdir "$run"
    t_version=$SECONDS
    echo "== CPython $version ($base_python)"
    step "create a fresh venv: $venv" "$base_python" -m venv "$venv"
    # Only the venv and the tool links on PATH; nothing of the caller's Python environment.
    clean=(env -i "HOME=$HOME" "PATH=$venv/bin:$work/tools" "TMPDIR=$work"
           "LANG=C.UTF-8" "MPLBACKEND=Agg" "MPLCONFIGDIR=$run/mpl"
           "PIP_DISABLE_PIP_VERSION_CHECK=1")
    step "no compiler on the test PATH (cc, c++, gcc, clang, cargo, rustc, zig)" \
        "${clean[@]}" sh -c 'for t in cc c++ gcc clang cargo rustc zig; do
            if command -v "$t" >/dev/null 2>&1; then
                echo "error: $t is on the test PATH: $(command -v "$t")" >&2; exit 1
            fi
        done'
    step "pip install $(basename "$wheel") (dependencies from PyPI, binary wheels only)" \
        "${clean[@]}" python -m pip install --quiet --only-binary=:all: "$wheel"
    cp "$task_example" "$run/"
    cd "$run"
    step "import graspidx from outside the repository ($run)" \
        "${clean[@]}" python -c 'import sys, graspidx
print(graspidx.__version__, "from", graspidx.__file__)
assert "site-packages" in graspidx.__file__, "graspidx not imported from the venv"
assert sys.version_info >= (3, 10)'
    version_out="$("${clean[@]}" python -c 'import graspidx; print(graspidx.__version__)')"
    help_out="$("${clean[@]}" graspidx --help)"
    if grep -q -- '--version' <<<"$help_out"; then
        step "graspidx --version" "${clean[@]}" graspidx --version
        got="$("${clean[@]}" graspidx --version)"
        if [ "$got" != "graspidx $version_out" ]; then
            echo "error: graspidx --version printed '$got', expected 'graspidx $version_out'" >&2
            exit 1
        fi
    else
        echo "-- graspidx --version: not offered (graspidx --help lists no --version); skipped"
    fi
    step "graspidx reproduce (every published value)" "${clean[@]}" graspidx reproduce
    step "graspidx plan (the default problem)" "${clean[@]}" graspidx plan
    step "graspidx plan $(basename "$task_example") --plot plots" \
        "${clean[@]}" graspidx plan "$(basename "$task_example")" --plot plots
    for png in composite.png grasp.png radar.png; do
        if [ ! -s "plots/$png" ]; then
            echo "error: graspidx plan --plot wrote no plots/$png" >&2
            exit 1
        fi
    done
    echo "   plots: $(cd plots && ls | tr '\n' ' ')"
    step "graspidx simulate --duration 2" "${clean[@]}" graspidx simulate --duration 2
    cd "$work"
    echo "== CPython $version: ok ($((SECONDS - t_version)) s)"
done
echo "== smoke-wheel: $(basename "$wheel") passed on CPython $versions ($SECONDS s)"
