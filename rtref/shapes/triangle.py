"""Ray-triangle intersection: Möller-Trumbore, and the watertight test that meshes use.

A triangle ``v0 v1 v2`` is the set of points ``P = (1 - u - v) v0 + u v1 + v v2`` with
``u, v >= 0`` and ``u + v <= 1`` (``u``, ``v``: the barycentric coordinates of ``v1`` and
``v2``). A ray ``O + t D`` meets it where ``O + t D = v0 + u e1 + v e2``, ``e1 = v1 - v0``,
``e2 = v2 - v0``: three linear equations in ``(t, u, v)``.

Two ways of solving them:

- :func:`intersect_triangle` (Möller and Trumbore 1997), Cramer's rule with scalar triple
  products: the kernel a student writes (``rtref.base.kernels.Kernels.intersect_triangle``).
  Its edge tests are made on ``u`` and ``v`` computed from each triangle's own edges, so a
  ray through the edge two triangles share can round to "outside" in both: it slips through.
- :func:`intersect_watertight` (Woop, Benthin and Wald 2013) moves the ray to the origin
  and shears space so that the ray runs along ``+z``; the edge test of the triangles
  becomes a 2D edge function ``U, V, W`` of the projected vertices, computed from the
  vertices alone, so two triangles sharing an edge compute the same number for it with
  opposite signs: a ray is never outside both. Meshes use this one (a closed mesh must
  hold every ray that starts inside: ``tests/test_mesh.py`` checks it).
"""

from __future__ import annotations

import numpy as np

__all__ = ["intersect_triangle", "intersect_watertight", "Shear", "watertight_pairs", "edge_functions_t"]


def intersect_triangle(origin, direction, v0, v1, v2):
    """Möller-Trumbore: each ray ``i`` against its own triangle ``i``.

    Parameters
    ----------
    origin, direction : ndarray, shape (N, 3)
        The rays ``O + t D``.
    v0, v1, v2 : ndarray, shape (N, 3)
        The triangles' vertices (row ``i`` is the triangle of ray ``i``).

    Returns
    -------
    t, u, v : ndarray, shape (N,)
        The distance along the ray (``inf`` on a miss, for ``t <= 0`` and for a ray
        parallel to the triangle's plane) and the barycentric coordinates of ``v1`` and
        ``v2`` at the hit (0 on a miss).

    Notes
    -----
    With ``e1 = v1 - v0``, ``e2 = v2 - v0``, ``s = O - v0``, ``p = D x e2``, ``q = s x e1``
    and ``det = e1 . p`` (zero when ``D`` is parallel to the plane), Cramer's rule gives::

        u = (s . p) / det,   v = (D . q) / det,   t = (e2 . q) / det

    and the ray hits where ``u >= 0``, ``v >= 0``, ``u + v <= 1`` and ``t > 0``.

    Examples
    --------
    >>> o, d = np.array([[0.25, 0.25, 1.0]]), np.array([[0.0, 0, -1]])
    >>> tri = np.eye(3)[[2, 0, 1]] * [[0], [1], [1]]   # (0,0,0), (1,0,0), (0,1,0)
    >>> t, u, v = intersect_triangle(o, d, tri[:1], tri[1:2], tri[2:])
    >>> t.tolist(), u.tolist(), v.tolist()
    ([1.0], [0.25], [0.25])
    """
    e1, e2, s = v1 - v0, v2 - v0, origin - v0
    p = np.cross(direction, e2)
    q = np.cross(s, e1)
    det = np.einsum("ij,ij->i", e1, p)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / det
        u = np.einsum("ij,ij->i", s, p) * inv
        v = np.einsum("ij,ij->i", direction, q) * inv
        t = np.einsum("ij,ij->i", e2, q) * inv
    hit = (det != 0) & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0) & np.isfinite(t)
    return np.where(hit, t, np.inf), np.where(hit, u, 0), np.where(hit, v, 0)


