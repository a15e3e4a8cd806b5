"""The import graph of the Python package: no cycles, and every import goes down the layers.

Every module under ``python/graspidx`` is parsed with :mod:`ast` (nothing is imported), and
every import of another graspidx module is collected: module level and function level alike,
but not those under ``if TYPE_CHECKING:`` (they never run). ``from . import name`` is an
import of the submodule ``graspidx.name`` when there is one, else of the package
``graspidx`` itself (its ``__init__``: ``plan``, ``evaluate``, ...).
"""

from __future__ import annotations

import ast
import re
from collections.abc import Iterator
from pathlib import Path

import pytest

PACKAGE = "graspidx"
ROOT = Path(__file__).resolve().parent.parent / "python" / PACKAGE
ARCHITECTURE = Path(__file__).resolve().parent.parent / "docs" / "architecture.md"

#: The layers, lowest first: a module may import only modules of strictly lower layers.
#: Names are relative to the package ("" is ``graspidx/__init__``).
LAYERS: list[tuple[str, ...]] = [
    ("exceptions",),
    ("_core",),  # the native module (only its stub, _core.pyi, is in the tree)
    ("progress", "_names", "_checks", "_stats", "_moved"),
    ("problem.regions", "problem.tasks"),
    ("problem", "problem.mesh"),
    ("planning.results",),
    ("scenarios",),
    ("measures", "execution.objects", "execution.forces"),
    ("problem.taskfile", "planning.local", "execution.scene"),
    ("planning.distributed", "emulator.hand"),
    ("planning.planner", "emulator", "execution.run"),
    ("planning", "execution.compare", "execution.crosscheck"),
    ("execution", "emulator.files", "emulator.ranking"),
    # The package: the public names of every layer below.
    ("",),
    ("reproduce",),
    ("plotting._common", "plotting._spatial"),
    ("plotting.grasp", "plotting.html", "plotting.indices", "plotting.emulator",
     "plotting.execution"),
    ("plotting.report",),
    ("plotting",),
    ("cli._common",),
    ("cli.plan", "cli.plan_many", "cli.reproduce", "cli.simulate", "cli.execute"),
    ("cli",),
    ("__main__", "cli.__main__"),
]

#: Known upward imports, each ``(importer, imported): names`` (none today; each one listed
#: is checked to still exist, so a fixed one must be taken off the list).
KNOWN_UPWARD: dict[tuple[str, str], frozenset[str]] = {}


def _module_name(path: Path, root: Path) -> str:
    parts = list(path.relative_to(root.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _modules(root: Path) -> dict[str, Path]:
    mods = {_module_name(p, root): p for p in sorted(root.rglob("*.py"))}
    for stub in root.rglob("*.pyi"):  # native modules, known by their stubs
        mods.setdefault(_module_name(stub, root), stub)
    return mods


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _runtime_imports(node: ast.AST) -> Iterator[ast.Import | ast.ImportFrom]:
    """Every import statement under ``node`` except those only under ``if TYPE_CHECKING:``."""
    if isinstance(node, ast.If) and _is_type_checking(node.test):
        for child in node.orelse:
            yield from _runtime_imports(child)
        return
    if isinstance(node, (ast.Import, ast.ImportFrom)):
        yield node
    for child in ast.iter_child_nodes(node):
        yield from _runtime_imports(child)


def _resolve(importer: str, is_package: bool, node: ast.Import | ast.ImportFrom,
             modules: dict[str, Path]) -> Iterator[tuple[str, str | None]]:
    """``(imported module, name imported from it or None)`` for the graspidx modules that
    ``node`` imports."""
    if isinstance(node, ast.Import):
        for alias in node.names:
            if alias.name == PACKAGE or alias.name.startswith(PACKAGE + "."):
                yield alias.name, None
        return
    if node.level:
        base = importer.split(".") if is_package else importer.split(".")[:-1]
        base = base[: len(base) - (node.level - 1)]
        target = ".".join(base + ([node.module] if node.module else []))
    else:
        target = node.module or ""
    if target != PACKAGE and not target.startswith(PACKAGE + "."):
        return
    for alias in node.names:
        sub = f"{target}.{alias.name}"
        if sub in modules:
            yield sub, None
        else:
            yield target, alias.name


def import_graph(root: Path = ROOT) -> dict[tuple[str, str], set[str | None]]:
    """``(importer, imported) -> names`` for every runtime import between graspidx modules."""
    modules = _modules(root)
    edges: dict[tuple[str, str], set[str | None]] = {}
    for name, path in modules.items():
        if path.suffix != ".py":
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        is_package = path.name == "__init__.py"
        for node in _runtime_imports(tree):
            for target, imported in _resolve(name, is_package, node, modules):
                if target != name:
                    edges.setdefault((name, target), set()).add(imported)
    return edges


def find_cycle(edges: dict[tuple[str, str], set[str | None]]) -> list[str] | None:
    """A cycle of the graph as ``[a, b, ..., a]``, or None."""
    succ: dict[str, list[str]] = {}
    for a, b in sorted(edges):
        succ.setdefault(a, []).append(b)
    state: dict[str, int] = {}  # 1: on the stack, 2: done
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in succ.get(node, []):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt):] + [nxt]
            if nxt not in state:
                found = visit(nxt)
                if found:
                    return found
        stack.pop()
        state[node] = 2
        return None

    for start in sorted(succ):
        if start not in state:
            found = visit(start)
            if found:
                return found
    return None


