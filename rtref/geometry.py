"""The scene's shapes as one object: nearest hits, normals and shadow transmittance.

:class:`World` groups the scene's objects by kind (all spheres in one
:class:`rtref.shapes.Spheres`, and so on) and loops over the kinds, never over rays.
Objects keep their index in ``scene.objects`` ("object ids") throughout.
"""

from __future__ import annotations

import numpy as np

from rtref.scene import Scene
from rtref.shapes import SHAPE_KINDS

__all__ = ["World"]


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
        for kind, cls in SHAPE_KINDS.items():
            ids = [i for i, o in enumerate(scene.objects) if o.type == kind]
            if ids:
                shapes = cls([scene.objects[i] for i in ids], self.dtype)
                self.kinds.append((shapes, np.asarray(ids)))
        self.count = len(scene.objects)
        self.local_index = np.zeros(self.count, dtype=np.intp)
        for _, ids in self.kinds:
            self.local_index[ids] = np.arange(len(ids))

    def nearest(self, origin: np.ndarray, direction: np.ndarray):
        """The nearest hit of each ray: ``t`` (N,), ``inf`` on a miss, and the object id (N,)."""
        n = len(origin)
        t_best = np.full(n, np.inf, dtype=self.dtype)
        obj = np.full(n, -1, dtype=np.intp)
        for shapes, ids in self.kinds:
            t = shapes.hits(origin, direction)
            k = np.argmin(t, axis=1)
            t_k = t[np.arange(n), k]
            closer = t_k < t_best
            t_best = np.where(closer, t_k, t_best)
            obj = np.where(closer, ids[k], obj)
        return t_best, obj

    def geometric_normal(self, point: np.ndarray, obj: np.ndarray) -> np.ndarray:
        """The outward unit normal ``Ng`` of object ``obj[i]`` at ``point[i]``."""
        normal = np.empty_like(point)
        for shapes, ids in self.kinds:
            rows = np.flatnonzero(np.isin(obj, ids))
            if len(rows):
                normal[rows] = shapes.normal(point[rows], self.local_index[obj[rows]])
        return normal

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
        s = np.ones(len(origin), dtype=self.dtype)
        for shapes, ids in self.kinds:
            crossed = shapes.crosses(origin, direction, tmax)
            s *= np.where(crossed, kt[ids], 1).prod(axis=1)
        return s
