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

# Every region kind of graspidx.problem.regions.REGION_KINDS, by its parameters
# (docs/reference/task-file.md lists them), e.g.
# kind = "polyline": points = [[x, y], ...]
# kind = "patch": shape = "rectangle" | "disc", centre, u, v (half-axes), normal (optional)
# kind = "points": points = [[x, y, z], ...], normals = [[...], ...] (optional),
#                 centre = [x, y, z] and half_extent (optional, together: the uncertainty
#                 index's reference; else the centroid and the largest distance from it)
# With an [object] mesh (below), regions on the mesh (docs/meshes.md):
# kind = "mesh_patch": centre = [x, y, z], radius, samples (points), seed
# kind = "mesh_faces": normal = [x, y, z], angle (degrees, default 10), samples, seed
# kind = "mesh_section": origin, normal (the plane; default [0, 0, 0], [0, 0, 1]), outline
#                        (0: the largest), start, end (arc-length fractions): a planar polyline

# [object]                    # optional: the object as a mesh
# mesh = "mug.stl"            # STL, OBJ or PLY, relative to the task file
# scale = 1.0                 # e.g. 0.001 for a file in millimetres
# origin = "centroid"         # or "bbox", "file", [x, y, z] (file axes, metres)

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
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Literal, overload

# The one place graspidx imports TOML: the standard library's tomllib from 3.11, its
# backport tomli (a dependency on 3.10) before; other modules use parse_toml below.
if sys.version_info >= (3, 11):
    import tomllib
else:
    import tomli as tomllib

from ..exceptions import GraspError, InvalidArgumentError, MissingDependencyError, TaskFileError
from .mesh import ORIGINS, Mesh
from .regions import REGION_KINDS, Problem, Region, region_from_params
from .tasks import Task

__all__ = ["TaskFile", "load", "loads", "dumps"]

_PROBLEM_KEYS = {"samples", "uncertainty", "contact", "regions"}
_OBJECT_KEYS = {"mesh", "scale", "origin"}
#: Points per mesh region when neither the region nor [problem] gives ``samples``.
DEFAULT_SAMPLES = 11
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
    #: The ``[object]`` mesh, if the file has one.
    mesh: Mesh | None = None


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


def _number(table: dict[str, Any], name: str, key: str, default: float | None = None,
            low: float | None = None, high: float | None = None, positive: bool = False) -> float:
    """``table[name]`` as a number (``default`` when absent; missing when that is None), in
    ``[low, high]`` or ``> 0``."""
    if name not in table:
        if default is None:
            raise TaskFileError(f"{key}.{name} is missing")
        return default
    v = table[name]
    ok = isinstance(v, (int, float)) and not isinstance(v, bool)
    if ok and positive:
        ok = v > 0 and v != float("inf")
    if ok and low is not None and high is not None:
        ok = low <= v <= high
    if not ok:
        want = ("a number > 0" if positive else f"a number in [{low:g}, {high:g}]"
                if low is not None and high is not None else "a number")
        raise TaskFileError(f"{key}.{name} must be {want}, got {_show(v)}")
    return float(v)


def _integer(table: dict[str, Any], name: str, key: str, default: int) -> int:
    """``table[name]`` as an integer >= 0 (``default`` when absent)."""
    v = table.get(name, default)
    if isinstance(v, bool) or not isinstance(v, int) or v < 0:
        raise TaskFileError(f"{key}.{name} must be an integer >= 0, got {_show(v)}")
    return v


def _vector3(table: dict[str, Any], name: str, key: str,
             default: list[float] | None = None) -> list[float]:
    if name not in table and default is not None:
        return default
    v = _vector(table, name, key)
    if len(v) != 3:
        raise TaskFileError(f"{key}.{name} must have 3 numbers, got {len(v)}")
    return v


