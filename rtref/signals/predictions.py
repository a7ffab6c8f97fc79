"""What sampling theory predicts, and how the same quantity is read off a sampled signal.

Sampling at one sample per pixel can only represent frequencies up to the Nyquist limit
of 1/2 cycle per pixel; a frequency ``f`` above it shows up as ``|f - round(f)|``
(:func:`alias_frequency`). From that: where a zone plate shows phantom rings
(:func:`zone_plate_phantoms`), the period a comb aliases into (:func:`comb_alias_period`),
the rotation a filmed wheel seems to make (:func:`wheel_apparent_rotation`) and what an
open shutter does to its spokes (:func:`shutter_attenuation`). The measured counterparts:
:func:`dominant_period` of a profile and :func:`measured_rotation` of filmed frames.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "alias_frequency",
    "zone_plate_phantoms",
    "comb_alias_period",
    "dominant_period",
    "wheel_apparent_rotation",
    "measured_rotation",
    "shutter_attenuation",
]


# --------------------------------------------------------------------------- Nyquist


def alias_frequency(f):
    """The frequency that ``f`` (in cycles per sample) appears at after sampling.

    Parameters
    ----------
    f : float or array_like
        Frequency in cycles per sample (per pixel). For a 2D frequency vector
        apply it per component.

    Returns
    -------
    float or ndarray
        ``|f - round(f)|``, in ``[0, 1/2]``.

    Notes
    -----
    At integer sample positions ``t``, ``cos(2 pi f t + phi) = cos(2 pi (f - m) t + phi)``
    for every integer ``m``; the lowest of these frequencies, ``m = round(f)``,
    is what a reconstruction shows. Frequencies up to the Nyquist limit
    ``1/2`` are their own alias.

    Examples
    --------
    >>> float(alias_frequency(0.3)), float(alias_frequency(0.7)), float(alias_frequency(1.01))
    (0.3, 0.30000000000000004, 0.010000000000000009)
    """
    f = np.asarray(f, dtype=np.float64)
    return np.abs(f - np.round(f))


# --------------------------------------------------------------------------- zone plate


def zone_plate_phantoms(k: float, width: int, height: int, center=None, spacing: float = 1.0) -> np.ndarray:
    """Where sampling a zone plate makes phantom rings: the centres of its aliases.

    Parameters
    ----------
    k : float
    width, height : int
    center : (float, float), optional
        The zone plate's centre; default the image centre.
    spacing : float
        The distance between samples, pixels (``1/n`` for an ``n x n`` regular grid).

    Returns
    -------
    ndarray, shape (M, 2)
        The predicted ``(x, y)`` of the phantom centres inside the image.

    Notes
    -----
    At offset ``d`` from the centre the local frequency vector is
    ``k d / pi`` cycles per pixel. Where it equals a multiple of the sampling
    frequency, ``(m, n) / spacing``, the alias frequency is zero and a phantom
    zone plate is centred: ``d = (pi / (k spacing)) (m, n)``, ``(m, n) != 0``.
    """
    cx, cy = (width / 2, height / 2) if center is None else center
    step = math.pi / (k * spacing)
    mx = np.arange(-math.floor(cx / step), math.floor((width - cx) / step) + 1)
    my = np.arange(-math.floor(cy / step), math.floor((height - cy) / step) + 1)
    m, n = (a.ravel() for a in np.meshgrid(mx, my))
    keep = (m != 0) | (n != 0)
    return np.stack([cx + step * m[keep], cy + step * n[keep]], axis=-1)


# --------------------------------------------------------------------------- Cook's comb


def comb_alias_period(tooth_width: float, spacing: float = 1.0, harmonics: int = 1) -> float:
    """The predicted period, in pixels, of the pattern a comb aliases into.

    Parameters
    ----------
    tooth_width : float
        Pixels.
    spacing : float
        The distance between samples, pixels.
    harmonics : int
        Consider the harmonics ``m f``, ``m = 1 .. harmonics``, of the teeth
        frequency ``f`` (sharp teeth have them all) and return the longest
        of their alias periods.

    Notes
    -----
    The teeth repeat at ``f = spacing / w`` cycles per sample; a harmonic
    ``m f`` aliases to ``|m f - round(m f)|`` cycles per sample, whose period
    is ``spacing / |m f - round(m f)|`` pixels (harmonics that alias to zero
    are skipped). Teeth 1.01 pixels wide alias into a period of 101 pixels;
    teeth 2.5 pixels wide are below the Nyquist limit, but their second and
    third harmonics alias to 0.2 cycles per pixel: every other tooth looks
    different, a period of 5 pixels.

    Examples
    --------
    >>> round(comb_alias_period(1.01), 6), round(comb_alias_period(2.5, harmonics=3), 6)
    (101.0, 5.0)
    """
    f = spacing / tooth_width * np.arange(1, harmonics + 1)
    f_alias = alias_frequency(f)
    f_alias = f_alias[f_alias > 1e-12]
    return math.inf if f_alias.size == 0 else float(spacing / f_alias.min())


def dominant_period(profile, pad: int = 64) -> float:
    """The period, in samples, of the strongest non-constant frequency of a 1D profile.

    Notes
    -----
    The mean is removed, the profile multiplied by a Hann window (so that
    the mirror image of a peak at few cycles per record does not pull it
    aside) and zero-padded ``pad`` times, so that the peak of the power
    spectrum is located to a fraction of a frequency bin. The lowest bins,
    below one cycle per record, are skipped.
    """
    p = np.asarray(profile, dtype=np.float64)
    n = pad * len(p)
    power = np.abs(np.fft.rfft((p - p.mean()) * np.hanning(len(p)), n)) ** 2
    peak = pad + int(np.argmax(power[pad:]))
    return n / peak


# --------------------------------------------------------------------------- wagon wheel


def wheel_apparent_rotation(omega, fps: float, n_spokes: int):
    """The rotation per frame that a filmed wheel appears to make, radians.

    Notes
    -----
    The wheel looks the same after turning by ``2 pi / n``, so the true
    rotation per frame ``omega / f`` is seen modulo ``2 pi / n``, as the
    smallest such angle: ``((omega/f + pi/n) mod 2 pi/n) - pi/n``.
    A negative value is the wagon wheel turning backwards.

    Examples
    --------
    A wheel of 8 spokes at 2.9 revolutions per second, filmed at 24 frames per
    second, turns 0.9667 of a spoke spacing per frame and seems to turn back
    by 0.0333 of one:

    >>> round(float(wheel_apparent_rotation(2 * np.pi * 2.9, 24, 8) / (2 * np.pi / 8)), 4)
    -0.0333
    """
    step = 2 * np.pi / n_spokes
    return np.mod(np.asarray(omega) / fps + step / 2, step) - step / 2


def measured_rotation(frames: np.ndarray, n_spokes: int) -> np.ndarray:
    """The rotation between consecutive frames, from the phase of the ``n``-th angular harmonic.

    Parameters
    ----------
    frames : ndarray, shape (F, A)
        From :func:`~rtref.signals.patterns.wagon_wheel_frames`.

    Returns
    -------
    ndarray, shape (F - 1,)
        Radians per frame, in ``(-pi/n, pi/n]``.

    Notes
    -----
    ``c_k = sum_a frame_k(theta_a) exp(-i n theta_a)`` is proportional to
    ``exp(-i n phi_k)`` for a wheel turned by ``phi_k``, so the rotation is
    ``-arg(c_{k+1} conj(c_k)) / n``.
    """
    theta = 2 * np.pi * np.arange(frames.shape[1]) / frames.shape[1]
    c = frames @ np.exp(-1j * n_spokes * theta)
    return -np.angle(c[1:] * np.conj(c[:-1])) / n_spokes


def shutter_attenuation(omega, fps: float, n_spokes: int, shutter: float):
    """The factor by which an open shutter lowers the contrast of the spokes.

    Notes
    -----
    Averaging ``exp(-i n omega t)`` over the open time ``T = shutter / fps``
    multiplies it by ``exp(-i n omega T / 2) sinc(n omega T / (2 pi))``
    (``sinc(t) = sin(pi t)/(pi t)``): the spokes' contrast falls to
    ``|sinc(n omega T / 2 pi)|``, zero when the wheel turns a whole spoke
    spacing while the shutter is open.
    """
    return np.abs(np.sinc(n_spokes * np.asarray(omega) * shutter / fps / (2 * np.pi)))
