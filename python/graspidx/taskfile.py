"""Task files: a problem, a task and search options in TOML.

```toml
[problem]
samples = 11                  # an int for every finger, or one per region
uncertainty = "relative"      # or "absolute"

contact = "point_friction"    # or "frictionless", "soft_finger" (these need normals)

[[problem.regions]]           # one table per finger, in finger order
kind = "segment"              # the region kind (default "segment")
start = [-0.03, -0.07]        # metres, 2 (planar) or 3 (spatial) numbers
end = [-0.03, -0.03]
# normal = [1.0, 0.0]         # optional inward unit normal

# kind = "polyline": points = [[x, y], ...]
# kind = "patch": shape = "rectangle" | "disc", centre, u, v (half-axes), normal (optional)
# kind = "points": points = [[x, y, z], ...], normals = [[...], ...] (optional)

[task]
weights = [1.0, 1.5, 1.0, 1.0, 1.0]   # or: preset = "hybrid"
# measures = { epsilon_l1 = 1.0 }     # classical measures in the composite, with weights
# friction = 0.5                      # friction cones of the measures (graspidx.measures)
# cone_edges = 8
# torque_scale = 10.0                 # 1/m; default 1 / the farthest region point from O_o
# require_force_closure = true        # leave out candidates that are not force closure

[search]                      # optional
top = 5
keep = "best"                 # or "all"
```
Every malformed entry raises :class:`~graspidx.exceptions.TaskFileError` naming its key.
"""

from __future__ import annotations

import os
import reprlib
import tomllib
from dataclasses import dataclass, field
from typing import Any, Literal, overload

from .exceptions import GraspError, TaskFileError
from .problem import Patch, Points, Polyline, Problem, Region, Segment
from .tasks import Task

__all__ = ["TaskFile", "load", "loads", "dumps"]

_PROBLEM_KEYS = {"samples", "uncertainty", "contact", "regions"}
_REGION_KEYS = {
    "segment": {"kind", "start", "end", "normal", "samples"},
    "polyline": {"kind", "points", "samples"},
    "patch": {"kind", "shape", "centre", "u", "v", "normal", "samples"},
    "points": {"kind", "points", "normals", "samples"},
}
_TASK_KEYS = {"weights", "preset", "measures", "friction", "cone_edges", "torque_scale",
              "require_force_closure"}
_SEARCH_KEYS = {"top", "keep", "threads"}

_REPR = reprlib.Repr()
_REPR.maxlevel, _REPR.maxlist, _REPR.maxdict, _REPR.maxstring, _REPR.maxother = 3, 6, 6, 60, 60


def _show(value: Any) -> str:
    """A short repr of ``value`` for a message (bounded however large or deep it is)."""
    return _REPR.repr(value)


