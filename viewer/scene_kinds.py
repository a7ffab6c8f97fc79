"""What the viewer needs to know of each shape and light, asked of the engine's interfaces.

Pure NumPy, no display. Every answer comes from the registries ``rtref.shapes.SHAPES`` and
``rtref.lights.LIGHTS`` and the :class:`rtref.base.shape.Shape` interface (``bounds()``,
``mesh()``, ``smooth()``, ``triangles()``, ``bounding_sphere()``): the viewer never tests a
type name, nor probes a shape for a method, so a new shape or light is drawn as soon as it is
in its registry.
"""

from __future__ import annotations

import numpy as np

from rtref.lights import LIGHTS
from rtref.shapes import SHAPES

__all__ = ["shape_of", "emitter_of", "shape_bounds", "light_anchor", "shape_frame", "is_curved",
           "is_smooth", "shape_triangles", "surface_polygons"]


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
    center, radius = shape_of(shape).bounding_sphere(0)
    return np.asarray(center, float), 1.6 * float(radius)


def is_curved(shape) -> bool:
    """True for the shapes drawn with smooth (interpolated) shading (``Shape.curved``)."""
    return bool(SHAPES[shape.type].curved)


def is_smooth(shape) -> bool:
    """True for a shape drawn with smooth shading (``Shape.smooth``): a curved one, but of the
    meshes only those whose normals are interpolated (``smooth``, by default where the mesh's
    file has vertex normals)."""
    return bool(shape_of(shape).smooth(0))


def shape_triangles(shape) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """The corners ``(v0, v1, v2)``, each (F, 3), of a shape made of triangles (``Shape.triangles``);
    None for the others.

    Examples
    --------
    >>> from rtref.scene import Sphere
    >>> shape_triangles(Sphere((0.0, 0.0, 0.0), 1.0, "m")) is None
    True
    """
    triangles = shape_of(shape).triangles(0)
    return None if triangles is None else tuple(np.asarray(v, dtype=np.float64) for v in triangles)


def surface_polygons(surface, resolution: tuple[int, int], around=None) -> tuple[np.ndarray, np.ndarray]:
    """The polygons of instance 0 of an engine shape (``Shape.mesh``), as pyvista's flat face list.

    Returns
    -------
    points : ndarray, shape (V, 3)
    faces : ndarray of int, shape (F (k + 1),)
        Each face as its vertex count ``k`` followed by its ``k`` vertices.

    Examples
    --------
    >>> from rtref.scene import Rect
    >>> points, faces = surface_polygons(shape_of(Rect((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), (0.0, 1.0, 0.0),
    ...                                                 (2.0, 1.0), "m")), (1, 1))
    >>> points.shape, faces.tolist()
    ((4, 3), [4, 0, 2, 3, 1])
    """
    points, faces = surface.mesh(0, resolution, around)
    faces = np.asarray(faces)
    return np.asarray(points, float), np.column_stack([np.full(len(faces), faces.shape[1]), faces]).ravel()
