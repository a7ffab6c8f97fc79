"""What the viewer needs to know of each shape and light, asked of the engine's interfaces.

Pure NumPy, no display. Every answer comes from the registries ``rtref.shapes.SHAPES`` and
``rtref.lights.LIGHTS`` and the :class:`rtref.base.shape.Shape` protocol (``bounds()``,
``area()``, ``sample()``): the viewer never tests a type name, so a new shape or light is
drawn as soon as it is in its registry.
"""

from __future__ import annotations

import numpy as np

from rtref.lights import LIGHTS
from rtref.shapes import SHAPES

__all__ = ["shape_of", "emitter_of", "shape_bounds", "light_anchor", "shape_frame", "is_curved",
           "is_smooth", "shape_triangles", "surface_grid"]


def shape_of(record):
    """The engine's shape (one instance, float64) of a scene object."""
    return SHAPES[record.type]([record], np.float64)


def emitter_of(light):
    """The shape an area light emits from (one instance, float64), or None for a delta light."""
    source = LIGHTS[light.type](light, np.float64)
    return None if source.delta else source.surface


def shape_bounds(shape) -> tuple[np.ndarray, np.ndarray] | None:
    """The axis-aligned box ``(lo, hi)`` of a bounded shape (its ``bounds()``); None for an unbounded one.

    Examples
    --------
    >>> from rtref.scene import Sphere
    >>> lo, hi = shape_bounds(Sphere((0.0, 1.0, 0.0), 0.5, "m"))
    >>> lo.tolist(), hi.tolist()
    ([-0.5, 0.5, -0.5], [0.5, 1.5, 0.5])
    """
    lo, hi = (b[0] for b in shape_of(shape).bounds())
    if not (np.isfinite(lo).all() and np.isfinite(hi).all()):
        return None
    return lo, hi


def light_anchor(light) -> np.ndarray | None:
    """Where a light is placed in the scene; None for a light at infinity (it has no ``position``)."""
    position = getattr(light, "position", None)
    return None if position is None else np.asarray(position, float)


def shape_frame(shape) -> tuple[np.ndarray, float] | None:
    """The sphere (centre, radius) that frames a curved shape seen whole, or None for the flat
    shapes, which are framed around the rays' hits on them instead."""
    if not is_curved(shape):
        return None
    try:
        center, radius = shape_of(shape).bounding_sphere(0)
    except NotImplementedError:     # a curved shape that emits no light: the sphere around its box
        lo, hi = shape_bounds(shape)
        center, radius = (lo + hi) / 2, float(np.linalg.norm(hi - lo)) / 2
    return np.asarray(center, float), 1.6 * float(radius)


def is_curved(shape) -> bool:
    """True for the shapes drawn with smooth (interpolated) shading (``Shape.curved``)."""
    return bool(SHAPES[shape.type].curved)


def is_smooth(shape) -> bool:
    """True for a shape drawn with smooth shading: a curved one, but of the shapes made of triangles
    (:func:`shape_triangles`) only those whose normals are interpolated (``smooth``, by default
    where the mesh's file has vertex normals)."""
    if getattr(shape_of(shape), "triangles", None) is not None:
        smooth = getattr(shape, "smooth", None)
        if smooth is None:  # the scene format's default: smooth where the file has vertex normals
            smooth = getattr(getattr(shape, "data", None), "normals", None) is not None
        return bool(smooth)
    return is_curved(shape)


def shape_triangles(shape) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """The corners ``(v0, v1, v2)``, each (F, 3), of a shape made of triangles (its ``triangles``);
    None for the others, which are meshed from their ``sample`` map instead.

    Examples
    --------
    >>> from rtref.scene import Sphere
    >>> shape_triangles(Sphere((0.0, 0.0, 0.0), 1.0, "m")) is None
    True
    """
    triangles = getattr(shape_of(shape), "triangles", None)
    if triangles is None:
        return None
    if callable(triangles):
        triangles = triangles()
    return tuple(np.asarray(v, dtype=np.float64) for v in triangles)


def surface_grid(surface, resolution: tuple[int, int]):
    """Points ``Q(u)`` on a ``(n1 + 1) x (n2 + 1)`` grid of the unit square, through the shape's ``sample``.

    Any shape with a finite area maps the unit square onto its surface (``Shape.sample``), so
    the grid of those points is a mesh of the surface: quads between neighbouring points.

    Returns
    -------
    points : ndarray, shape ((n1 + 1) (n2 + 1), 3)
    quads : ndarray of int, shape (n1 n2, 4)
    """
    n1, n2 = resolution
    u1, u2 = np.meshgrid(np.linspace(0, 1, n1 + 1), np.linspace(0, 1, n2 + 1), indexing="ij")
    points, _ = surface.sample(np.stack([u1.ravel(), u2.ravel()], axis=-1), 0)
    i, j = np.meshgrid(np.arange(n1), np.arange(n2), indexing="ij")
    p0 = (i * (n2 + 1) + j).ravel()
    return np.asarray(points, float), np.column_stack([p0, p0 + n2 + 1, p0 + n2 + 2, p0 + 1])
