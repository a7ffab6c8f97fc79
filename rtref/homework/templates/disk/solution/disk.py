"""Assignment 5, a solution: Shirley and Chiu's concentric map, and points on a disk in space.

The instructor's answer key (``rtref homework new disk DIR --solution``), written out on whole
arrays without calling rtref's own.
"""

import numpy as np


def concentric_disk(u):
    """The concentric map: ``r = a, phi = (pi/4) b/a`` where ``|a| > |b|``, else ``r = b,
    phi = pi/2 - (pi/4) a/b``, with ``(a, b) = 2u - 1``; the point ``r (cos phi, sin phi)``."""
    u = np.asarray(u)
    dtype = np.dtype(np.float32 if u.dtype == np.float32 else np.float64)
    a = (2 * u[..., 0] - 1).astype(dtype, copy=False)
    b = (2 * u[..., 1] - 1).astype(dtype, copy=False)
    first = np.abs(a) > np.abs(b)
    r = np.where(first, a, b)
    safe_a = np.where(a == 0, 1, a)
    safe_b = np.where(b == 0, 1, b)
    quarter = dtype.type(np.pi / 4)
    phi = np.where(first, quarter * b / safe_a, 2 * quarter - quarter * a / safe_b)
    return np.stack([r * np.cos(phi), r * np.sin(phi)], axis=-1)


def disk_points(center, normal, radius, u):
    """``C + R (x e1 + y e2)`` with ``(x, y) = concentric_disk(u)`` and ``(e1, e2, n)`` orthonormal.

    ``e1 = normalize(axis x n)`` for the coordinate axis least aligned with ``n``, ``e2 = n x e1``.
    """
    n = np.asarray(normal, dtype=np.float64)
    n = n / np.linalg.norm(n)
    axis = np.zeros(3)
    axis[np.argmin(np.abs(n))] = 1.0
    e1 = np.cross(axis, n)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(n, e1)
    xy = concentric_disk(np.asarray(u))
    return np.asarray(center, dtype=np.float64) + radius * (xy[:, :1] * e1 + xy[:, 1:] * e2)
