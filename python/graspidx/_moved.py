"""The old module paths of graspidx, kept for one release with a :class:`DeprecationWarning`.

The modules moved into subpackages by job (``problem/``, ``planning/``, ``emulator/``): the
tables below are the only record of where each went, and :func:`install` makes every old
path work through them:

- ``import graspidx.mesh``, ``from graspidx.mesh import Mesh``: a finder at the front of
  :data:`sys.meta_path` answers for the old names of :data:`MODULES` with the module itself
  (the same object as the new path's), warning once per import;
- ``graspidx.taskfile``, ``from graspidx import taskfile``: the package's ``__getattr__``
  returns the module, warning at each use (the import system's binding of an imported old
  path on the package is skipped, so ``gi.simulate`` stays the function);
- a package that kept an old module's name (``graspidx.problem``, ``graspidx.planning``)
  re-exports that module's public names, and finds any other name the module had in
  :data:`CONTENTS`'s module, warning.

Every warning names the new path and is attributed to the line that used the old one.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import importlib.util
import sys
import types
import warnings

#: The release that drops the old paths.
REMOVED_IN = "0.3"

#: Old module path -> the module now holding its contents.
MODULES: dict[str, str] = {
    "graspidx.mesh": "graspidx.problem.mesh",
    "graspidx.tasks": "graspidx.problem.tasks",
    "graspidx.taskfile": "graspidx.problem.taskfile",
    "graspidx.local": "graspidx.planning.local",
    "graspidx.distributed": "graspidx.planning.distributed",
    "graspidx.results": "graspidx.planning.results",
    "graspidx.simulate": "graspidx.emulator.hand",
    "graspidx.simfile": "graspidx.emulator.files",
    "graspidx.compare": "graspidx.emulator.ranking",
    "graspidx.plotting.simulation": "graspidx.plotting.emulator",
}

#: Package that kept an old module's name -> the module its contents moved to.
CONTENTS: dict[str, str] = {
    "graspidx.problem": "graspidx.problem.regions",
    "graspidx.planning": "graspidx.planning.planner",
}


def _stacklevel() -> int:
    """The ``stacklevel`` for :func:`warnings.warn` called by :func:`_warn`: the first frame
    outside this module and the import system. :mod:`warnings` itself skips (and does not
    count) the frames of ``importlib._bootstrap``; the others are counted here."""
    level = 1  # _warn
    frame: types.FrameType | None = sys._getframe(2)  # _warn's caller
    while frame is not None:
        name = frame.f_code.co_filename
        if "importlib" in name and "_bootstrap" in name:
            frame = frame.f_back
            continue
        level += 1
        if name != __file__ and name != importlib.__file__:
            break
        frame = frame.f_back
    return level


def _warn(old: str, new: str) -> None:
    warnings.warn(f"{old} is deprecated: use {new} ({old} goes in graspidx {REMOVED_IN})",
                  DeprecationWarning, stacklevel=_stacklevel())


class _Finder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Imports an old path of :data:`MODULES` as the module it moved to."""

    def find_spec(self, fullname: str, path: object = None,
                  target: types.ModuleType | None = None) -> importlib.machinery.ModuleSpec | None:
        if fullname not in MODULES:
            return None
        return importlib.machinery.ModuleSpec(fullname, self)

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> types.ModuleType:
        module = importlib.import_module(MODULES[spec.name])
        spec.loader_state = module.__spec__  # the import system overwrites __spec__
        return module

    def exec_module(self, module: types.ModuleType) -> None:
        alias = module.__spec__
        assert alias is not None
        module.__spec__ = alias.loader_state
        _warn(alias.name, module.__name__)


class Package(types.ModuleType):
    """The module type of the packages with old names under them (see the module's doc)."""

    def __getattr__(self, name: str) -> object:
        old = f"{self.__name__}.{name}"
        if old in MODULES:
            _warn(old, MODULES[old])
            return importlib.import_module(MODULES[old])
        if self.__name__ in CONTENTS and not name.startswith("__"):
            module = importlib.import_module(CONTENTS[self.__name__])
            if name in vars(module):
                _warn(old, f"{module.__name__}.{name}")
                return vars(module)[name]
        raise AttributeError(f"module {self.__name__!r} has no attribute {name!r}")

    def __setattr__(self, name: str, value: object) -> None:
        if isinstance(value, types.ModuleType) and f"{self.__name__}.{name}" in MODULES:
            return  # the import system binding an old path: leave it to __getattr__
        super().__setattr__(name, value)


def install(package: types.ModuleType) -> None:
    """Make the old paths under ``package`` work (idempotent)."""
    package.__class__ = Package
    if not any(isinstance(finder, _Finder) for finder in sys.meta_path):
        sys.meta_path.insert(0, _Finder())
