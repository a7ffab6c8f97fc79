"""What the viewer needs to know of each shape and light type, one function per concern.

Pure NumPy, no display. These are the only places outside the meshes
(:func:`rtref.viewer.scene_meshes.shape_mesh` and
:func:`~rtref.viewer.scene_meshes.light_meshes`) where the viewer looks at a shape's or a
light's ``type``; when shapes and lights answer ``bounds()`` themselves, each function
becomes one call.
"""

from __future__ import annotations

import numpy as np

__all__ = ["shape_bounds", "light_anchor", "shape_frame", "is_curved"]


def shape_bounds(shape) -> tuple[np.ndarray, np.ndarray] | None:
    """A box ``(lo, hi)`` around a bounded shape; None for an infinite plane.

    A sphere's and a disk's box is ``center -+ radius``; a rectangle's is the cube around
    its centre whose half side is half its diagonal (whatever its orientation).

    Examples
    --------
    >>> from rtref.scene import Sphere
    >>> lo, hi = shape_bounds(Sphere((0.0, 1.0, 0.0), 0.5, "m"))
    >>> lo.tolist(), hi.tolist()
    ([-0.5, 0.5, -0.5], [0.5, 1.5, 0.5])
    """
    kind = shape.type
    if kind in ("sphere", "disk"):
        c, r = np.asarray(shape.center, float), float(shape.radius)
    elif kind == "rect":
        c, r = np.asarray(shape.center, float), 0.5 * float(np.hypot(*shape.size))
    else:
        return None
    return c - r, c + r


def light_anchor(light) -> np.ndarray | None:
    """Where a light is placed in the scene; None for a directional light (infinitely far)."""
    if light.type == "directional":
        return None
    return np.asarray(light.position, float)


def shape_frame(shape) -> tuple[np.ndarray, float] | None:
    """The sphere (centre, radius) that frames a shape seen whole, or None for the shapes
    that are framed around the rays' hits on them instead (planes, rectangles, disks)."""
    if shape.type == "sphere":
        return np.asarray(shape.center, float), 1.6 * float(shape.radius)
    return None


def is_curved(shape) -> bool:
    """True for the shapes drawn with smooth (interpolated) shading."""
    return shape.type == "sphere"
