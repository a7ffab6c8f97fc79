"""Fresnel reflectance of a dielectric interface, exact and in Schlick's approximation.

How much of the light that meets a smooth surface between two dielectrics is reflected,
``R``, and how much is transmitted, ``T = 1 - R``: per polarization
(:func:`fresnel_dielectric_sp`), unpolarized (:func:`fresnel_dielectric`, what the
tracer weights its reflection and transmission rays with) and approximated
(:func:`schlick`). The conventions are those of :mod:`rtref.util.optics` (``cos_i`` on
the ``n1`` side, ``eta = n1 / n2``, float32 in, float32 out), whose argument checks and
Snell's law of cosines (``_cos_transmitted``) these functions share.

Examples
--------
Glass (n = 1.5) seen head-on reflects 4 %: ``((1.5 - 1) / (1.5 + 1))^2 = 0.04``.

>>> round(float(fresnel_dielectric(1.0, 1.0, 1.5)), 6)
0.04
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from rtref.util.optics import _as_cosine, _as_index, _check_broadcast, _cos_transmitted

__all__ = ["fresnel_dielectric", "fresnel_dielectric_sp", "FresnelSP", "schlick"]


class FresnelSP(NamedTuple):
    """Fresnel reflectances and transmittances for s and p polarization.

    ``R_s + T_s = 1`` and ``R_p + T_p = 1``: energy is conserved.
    Under total internal reflection ``R_s = R_p = 1`` and ``T_s = T_p = 0``.
    """

    R_s: np.ndarray
    """Reflectance of the s (perpendicular, TE) polarization, ``r_s^2``."""
    R_p: np.ndarray
    """Reflectance of the p (parallel, TM) polarization, ``r_p^2``."""
    T_s: np.ndarray
    """Transmittance of the s polarization, from the amplitude ``t_s``."""
    T_p: np.ndarray
    """Transmittance of the p polarization, from the amplitude ``t_p``."""

    @property
    def R(self) -> np.ndarray:
        """Unpolarized reflectance ``(R_s + R_p) / 2``."""
        return (self.R_s + self.R_p) / 2

    @property
    def T(self) -> np.ndarray:
        """Unpolarized transmittance ``(T_s + T_p) / 2``."""
        return (self.T_s + self.T_p) / 2


def _reflection_amplitudes(cos_i, cos_t, eta) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Fresnel amplitudes ``r_s, r_p`` and their denominators (made safe).

    With the indices divided by ``n2``:
    ``r_s = (eta c1 - c2) / (eta c1 + c2)``, ``r_p = (c1 - eta c2) / (c1 + eta c2)``.
    Both denominators vanish only at ``c1 = c2 = 0`` (grazing incidence with
    ``n1 = n2``, or under TIR); there the numerators vanish too, and the
    denominators are replaced by 1 so that ``r = 0``.
    """
    a = eta * cos_i
    b = eta * cos_t
    den_s = a + cos_t
    den_p = cos_i + b
    den_s = np.where(den_s > 0, den_s, 1)
    den_p = np.where(den_p > 0, den_p, 1)
    return (a - cos_t) / den_s, (cos_i - b) / den_p, den_s, den_p


def _fresnel(cos_i, cos_t, eta, tir) -> np.ndarray:
    """Unchecked core of :func:`fresnel_dielectric`, from both cosines.

    ``cos_t`` and ``tir`` are those of :func:`_cos_transmitted` (``cos_t = 0``
    under TIR).
    """
    r_s, r_p, _, _ = _reflection_amplitudes(cos_i, cos_t, eta)
    return np.where(tir, 1, (r_s * r_s + r_p * r_p) / 2)


