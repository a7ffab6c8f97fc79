"""The import graph, read from the source: the layers hold, package by package; no cycle;
nothing imports the command line; the core imports the viewer only in the command that opens it;
the layer diagram of ``docs/architecture.md`` is the one the imports give.

Every module of ``rtref/`` and of ``viewer/`` (installed as ``rtref.viewer``) is found by
walking the folders, and every import counts: those inside functions, and those under
``if TYPE_CHECKING:`` (a type hint is a dependency too). The layers and the reading of the
imports are ``docs/make_architecture.py``, which also writes the diagram.
"""

from __future__ import annotations

import ast
import importlib.util
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
_spec = importlib.util.spec_from_file_location("make_architecture", ROOT / "docs" / "make_architecture.py")
architecture = sys.modules.setdefault(_spec.name, importlib.util.module_from_spec(_spec))
_spec.loader.exec_module(architecture)

#: The command line and the entry points into it: they may import it; nothing else may.
COMMAND_LINE = ("rtref.cli", "rtref.__main__", "rtref.homework.__main__")

#: Imports against the layer order that the source still has, by file: each is to be removed
#: (and its line here deleted) by the change that moves it. The test fails on any other such
#: import, and on a line here whose import is gone.
KNOWN_AGAINST_THE_ORDER: dict[str, set[str]] = {}

#: Module cycles that the source still has: each is to be removed by the change that breaks it.
KNOWN_CYCLES: list[list[str]] = []


def _is_under(name: str, packages) -> bool:
    return any(name == p or name.startswith(p + ".") for p in packages)


def cycles(graph) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in list(graph):
        if v not in index:
            visit(v)
    return sorted(out)


def _file(module: str, modules) -> str:
    return modules[module].relative_to(ROOT).as_posix()


@pytest.fixture(scope="module")
def graph():
    return architecture.import_graph()


def _package(tmp_path, files: dict[str, str]) -> Path:
    pkg = tmp_path / "pkg"
    for name, text in files.items():
        path = pkg / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return pkg


def test_the_walk_finds_the_modules_of_both_folders(graph):
    assert {"rtref", "rtref.cli", "rtref.cli.flags", "rtref.resources", "rtref.cli.homework",
            "rtref.viewer", "rtref.viewer.app", "rtref.viewer.state"} <= set(graph)
    assert not any(name.startswith("rtref.homework.templates") for name in graph)


# --------------------------------------------------------------------------- the layers


def test_every_module_belongs_to_a_unit_of_the_layers(graph):
    assert architecture.unplaced(graph) == [], "place it in LAYERS (docs/make_architecture.py)"
    units = [u for _, us in architecture.LAYERS for u in us]
    assert len(units) == len(set(units))


def test_each_package_imports_only_the_layers_below_its_own(graph):
    modules = architecture.find_modules()
    found = {_file(m, modules): units for m, units in architecture.against_the_order(graph).items()}
    new = {f: sorted(us - KNOWN_AGAINST_THE_ORDER.get(f, set())) for f, us in found.items()}
    gone = {f: sorted(us - found.get(f, set())) for f, us in KNOWN_AGAINST_THE_ORDER.items()}
    assert {f: us for f, us in new.items() if us} == {}, "imports a package of its own layer or above"
    assert {f: us for f, us in gone.items() if us} == {}, "fixed: delete it from KNOWN_AGAINST_THE_ORDER"


def test_the_layer_check_finds_an_import_of_a_layer_above_even_under_type_checking(tmp_path):
    pkg = _package(tmp_path, {
        "__init__.py": "",
        "low/__init__.py": "",
        "low/a.py": "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from pkg.high import b\n",
        "high/__init__.py": "",
        "high/b.py": "def f():\n    from pkg.low import a\n",
        "side/__init__.py": "from pkg import low\n",
        "mid.py": "import pkg.side\n",
    })
    g = architecture.import_graph({pkg: "pkg"})
    layers = [("low", ("pkg.low", "pkg.side")), ("top", ("pkg.high", "pkg.mid"))]
    assert architecture.against_the_order(g, layers) == {"pkg.low.a": {"pkg.high"}, "pkg.side": {"pkg.low"}}
    assert g["pkg.low.a"]["pkg.high.b"].guarded and g["pkg.high.b"]["pkg.low.a"].lazy


def test_the_diagram_in_the_docs_is_the_one_the_imports_give(graph):
    text = (ROOT / "docs" / "architecture.md").read_text(encoding="utf-8")
    assert architecture.updated(text, graph) == text, "run: python docs/make_architecture.py"


# --------------------------------------------------------------------------- cycles, the command line, the viewer


def test_there_is_no_import_cycle(graph):
    assert cycles(graph) == KNOWN_CYCLES


def test_the_cycle_check_finds_a_cycle_through_an_import_inside_a_function(tmp_path):
    pkg = _package(tmp_path, {
        "__init__.py": "",
        "a.py": "from pkg import b\n",
        "b.py": "def f():\n    from pkg.c import g\n",
        "c.py": "from . import a\n",
        "d.py": "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from pkg import e\n",
        "e.py": "from pkg import d\n",
    })
    g = architecture.import_graph({pkg: "pkg"})
    assert cycles(g) == [["pkg.a", "pkg.b", "pkg.c"], ["pkg.d", "pkg.e"]]
    assert g["pkg.b"]["pkg.c"].lazy and g["pkg.d"]["pkg.e"].guarded and not g["pkg.e"]["pkg.d"].guarded


def test_nothing_outside_the_command_line_imports_it(graph):
    offenders = {name: sorted(t for t in targets if _is_under(t, ("rtref.cli",)))
                 for name, targets in graph.items() if not _is_under(name, COMMAND_LINE)}
    assert {k: v for k, v in offenders.items() if v} == {}


def test_the_core_imports_the_viewer_only_when_the_view_command_runs(graph):
    core = {name: targets for name, targets in graph.items() if not _is_under(name, ("rtref.viewer",))}
    importers = {name: targets for name, targets in core.items()
                 if any(_is_under(t, ("rtref.viewer",)) for t in targets)}
    assert set(importers) <= {"rtref.cli.view"}
    for name, targets in importers.items():
        assert all(edge.lazy for t, edge in targets.items() if _is_under(t, ("rtref.viewer",))), name


def test_no_module_imports_a_top_level_viewer_package():
    for name, path in architecture.find_modules().items():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                heads = [a.name.split(".")[0] for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                heads = [node.module.split(".")[0]]
            else:
                continue
            assert "viewer" not in heads, f"{name} imports the top-level package viewer"