def _object(doc: dict[str, Any], base: str | None) -> Mesh | None:
    """The ``[object]`` table's mesh (None without one); ``base``: the directory relative
    mesh paths are in (None: the current directory)."""
    t = _table(doc, "object", required=False)
    _unknown(t, _OBJECT_KEYS, "[object]")
    if not t:
        return None
    name = t.get("mesh")
    if name is None:
        raise TaskFileError("object.mesh is missing")
    if not isinstance(name, str) or not name:
        raise TaskFileError(f"object.mesh must be a file name (a string), got {_show(name)}")
    scale = _number(t, "scale", "object", default=1.0, positive=True)
    origin: Any = t.get("origin", "centroid")
    if isinstance(origin, str):
        if origin not in ORIGINS:
            raise TaskFileError(
                f'object.origin must be "centroid", "bbox", "file" or 3 numbers, got '
                f"{_show(origin)}"
            )
    else:
        origin = _vector3(t, "origin", "object")
    path = name if base is None or os.path.isabs(name) else os.path.join(base, name)
    try:
        return Mesh.load(path, scale=scale, origin=origin)
    except MissingDependencyError:
        raise
    except GraspError as exc:
        raise TaskFileError(f"object.mesh: {exc}") from exc


def _mesh_patch(table: dict[str, Any], key: str, mesh: Mesh, n: int) -> Region:
    """A ``mesh_patch`` region: :meth:`Mesh.patch`."""
    centre = _vector3(table, "centre", key)
    radius = _number(table, "radius", key, positive=True)
    return mesh.patch(centre, radius, n, seed=_integer(table, "seed", key, 0))


def _mesh_faces(table: dict[str, Any], key: str, mesh: Mesh, n: int) -> Region:
    """A ``mesh_faces`` region: :meth:`Mesh.faces_region` of the faces facing ``normal``."""
    normal = _vector3(table, "normal", key)
    angle = _number(table, "angle", key, default=10.0, low=0.0, high=180.0)
    mask = mesh.facing(normal, angle)
    if not mask.any():
        raise TaskFileError(
            f"{key}: no face's outward normal is within {angle:g} degrees of {normal}"
        )
    seed = _integer(table, "seed", key, 0)
    region = mesh.faces_region(mask, n, seed=seed)
    region.made_on = (mesh, {"kind": "mesh_faces", "normal": normal, "angle": angle,
                             "samples": n, "seed": seed})
    return region


def _mesh_section(table: dict[str, Any], key: str, mesh: Mesh, n: int) -> Region:
    """A ``mesh_section`` region: part of an outline of a plane section (``n`` unused: a
    section's samples are its finger's)."""
    origin = _vector3(table, "origin", key, [0.0, 0.0, 0.0])
    normal = _vector3(table, "normal", key, [0.0, 0.0, 1.0])
    start = _number(table, "start", key, default=0.0, low=0.0, high=1.0)
    end = _number(table, "end", key, default=1.0, low=0.0, high=1.0)
    if start == end:
        raise TaskFileError(f"{key}.end must differ from {key}.start, got {end} for both")
    outlines = mesh.section(origin, normal)
    if not outlines:
        raise TaskFileError(f"{key}: the plane through {origin} with normal {normal} does not "
                            "cut the mesh")
    which = _integer(table, "outline", key, 0)
    if which >= len(outlines):
        raise TaskFileError(
            f"{key}.outline must be below {len(outlines)} (the section has {len(outlines)} "
            f"outline{'s' if len(outlines) > 1 else ''}), got {which}"
        )
    return outlines[which].part(start, end)


