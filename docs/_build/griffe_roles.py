"""A Griffe extension for the API reference: turns the reST roles of graspidx's docstrings
(``:class:`~graspidx.Grasp```, ``:func:`plan```, ``:data:`X```, ``:mod:`.grasp```) into
Markdown code spans, which is how mkdocstrings renders the rest of the docstring text.
Double-backtick literals are already valid Markdown code spans."""

from __future__ import annotations

import re
from typing import Any

from griffe import Extension, Object

_ROLE = re.compile(r":(?:class|func|meth|data|mod|attr|exc|obj|const|py:\w+):`~?\.?([^`]+)`")


class ReSTRoles(Extension):
    """Rewrites every docstring's roles once, when Griffe has loaded the object."""

    def on_instance(self, *, obj: Object, **kwargs: Any) -> None:
        if obj.docstring is not None:
            obj.docstring.value = _ROLE.sub(r"`\1`", obj.docstring.value)
