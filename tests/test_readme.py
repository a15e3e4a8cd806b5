"""The README keeps its promises: at most ~200 lines, the two commands a newcomer runs (CI
runs the second exactly), links that resolve, no placeholder URLs in the package metadata."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
README = (ROOT / "README.md").read_text()


def test_readme_is_short():
    assert len(README.splitlines()) <= 200


def test_the_two_commands_are_the_scripts_and_ci_runs_the_test_command():
    block = README.split("## The two commands", 1)[1].split("```bash\n", 1)[1].split("```")[0]
    commands = [ln.split("#")[0].strip() for ln in block.splitlines() if ln.strip()]
    assert commands == ["bash scripts/run.sh", "bash scripts/test.sh"]
    ci = (ROOT / ".ci" / "run").read_text()
    assert "exec bash scripts/test.sh" in ci
    run = (ROOT / "scripts" / "run.sh").read_text()
    assert run.rstrip().endswith('.venv/bin/graspidx plan "$@"')
    test = (ROOT / "scripts" / "test.sh").read_text()
    assert 'pytest -q "$@"' in test  # the test command passes its arguments to pytest


def test_relative_links_resolve():
    for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", README):
        if "://" in target:
            continue
        assert (ROOT / target).exists(), f"README links to missing {target}"


def test_no_placeholder_urls():
    for name in ("README.md", "pyproject.toml", "Cargo.toml"):
        text = (ROOT / name).read_text()
        assert "example.invalid" not in text and "example.com" not in text, name