def _layer_of() -> dict[str, int]:
    return {(f"{PACKAGE}.{m}" if m else PACKAGE): i for i, layer in enumerate(LAYERS)
            for m in layer}


def _without_known(edges: dict[tuple[str, str], set[str | None]]
                   ) -> dict[tuple[str, str], set[str | None]]:
    out = {}
    for key, names in edges.items():
        rest = names - KNOWN_UPWARD.get(key, frozenset())
        if rest:
            out[key] = rest
    return out


def _fmt(edge: tuple[str, str], names: set[str | None]) -> str:
    named = sorted(n for n in names if n is not None)
    return f"{edge[0]} -> {edge[1]}" + (f" ({', '.join(named)})" if named else "")


def test_every_module_has_a_layer() -> None:
    layer = _layer_of()
    missing = sorted(set(_modules(ROOT)) - set(layer))
    assert not missing, f"modules with no place in LAYERS (add them): {missing}"
    gone = sorted(set(layer) - set(_modules(ROOT)))
    assert not gone, f"LAYERS names modules that do not exist: {gone}"


def test_no_import_cycle() -> None:
    cycle = find_cycle(_without_known(import_graph()))
    assert cycle is None, "import cycle: " + " -> ".join(cycle or [])


def test_imports_go_down_the_layers() -> None:
    layer = _layer_of()
    upward = [
        _fmt(edge, names) for edge, names in sorted(_without_known(import_graph()).items())
        if layer[edge[1]] >= layer[edge[0]]
    ]
    assert not upward, "imports that do not go down the layers:\n  " + "\n  ".join(upward)


def test_known_upward_imports_still_exist() -> None:
    edges = import_graph()
    for edge, names in KNOWN_UPWARD.items():
        assert names <= edges.get(edge, set()), (
            f"{_fmt(edge, set(names))} is gone: take it off KNOWN_UPWARD"
        )


def documented_layers(text: str) -> list[tuple[str, ...]]:
    """The layers of the Python table (``| layer | modules | job |``) of architecture.md: one
    row per layer, numbered from 0, each module in backticks (``graspidx`` is the package)."""
    lines = text.splitlines()
    start = lines.index("| layer | modules | job |") + 2
    layers: list[tuple[str, ...]] = []
    for line in lines[start:]:
        if not line.startswith("|"):
            break
        number, modules = (cell.strip() for cell in line.strip("|").split("|")[:2])
        assert number == str(len(layers)), f"architecture.md: layer {number!r} out of order"
        names = re.findall(r"`([^`]+)`", modules)
        layers.append(tuple("" if n == PACKAGE else n for n in names))
    return layers


def test_the_documented_layers_are_the_checked_ones() -> None:
    """docs/architecture.md's Python table lists LAYERS, layer by layer."""
    documented = documented_layers(ARCHITECTURE.read_text(encoding="utf-8"))
    assert [set(layer) for layer in documented] == [set(layer) for layer in LAYERS], (
        "docs/architecture.md's Python table and LAYERS disagree"
    )


def test_the_table_is_read_row_by_row() -> None:
    """A module moved in the table, or a row skipped, is seen."""
    head = "| layer | modules | job |\n|---|---|---|\n"
    table = head + "| 0 | `exceptions` | x |\n| 1 | `_core`, `graspidx` | y |\n\nafter\n"
    assert documented_layers(table) == [("exceptions",), ("_core", "")]
    with pytest.raises(AssertionError, match="out of order"):
        documented_layers(head + "| 0 | `exceptions` | x |\n| 2 | `_core` | y |\n")


def test_the_checks_catch_a_planted_cycle(tmp_path: Path) -> None:
    """The graph sees function-level imports, skips TYPE_CHECKING ones, and finds cycles."""
    pkg = tmp_path / PACKAGE
    pkg.mkdir()
    (pkg / "__init__.py").write_text("from .a import f\n")
    (pkg / "a.py").write_text(
        "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from .c import C\n"
        "def f():\n    from .b import g\n    return g()\n"
    )
    (pkg / "b.py").write_text("from . import a\n")
    (pkg / "c.py").write_text("from .a import f\n")
    edges = import_graph(pkg)
    assert (f"{PACKAGE}.a", f"{PACKAGE}.c") not in edges
    assert find_cycle(edges) == [f"{PACKAGE}.a", f"{PACKAGE}.b", f"{PACKAGE}.a"]
    (pkg / "b.py").write_text("from . import f\n")
    assert find_cycle(import_graph(pkg)) == [PACKAGE, f"{PACKAGE}.a", f"{PACKAGE}.b", PACKAGE]


@pytest.mark.parametrize("edge", sorted(KNOWN_UPWARD))
def test_known_upward_imports_are_function_level(edge: tuple[str, str]) -> None:
    """A known exception may not spread to module level (that would be an import-time cycle)."""
    importer, imported = edge
    path = _modules(ROOT)[importer]
    tree = ast.parse(path.read_text(encoding="utf-8"))
    modules = _modules(ROOT)
    for node in tree.body:
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            for target, name in _resolve(importer, path.name == "__init__.py", node, modules):
                assert not (target == imported and name in KNOWN_UPWARD[edge]), (
                    f"{importer} imports {imported} at module level"
                )
