"""Sampling wavelengths: the visible-light density and hero-wavelength sampling.

Hero-wavelength sampling (Wilkie, Nawaz, Droske, Weidlich and Hanika, "Hero Wavelength
Spectral Sampling", EGSR 2014): each pixel sample draws one *hero* wavelength and carries
``HEROES - 1`` more, rotated from it by equal steps of the sampled domain. rtref carries 8
(Wilkie et al. use 4): a ray's colour work grows with them but its intersections do not, and
with 8 a scene without dispersion renders within 50 dB of its RGB image at 16 samples per
pixel (4: within about 38 dB, measured on the bundled scenes). All of them
follow the same path as long as nothing depends on wavelength, so one path estimates the
spectrum at several wavelengths at once; a dispersive refraction sends each of them its
own way (:mod:`rtref.spectral.transport`).

The rotation is done on the primary sample ``u`` in ``[0, 1)``, then mapped through the
inverse of the cumulative distribution of the wavelength density, so that every
wavelength of the set has that density:

    u_k = (u + k / HEROES) mod 1,    lambda_k = P^-1(u_k)

The density is pbrt-v4's visible-wavelength density (Pharr, Jakob and Humphreys,
*Physically Based Rendering*, 4th ed., section 4.6.5),
``p(lambda) ~ 1 / cosh^2(0.0072 (lambda - 538))``, cut to :data:`LAMBDA_MIN` to
:data:`LAMBDA_MAX`, whose cumulative distribution inverts in closed form (``tanh``).
The pixel's samples draw ``u`` as a shifted lattice
(:meth:`rtref.samplers.dimensions.PixelDimensions.wavelength`): with ``s`` samples per
pixel, the pixel's ``HEROES s`` wavelengths lie one in each of ``HEROES s`` strata of equal
probability.
"""

from __future__ import annotations

import numpy as np

__all__ = ["LAMBDA_MIN", "LAMBDA_MAX", "HEROES", "visible_pdf", "sample_visible", "hero_wavelengths"]

LAMBDA_MIN = 380.0
"""Shortest wavelength sampled (nm): where the RGB-to-spectrum basis begins."""
LAMBDA_MAX = 780.0
"""Longest wavelength sampled (nm)."""
HEROES = 8
"""Wavelengths per pixel sample: the hero and seven rotated from it; the tracer's channels hold their radiance."""

_K, _MID = 0.0072, 538.0
_T0, _T1 = np.tanh(_K * (LAMBDA_MIN - _MID)), np.tanh(_K * (LAMBDA_MAX - _MID))


def visible_pdf(wavelength_nm):
    """``p(lambda) = K / ((t1 - t0) cosh^2(K (lambda - 538)))`` on ``[380, 780]`` nm, 0 outside (1/nm).

    Examples
    --------
    It integrates to one:

    >>> lam = np.linspace(380, 780, 40001)
    >>> round(float(np.trapezoid(visible_pdf(lam), lam)), 6)
    1.0
    """
    lam = np.asarray(wavelength_nm, dtype=np.float64)
    p = _K / ((_T1 - _T0) * np.cosh(_K * (lam - _MID)) ** 2)
    return np.where((lam >= LAMBDA_MIN) & (lam <= LAMBDA_MAX), p, 0.0)


def sample_visible(u):
    """``lambda = P^-1(u)``: ``538 + atanh(t0 + u (t1 - t0)) / K`` nm for ``u`` in ``[0, 1)``.

    Examples
    --------
    >>> sample_visible(np.array([0.0, 1.0])).round(6).tolist()
    [380.0, 780.0]
    """
    u = np.asarray(u, dtype=np.float64)
    return _MID + np.arctanh(_T0 + u * (_T1 - _T0)) / _K


def hero_wavelengths(u, heroes: int = HEROES):
    """The hero wavelength of each sample and the ``heroes - 1`` rotated from it, (N, heroes) nm.

    ``u`` (N,) are the samples' primary numbers in ``[0, 1)``; column 0 is the hero.

    Examples
    --------
    >>> lam = hero_wavelengths(np.array([0.5]))
    >>> lam.shape, round(float(lam[0, 0]), 3)
    ((1, 8), 546.824)
    """
    u = np.asarray(u, dtype=np.float64)
    rotated = np.mod(u[:, None] + np.arange(heroes) / heroes, 1.0)
    return sample_visible(rotated)
