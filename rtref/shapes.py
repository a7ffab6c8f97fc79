"""Ray-surface intersection, vectorized over a batch of rays and all shapes of one kind.

Each kind (spheres, planes, rectangles, disks) holds the arrays of all its instances in
the scene and answers three questions for a batch of rays ``P(t) = O + t D``:

- ``hits(O, D)``: the ray parameters ``t`` of the nearest hit of every ray with every
  instance, shape ``(N, S)``, ``inf`` where there is none in ``(0, inf)``;
- ``crosses(O, D, tmax)``: whether each instance meets each ray in ``(0, tmax)``
  (shadow rays, which need every occluder, not only the nearest);
- ``normal(P, i)``: the outward geometric normal at hit points on instances ``i``.

A hit counts when ``0 < t < tmax``. Secondary rays start off the surface (see
:func:`rtref.rays.offset_origin`), so no ``t > epsilon`` is needed here. ``inf`` (never NaN)
marks a miss, so the nearest-hit choice (``argmin``) cannot be won by a NaN.
"""

from __future__ import annotations

import numpy as np

from rtref.scene import Disk, Plane, Rect, Sphere
from rtref.vecmath import cross, normalize

__all__ = ["Spheres", "Planes", "Rects", "Disks", "SHAPE_KINDS"]


def _as(values, dtype):
    return np.asarray(values, dtype=dtype)


class Spheres:
    """All spheres of a scene: centres ``C`` (S, 3), radii ``r`` (S,)."""

    def __init__(self, objects: list[Sphere], dtype):
        self.center = _as([o.center for o in objects], dtype).reshape(-1, 3)
        self.radius = _as([o.radius for o in objects], dtype)

    def roots(self, origin, direction):
        """Both ray parameters ``t_near <= t_far`` of every ray with every sphere, (N, S).

        Notes
        -----
        With ``f = O - C`` and unit ``D``, the roots of ``|f + t D|^2 = r^2`` are
        ``t = -(f.D) +- sqrt(Delta)``. The discriminant is computed geometrically as
        ``Delta = r^2 - |f - (f.D) D|^2`` (the squared half chord), which keeps its accuracy
        when the sphere is far or small, where ``(f.D)^2 - (|f|^2 - r^2)`` cancels
        catastrophically. The roots are the stable pair ``q = -(f.D) - sign(f.D) sqrt(Delta)``,
        ``t = q`` and ``t = (|f|^2 - r^2) / q`` (no subtraction of nearly equal numbers).
        Rays that miss get ``inf`` for both.
        """
        f = origin[:, None, :] - self.center[None, :, :]
        b = np.einsum("nsk,nk->ns", f, direction)
        chord = f - b[..., None] * direction[:, None, :]
        delta = self.radius**2 - np.einsum("nsk,nsk->ns", chord, chord)
        miss = delta < 0
        sign = np.where(b >= 0, 1, -1).astype(b.dtype)
        q = -b - sign * np.sqrt(np.where(miss, 0, delta))
        c = np.einsum("nsk,nsk->ns", f, f) - self.radius**2
        t_other = np.divide(c, q, out=np.zeros_like(q), where=q != 0)
        t_near = np.where(miss, np.inf, np.minimum(q, t_other))
        t_far = np.where(miss, np.inf, np.maximum(q, t_other))
        return t_near, t_far

    def hits(self, origin, direction):
        t_near, t_far = self.roots(origin, direction)
        return np.where(t_near > 0, t_near, np.where(t_far > 0, t_far, np.inf))

    def crosses(self, origin, direction, tmax):
        t_near, t_far = self.roots(origin, direction)
        tmax = tmax[:, None]
        return ((t_near > 0) & (t_near < tmax)) | ((t_far > 0) & (t_far < tmax))

    def normal(self, point, i):
        """``N = (P - C) / r``."""
        return (point - self.center[i]) / self.radius[i][:, None]


class Planes:
    """All infinite planes: a point ``Q`` and unit normal ``n`` each."""

    def __init__(self, objects: list[Plane], dtype):
        self.point = _as([o.point for o in objects], dtype).reshape(-1, 3)
        self.unit_normal = normalize(_as([o.normal for o in objects], dtype).reshape(-1, 3))

    def plane_t(self, origin, direction):
        """``t = ((Q - O).n) / (D.n)``, ``inf`` for rays parallel to the plane (``D.n = 0``)."""
        denom = direction @ self.unit_normal.T
        numer = (self.point * self.unit_normal).sum(axis=1) - origin @ self.unit_normal.T
        t = np.divide(numer, denom, out=np.full_like(denom, np.inf), where=denom != 0)
        return np.where(t > 0, t, np.inf)

    def hits(self, origin, direction):
        return self.plane_t(origin, direction)

    def crosses(self, origin, direction, tmax):
        return self.hits(origin, direction) < tmax[:, None]

    def normal(self, point, i):
        return self.unit_normal[i]


class Rects(Planes):
    """Rectangles: centre, unit normal, unit ``up`` (height axis) and ``right`` (width axis), size."""

    def __init__(self, objects: list[Rect], dtype):
        self.point = _as([o.center for o in objects], dtype).reshape(-1, 3)
        self.unit_normal = normalize(_as([o.normal for o in objects], dtype).reshape(-1, 3))
        self.up = normalize(_as([o.up for o in objects], dtype).reshape(-1, 3))
        self.right = cross(self.up, self.unit_normal)
        self.half = _as([o.size for o in objects], dtype).reshape(-1, 2) / 2

    def hits(self, origin, direction):
        """The plane's ``t`` where the hit point lies within ``|x| <= w/2``, ``|y| <= h/2``."""
        t = self.plane_t(origin, direction)
        finite = np.where(np.isfinite(t), t, 0)
        local = origin[:, None, :] + finite[..., None] * direction[:, None, :] - self.point
        x = np.einsum("nsk,sk->ns", local, self.right)
        y = np.einsum("nsk,sk->ns", local, self.up)
        inside = (np.abs(x) <= self.half[:, 0]) & (np.abs(y) <= self.half[:, 1])
        return np.where(inside, t, np.inf)


class Disks(Planes):
    """Disks: centre, unit normal, radius."""

    def __init__(self, objects: list[Disk], dtype):
        self.point = _as([o.center for o in objects], dtype).reshape(-1, 3)
        self.unit_normal = normalize(_as([o.normal for o in objects], dtype).reshape(-1, 3))
        self.radius = _as([o.radius for o in objects], dtype)

    def hits(self, origin, direction):
        """The plane's ``t`` where the hit point lies within ``|P - C| <= r``."""
        t = self.plane_t(origin, direction)
        finite = np.where(np.isfinite(t), t, 0)
        local = origin[:, None, :] + finite[..., None] * direction[:, None, :] - self.point
        inside = np.einsum("nsk,nsk->ns", local, local) <= self.radius**2
        return np.where(inside, t, np.inf)


SHAPE_KINDS = {"sphere": Spheres, "plane": Planes, "rect": Rects, "disk": Disks}
