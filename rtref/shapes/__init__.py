"""Ray-surface intersection, vectorized over a batch of rays.

Each kind of shape (spheres, planes, rectangles, disks) holds the arrays of all its
instances in the scene and answers, for a batch of rays ``P(t) = O + t D``:

- ``distances(O, D)``: for each instance in turn, the ray parameter ``t`` of each ray's
  first hit with it, ``inf`` where there is none in ``(0, inf)``;
- ``crossings(O, D, tmax)``: for each instance, whether it meets each ray in ``(0, tmax)``
  (shadow rays need every occluder, not only the nearest);
- ``refine(P, i)``: hit points on instances ``i`` projected back onto the surface, and the
  outward unit geometric normals there.

Moving instances (motion blur) are handled by :class:`Motion`: at time ``t`` instance ``i``
is its shape at rest translated by ``v_i t``, and a ray ``O + s D`` meets the moved shape
where the ray ``(O - v_i t) + s D`` meets the shape at rest, at the same ``s``.

``O`` and ``D`` come as three contiguous coordinate arrays each, ``(ox, oy, oz)``: every
formula then runs on arrays of one number per ray, which stay in cache (several times
faster than ``(N, S, 3)`` arrays over all instances at once). The loop over instances is a
loop over primitives, never over rays.

A hit counts when ``0 < t < tmax``; secondary rays start off their surface (see
:func:`rtref.integrator.rays.offset_origin`), so no ``t > epsilon`` is needed. A miss is ``inf``, never
NaN, so the nearest-hit choice cannot be won by a NaN.
"""

from __future__ import annotations

import numpy as np

from rtref.scene import Disk, Plane, Rect, Sphere
from rtref.util.vecmath import cross, dot, normalize

__all__ = ["Spheres", "Planes", "Rects", "Disks", "SHAPE_KINDS", "Motion"]


def _rows(values, dtype, width=3):
    return np.asarray(values, dtype=dtype).reshape(-1, width)


class Motion:
    """The instances of one kind moving at constant velocity, seen by rays at their own times.

    Parameters
    ----------
    velocity : ndarray, shape (S, 3)
        Each instance's velocity ``v_i`` (world units per unit time).
    time : ndarray, shape (N,)
        Each ray's time ``t``.
    """

    def __init__(self, velocity: np.ndarray, time: np.ndarray):
        self.velocity, self.time = velocity, time
        self.moves = velocity.any(axis=1)

    def origin(self, o, i):
        """The ray origins relative to instance ``i`` at rest: ``O - v_i t`` (``o`` itself if it stands still)."""
        if not self.moves[i]:
            return o
        (vx, vy, vz), t = self.velocity[i], self.time
        return o[0] - vx * t, o[1] - vy * t, o[2] - vz * t


def _origins(o, n, motion):
    """The ray origins to intersect each of ``n`` instances with."""
    if motion is None:
        return [o] * n
    return (motion.origin(o, i) for i in range(n))


class Spheres:
    """All spheres of a scene: centres ``C`` (S, 3), radii ``r`` (S,)."""

    def __init__(self, objects: list[Sphere], dtype):
        self.center = _rows([o.center for o in objects], dtype)
        self.radius = np.asarray([o.radius for o in objects], dtype=dtype)

    def roots(self, o, d, i):
        """Both roots ``t_near <= t_far`` of each ray with sphere ``i``; ``delta < 0`` marks a miss.

        Notes
        -----
        With ``f = O - C`` and unit ``D``, ``|f + t D|^2 = r^2`` has the roots
        ``t = -(f.D) +- sqrt(Delta)``. The discriminant is computed geometrically,
        ``Delta = r^2 - |f - (f.D) D|^2`` (the squared half chord), which stays accurate for
        far and small spheres, where the textbook ``(f.D)^2 - (|f|^2 - r^2)`` cancels
        catastrophically. The roots are the stable pair ``q = -(f.D) - sign(f.D) sqrt(Delta)``
        and ``c / q`` with ``c = |f|^2 - r^2`` (Vieta: their product is ``c``), so no two
        nearly equal numbers are subtracted.
        """
        (cx, cy, cz), r2 = self.center[i], self.radius[i] ** 2
        fx, fy, fz = o[0] - cx, o[1] - cy, o[2] - cz
        b = fx * d[0] + fy * d[1] + fz * d[2]
        hx, hy, hz = fx - b * d[0], fy - b * d[1], fz - b * d[2]
        delta = r2 - (hx * hx + hy * hy + hz * hz)
        q = -b - np.copysign(np.sqrt(np.maximum(delta, 0)), b)
        c = (fx * fx + fy * fy + fz * fz) - r2
        with np.errstate(divide="ignore", invalid="ignore"):
            other = c / q
        return np.fmin(q, other), np.fmax(q, other), delta  # fmin/fmax: a NaN never wins

    def distances(self, o, d, motion=None):
        for i, oi in enumerate(_origins(o, len(self.radius), motion)):
            t_near, t_far, delta = self.roots(oi, d, i)
            t = np.where(t_near > 0, t_near, t_far)
            yield np.where((delta >= 0) & (t > 0), t, np.inf)

    def crossings(self, o, d, tmax, motion=None):
        for i, oi in enumerate(_origins(o, len(self.radius), motion)):
            t_near, t_far, delta = self.roots(oi, d, i)
            near = (t_near > 0) & (t_near < tmax)
            yield (delta >= 0) & (near | ((t_far > 0) & (t_far < tmax)))

    def refine(self, point, i):
        """Hit points projected back onto the spheres ``i``, and their unit normals.

        ``N = normalize(P - C)``, ``P' = C + r N``: the computed ``P`` is off the surface by its
        rounding error; projecting it back keeps that error from growing over many bounces
        (inside a mirror sphere it would otherwise push the next origin out of the sphere).
        """
        center = np.take(self.center, i, axis=0)
        normal = normalize(point - center)
        return center + self.radius[i][:, None] * normal, normal