def _fresnel_sp(cos_i, cos_t, eta, tir) -> FresnelSP:
    """Unchecked core of :func:`fresnel_dielectric_sp`, from both cosines."""
    r_s, r_p, den_s, den_p = _reflection_amplitudes(cos_i, cos_t, eta)
    # Where both cosines are 0 and there is no TIR, n1 = n2: no interface, t = 1.
    no_interface = (cos_i + cos_t == 0) & ~tir
    # Transmission amplitudes (divided through by n2 below, as r_s and r_p are):
    # t_s = 2 n1 c1 / (n1 c1 + n2 c2), t_p = 2 n1 c1 / (n2 c1 + n1 c2);
    # and those of the reverse path (n2 -> n1): t_s' = 2 n2 c2 / (n1 c1 + n2 c2), t_p' = 2 n2 c2 / (n2 c1 + n1 c2).
    t_s = np.where(no_interface, 1, 2 * eta * cos_i / den_s)
    t_p = np.where(no_interface, 1, 2 * eta * cos_i / den_p)
    t_s_rev = np.where(no_interface, 1, 2 * cos_t / den_s)
    t_p_rev = np.where(no_interface, 1, 2 * cos_t / den_p)
    # T = (n2 c2 / n1 c1) t^2, written as t t' (Stokes) so that c1 = 0 needs no division.
    T_s = t_s * t_s_rev
    T_p = t_p * t_p_rev
    return FresnelSP(
        R_s=np.where(tir, 1, r_s * r_s),
        R_p=np.where(tir, 1, r_p * r_p),
        T_s=np.where(tir, 0, T_s),
        T_p=np.where(tir, 0, T_p),
    )


def _fresnel_arguments(func: str, cos_i, n1, n2) -> tuple[np.ndarray, np.ndarray]:
    """Checked ``cos_i`` and ``eta = n1 / n2`` for the public Fresnel functions."""
    cos_i = _as_cosine(cos_i)
    n1 = _as_index(n1, "n1", cos_i.dtype)
    n2 = _as_index(n2, "n2", cos_i.dtype)
    _check_broadcast(func, {}, {"cos_i": cos_i.shape, "n1": n1.shape, "n2": n2.shape})
    return cos_i, n1 / n2


def fresnel_dielectric_sp(cos_i, n1, n2) -> FresnelSP:
    """Fresnel reflectances and transmittances of a dielectric, per polarization.

    Parameters
    ----------
    cos_i : float or array_like, shape (...)
        Cosine of the angle of incidence, in ``[0, 1]``, on the ``n1`` side.
    n1, n2 : float or array_like, shape (...)
        Refractive indices of the incident and the other side; positive, finite.

    Returns
    -------
    FresnelSP
        Named tuple ``(R_s, R_p, T_s, T_p)`` of arrays of shape ``(...)``
        (float32 if ``cos_i`` is float32), with the properties ``R`` and
        ``T`` for unpolarized light.

    Raises
    ------
    ValueError
        If ``cos_i`` is outside ``[0, 1]``, an index is not positive and
        finite, or the shapes do not broadcast.

    Notes
    -----
    With ``c1 = cos(theta_i)`` and ``c2 = cos(theta_t)`` from Snell's law,
    the Fresnel amplitude coefficients are::

        r_s = (n1 c1 - n2 c2) / (n1 c1 + n2 c2)     t_s = 2 n1 c1 / (n1 c1 + n2 c2)
        r_p = (n2 c1 - n1 c2) / (n2 c1 + n1 c2)     t_p = 2 n1 c1 / (n2 c1 + n1 c2)

    and the reflectances and transmittances (fractions of the power)::

        R = r^2,   T = (n2 c2 / n1 c1) t^2

    ``T`` is computed from the amplitudes, not as ``1 - R``, so that
    ``R + T = 1`` is a check of the formulas. It is evaluated as ``t t'``,
    with ``t'`` the amplitude of the reverse path (the same value, without a
    division by ``c1``, which vanishes at grazing incidence). Under total
    internal reflection (``n1 sin(theta_i) > n2``) ``R = 1`` and ``T = 0``.
    At Brewster's angle, ``tan(theta_B) = n2 / n1``, ``R_p = 0``.

    Examples
    --------
    At normal incidence from air into glass, ``R_s = R_p = ((1 - 1.5) / (1 + 1.5))^2 = 0.04``:

    >>> f = fresnel_dielectric_sp(1.0, 1.0, 1.5)
    >>> [round(float(x), 12) for x in f]
    [0.04, 0.04, 0.96, 0.96]
    """
    cos_i, eta = _fresnel_arguments("fresnel_dielectric_sp", cos_i, n1, n2)
    cos_t, tir = _cos_transmitted(cos_i, eta)
    return _fresnel_sp(cos_i, cos_t, eta, tir)


