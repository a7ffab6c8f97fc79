"""The scene's shapes as one object: nearest hits, normals and shadow transmittance.

:class:`World` groups the scene's objects by kind (all spheres in one
:class:`rtref.shapes.Spheres`, and so on) and loops over kinds and instances, never over
rays. Objects keep their index in ``scene.objects`` ("object ids") throughout.
"""

from __future__ import annotations

import numpy as np

from rtref.scene import Scene
from rtref.shapes import SHAPE_KINDS

__all__ = ["World", "coordinates"]


def coordinates(v: np.ndarray) -> np.ndarray:
    """``(N, 3)`` vectors as a ``(3, N)`` array: three contiguous coordinate arrays."""
    return np.ascontiguousarray(v.T)


class World:
    """The geometry of a scene in one dtype.

    Parameters
    ----------
    scene : Scene
    dtype : numpy dtype
    """

    def __init__(self, scene: Scene, dtype=np.float64):
        self.dtype = np.dtype(dtype)
        self.kinds = []  # (shapes of one kind, their object ids)
        n = len(scene.objects)
        self.kind_of = np.zeros(n, dtype=np.intp)
        self.local_index = np.zeros(n, dtype=np.intp)
        for kind, cls in SHAPE_KINDS.items():
            ids = [i for i, o in enumerate(scene.objects) if o.type == kind]
            if ids:
                self.kind_of[ids] = len(self.kinds)
                self.local_index[ids] = np.arange(len(ids))
                self.kinds.append((cls([scene.objects[i] for i in ids], self.dtype), np.asarray(ids)))

    def nearest(self, origin: np.ndarray, direction: np.ndarray):
        """The nearest hit of each ray: ``t`` (N,), ``inf`` on a miss, and the object id (N,), -1 on a miss."""
        o, d = coordinates(origin), coordinates(direction)
        t_best = np.full(len(origin), np.inf, dtype=self.dtype)
        obj = np.full(len(origin), -1, dtype=np.intp)
        for shapes, ids in self.kinds:
            for object_id, t in zip(ids, shapes.distances(o, d)):
                closer = t < t_best
                t_best = np.where(closer, t, t_best)
                obj = np.where(closer, object_id, obj)
        return t_best, obj

    def refine(self, point: np.ndarray, obj: np.ndarray):
        """Hit points ``point[i]`` on objects ``obj[i]`` projected onto the surface, and ``Ng`` there.

        Returns
        -------
        point, geometric_normal : ndarray, shape (N, 3)
            ``Ng`` is the outward unit normal.
        """
        if len(self.kinds) == 1:
            return self.kinds[0][0].refine(point, self.local_index[obj])
        refined, normal = np.empty_like(point), np.empty_like(point)
        kind = self.kind_of[obj]
        for k, (shapes, _) in enumerate(self.kinds):
            rows = np.flatnonzero(kind == k)
            refined[rows], normal[rows] = shapes.refine(np.take(point, rows, axis=0),
                                                        self.local_index[obj[rows]])
        return refined, normal

    def transmittance(self, origin, direction, tmax, kt: np.ndarray) -> np.ndarray:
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
        """
        o, d = coordinates(origin), coordinates(direction)
        s = np.ones(len(origin), dtype=self.dtype)
        for shapes, ids in self.kinds:
            for object_id, crossed in zip(ids, shapes.crossings(o, d, tmax)):
                s = np.where(crossed, s * kt[object_id], s)
        return s
