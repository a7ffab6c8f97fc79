"""The sphere as an emitter: sampled by solid angle, in the cone of directions it fills."""

from __future__ import annotations

import numpy as np

from rtref.lights.emitters import Emitter, EmitterSample, float_dtype
from rtref.util.vecmath import dot, orthonormal_basis, take_rows

__all__ = ["SphereEmitter"]


class SphereEmitter(Emitter):
    """A sphere (:class:`rtref.shapes.sphere.Spheres`), sampled uniformly in the cone it subtends.

    Notes
    -----
    Seen from ``x`` at distance ``d_c = |C - x|`` from the centre, a sphere of radius ``r``
    fills the cone about ``w_c = (C - x) / d_c`` of half-angle ``theta_max``,
    ``sin^2 theta_max = r^2 / d_c^2``, a solid angle ``Omega = 2 pi (1 - cos theta_max)``.
    Directions uniform in it (pbrt's sampling of a sphere by solid angle) have ``p_omega = 1 / Omega``::

        cos theta = 1 - u_1 (1 - cos theta_max),   phi = 2 pi u_2,
        wi = sin theta cos phi e_1 + sin theta sin phi e_2 + cos theta w_c

    (``e_1, e_2, w_c`` an orthonormal frame). The ray meets the sphere first at::

        t = d_c cos theta - sqrt(r^2 - d_c^2 sin^2 theta)
          = (d_c^2 - r^2) / (d_c cos theta + sqrt(r^2 - d_c^2 sin^2 theta)),

    the second form free of cancellation, and ``Q = x + t wi`` is the point on the sphere.
    ``1 - cos theta_max`` is computed as ``sin^2 theta_max / (1 + cos theta_max)``, exact for
    a small far sphere, where ``cos theta_max`` rounds to 1. From outside, a ray meets the
    outer face first, so ``L_e`` is seen where the front emits. From inside (``d_c < r``) every
    direction meets the sphere: it falls back to sampling uniformly in area (:class:`Emitter`).
    """

    def distance(self, x, wi):
        """The near root from outside, the far root from inside (the shape's ``intersect`` kernel)."""
        dtype = x.dtype
        return self.shape.intersect(x, wi, self.shape.center[self.index].astype(dtype, copy=False),
                                    dtype.type(self.shape.radius[self.index]))

    def _cone(self, x):
        """``w_c`` (N, 3), ``d_c``, ``r``, ``sin^2 theta_max``, ``1 - cos theta_max`` and ``d_c >= r`` (N,)."""
        dtype = x.dtype
        c = self.shape.center[self.index].astype(dtype, copy=False)
        r = dtype.type(self.shape.radius[self.index])
        to_c = c - x
        dc = np.sqrt(dot(to_c, to_c))
        outside = dc >= r
        with np.errstate(divide="ignore", invalid="ignore"):
            wc = to_c / np.where(dc > 0, dc, 1)[:, None]
            sin2_max = np.minimum((r / dc) ** 2, 1)
        one_minus_cos_max = sin2_max / (1 + np.sqrt(1 - sin2_max))
        return wc, dc, r, sin2_max, one_minus_cos_max, outside

    def sample(self, x, u):
        """Directions uniform in the sphere's cone from the points ``x`` (N, 3) outside it; in area from inside."""
        dtype = float_dtype(x)
        x, u = np.asarray(x, dtype=dtype), np.asarray(u, dtype=dtype)
        wc, dc, r, sin2_max, omc, outside = self._cone(x)
        one = dtype.type(1)
        u1, u2 = u[:, 0], u[:, 1]
        one_minus_cos = u1 * omc                                   # 1 - cos theta, exactly
        cos_t = one - one_minus_cos
        sin2_t = one_minus_cos * (2 - one_minus_cos)               # (1 - cos)(1 + cos)
        sin_t = np.sqrt(sin2_t)
        phi = dtype.type(2 * np.pi) * u2
        e1, e2 = orthonormal_basis(wc)
        wi = (sin_t * np.cos(phi))[:, None] * e1 + (sin_t * np.sin(phi))[:, None] * e2 + cos_t[:, None] * wc
        half_chord = dc * np.sqrt(np.maximum(sin2_max - sin2_t, 0))
        with np.errstate(divide="ignore", invalid="ignore"):
            dist = (dc - r) * (dc + r) / (dc * cos_t + half_chord)
        pdf = one / (dtype.type(2 * np.pi) * omc)
        Le = np.broadcast_to(self.radiance(np.ones(1, dtype=dtype), dtype), wi.shape).copy()
        inside = np.flatnonzero(~outside)
        if len(inside):                                            # every direction hits: by area
            s = Emitter.sample(self, take_rows(x, inside), take_rows(u, inside))
            wi[inside], dist[inside], Le[inside], pdf[inside] = s
        return EmitterSample(wi, dist, Le, pdf)

    def pdf(self, x, wi):
        """``1 / (2 pi (1 - cos theta_max))`` where ``wi . w_c >= cos theta_max`` (the ray meets the sphere), else 0.

        From inside the sphere, the density of sampling by area (:meth:`Emitter.pdf`).
        """
        dtype = float_dtype(x)
        x, wi = np.asarray(x, dtype=dtype), np.asarray(wi, dtype=dtype)
        wc, dc, r, sin2_max, omc, outside = self._cone(x)
        in_cone = (1 - dot(wi, wc)) <= omc
        pdf = np.where(in_cone, 1 / (dtype.type(2 * np.pi) * omc), dtype.type(0))
        inside = np.flatnonzero(~outside)
        if len(inside):
            pdf[inside] = Emitter.pdf(self, take_rows(x, inside), take_rows(wi, inside))
        return pdf
