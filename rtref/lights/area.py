"""Area lights (rectangle, disk, sphere): points on them for soft shadows, and their estimator.

The model
---------
An area light of intensity ``I = intensity * color`` is a Lambertian emitter of radiance
``L_e = I / A_proj``, ``A_proj`` the area it shows along its normal (``w h`` for a rectangle,
``pi R^2`` for a disk or a sphere): seen from afar it is the point light of the same
intensity (along its normal). Rectangles and disks emit from the side of their ``normal``
only. The light reaching a shading point ``P`` of normal ``N`` is the integral over the
light's surface

    E = integral over A of  V(P, Q) L_e cos(theta_r) cos(theta_l) / r^2  dA(Q)

with ``r = |Q - P|``, ``L = (Q - P) / r``, ``cos(theta_r) = N.L``, ``cos(theta_l) = -n_Q.L``
(``n_Q`` the light's normal at ``Q``) and ``V`` the shadow ray's transmittance. That is the
radiometric light of ``falloff = "inverse_square"``; with ``falloff = "none"`` (the Whitted
model's lights, which do not fall off) the ``1 / r^2`` is left out.

The estimator
-------------
Each light is a map ``u -> Q(u)`` of the unit square onto its surface that is uniform in area
(``dA = A du``): the rectangle directly, the disk through the concentric map, the sphere by
``z = 1 - 2 u2``, ``phi = 2 pi u1`` (Archimedes). With ``m`` samples ``u_k`` of density
``p(u_k)`` per shading point, the Phong shading of the light is

    (1/m) sum_k  S_k  f_k  I (kd C N.L_k + ks max(0, R.L_k)^n),
    f_k = kappa max(0, cos theta_l) / (p(u_k) r_k^2),     kappa = A / A_proj,

(without ``r_k^2`` for ``falloff = "none"``): ``f_k`` takes the place of a point light's
``f(r)``, and the mean is an unbiased estimate of the integral. Uniform sampling has
``p = 1``. Importance sampling (:class:`rtref.lights.importance.BlockTable`) tabulates the weighting
function ``w(u) = max(0, cos theta_r) max(0, cos theta_l) / r^2`` (the unshadowed
diffuse integrand; without ``1 / r^2`` for ``falloff = "none"``) per shading point: each
cell of a ``TABLE_SIDE x TABLE_SIDE`` grid weighs the mean of ``w`` at its corners, plus
``FLOOR`` times the mean cell weight (so that no cell where the integrand is not zero has
zero density), and the samples are drawn in blocks of equal weight. Where the light is
small for its distance (its bounding radius below ``NEAR`` times the distance to its
centre) the weighting function is nearly constant over it, the blocks would be nearly the
strata themselves, and no table is built: those points sample uniformly (``p = 1``). Each
point's density is that of the scheme it used, so the estimate stays unbiased.
"""

from __future__ import annotations

import numpy as np

from rtref.lights.importance import BlockTable
from rtref.integrator.rays import take_rows
from rtref.samplers import concentric_disk
from rtref.scene import Light
from rtref.util.vecmath import cross, dot, norm, orthonormal_basis

__all__ = ["AREA_LIGHT_TYPES", "AreaLight", "LightSampler", "TABLE_SIDE", "FLOOR", "NEAR"]

AREA_LIGHT_TYPES = ("rect", "disk", "sphere")
TABLE_SIDE = 6      # cells of the importance table along each axis
FLOOR = 0.1         # each cell keeps at least this fraction of the mean cell weight (pdf > 0)
TABLE_BLOCK = 2048  # shading points per block when building tables (their arrays stay in cache)
NEAR = 0.25         # tables only where the light's extent exceeds this fraction of its distance


class AreaLight:
    """The geometry of one area light, in the render's dtype.

    Attributes
    ----------
    area : float
        ``A``: ``w h``, ``pi R^2`` or ``4 pi R^2``.
    kappa : float
        ``A / A_proj``: 1 for rectangles and disks, 4 for spheres.
    extent : float
        The radius of the smallest sphere about the centre that holds the light.
    exponent : int
        2 for ``falloff = "inverse_square"``, 0 for ``"none"``.
    """

    def __init__(self, light: Light, dtype):
        self.type = light.type
        self.dtype = np.dtype(dtype)
        self.center = np.asarray(light.position, dtype=self.dtype)
        self.normal = np.asarray(light.normal, dtype=self.dtype)
        self.exponent = 2 if light.falloff == "inverse_square" else 0
        self.samples = light.samples
        self._corners = {}
        if self.type == "rect":
            up = np.asarray(light.up, dtype=self.dtype)
            w, h = light.size
            self.axes = (cross(up, self.normal) * (w / 2), up * (h / 2))
            self.area, self.kappa, self.extent = w * h, 1.0, float(np.hypot(w, h)) / 2
        elif self.type == "disk":
            self.axes = tuple(a * light.radius for a in orthonormal_basis(self.normal))
            self.area, self.kappa, self.extent = np.pi * light.radius ** 2, 1.0, light.radius
        else:
            self.radius = light.radius
            self.area, self.kappa, self.extent = 4 * np.pi * light.radius ** 2, 4.0, light.radius

    def points(self, uv: np.ndarray):
        """Points ``Q(u)`` (..., 3) on the light and its unit normals there, for ``uv`` (..., 2).

        Rectangle: ``Q = C + (2 u1 - 1) (w/2) x + (2 u2 - 1) (h/2) y``; disk: ``C + R (a e1 + b e2)``
        with ``(a, b)`` the concentric map of ``u``; sphere: ``C + R n`` with
        ``n = (sqrt(1 - z^2) cos phi, sqrt(1 - z^2) sin phi, z)``.

        Examples
        --------
        >>> rect = AreaLight(Light(type="rect", position=(0, 2, 0), size=(2.0, 1.0)), np.float64)
        >>> q, n = rect.points(np.array([[1.0, 0.5], [0.5, 1.0]]))
        >>> q.tolist(), n[0].tolist()
        ([[1.0, 2.0, 0.0], [0.0, 2.0, 0.5]], [0.0, -1.0, 0.0])
        """
        uv = np.asarray(uv, dtype=self.dtype)
        if self.type == "sphere":
            z = 1 - 2 * uv[..., 1]
            phi = (2 * np.pi) * uv[..., 0]
            s = np.sqrt(np.maximum(1 - z * z, 0))
            n = np.stack([s * np.cos(phi), s * np.sin(phi), z], axis=-1)
            return self.center + self.radius * n, n
        ab = 2 * uv - 1 if self.type == "rect" else concentric_disk(uv)
        q = self.center + ab[..., :1] * self.axes[0] + ab[..., 1:] * self.axes[1]
        return q, np.broadcast_to(self.normal, q.shape)

    def corners(self, side: int):
        """The points (relative to the centre) and normals at the ``(side + 1)^2`` corners of the table's grid."""
        if side not in self._corners:
            grid = np.linspace(0, 1, side + 1)
            uv = np.stack(np.meshgrid(grid, grid, indexing="ij"), axis=-1).reshape(-1, 2)
            q, n = self.points(uv)
            self._corners[side] = (np.ascontiguousarray(q - self.center), np.ascontiguousarray(n))
        return self._corners[side]