def parse_toml(text: str) -> dict[str, Any]:
    """``tomllib.loads`` with every failure a :class:`TaskFileError` (invalid TOML, and
    nesting too deep for the parser: tomllib recurses once per level)."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise TaskFileError(f"not valid TOML: {exc}") from exc
    except RecursionError:
        raise TaskFileError(
            "not a task file: arrays or inline tables nested too deeply"
        ) from None


def _search(s: dict[str, Any]) -> dict[str, Any]:
    """``[search]`` with its types checked (the values are checked where they are used):
    ``top`` and ``threads`` integers, ``keep`` a string."""
    out: dict[str, Any] = {}
    for key in ("top", "threads"):
        if key in s:
            v = s[key]
            if isinstance(v, bool) or not isinstance(v, int):
                raise TaskFileError(f"search.{key} must be an integer, got {_show(v)}")
            out[key] = v
    if "keep" in s:
        if not isinstance(s["keep"], str):
            raise TaskFileError(f'search.keep must be "best" or "all", got {_show(s["keep"])}')
        out["keep"] = s["keep"]
    return out


@dataclass
class TaskFile:
    """What a task file holds."""

    problem: Problem
    task: Task
    search: dict[str, Any] = field(default_factory=dict)


def _table(doc: dict, key: str, required: bool = True) -> dict:
    value = doc.get(key)
    if value is None:
        if required:
            raise TaskFileError(f"missing [{key}] table")
        return {}
    if not isinstance(value, dict):
        raise TaskFileError(f"{key} must be a table, got {type(value).__name__}")
    return value


def _unknown(table: dict, allowed: set[str], where: str) -> None:
    extra = sorted(set(table) - allowed)
    if extra:
        raise TaskFileError(
            f"{where}: unknown key{'s' if len(extra) > 1 else ''} {', '.join(extra)} "
            f"(allowed: {', '.join(sorted(allowed))})"
        )


def _numbers(value: Any, key: str) -> list[float]:
    if not isinstance(value, list) or not all(
        isinstance(v, (int, float)) and not isinstance(v, bool) for v in value
    ):
        raise TaskFileError(f"{key} must be a list of numbers, got {_show(value)}")
    return [float(v) for v in value]


@overload
def _vector(table: dict[str, Any], name: str, key: str,
            required: Literal[True] = ...) -> list[float]: ...
@overload
def _vector(table: dict[str, Any], name: str, key: str,
            required: bool) -> list[float] | None: ...
def _vector(table: dict[str, Any], name: str, key: str,
            required: bool = True) -> list[float] | None:
    if name not in table:
        if required:
            raise TaskFileError(f"{key}.{name} is missing")
        return None
    v = _numbers(table[name], f"{key}.{name}")
    if len(v) not in (2, 3):
        raise TaskFileError(f"{key}.{name} must have 2 or 3 numbers, got {len(v)}")
    return v


@overload
def _point_list(table: dict[str, Any], name: str, key: str,
                required: Literal[True] = ...) -> list[list[float]]: ...
@overload
def _point_list(table: dict[str, Any], name: str, key: str,
                required: bool) -> list[list[float]] | None: ...
def _point_list(table: dict[str, Any], name: str, key: str,
                required: bool = True) -> list[list[float]] | None:
    if name not in table:
        if required:
            raise TaskFileError(f"{key}.{name} is missing")
        return None
    value = table[name]
    if not isinstance(value, list) or not value:
        raise TaskFileError(f"{key}.{name} must be a non-empty list of points")
    return [_numbers(p, f"{key}.{name}[{j}]") for j, p in enumerate(value)]


def _region(i: int, table: Any) -> tuple[Region, int | None]:
    key = f"problem.regions[{i}]"
    if not isinstance(table, dict):
        raise TaskFileError(f"{key} must be a table")
    kind = table.get("kind", "segment")
    if not isinstance(kind, str) or kind not in _REGION_KEYS:
        raise TaskFileError(
            f"{key}.kind: unknown region kind {_show(kind)} (known: {', '.join(_REGION_KEYS)})"
        )
    _unknown(table, _REGION_KEYS[kind], key)
    n = table.get("samples")
    if n is not None and (isinstance(n, bool) or not isinstance(n, int)):
        raise TaskFileError(f"{key}.samples must be an integer, got {_show(n)}")
    try:
        if kind == "segment":
            region: Region = Segment(_vector(table, "start", key), _vector(table, "end", key),
                                     _vector(table, "normal", key, required=False))
        elif kind == "polyline":
            region = Polyline(_point_list(table, "points", key))
        elif kind == "patch":
            shape = table.get("shape", "rectangle")
            if shape not in ("rectangle", "disc"):
                raise TaskFileError(
                    f'{key}.shape must be "rectangle" or "disc", got {_show(shape)}'
                )
            region = Patch(_vector(table, "centre", key), _vector(table, "u", key),
                           _vector(table, "v", key), shape,
                           _vector(table, "normal", key, required=False))
        else:
            region = Points(_point_list(table, "points", key),
                            _point_list(table, "normals", key, required=False))
    except TaskFileError:
        raise
    except GraspError as exc:
        raise TaskFileError(f"{key}: {exc}") from exc
    return region, n


def _task_extras(t: dict) -> dict[str, Any]:
    """The classical-measure keys of ``[task]``, checked, as ``Task`` keyword arguments."""
    from .measures import MEASURE_NAMES

    out: dict[str, Any] = {}
    if "measures" in t:
        m = t["measures"]
        if not isinstance(m, dict):
            raise TaskFileError(
                f"task.measures must be a table of measure = weight, got {_show(m)}"
            )
        for name, w in m.items():
            if name not in MEASURE_NAMES:
                raise TaskFileError(
                    f"task.measures.{name}: unknown measure (known: {', '.join(MEASURE_NAMES)})"
                )
            if isinstance(w, bool) or not isinstance(w, (int, float)) or not w >= 0:
                raise TaskFileError(f"task.measures.{name} must be a number >= 0, got {_show(w)}")
        out["measures"] = {k: float(v) for k, v in m.items()}
    if "friction" in t:
        f = t["friction"]
        if isinstance(f, bool) or not isinstance(f, (int, float)) or not f >= 0:
            raise TaskFileError(f"task.friction must be a number >= 0, got {_show(f)}")
        out["friction"] = float(f)
    if "cone_edges" in t:
        k = t["cone_edges"]
        if isinstance(k, bool) or not isinstance(k, int) or k < 3:
            raise TaskFileError(f"task.cone_edges must be an integer >= 3, got {_show(k)}")
        out["cone_edges"] = k
    if "torque_scale" in t:
        s = t["torque_scale"]
        if isinstance(s, bool) or not isinstance(s, (int, float)) or not s > 0:
            raise TaskFileError(f"task.torque_scale must be a number > 0 (1/m), got {_show(s)}")
        out["torque_scale"] = float(s)
    if "require_force_closure" in t:
        r = t["require_force_closure"]
        if not isinstance(r, bool):
            raise TaskFileError(f"task.require_force_closure must be true or false, got {_show(r)}")
        out["require_force_closure"] = r
    return out


def from_dict(doc: dict) -> TaskFile:
    """A :class:`TaskFile` from parsed TOML."""
    _unknown(doc, {"problem", "task", "search"}, "top level")
    p = _table(doc, "problem")
    _unknown(p, _PROBLEM_KEYS, "[problem]")
    raw_regions = p.get("regions")
    if not isinstance(raw_regions, list) or not raw_regions:
        raise TaskFileError("problem.regions must be a list of [[problem.regions]] tables")
    parsed = [_region(i, r) for i, r in enumerate(raw_regions)]
    samples: Any = p.get("samples", 11)
    if isinstance(samples, bool) or not isinstance(samples, (int, list)):
        raise TaskFileError(f"problem.samples must be an integer or a list, got {_show(samples)}")
    if isinstance(samples, int):
        samples = [samples] * len(parsed)
    for i, (_, n) in enumerate(parsed):
        if n is not None:
            if i >= len(samples):
                break
            samples[i] = n
    uncertainty = p.get("uncertainty", "relative")
    contact = p.get("contact", "point_friction")
    try:
        problem = Problem([r for r, _ in parsed], samples=samples, uncertainty=uncertainty,
                          contact=contact)
    except GraspError as exc:
        raise TaskFileError(f"[problem]: {exc}") from exc

    t = _table(doc, "task", required=False)
    _unknown(t, _TASK_KEYS, "[task]")
    if "weights" in t and "preset" in t:
        raise TaskFileError("[task]: give weights or preset, not both")
    extras = _task_extras(t)
    try:
        if "weights" in t:
            task = Task(_numbers(t["weights"], "task.weights"), **extras)
        elif "preset" in t:
            if not isinstance(t["preset"], str):
                raise TaskFileError(f"task.preset must be a string, got {_show(t['preset'])}")
            task = Task.preset(t["preset"])
        else:
            task = Task.preset("equal")
    except TaskFileError:
        raise
    except GraspError as exc:
        key = "task.weights" if "weights" in t else "task.preset"
        raise TaskFileError(f"{key}: {exc}") from exc
    if extras and "weights" not in t:
        try:
            task = Task(task.weights, name=task.name, **extras)
        except GraspError as exc:
            raise TaskFileError(f"[task]: {exc}") from exc

    s = _table(doc, "search", required=False)
    _unknown(s, _SEARCH_KEYS, "[search]")
    return TaskFile(problem=problem, task=task, search=_search(s))


def loads(text: str) -> TaskFile:
    """Parses a task file's text."""
    return from_dict(parse_toml(text))


