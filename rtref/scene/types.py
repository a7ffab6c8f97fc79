"""The record class of each ``type`` of light and object: read from the engine's registries.

The registries ``rtref.shapes.SHAPES`` and ``rtref.lights.LIGHTS`` map each type name of the
scene format to its class, and each class names its scene record (``record``). The loader,
the writer and the generated documentation ask :func:`record_types`, so a new shape or light
is known to the scene format as soon as it is in its registry.
"""

from __future__ import annotations

__all__ = ["record_types"]


def record_types(kind: str) -> dict[str, type]:
    """The record class of each type name of ``kind`` ("lights" or "objects"), in registry order.

    >>> list(record_types("objects"))
    ['sphere', 'plane', 'rect', 'disk', 'prism', 'mesh']
    """
    if kind == "objects":
        from rtref.shapes import SHAPES as registry
    elif kind == "lights":
        from rtref.lights import LIGHTS as registry
    else:
        raise ValueError(f"kind: expected 'lights' or 'objects', got {kind!r}")
    return {name: cls.record for name, cls in registry.items()}
