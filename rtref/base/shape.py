"""The Shape interface: all instances of one kind of surface, queried by batches of rays.

A shape class holds the arrays of every instance of its kind in a scene (all spheres of the
scene are one :class:`rtref.shapes.sphere.Spheres`). Rays are ``P(t) = O + t D`` with
``origin`` and ``direction`` of shape ``(N, 3)``; a hit counts when ``0 < t < tmax``, a miss
is ``inf``, never NaN. Secondary rays start off their surface, so no ``t > epsilon`` is needed.

Moving instances (motion blur): :class:`rtref.shapes.world.Motion` gives each instance the
ray origins relative to where it is at the rays' times.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import ClassVar, NamedTuple

import numpy as np

__all__ = ["Shape", "Surface"]


class Surface(NamedTuple):
    """The surface at hit points: all ``(N, 3)``.

    ``point`` is the hit point projected back onto the surface; ``geometric_normal`` the
    outward unit normal of the surface itself (it decides inside and outside, and the side
    secondary rays leave by); ``shading_normal`` the normal that shading uses (the same
    array for analytic shapes; interpolated for smooth meshes).
    """

    point: np.ndarray
    geometric_normal: np.ndarray
    shading_normal: np.ndarray


class Shape(ABC):
    """All instances of one kind of surface in a scene.

    Class attributes: ``type_name`` (the scene format's ``type``), ``record`` (the scene's
    dataclass for one instance), ``curved`` (drawn with smooth shading by the viewer).
    Instances are indexed ``0 .. len - 1`` in the order given.
    """

    type_name: ClassVar[str]
    record: ClassVar[type]
    curved: ClassVar[bool] = False
    primitives: ClassVar[bool] = False

    @abstractmethod
    def __len__(self) -> int:
        """The number of instances."""

    @abstractmethod
    def nearest(self, origin: np.ndarray, direction: np.ndarray, motion=None, so_far=None):
        """The nearest hit of each ray: ``t`` (N,), ``inf`` on a miss, and the instance hit (N,), -1 on a miss.

        ``so_far = (t, hit, ids)``: the nearest hits of the shapes asked before, updated in
        place where this shape is nearer, ``hit`` then holding ``ids[instance]`` (the world's
        object ids); the world passes them so that no second pass merges the answers.

        A shape whose instances are made of parts (a mesh's triangles) sets the class
        attribute ``primitives = True``; the world then passes a fourth array in ``so_far``,
        to receive the part hit, and hands it back to ``surface(point, index, primitive)``.
        """

    @abstractmethod
    def transmittance(self, origin, direction, tmax, kt: np.ndarray, motion=None, out=None) -> np.ndarray:
        """Any-hit for shadow rays: ``S = prod kt_i`` (N,) over the instances ``i`` met in ``(0, tmax)``.

        ``kt`` (len,) is each instance's transmission coefficient: 1 for a clear path, 0 behind
        an opaque instance. With ``out`` (N,), ``S`` multiplies into it (the other shapes' part).
        """

    @abstractmethod
    def surface(self, point: np.ndarray, index: np.ndarray) -> Surface:
        """The surface at hit points ``point`` (N, 3) on the instances ``index`` (N,)."""

    @abstractmethod
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Axis-aligned boxes ``(lower, upper)``, each (len, 3); ``-inf``/``inf`` where unbounded."""

    def area(self) -> np.ndarray:
        """Each instance's surface area ``A`` (len,); ``inf`` where unbounded."""
        raise NotImplementedError(f"{type(self).__name__} cannot emit light: it has no area()")

    def sample(self, u: np.ndarray, index: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """Points ``Q(u)`` (..., 3) uniform in area on instance ``index``, and the unit normals there.

        ``u`` (..., 2) in ``[0, 1)^2``; the map has the constant Jacobian ``dA = A du``.
        """
        raise NotImplementedError(f"{type(self).__name__} cannot emit light: it has no sample()")

    def bounding_sphere(self, index: int = 0) -> tuple[np.ndarray, float]:
        """The centre (3,) and radius of a sphere that holds instance ``index`` (for emitters)."""
        raise NotImplementedError(f"{type(self).__name__} cannot emit light: it has no bounding_sphere()")

    def projected_area(self, index: int = 0) -> float:
        """The area instance ``index`` shows along its brightest direction (``kappa = A / A_proj``)."""
        raise NotImplementedError(f"{type(self).__name__} cannot emit light: it has no projected_area()")
