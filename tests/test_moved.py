"""The old module paths (graspidx._moved): each still imports, warns DeprecationWarning naming
the new path, attributed to the line that used it, and gives the new path's very object."""

from __future__ import annotations

import importlib
import subprocess
import sys
import warnings

import pytest

import graspidx as gi
from graspidx import _moved

OLD_NEW = sorted(_moved.MODULES.items())


@pytest.mark.parametrize(("old", "new"), OLD_NEW)
def test_an_old_module_path_imports_the_new_module_with_a_warning(old, new, monkeypatch):
    monkeypatch.delitem(sys.modules, old, raising=False)
    module = importlib.import_module(new)
    with pytest.warns(DeprecationWarning, match=f"{old} is deprecated: use {new}") as record:
        assert importlib.import_module(old) is module
    assert record[0].filename == __file__
    assert sys.modules[old] is module
    assert module.__spec__.name == new  # the alias did not take the module's spec


@pytest.mark.parametrize(("old", "new"), OLD_NEW)
def test_from_an_old_path_import_a_name(old, new, monkeypatch):
    monkeypatch.delitem(sys.modules, old, raising=False)
    module = importlib.import_module(new)
    name = module.__all__[0]
    with pytest.warns(DeprecationWarning, match=new) as record:
        exec(f"from {old} import {name} as got", scope := {})
    assert scope["got"] is getattr(module, name)
    assert record[0].filename == "<string>"


#: The old top-level modules whose name the package does not use for something else (it
#: does for ``simulate``: gi.simulate is the function).
AS_ATTRIBUTES = [(o, n) for o, n in OLD_NEW
                 if o.count(".") == 1 and o.rpartition(".")[2] not in vars(gi)]


@pytest.mark.parametrize(("old", "new"), AS_ATTRIBUTES)
def test_an_old_module_as_an_attribute_of_the_package(old, new):
    leaf = old.rpartition(".")[2]
    with pytest.warns(DeprecationWarning, match=new) as record:
        assert getattr(gi, leaf) is importlib.import_module(new)
    assert record[0].filename == __file__
    with pytest.warns(DeprecationWarning, match=new):
        exec(f"from graspidx import {leaf} as got", scope := {})
    assert scope["got"] is importlib.import_module(new)


def test_gi_simulate_stays_the_function(monkeypatch):
    monkeypatch.delitem(sys.modules, "graspidx.simulate", raising=False)
    with pytest.warns(DeprecationWarning):
        import graspidx.simulate  # noqa: F401
    assert gi.simulate is importlib.import_module("graspidx.emulator").simulate
    assert callable(gi.simulate)


@pytest.mark.parametrize(("package", "module"), sorted(_moved.CONTENTS.items()))
def test_a_package_that_kept_an_old_name(package, module):
    """Its public names without a warning, the old module's others with one."""
    pkg, mod = importlib.import_module(package), importlib.import_module(module)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for name in mod.__all__:
            assert getattr(pkg, name) is getattr(mod, name)
    private = next(n for n in vars(mod) if not n.startswith("__") and n not in vars(pkg))
    with pytest.warns(DeprecationWarning, match=f"use {module}.{private}"):
        assert getattr(pkg, private) is getattr(mod, private)
    with pytest.raises(AttributeError, match="no_such_name"):
        pkg.no_such_name  # noqa: B018


def test_gi_has_no_other_attributes():
    with pytest.raises(AttributeError, match="no_such_name"):
        gi.no_such_name  # noqa: B018


def test_the_package_itself_uses_no_old_path():
    """Every module imports in a fresh interpreter with DeprecationWarning an error."""
    code = (
        "import importlib, pkgutil, graspidx\n"
        "for m in pkgutil.walk_packages(graspidx.__path__, 'graspidx.'):\n"
        "    if not m.name.endswith('__main__'):\n"
        "        importlib.import_module(m.name)\n"
    )
    subprocess.run([sys.executable, "-W", "error::DeprecationWarning", "-c", code], check=True)