def fresnel_dielectric(cos_i, n1, n2) -> np.ndarray:
    """Unpolarized Fresnel reflectance of a dielectric interface.

    Parameters
    ----------
    cos_i : float or array_like, shape (...)
        Cosine of the angle of incidence, in ``[0, 1]``, on the ``n1`` side.
    n1, n2 : float or array_like, shape (...)
        Refractive indices of the incident and the other side; positive, finite.

    Returns
    -------
    R : ndarray, shape (...)
        Fraction of the incident power that is reflected, in ``[0, 1]``;
        1 under total internal reflection. float32 if ``cos_i`` is float32.

    Raises
    ------
    ValueError
        If ``cos_i`` is outside ``[0, 1]``, an index is not positive and
        finite, or the shapes do not broadcast.

    Notes
    -----
    The average of the two polarizations (see :func:`fresnel_dielectric_sp`)::

        R = (r_s^2 + r_p^2) / 2,   r_s = (n1 c1 - n2 c2) / (n1 c1 + n2 c2),
                                   r_p = (n2 c1 - n1 c2) / (n2 c1 + n1 c2)

    with ``c2 = sqrt(1 - (n1/n2)^2 (1 - c1^2))``; ``R = 1`` where the square
    root's argument is negative (total internal reflection).

    Examples
    --------
    At normal incidence ``R = ((n1 - n2) / (n1 + n2))^2``, 0.04 for glass:

    >>> round(float(fresnel_dielectric(1.0, 1.0, 1.5)), 12)
    0.04
    >>> float(fresnel_dielectric(0.5, 1.5, 1.0))  # 60 degrees inside glass: TIR
    1.0
    """
    cos_i, eta = _fresnel_arguments("fresnel_dielectric", cos_i, n1, n2)
    cos_t, tir = _cos_transmitted(cos_i, eta)
    return _fresnel(cos_i, cos_t, eta, tir)


# --------------------------------------------------------------------------
# Schlick's approximation
# --------------------------------------------------------------------------


def _schlick(cos_i, cos_t, eta, tir) -> np.ndarray:
    """Unchecked core of :func:`schlick`, from both cosines (``cos_t = 0`` under TIR)."""
    r0 = ((eta - 1) / (eta + 1)) ** 2
    # The cosine on the optically thinner side: theta_i entering a denser medium, theta_t leaving it.
    c = np.where(eta > 1, cos_t, cos_i)
    return np.where(tir, 1, r0 + (1 - r0) * (1 - c) ** 5)


def schlick(cos_i, n1, n2) -> np.ndarray:
    """Schlick's approximation of the Fresnel reflectance, valid on both sides.

    Parameters
    ----------
    cos_i : float or array_like, shape (...)
        Cosine of the angle of incidence, in ``[0, 1]``, on the ``n1`` side.
    n1, n2 : float or array_like, shape (...)
        Refractive indices of the incident and the other side; positive, finite.

    Returns
    -------
    R : ndarray, shape (...)
        Approximate reflectance in ``[0, 1]``; 1 under total internal
        reflection. float32 if ``cos_i`` is float32.

    Raises
    ------
    ValueError
        If ``cos_i`` is outside ``[0, 1]``, an index is not positive and
        finite, or the shapes do not broadcast.

    Notes
    -----
    Schlick (1994)::

        R(theta) = R0 + (1 - R0) (1 - cos theta)^5,   R0 = ((n1 - n2) / (n1 + n2))^2

    ``theta`` is the angle on the optically thinner side: ``theta_i`` when
    ``n1 <= n2``, the refraction angle ``theta_t`` when ``n1 > n2`` (the
    exact reflectance is the same seen from both sides, so the thinner side's
    angle is the one the curve was fitted to). Using ``cos theta_i`` for
    ``n1 > n2`` errs by up to 0.96 just below the critical angle. Beyond the
    critical angle ``R = 1``. With ``n1 = n2`` the formula still gives
    ``(1 - cos theta)^5``, not 0: there is no interface, and no reflection to
    shade. For glass (n = 1.5) the approximation is within
    0.036 of :func:`fresnel_dielectric` at every angle, on both sides.

    Examples
    --------
    >>> round(float(schlick(1.0, 1.0, 1.5)), 12)  # normal incidence: R0
    0.04
    >>> float(schlick(0.0, 1.0, 1.5))  # grazing incidence
    1.0
    """
    cos_i, eta = _fresnel_arguments("schlick", cos_i, n1, n2)
    cos_t, tir = _cos_transmitted(cos_i, eta)
    return _schlick(cos_i, cos_t, eta, tir)
