"""The rtref helpers that a template may import, written out alone for the student's process.

The sampling template imports two helpers, ``from rtref.samplers import chunk_rng,
grid_shape``. The student's process must have them, and must not have the rest of rtref:
``rtref.samplers`` also holds rtref's own ``jittered`` and ``adaptive_sample``, the very
functions the student writes. So the student's process gets a package ``rtref`` of its own,
written here: for each module a template imports from, a module that defines the imported
functions, and the functions of rtref they call, from their source, and nothing else.

Examples
--------
>>> text = helper_source("rtref.samplers", ["grid_shape"])
>>> "def grid_shape(" in text, "def check_size(" in text, "def jittered(" in text
(True, True, False)
"""

from __future__ import annotations

import ast
import importlib
import inspect
import textwrap
import types
from pathlib import Path

__all__ = ["template_helpers", "helper_source", "write_helpers"]


def template_helpers(template: str) -> dict[str, list[str]]:
    """The names a template's source imports from rtref, ``{module: [names]}``.

    >>> template_helpers("import numpy as np\\nfrom rtref.samplers import chunk_rng, grid_shape\\n")
    {'rtref.samplers': ['chunk_rng', 'grid_shape']}
    """
    found: dict[str, list[str]] = {}
    for node in ast.walk(ast.parse(template)):
        if isinstance(node, ast.ImportFrom) and (node.module or "").split(".")[0] == "rtref":
            found.setdefault(node.module, []).extend(alias.name for alias in node.names)
        elif isinstance(node, ast.Import) and any(a.name.split(".")[0] == "rtref" for a in node.names):
            raise ValueError("a template may only import names from rtref (from rtref.x import y), not rtref itself")
    return found


def _names(code: types.CodeType) -> set[str]:
    """Every global name a function's code (and the code nested in it) may look up."""
    names = set(code.co_names)
    for const in code.co_consts:
        if isinstance(const, types.CodeType):
            names |= _names(const)
    return names


def helper_source(module: str, names: list[str]) -> str:
    """The source of a module that defines ``names`` as rtref's ``module`` does.

    Each function is written from its source (:func:`inspect.getsource`), after the rtref
    functions it calls, found through its code's global names; the modules it uses (NumPy,
    the standard library) are imported under the names it uses. Anything else of rtref that
    a helper would need is refused, so that a helper cannot bring in more than it is.
    """
    imports: dict[str, str] = {}
    functions: dict[str, types.FunctionType] = {}

    def visit(name: str, value) -> None:
        if inspect.ismodule(value):
            if value.__name__.split(".")[0] == "rtref":
                raise ValueError(f"helper {name}: uses the module {value.__name__} of rtref")
            alias = "" if value.__name__ == name else f" as {name}"
            imports[name] = f"import {value.__name__}{alias}"
        elif inspect.isfunction(value) and value.__module__.split(".")[0] == "rtref":
            if functions.get(name, value) is not value:
                raise ValueError(f"helper {name}: two of rtref's functions have this name")
            if name not in functions:
                for used in sorted(_names(value.__code__)):
                    if used in value.__globals__ and used != name:
                        visit(used, value.__globals__[used])
                functions[name] = value
        else:
            raise ValueError(f"helper {name}: uses {value!r}, neither a module nor a function of rtref")

    source = importlib.import_module(module)
    for name in names:
        visit(name, getattr(source, name))
    head = f'"""rtref\'s {", ".join(names)} (from {module}), for the graded code: nothing else of rtref."""'
    body = [textwrap.dedent(inspect.getsource(f)) for f in functions.values()]
    return "\n\n".join([head + "\n\nfrom __future__ import annotations", "\n".join(sorted(imports.values())) + "\n",
                        *body])


def write_helpers(template: str, folder: Path) -> None:
    """Write the package ``rtref`` of a template's helpers into ``folder`` (one file per module)."""
    for module, names in template_helpers(template).items():
        parts = module.split(".")
        for depth in range(1, len(parts)):
            package = folder.joinpath(*parts[:depth])
            package.mkdir(parents=True, exist_ok=True)
            init = package / "__init__.py"
            if not init.exists():
                init.write_text('"""rtref\'s helpers for the graded code."""\n')
        folder.joinpath(*parts[:-1], parts[-1] + ".py").write_text(helper_source(module, names))
