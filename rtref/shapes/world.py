"""The scene's shapes as one object: nearest hits, normals and shadow transmittance.

:class:`World` groups the scene's objects by kind (all spheres in one
:class:`rtref.shapes.Spheres`, and so on) and loops over kinds and instances, never over
rays. Objects keep their index in ``scene.objects`` ("object ids") throughout.

Motion blur: an object with velocity ``v`` is at ``x + v t`` at time ``t`` (``x`` its position in
the scene file, where it is at ``t = 0``). The queries take the rays' times (``time``, None
when nothing moves); every ray sees the scene as it is at its own time. Without motion blur
(the shutter closed, ``open = close``) the world is built as it is at that one ``instant``.
"""

from __future__ import annotations

import numpy as np

from rtref.scene import Scene, replace
from rtref.shapes import SHAPE_KINDS, Motion

__all__ = ["World", "coordinates"]


def coordinates(v: np.ndarray) -> np.ndarray:
    """``(N, 3)`` vectors as a ``(3, N)`` array: three contiguous coordinate arrays."""
    return np.ascontiguousarray(v.T)


def _moved(shape, t: float):
    """The shape where it is at time ``t``: its ``center`` (or ``point``) moved by ``velocity * t``."""
    if not t or not any(shape.velocity):
        return shape
    key = "point" if shape.type == "plane" else "center"
    return replace(shape, **{key: tuple(x + v * t for x, v in zip(getattr(shape, key), shape.velocity))})


class World:
    """The geometry of a scene in one dtype.

    Parameters
    ----------
    scene : Scene
    dtype : numpy dtype
    instant : float
        The time the objects are placed at (``x + v instant``); rays with times of their own
        need ``instant = 0``.
    """

    def __init__(self, scene: Scene, dtype=np.float64, instant: float = 0.0):
        self.dtype = np.dtype(dtype)
        self.kinds = []  # (shapes of one kind, their object ids)
        objects = [_moved(o, instant) for o in scene.objects]
        n = len(objects)
        self.kind_of = np.zeros(n, dtype=np.intp)
        self.local_index = np.zeros(n, dtype=np.intp)
        self.velocity = np.asarray([o.velocity for o in objects], dtype=self.dtype).reshape(n, 3)
        self.moves = self.velocity.any(axis=1)
        self.instant = instant if self.moves.any() else 0.0
        for kind, cls in SHAPE_KINDS.items():
            ids = [i for i, o in enumerate(objects) if o.type == kind]
            if ids:
                self.kind_of[ids] = len(self.kinds)
                self.local_index[ids] = np.arange(len(ids))
                self.kinds.append((cls([objects[i] for i in ids], self.dtype), np.asarray(ids)))

    def _motion(self, ids, time):
        """The :class:`rtref.shapes.Motion` of the objects ``ids`` at the rays' times, or None."""
        if time is None or not self.moves[ids].any():
            return None
        return Motion(self.velocity[ids], time)

    def at_rest(self, point: np.ndarray, obj: np.ndarray, time) -> np.ndarray:
        """Points on the objects ``obj`` moved back to where the objects are at ``t = 0``: ``P - v t``.

        ``time`` (N,) the rays' times, or None: the world's ``instant``.
        """
        if time is None:
            if not self.instant:
                return point
            return point - np.take(self.velocity, obj, axis=0) * self.instant
        return point - np.take(self.velocity, obj, axis=0) * time[:, None]

    def nearest(self, origin: np.ndarray, direction: np.ndarray, time=None):
        """The nearest hit of each ray: ``t`` (N,), ``inf`` on a miss, and the object id (N,), -1 on a miss.

        ``time`` (N,): the rays' times, for moving objects (None: the scene at ``t = 0``).
        """
        o, d = coordinates(origin), coordinates(direction)
        t_best = np.full(len(origin), np.inf, dtype=self.dtype)
        obj = np.full(len(origin), -1, dtype=np.intp)
        for shapes, ids in self.kinds:
            for object_id, t in zip(ids, shapes.distances(o, d, self._motion(ids, time))):
                closer = t < t_best
                t_best = np.where(closer, t, t_best)
                obj = np.where(closer, object_id, obj)
        return t_best, obj

    def refine(self, point: np.ndarray, obj: np.ndarray, time=None):
        """Hit points ``point[i]`` on objects ``obj[i]`` projected onto the surface, and ``Ng`` there.

        With ``time``, each object is where it is at the ray's time (projected at rest, moved back).

        Returns
        -------
        point, geometric_normal : ndarray, shape (N, 3)
            ``Ng`` is the outward unit normal.
        """
        if time is not None:
            shift = np.take(self.velocity, obj, axis=0) * time[:, None]
            refined, normal = self.refine(point - shift, obj)
            return refined + shift, normal
        if len(self.kinds) == 1:
            return self.kinds[0][0].refine(point, self.local_index[obj])
        refined, normal = np.empty_like(point), np.empty_like(point)
        kind = self.kind_of[obj]
        for k, (shapes, _) in enumerate(self.kinds):
            rows = np.flatnonzero(kind == k)
            refined[rows], normal[rows] = shapes.refine(np.take(point, rows, axis=0),
                                                        self.local_index[obj[rows]])
        return refined, normal

    def transmittance(self, origin, direction, tmax, kt: np.ndarray, time=None) -> np.ndarray:
        """Shadow-ray transmittance: the product of ``kt`` over every object met in ``(0, tmax)``.

        ``S = prod_{objects o crossing the ray} kt_o``: 1 for a clear path, 0 behind an
        opaque object (``kt = 0``), 0.5 behind one occluder of ``kt = 0.5``.

        Parameters
        ----------
        origin, direction : ndarray, shape (N, 3)
        tmax : ndarray, shape (N,)
            Distance to the light (``inf`` for a directional light).
        kt : ndarray, shape (n_objects,)
            Each object's transmission coefficient.
        time : ndarray, shape (N,), optional
            The rays' times, for moving objects.
        """
        o, d = coordinates(origin), coordinates(direction)
        s = np.ones(len(origin), dtype=self.dtype)
        for shapes, ids in self.kinds:
            for object_id, crossed in zip(ids, shapes.crossings(o, d, tmax, self._motion(ids, time))):
                s = np.where(crossed, s * kt[object_id], s)
        return s
