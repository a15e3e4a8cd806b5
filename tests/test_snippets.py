"""Every code block of the README and the documentation runs, so none can rot.

Each fenced block of ``README.md``, ``CONTRIBUTING.md`` and ``docs/**/*.md`` is one test:

- ``python``: run as a script (``python snippet.py``) in a fresh interpreter, so every block
  carries its own imports;
- ``bash`` / ``sh``: run with ``bash -euo pipefail`` (the ``graspidx`` command and
  ``python`` of this environment first on ``PATH``);
- ``toml``: parsed; a block with a ``[problem]`` table must load as a task file.

Blocks run in a fresh temporary directory holding links to ``examples/`` and ``benches/``,
so paths read as they do from the repository root and files the blocks write land there.
Text blocks (no language, ``text``) are output and are not run.

A block that cannot run here (it needs a cluster, installs packages, or is one of the
README's two commands, which CI runs itself) is preceded by a line
``<!-- snippet: no-run REASON -->``: it is still compiled (``python``) or syntax-checked
(``bash -n``), every ``python PATH.py`` it names must exist and every ``graspidx SUB``
must be a sub-command. The reason is required, and :data:`NO_RUN_LIMIT` caps how many
blocks may carry the marker.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import tomllib
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PAGES = sorted(
    [ROOT / "README.md", ROOT / "CONTRIBUTING.md"]
    + [p for p in (ROOT / "docs").rglob("*.md") if "_build" not in p.parts]
)
RUN = {"python", "bash", "sh", "toml"}
TEXT = {"", "text", "console-output"}
NO_RUN = re.compile(r"^<!-- snippet: no-run (?P<reason>\S.*\S) -->$")
#: At most this many blocks may be marked ``no-run``.
NO_RUN_LIMIT = 12
FENCE = re.compile(r"^(?P<indent> *)```(?P<lang>[\w-]*)\s*$")
TIMEOUT = 600


@dataclass(frozen=True)
class Block:
    page: Path
    line: int
    lang: str
    code: str
    no_run: str | None

    @property
    def id(self) -> str:
        return f"{self.page.relative_to(ROOT)}:{self.line}"


def blocks(page: Path) -> list[Block]:
    lines = page.read_text().split("\n")
    out: list[Block] = []
    i = 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m:
            i += 1
            continue
        start, lang, indent = i, m["lang"], m["indent"]
        j = i + 1
        while j < len(lines) and lines[j].strip() != "```":
            j += 1
        assert j < len(lines), f"{page}:{start + 1}: unclosed code block"
        body = [ln[len(indent):] if ln.startswith(indent) else ln for ln in lines[i + 1:j]]
        prev = next((lines[k].strip() for k in range(start - 1, -1, -1) if lines[k].strip()),
                    "")
        marker = NO_RUN.match(prev)
        out.append(Block(page, start + 1, lang, "\n".join(body) + "\n",
                         marker["reason"] if marker else None))
        i = j + 1
    return out


ALL = [b for p in PAGES if p.exists() for b in blocks(p)]
RUNNABLE = [b for b in ALL if b.lang in RUN]


def test_every_block_has_a_known_language():
    unknown = [f"{b.id} ```{b.lang}" for b in ALL if b.lang not in RUN | TEXT]
    assert not unknown, "blocks the snippet runner does not know: " + ", ".join(unknown)
    assert len(RUNNABLE) >= 30  # the collector found the pages' blocks


def test_no_run_markers_are_few_and_give_a_reason():
    marked = [b for b in ALL if b.no_run]
    assert len(marked) <= NO_RUN_LIMIT, [b.id for b in marked]
    for b in marked:
        assert b.lang in RUN, f"{b.id}: a no-run marker on a text block"
        assert len(b.no_run or "") > 10, f"{b.id}: say why the block cannot run"


def _workdir(tmp_path: Path) -> Path:
    for name in ("examples", "benches"):
        (tmp_path / name).symlink_to(ROOT / name)
    return tmp_path


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    env["MPLBACKEND"] = "Agg"
    env.setdefault("GRASPIDX_THREADS", "2")
    return env


def subcommands() -> set[str]:
    """The ``graspidx`` sub-commands, as the parser registers them."""
    from graspidx.cli import build_parser

    parser = build_parser()
    action = next(a for a in parser._actions if a.dest == "command")
    return set(action.choices)  # type: ignore[arg-type]


def _check_static(block: Block, tmp: Path) -> None:
    if block.lang == "python":
        compile(block.code, block.id, "exec")
        return
    if block.lang == "toml":
        tomllib.loads(block.code)
        return
    script = tmp / "snippet.sh"
    script.write_text(block.code)
    out = subprocess.run(["bash", "-n", str(script)], capture_output=True, text=True)
    assert out.returncode == 0, f"{block.id}: {out.stderr}"
    for path in re.findall(r"\bpython3?\s+(\S+\.py)\b", block.code):
        assert (ROOT / path).exists(), f"{block.id}: {path} does not exist"
    subs = subcommands()
    code = "\n".join(ln.split("#")[0] for ln in block.code.splitlines())  # not comments
    for sub in re.findall(r"(?:^|[\s;&|(])graspidx\s+([a-z][\w-]*)", code):
        assert sub in subs, f"{block.id}: graspidx {sub} is not a sub-command"


@pytest.mark.parametrize("block", RUNNABLE, ids=lambda b: b.id)
def test_snippet(block: Block, tmp_path: Path) -> None:
    work = _workdir(tmp_path)
    if block.no_run:
        _check_static(block, work)
        return
    if block.lang == "toml":
        doc = tomllib.loads(block.code)
        if "problem" in doc:
            from graspidx.problem import taskfile

            taskfile.loads(block.code, base=ROOT / "examples")
        return
    if block.lang == "python":
        (work / "snippet.py").write_text(block.code)
        cmd = [sys.executable, "snippet.py"]
    else:
        (work / "snippet.sh").write_text(block.code)
        cmd = ["bash", "-euo", "pipefail", "snippet.sh"]
    out = subprocess.run(cmd, cwd=work, env=_env(), capture_output=True, text=True,
                         timeout=TIMEOUT)
    assert out.returncode == 0, (
        f"{block.id} ({block.lang}) exited {out.returncode}\n--- stdout\n{out.stdout[-3000:]}"
        f"\n--- stderr\n{out.stderr[-3000:]}"
    )
