"""The reference pages name what the code accepts: every task-file key the reader allows
appears in docs/reference/task-file.md, every sub-command in docs/reference/cli.md."""

from __future__ import annotations

from pathlib import Path

from graspidx.emulator import files as simfile
from graspidx.problem import taskfile
from test_snippets import subcommands

DOCS = Path(__file__).resolve().parent.parent / "docs" / "reference"


def _named(page: str) -> str:
    return (DOCS / page).read_text()


def test_task_file_reference_names_every_key():
    text = _named("task-file.md")
    keys = (set(taskfile._PROBLEM_KEYS) | set(taskfile._OBJECT_KEYS)
            | set(taskfile._TASK_KEYS) | set(taskfile._SEARCH_KEYS)
            | set(simfile._SIM_KEYS) | set(simfile._HAND_KEYS))
    for allowed in taskfile._REGION_KEYS.values():
        keys |= set(allowed)
    missing = sorted(k for k in keys if f"`{k}`" not in text)
    assert not missing, f"docs/reference/task-file.md does not name {missing}"
    kinds = sorted(k for k in taskfile._REGION_KEYS if f'`"{k}"`' not in text)
    assert not kinds, f"docs/reference/task-file.md does not name the region kinds {kinds}"


def test_cli_reference_covers_every_sub_command():
    text = _named("cli.md")
    missing = sorted(s for s in subcommands() if f"<!-- cli-help: {s} -->" not in text)
    assert not missing, f"docs/reference/cli.md has no help block for {missing}"