def _parameters(kind: str, table: dict[str, Any], key: str) -> dict[str, Any]:
    """The parameters of a region of the core's ``kind`` in ``table``, each read by its type
    in the registry (the values are checked by the core)."""
    out: dict[str, Any] = {}
    for p in REGION_KINDS[kind]["parameters"]:
        name, shape = p["name"], p["shape"]
        if name not in table:
            if p["required"]:
                raise TaskFileError(f"{key}.{name} is missing")
            continue
        if p["with"] is not None and p["with"] not in table:
            raise TaskFileError(f"{key}.{p['with']} is missing (it goes with {name})")
        if shape == "point":
            out[name] = _vector(table, name, key)
        elif shape == "points":
            out[name] = _point_list(table, name, key)
        elif shape in ("number", "positive"):
            out[name] = _number(table, name, key, positive=shape == "positive")
        elif shape == "count":
            out[name] = _integer(table, name, key, 0)
        else:
            choices = p["choices"]
            if table[name] not in choices:
                want = " or ".join(f'"{c}"' for c in choices)
                raise TaskFileError(f"{key}.{name} must be {want}, got {_show(table[name])}")
            out[name] = table[name]
    return out


#: The regions made on the ``[object]`` mesh (docs/meshes.md): their keys besides ``kind``
#: and how each is made, ``(table, key, mesh, samples) -> region``.
_MESH_KINDS: dict[str, tuple[set[str], Callable[[dict[str, Any], str, Mesh, int], Region]]] = {
    "mesh_patch": ({"centre", "radius", "samples", "seed"}, _mesh_patch),
    "mesh_faces": ({"normal", "angle", "samples", "seed"}, _mesh_faces),
    "mesh_section": ({"origin", "normal", "outline", "start", "end", "samples"}, _mesh_section),
}
#: The one table of the region kinds a task file names, and their keys: the core's (their
#: registry parameters, :data:`~graspidx.problem.regions.REGION_KINDS`) and the mesh regions.
_REGION_KEYS = {
    **{kind: {"kind", "samples", *(p["name"] for p in info["parameters"])}
       for kind, info in REGION_KINDS.items()},
    **{kind: {"kind", *keys} for kind, (keys, _) in _MESH_KINDS.items()},
}


def _region(i: int, table: Any, mesh: Mesh | None = None,
            default_n: int = DEFAULT_SAMPLES) -> tuple[Region, int | None]:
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
    if kind in _MESH_KINDS and mesh is None:
        raise TaskFileError(f"{key}.kind: a {kind} region needs an [object] mesh")
    try:
        if kind in _MESH_KINDS:
            assert mesh is not None
            count = default_n if n is None or kind == "mesh_section" else n
            region: Region = _MESH_KINDS[kind][1](table, key, mesh, count)
        else:
            region = region_from_params(kind, _parameters(kind, table, key))
    except TaskFileError:
        raise
    except GraspError as exc:
        raise TaskFileError(f"{key}: {exc}") from exc
    return region, n


def _task_extras(t: dict) -> dict[str, Any]:
    """The classical-measure keys of ``[task]``, checked, as ``Task`` keyword arguments."""
    from ..measures import MEASURE_NAMES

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


def _default_count(samples: Any, i: int) -> int:
    """The points of mesh region ``i`` when it gives no ``samples``: [problem] ``samples``
    (its entry ``i`` for a list)."""
    if isinstance(samples, list):
        samples = samples[i] if i < len(samples) else DEFAULT_SAMPLES
    if isinstance(samples, bool) or not isinstance(samples, int):
        return DEFAULT_SAMPLES
    return samples


def from_dict(doc: dict, base: str | os.PathLike | None = None) -> TaskFile:
    """A :class:`TaskFile` from parsed TOML; ``base`` is the directory an ``[object]`` mesh
    path is relative to (default: the current directory)."""
    _unknown(doc, {"problem", "task", "search", "object"}, "top level")
    p = _table(doc, "problem")
    _unknown(p, _PROBLEM_KEYS, "[problem]")
    raw_regions = p.get("regions")
    if not isinstance(raw_regions, list) or not raw_regions:
        raise TaskFileError("problem.regions must be a list of [[problem.regions]] tables")
    samples: Any = p.get("samples", 11)
    mesh = _object(doc, None if base is None else os.fspath(base))
    parsed = [_region(i, r, mesh, _default_count(samples, i)) for i, r in enumerate(raw_regions)]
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
    return TaskFile(problem=problem, task=task, search=_search(s), mesh=mesh)


