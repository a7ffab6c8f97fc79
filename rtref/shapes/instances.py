"""What the analytic shapes share: a loop over instances, never over rays.

An analytic shape (sphere, plane, rect, disk) intersects the whole batch with one instance
at a time (:meth:`Shape.distances`), each formula running on arrays of one number per ray.
:class:`Instances` turns those per-instance answers into the :class:`rtref.base.shape.Shape`
queries: the nearest hit and the shadow transmittance.
"""

from __future__ import annotations

import numpy as np

__all__ = ["Instances", "rows"]


def rows(values, dtype, width=3) -> np.ndarray:
    """A list of vectors as an ``(S, width)`` array of ``dtype``."""
    return np.asarray(values, dtype=dtype).reshape(-1, width)


class Instances:
    """Nearest hits and transmittance from a shape's per-instance ``distances`` and ``crossings``."""

    def origins(self, origin, motion):
        """The ray origins to intersect each instance with (moved back to it, for motion blur)."""
        if motion is None:
            return [origin] * len(self)
        return (motion.origin(origin, i) for i in range(len(self)))

    def distances(self, origin, direction, motion=None):
        """For each instance in turn, the ``t`` (N,) of each ray's first hit in ``(0, inf)``, else ``inf``."""
        raise NotImplementedError

    def crossings(self, origin, direction, tmax, motion=None):
        """For each instance, whether it meets each ray in ``(0, tmax)``: the first hit is before ``tmax``."""
        for t in self.distances(origin, direction, motion):
            yield t < tmax

    def nearest(self, origin, direction, motion=None, so_far=None):
        t_best, index, ids = so_far if so_far is not None else (
            np.full(len(origin), np.inf, dtype=origin.dtype), np.full(len(origin), -1, dtype=np.intp), None)
        for i, t in enumerate(self.distances(origin, direction, motion)):
            closer = t < t_best                      # strict: a NaN never wins, the first of equals does
            np.copyto(t_best, t, where=closer)
            np.copyto(index, i if ids is None else ids[i], where=closer)
        return t_best, index

    def transmittance(self, origin, direction, tmax, kt, motion=None, out=None):
        s = np.ones(len(origin), dtype=origin.dtype) if out is None else out
        for i, t in enumerate(self.distances(origin, direction, motion)):
            np.multiply(s, kt[i], out=s, where=t < tmax)   # S *= kt_i where the ray meets instance i
        return s
