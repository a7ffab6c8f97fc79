"""A student folder: its marker file (``homework.toml``), and importing the student's module.

A student folder (written by ``rtref homework new``) holds a ``homework.toml`` naming its
assignment and module; :func:`load_student` reads it and imports the module, under a name
of its own so that it never shadows another module of the same file name.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib.util
import sys
import tomllib
from dataclasses import dataclass
from pathlib import Path

from rtref.homework.assignments import ASSIGNMENTS, Assignment, get_assignment
from rtref.homework.errors import HomeworkError, describe_exception

__all__ = ["MARKER", "Student", "read_marker", "import_path", "load_student"]

MARKER = "homework.toml"
"""The file in a student folder that names its assignment and module."""

@dataclass
class Student:
    """A student folder: its assignment and the imported module."""

    folder: Path
    assignment: Assignment
    path: Path
    module: object


def read_marker(folder: Path) -> tuple[Assignment, Path]:
    """The assignment and module file of a student folder, from its ``homework.toml``.

    Without the marker, a folder holding exactly one assignment module (``optics.py``, ...)
    is taken as that assignment.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise HomeworkError(f"{folder}: no such folder")
    marker = folder / MARKER
    if marker.exists():
        try:
            data = tomllib.loads(marker.read_text())
            assignment = get_assignment(data["assignment"])
        except (tomllib.TOMLDecodeError, KeyError, ValueError) as exc:
            raise HomeworkError(f"{marker}: expected assignment = NAME and module = FILE, {exc}") from None
        path = folder / data.get("module", assignment.module)
    else:
        found = [a for a in ASSIGNMENTS.values() if (folder / a.module).exists()]
        if len(found) != 1:
            raise HomeworkError(f"{folder}: no {MARKER} (written by `rtref homework new`), and "
                                f"{'several' if found else 'no'} assignment modules found")
        assignment, path = found[0], folder / found[0].module
    if not path.exists():
        raise HomeworkError(f"{path}: the student module of assignment {assignment.name!r} is missing")
    return assignment, path


def import_path(path: Path):
    """Import a module from a file, with its folder first on ``sys.path`` during the import.

    The module gets a name of its own (``_rtref_student_optics_<hash>``), so that it never
    shadows or is shadowed by another module of the same file name.
    """
    path = Path(path).resolve()
    digest = hashlib.sha1(str(path).encode()).hexdigest()[:10]
    name = f"_rtref_student_{path.stem}_{digest}"
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.path.insert(0, str(path.parent))
    try:
        sys.modules[name] = module
        spec.loader.exec_module(module)
    except BaseException:
        sys.modules.pop(name, None)
        raise
    finally:
        with contextlib.suppress(ValueError):
            sys.path.remove(str(path.parent))
    return module


def load_student(folder) -> Student:
    """Read a student folder and import its module.

    Raises
    ------
    HomeworkError
        If the folder, its marker or its module is missing, or the module cannot be
        imported (the message names the file, the line and the error).
    """
    assignment, path = read_marker(Path(folder))
    try:
        module = import_path(path)
    except Exception as exc:  # the student's module: any error is theirs
        raise HomeworkError(f"could not import {path}: {describe_exception(exc, path)}") from None
    return Student(Path(folder), assignment, path, module)