class Planes:
    """All infinite planes: a point ``Q`` and a unit normal ``n`` each."""

    def __init__(self, objects: list[Plane], dtype):
        self.point = _rows([o.point for o in objects], dtype)
        self.unit_normal = normalize(_rows([o.normal for o in objects], dtype))

    def plane_t(self, o, d, i):
        """``t = ((Q - O).n) / (D.n)``; ``inf`` where it is not positive or ``D.n = 0``."""
        nx, ny, nz = self.unit_normal[i]
        denom = d[0] * nx + d[1] * ny + d[2] * nz
        numer = (self.point[i] @ self.unit_normal[i]) - (o[0] * nx + o[1] * ny + o[2] * nz)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = numer / denom
        return np.where(t > 0, t, np.inf)  # NaN (0/0) and -inf fail the test

    def inside(self, o, d, t, i):
        """Whether the hit point at ``t`` lies on the bounded shape (always, for a plane)."""
        return None

    def distances(self, o, d, motion=None):
        for i, oi in enumerate(_origins(o, len(self.point), motion)):
            t = self.plane_t(oi, d, i)
            inside = self.inside(oi, d, t, i)
            yield t if inside is None else np.where(inside, t, np.inf)

    def crossings(self, o, d, tmax, motion=None):
        for t in self.distances(o, d, motion):
            yield t < tmax

    def refine(self, point, i):
        """Hit points projected back onto the planes ``i``, ``P' = P - ((P - Q).n) n``, and ``n``."""
        n, q = np.take(self.unit_normal, i, axis=0), np.take(self.point, i, axis=0)
        distance = dot(point - q, n)
        return point - distance[:, None] * n, n

    def local_point(self, o, d, t, i):
        """The hit point relative to the shape's centre, ``O + t D - Q``, as three arrays."""
        t = np.where(np.isfinite(t), t, 0)
        q = self.point[i]
        return o[0] + t * d[0] - q[0], o[1] + t * d[1] - q[1], o[2] + t * d[2] - q[2]


class Rects(Planes):
    """Rectangles: centre, unit normal, unit ``up`` (height) and ``right`` (width) axes, size."""

    def __init__(self, objects: list[Rect], dtype):
        self.point = _rows([o.center for o in objects], dtype)
        self.unit_normal = normalize(_rows([o.normal for o in objects], dtype))
        self.up = normalize(_rows([o.up for o in objects], dtype))
        self.right = cross(self.up, self.unit_normal)
        self.half = _rows([o.size for o in objects], dtype, width=2) / 2

    def inside(self, o, d, t, i):
        """``|x| <= w/2`` and ``|y| <= h/2`` in the rectangle's own axes."""
        px, py, pz = self.local_point(o, d, t, i)
        (rx, ry, rz), (ux, uy, uz) = self.right[i], self.up[i]
        x = px * rx + py * ry + pz * rz
        y = px * ux + py * uy + pz * uz
        return (np.abs(x) <= self.half[i, 0]) & (np.abs(y) <= self.half[i, 1])


class Disks(Planes):
    """Disks: centre, unit normal, radius."""

    def __init__(self, objects: list[Disk], dtype):
        self.point = _rows([o.center for o in objects], dtype)
        self.unit_normal = normalize(_rows([o.normal for o in objects], dtype))
        self.radius = np.asarray([o.radius for o in objects], dtype=dtype)

    def inside(self, o, d, t, i):
        """``|P - C| <= r``."""
        px, py, pz = self.local_point(o, d, t, i)
        return px * px + py * py + pz * pz <= self.radius[i] ** 2


SHAPE_KINDS = {"sphere": Spheres, "plane": Planes, "rect": Rects, "disk": Disks}
