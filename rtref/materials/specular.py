"""The delta lobes of a BSDF: the perfect mirror and smooth glass.

Each scatters a direction ``wo`` into one or two directions only, so its ``f`` is a Dirac
delta: :meth:`evaluate` and :meth:`pdf` return 0 and :meth:`sample` does all the work (see the
conventions of :mod:`rtref.materials.bsdf`). The directions are those of the Whitted tracer,
from the same formulas (:func:`rtref.util.optics.reflect`, :func:`rtref.util.optics.refract`,
:func:`rtref.util.fresnel.fresnel_dielectric`) applied to the ray's direction ``d = -wo``.
"""

from __future__ import annotations

import numpy as np

from rtref.materials.bsdf import BSDF, BSDFSample, float_type, grey
from rtref.util.fresnel import fresnel_dielectric
from rtref.util.optics import reflect, refract
from rtref.util.vecmath import dot

__all__ = ["Mirror", "Dielectric"]


class Mirror(BSDF):
    """The perfect mirror: ``wi = reflect(-wo, n)``, weight ``kr``.

    Parameters
    ----------
    kr : float
        The fraction reflected, the material's ``reflection``; grey, the same in the three
        channels (as the Whitted tracer's reflection ray carries ``kr``, not a colour).

    Notes
    -----
    With ``R = 2 (wo . n) n - wo``, the lecture's ``R = I - 2 (I . N) N`` for ``I = -wo``::

        f(wo, wi) = kr delta(wi - R) / |cos theta_i|

    so that ``L_o(wo) = kr L_i(R)``: the weight of the sample is ``kr``, its probability 1.
    The normal may face either side (``R`` does not depend on it).

    Examples
    --------
    >>> s = Mirror(0.9).sample(np.array([[0.6, 0.0, 0.8]]), np.array([[0.0, 0.0, 1.0]]), np.zeros((1, 2)))
    >>> s.wi.round(12).tolist(), s.weight.tolist(), s.pdf.tolist(), s.delta.tolist()
    ([[-0.6, 0.0, 0.8]], [[0.9, 0.9, 0.9]], [1.0], [True])
    """

    delta = True

    def __init__(self, kr: float = 1.0):
        self.kr = float(kr)

    def evaluate(self, wo, wi, n):
        return np.zeros((len(wo), 3), dtype=float_type(wo))

    def pdf(self, wo, wi, n):
        return np.zeros(len(wo), dtype=float_type(wo))

    def sample(self, wo, n, u):
        dtype = float_type(wo)
        wi = reflect(-wo, n).astype(dtype, copy=False)
        return BSDFSample(wi, np.full((len(wo), 3), self.kr, dtype=dtype), np.ones(len(wo), dtype=dtype),
                          np.ones(len(wo), dtype=bool))

    def selection_weight(self):
        return np.asarray(self.kr)


