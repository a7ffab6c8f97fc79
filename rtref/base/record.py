"""The record of a table of the scene format: a frozen dataclass whose fields are its keys.

Each shape, light and camera class has its record beside it, in its own module (the
``record`` attribute of the class names it), and so does the material; the scene as a
whole (``[render]``, the lists of lights and objects) is :mod:`rtref.scene.model`. A field
made with :func:`key` carries the key's meaning, unit and check in its metadata (a
:class:`rtref.base.schema.Key`), and the loader, the writer and the generated
``docs/scene_format.md`` all read it from there.

>>> from dataclasses import dataclass
>>> from rtref.base.schema import LENGTH, keys_of
>>> @dataclass(frozen=True)
... class Ball(Record):
...     radius: float = key(1.0, check=LENGTH, unit=WORLD, doc="radius")
>>> list(keys_of(Ball)), Ball().radius
(['radius'], 1.0)
"""

from __future__ import annotations

import dataclasses
from typing import Any, Mapping

from rtref.base.schema import Key

__all__ = ["Record", "key", "Vec3", "WORLD"]

Vec3 = tuple[float, float, float]
"""A vector of the scene format: three floats (the tracer makes arrays of them)."""

WORLD = "world units"
"""The unit of positions and lengths."""


def key(default: Any = dataclasses.MISSING, *, check, doc: str, unit: str | None = None,
        compare: bool = True):
    """A dataclass field that is a key of the scene format (no ``default``: required).

    ``check`` is a value kind of :mod:`rtref.base.schema`; ``compare=False`` for keys whose
    values are arrays (a mesh's ``vertices``), which records do not compare.
    """
    return dataclasses.field(default=default, compare=compare, metadata={"key": Key(check, doc, unit)})


class Record:
    """A table of the scene format: its keys are the fields that carry a :class:`rtref.base.schema.Key`."""

    def checked(self, path: str, table: Mapping) -> Record:
        """The record after the checks that involve several keys (``table``: as given).

        Raises :class:`rtref.base.schema.Invalid`; may return a corrected copy (a
        rectangle's ``up`` made orthogonal to its ``normal``).
        """
        return self

    def resolved(self, path: str, base: str | None) -> Record:
        """The record with the files it names read (``base``: the scene file's directory, or None)."""
        return self