def loads(text: str, base: str | os.PathLike | None = None) -> TaskFile:
    """Parses a task file's text (``base``: as :func:`from_dict`)."""
    return from_dict(parse_toml(text), base)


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
        return loads(text, os.path.dirname(os.path.abspath(path)))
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


def _shared_mesh(problem: Problem) -> Mesh | None:
    """The mesh the problem's mesh regions were made on, if they share one read from a file."""
    meshes = {id(r.made_on[0]): r.made_on[0] for r in problem.regions if r.made_on is not None}
    if len(meshes) != 1:
        return None
    (mesh,) = meshes.values()
    return mesh if mesh.source is not None else None


def _object_lines(mesh: Mesh, base: str | os.PathLike | None) -> list[str]:
    """The ``[object]`` table of ``mesh``: its file relative to ``base``, else absolute."""
    if mesh.source is None:
        raise InvalidArgumentError(
            "dumps: the mesh was not read from a file (Mesh.load), so a task file cannot name it"
        )
    path = os.path.abspath(mesh.source)
    if base is not None:
        path = os.path.relpath(path, os.path.abspath(base))
    return ["[object]", f"mesh = {_toml_value(path)}", f"scale = {_toml_value(mesh.scale)}",
            f"origin = {_toml_value(mesh.origin)}", ""]


def dumps(problem: Problem, task: Task, search: dict[str, Any] | None = None, *,
          mesh: Mesh | None = None, base: str | os.PathLike | None = None) -> str:
    """The task-file text of a problem, a task and search options: :func:`loads` of it gives
    them back (``load(path)`` of a task file written from ``load(f)`` equals ``load(f)``,
    sampled points and normals bit for bit).

    ``mesh`` is the ``[object]`` to write, a mesh read from a file (:meth:`Mesh.load`);
    default: the one the problem's mesh regions were made on, when they share one read from a
    file. Regions made on it (:attr:`~graspidx.Points.made_on`: a task file's ``mesh_patch``,
    ``mesh_faces`` and ``mesh_section`` regions, :meth:`Mesh.patch`, a section's
    :meth:`Outline.part`) are written as those kinds with their parameters, which make them
    again; every other region (a :meth:`Mesh.faces_region` of a face selection, say, or a
    patch of other than its finger's samples) by its points. The mesh's path is written
    relative to ``base``, the directory the text will be saved in (where :func:`load` will
    find it); without ``base``, absolute.

    Raises:
        InvalidArgumentError: ``mesh`` was not read from a file.
    """
    if mesh is None:
        mesh = _shared_mesh(problem)
    p = problem.to_dict()
    lines = [] if mesh is None else _object_lines(mesh, base)
    lines += ["[problem]", f"samples = {_toml_value(p['samples'])}",
              f"uncertainty = {_toml_value(p['uncertainty'])}",
              f"contact = {_toml_value(p['contact'])}", ""]
    for region, table, n in zip(problem.regions, p["regions"], p["samples"], strict=True):
        made = region.made_on
        # A mesh region's samples are its finger's in [problem] too (loads makes them so).
        if made is not None and made[0] is mesh and made[1].get("samples", n) == n:
            table = made[1]
        lines.append("[[problem.regions]]")
        lines.extend(f"{k} = {_toml_value(v)}" for k, v in table.items())
        lines.append("")
    lines.append("[task]")
    lines.extend(f"{k} = {_toml_value(v)}" for k, v in task.to_dict().items())
    if search:
        lines += ["", "[search]"]
        lines.extend(f"{k} = {_toml_value(v)}" for k, v in search.items())
    return "\n".join(lines) + "\n"