def read_text(path: str | os.PathLike) -> str:
    """A task file's text (the ``plan`` and the ``simulate`` files alike); an unreadable or
    non-UTF-8 file is a :class:`TaskFileError` naming it."""
    try:
        with open(path, "rb") as fh:
            return fh.read().decode("utf-8")
    except OSError as exc:
        raise TaskFileError(f"cannot read task file {os.fspath(path)!r}: {exc.strerror}") from exc
    except UnicodeDecodeError as exc:
        raise TaskFileError(f"task file {os.fspath(path)!r} is not UTF-8") from exc


def load(path: str | os.PathLike) -> TaskFile:
    """Reads a task file."""
    text = read_text(path)
    try:
        return loads(text)
    except TaskFileError as exc:
        raise TaskFileError(f"{os.fspath(path)}: {exc}") from exc


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(f"cannot write {v!r} to TOML")


def dumps(problem: Problem, task: Task, search: dict[str, Any] | None = None) -> str:
    """The task-file text of a problem and a task (round-trips through :func:`loads`)."""
    p = problem.to_dict()
    lines = ["[problem]", f"samples = {_toml_value(p['samples'])}",
             f"uncertainty = {_toml_value(p['uncertainty'])}",
             f"contact = {_toml_value(p['contact'])}", ""]
    for r in p["regions"]:
        lines.append("[[problem.regions]]")
        lines.extend(f"{k} = {_toml_value(v)}" for k, v in r.items())
        lines.append("")
    lines.append("[task]")
    lines.extend(f"{k} = {_toml_value(v)}" for k, v in task.to_dict().items())
    if search:
        lines += ["", "[search]"]
        lines.extend(f"{k} = {_toml_value(v)}" for k, v in search.items())
    return "\n".join(lines) + "\n"