class Shear:
    """The per-ray constants of the watertight test (Woop, Benthin and Wald 2013).

    ``kz`` is the axis along which ``|D|`` is largest, ``kx``, ``ky`` the two others (swapped
    when ``D_kz < 0``, so that the triangles' winding is kept); the shear
    ``S = (D_kx / D_kz, D_ky / D_kz, 1 / D_kz)`` maps the ray onto the ``+z`` axis. All (N,).
    """

    def __init__(self, direction: np.ndarray):
        d = np.asarray(direction)
        kz = np.argmax(np.abs(d), axis=1)
        kx = (kz + 1) % 3
        ky = (kx + 1) % 3
        rows = np.arange(len(d))
        dz = d[rows, kz]
        flip = dz < 0
        kx, ky = np.where(flip, ky, kx), np.where(flip, kx, ky)
        with np.errstate(divide="ignore", invalid="ignore"):
            self.sx, self.sy, self.sz = d[rows, kx] / dz, d[rows, ky] / dz, 1.0 / dz
        self.kx, self.ky, self.kz = kx, ky, kz


def watertight_pairs(origin, shear: Shear, ray, v0, v1, v2):
    """The watertight test on pairs: ray ``ray[j]`` (of ``origin``, ``shear``) against triangle ``j``.

    Parameters
    ----------
    origin : ndarray, shape (N, 3)
        The ray origins; ``shear`` the rays' :class:`Shear`.
    ray : ndarray of int, shape (M,)
        The ray of each pair.
    v0, v1, v2 : ndarray, shape (M, 3)
        The triangle of each pair.

    Returns
    -------
    t, u, v : ndarray, shape (M,)
        As :func:`intersect_triangle`.

    Notes
    -----
    With ``A = v0 - O`` (likewise ``B``, ``C``) in the permuted axes, the sheared 2D vertices
    are ``A_x' = A_x - S_x A_z``, ``A_y' = A_y - S_y A_z``, and the edge functions::

        U = C_x' B_y' - C_y' B_x',   V = A_x' C_y' - A_y' C_x',   W = B_x' A_y' - B_y' A_x'

    The ray hits when ``U, V, W`` are all ``>= 0`` or all ``<= 0`` and ``det = U + V + W != 0``;
    then ``t = S_z (U A_z + V B_z + W C_z) / det``, ``u = V / det``, ``v = W / det``. ``U``
    depends only on ``B`` and ``C``, the shared edge's vertices, so a ray on an edge sees the
    same value from both sides. Where an edge function rounds to 0 in float32 it is
    recomputed in float64, as the paper prescribes.
    """
    k = (shear.kx[ray], shear.ky[ray], shear.kz[ray])
    sx, sy, sz = shear.sx[ray], shear.sy[ray], shear.sz[ray]
    o = origin[ray]
    rows = np.arange(len(ray))

    def sheared(vertex):
        a = vertex - o
        az = a[rows, k[2]]
        return a[rows, k[0]] - sx * az, a[rows, k[1]] - sy * az, az

    (ax, ay, az), (bx, by, bz), (cx, cy, cz) = sheared(v0), sheared(v1), sheared(v2)
    return edge_functions_t(ax, ay, az, bx, by, bz, cx, cy, cz, sz)


def edge_functions_t(ax, ay, az, bx, by, bz, cx, cy, cz, sz):
    """``(t, u, v)`` from the sheared vertices of :func:`watertight_pairs` (its notes give the formulas)."""
    U, V, W = cx * by - cy * bx, ax * cy - ay * cx, bx * ay - by * ax
    if U.dtype != np.float64:
        zero = (U == 0) | (V == 0) | (W == 0)
        if zero.any():
            f = [np.float64(x[zero]) for x in (ax, ay, bx, by, cx, cy)]
            U[zero] = f[4] * f[3] - f[5] * f[2]
            V[zero] = f[0] * f[5] - f[1] * f[4]
            W[zero] = f[2] * f[1] - f[3] * f[0]
    inside = ((U >= 0) & (V >= 0) & (W >= 0)) | ((U <= 0) & (V <= 0) & (W <= 0))
    det = U + V + W
    T = (U * az + V * bz + W * cz) * sz
    with np.errstate(divide="ignore", invalid="ignore"):
        t, u, v = T / det, V / det, W / det
    hit = inside & (det != 0) & (t > 0) & np.isfinite(t)
    return np.where(hit, t, np.inf), np.where(hit, u, 0), np.where(hit, v, 0)


def intersect_watertight(origin, direction, v0, v1, v2):
    """The watertight test, each ray ``i`` against its own triangle ``i``; as :func:`intersect_triangle`."""
    rows = np.arange(len(origin))
    return watertight_pairs(origin, Shear(direction), rows, v0, v1, v2)