def _corner_table(light: AreaLight, point, normal, side: int) -> np.ndarray:
    """Cell weights (N, side, side): the mean of ``w`` at each cell's four corners, floored.

    The corners ``Q_c`` (and normals ``n_c``) are the same for every shading point, so with
    ``d = Q_c - P`` the products ``N.d``, ``n_c.d`` and ``|d|^2`` are matrix products over all
    corners at once (coordinates relative to the light's centre).
    """
    qc, nc = light.corners(side)
    p = point - light.center
    n_dot_d = normal @ qc.T - dot(normal, p)[:, None]                 # N.(Q - P)
    emit = (nc * qc).sum(axis=1) - p @ nc.T                          # n_Q.(Q - P) = -r cos(theta_l)
    r2 = np.maximum((qc * qc).sum(axis=1) - 2 * (p @ qc.T) + dot(p, p)[:, None], 1e-30)
    w = np.maximum(n_dot_d, 0) * np.maximum(-emit, 0) / (r2 * r2 if light.exponent else r2)
    w = w.reshape(len(point), side + 1, side + 1)
    cells = (w[:, :-1, :-1] + w[:, 1:, :-1] + w[:, :-1, 1:] + w[:, 1:, 1:]) * 0.25
    mean = cells.mean(axis=(1, 2), keepdims=True)
    return cells + FLOOR * mean + (mean == 0)


def _tables(light: AreaLight, point, normal) -> np.ndarray:
    """:func:`_corner_table` for every shading point, in blocks of ``TABLE_BLOCK`` points.

    The ``(N, (side + 1)^2)`` temporaries of a whole chunk do not fit in the processor's cache;
    blocks of a few thousand points do, which makes the tables several times faster.
    """
    cells = np.empty((len(point), TABLE_SIDE, TABLE_SIDE), dtype=light.dtype)
    for start in range(0, len(point), TABLE_BLOCK):      # a loop over blocks of rays
        block = slice(start, start + TABLE_BLOCK)
        cells[block] = _corner_table(light, point[block], normal[block], TABLE_SIDE)
    return cells


class LightSampler:
    """Draws points on one area light for a batch of shading points.

    Parameters
    ----------
    light : AreaLight
    point, normal : ndarray, shape (N, 3)
        Shading points and their normals (on the side the light must be).
    importance : bool
        Sample in blocks of equal weight (True) or uniformly in area (False); with True,
        the shading points far from the light (``NEAR``) sample uniformly too.
    """

    def __init__(self, light: AreaLight, point, normal, importance: bool):
        self.light, self.point = light, point
        self.near = np.zeros(0, dtype=np.intp)
        if importance:
            to_light = point - light.center
            self.near = np.flatnonzero(dot(to_light, to_light) * NEAR**2 < light.extent**2)
        if len(self.near):
            self.table = BlockTable(_tables(light, take_rows(point, self.near), take_rows(normal, self.near)))

    def sample(self, u: np.ndarray):
        """One light sample per shading point from stratified ``u`` (N, 2).

        Returns
        -------
        L : ndarray, shape (N, 3)
            Unit vectors towards the sampled points ``Q``.
        r : ndarray, shape (N,)
            Distances to them (the shadow rays' length).
        f : ndarray, shape (N,)
            ``kappa max(0, cos theta_l) / (p r^e m)``: the estimator's factor (module notes),
            already divided by the light's ``m`` samples per shading point.
        """
        light = self.light
        uv, pdf = u, 1
        if len(self.near):
            uv, pdf = u.copy(), np.ones(len(u), dtype=light.dtype)
            uv[self.near], pdf[self.near] = self.table.sample(take_rows(u, self.near))
        q, n_q = light.points(uv)
        d = q - self.point
        r = norm(d)
        L = d / np.where(r > 0, r, 1)[:, None]
        f = np.maximum(-dot(n_q, L), 0) * (light.kappa / light.samples) / pdf
        if light.exponent:
            f = f / (r * r)
        return L, r, f.astype(light.dtype, copy=False)
