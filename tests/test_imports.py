"""The import graph, read from the source: no cycle; nothing imports the command line; the
core imports the viewer only in the command that opens it.

Every module of ``rtref/`` and of ``viewer/`` (installed as ``rtref.viewer``) is found by
walking the folders, and every import counts, those inside functions included (a guard
``if TYPE_CHECKING:`` does not).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
#: Folder -> the package name it installs as.
PACKAGES = {ROOT / "rtref": "rtref", ROOT / "viewer": "rtref.viewer"}
#: The modules of the command line: they may import each other; nothing else may import them.
COMMAND_LINE = ("rtref.cli", "rtref.__main__", "rtref.homework.cli", "rtref.homework.__main__")


def _is_under(name: str, packages) -> bool:
    return any(name == p or name.startswith(p + ".") for p in packages)


def find_modules(packages: dict[Path, str]) -> dict[str, Path]:
    """Module name -> file, for every ``.py`` file under the folders (templates are data)."""
    modules = {}
    for folder, package in packages.items():
        for path in sorted(folder.rglob("*.py")):
            rel = path.relative_to(folder).with_suffix("")
            if "templates" in rel.parts or "__pycache__" in rel.parts:
                continue
            parts = [] if rel.parts == ("__init__",) else list(rel.parts)
            if parts and parts[-1] == "__init__":
                parts = parts[:-1]
            modules[".".join([package, *parts])] = path
    return modules


def _type_checking_nodes(tree) -> set[int]:
    guarded = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            guarded |= {id(sub) for stmt in node.body for sub in ast.walk(stmt)}
    return guarded


def imports_of(name: str, path: Path, known: set[str]) -> dict[str, bool]:
    """The known modules that module ``name`` imports -> whether only inside functions."""
    tree = ast.parse(path.read_text(), str(path))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    guarded = _type_checking_nodes(tree)
    in_function = {id(sub) for node in ast.walk(tree)
                   if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda))
                   for sub in ast.walk(node) if sub is not node}
    out: dict[str, bool] = {}
    for node in ast.walk(tree):
        if id(node) in guarded:
            continue
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                base = ".".join(up + ([base] if base else []))
            targets = [base] + [f"{base}.{a.name}" for a in node.names]
        else:
            continue
        for target in targets:
            while target and target not in known:
                target = target.rpartition(".")[0]
            if target and target != name and not name.startswith(target + "."):
                out[target] = out.get(target, True) and id(node) in in_function
    return out


def import_graph(packages=PACKAGES) -> dict[str, dict[str, bool]]:
    modules = find_modules(packages)
    known = set(modules)
    return {name: imports_of(name, path, known) for name, path in modules.items()}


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
    return out


@pytest.fixture(scope="module")
def graph():
    return import_graph()


def test_the_walk_finds_the_modules_of_both_folders(graph):
    assert {"rtref", "rtref.cli", "rtref.cli.flags", "rtref.resources", "rtref.homework.cli",
            "rtref.viewer", "rtref.viewer.app", "rtref.viewer.state"} <= set(graph)
    assert not any(name.startswith("rtref.homework.templates") for name in graph)


def test_there_is_no_import_cycle(graph):
    assert cycles(graph) == []


def test_the_cycle_check_finds_a_cycle_through_an_import_inside_a_function(tmp_path):
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("from pkg import b\n")
    (pkg / "b.py").write_text("def f():\n    from pkg.c import g\n")
    (pkg / "c.py").write_text("from . import a\n")
    (pkg / "d.py").write_text("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from pkg import a\n")
    (pkg / "e.py").write_text("from pkg import d\n")
    g = import_graph({pkg: "pkg"})
    assert cycles(g) == [["pkg.a", "pkg.b", "pkg.c"]]
    assert g["pkg.b"] == {"pkg.c": True} and "pkg.a" not in g["pkg.d"]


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
        assert all(lazy for t, lazy in targets.items() if _is_under(t, ("rtref.viewer",))), name


def test_no_module_imports_a_top_level_viewer_package():
    for name, path in find_modules(PACKAGES).items():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                heads = [a.name.split(".")[0] for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                heads = [node.module.split(".")[0]]
            else:
                continue
            assert "viewer" not in heads, f"{name} imports the top-level package viewer"