class Dielectric(BSDF):
    """A smooth interface between two dielectrics: reflection or refraction, chosen by Fresnel.

    Parameters
    ----------
    ior : float
        The refractive index of the object's inside.
    kt : float
        The material's ``transmission``: a grey factor on both events (1 for clear glass).
    outside : float
        The refractive index of the medium outside the object (1: air or vacuum).
    fresnel : bool
        True: the exact Fresnel reflectance ``F`` splits the light. False (a record with
        ``fresnel = false``, as the Whitted tracer reads it): everything is refracted, ``F = 0``,
        except under total internal reflection.

    Notes
    -----
    Let ``eta_o`` be the index on the side of ``wo`` (``outside`` where ``wo . n >= 0``, ``ior``
    where ``wo . n < 0``) and ``eta_i`` the index on the other side, ``d = -wo``,
    ``R = reflect(d, n)``, ``T = refract(d, n, eta_o, eta_i)`` and
    ``F = fresnel_dielectric(|wo . n|, eta_o, eta_i)`` (1 under total internal reflection,
    where there is no ``T``)::

        f(wo, wi) = kt F delta(wi - R) / |cos theta_i|
                  + kt (1 - F) (eta_o / eta_i)^2 delta(wi - T) / |cos theta_i|

    :meth:`sample` chooses the reflection with probability ``F`` (where ``u[:, 0] < F``) and
    the refraction with probability ``1 - F``, so the weights are ``kt`` and
    ``kt (eta_o / eta_i)^2``, and ``pdf`` is ``F`` or ``1 - F``.

    *Radiance across the interface*: a refracted beam is squeezed into a narrower cone on the
    denser side, and the quantity that is kept along it is ``L / eta^2``, not ``L``. So
    radiance arriving from the ``wi`` side leaves towards ``wo`` times ``(eta_o / eta_i)^2``
    (the non-symmetric BSDF of radiance transport, Veach 1997, section 5.2; pbrt-v4 divides by
    ``etap^2`` in its radiance mode): a camera in air looking into glass (``eta_o = 1``,
    ``eta_i = 1.5``) sees ``1 / 2.25`` of the radiance inside it, times ``1 - F``. Energy is
    still conserved: ``F + (1 - F) = 1`` of the power, times ``kt``. A light-tracing
    integrator (importance, not radiance) would leave the factor out.

    Examples
    --------
    Head-on from air into glass: ``F = 0.04``; the refracted ray goes straight on and carries
    ``1 / 1.5^2`` of the radiance:

    >>> glass = Dielectric(1.5)
    >>> z = np.array([[0.0, 0.0, 1.0]])
    >>> s = glass.sample(z, z, np.array([[0.5, 0.0]]))
    >>> (s.wi.round(12) + 0.0).tolist(), s.weight.round(6).tolist(), s.pdf.round(12).tolist()
    ([[0.0, 0.0, -1.0]], [[0.444444, 0.444444, 0.444444]], [0.96])
    """

    delta = True

    def __init__(self, ior: float, kt: float = 1.0, outside: float = 1.0, fresnel: bool = True):
        self.ior, self.kt, self.outside, self.fresnel = float(ior), float(kt), float(outside), bool(fresnel)

    def evaluate(self, wo, wi, n):
        return np.zeros((len(wo), 3), dtype=float_type(wo))

    def pdf(self, wo, wi, n):
        return np.zeros(len(wo), dtype=float_type(wo))

    def interface(self, wo, n):
        """``eta_o``, ``eta_i`` (N,): the indices on the side of ``wo`` and on the other side."""
        outside = dot(wo, n) >= 0
        dtype = float_type(wo)
        return (np.where(outside, self.outside, self.ior).astype(dtype),
                np.where(outside, self.ior, self.outside).astype(dtype))

    def split(self, wo, n):
        """The refracted directions ``T`` (NaN under TIR), the reflectance ``F`` and ``eta_o / eta_i``."""
        eta_o, eta_i = self.interface(wo, n)
        t, tir = refract(-wo, n, eta_o, eta_i)
        cos_o = np.clip(np.abs(dot(wo, n)), 0, 1)
        F = fresnel_dielectric(cos_o, eta_o, eta_i) if self.fresnel else np.zeros_like(cos_o)
        return t, np.where(tir, 1, F).astype(cos_o.dtype), eta_o / eta_i

    def sample(self, wo, n, u):
        dtype = float_type(wo)
        t, F, eta = self.split(wo, n)
        reflected = np.asarray(u, dtype=dtype)[:, 0] < F
        wi = np.where(reflected[:, None], reflect(-wo, n), t).astype(dtype, copy=False)
        weight = self.kt * np.where(reflected, 1, eta * eta)
        pdf = np.where(reflected, F, 1 - F)
        return BSDFSample(wi, grey(weight.astype(dtype)), pdf.astype(dtype), np.ones(len(wo), dtype=bool))

    def selection_weight(self):
        return np.asarray(self.kt)
