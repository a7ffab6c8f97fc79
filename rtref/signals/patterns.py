"""The test signals of the aliasing lectures, evaluated wherever a sampler puts its samples.

Each pattern takes image-plane positions ``xy`` (the convention of
:mod:`rtref.samplers`: pixel units, ``y`` down) and returns its value there, so that any
sampler can be run on it: :func:`stripes`, :func:`zone_plate`, :func:`halfplane`,
:func:`disk`, :func:`comb` (with its outline :func:`comb_vertices`). The wagon wheel is a
signal in angle and time: :func:`wagon_wheel`, filmed by :func:`wagon_wheel_frames`.
Their exact box-filtered pixel values are in :mod:`rtref.signals.references`.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "stripes",
    "zone_plate",
    "halfplane",
    "disk",
    "comb_vertices",
    "comb",
    "wagon_wheel",
    "wagon_wheel_frames",
]


# --------------------------------------------------------------------------- stripes


def _stripe_direction(f: float, angle: float) -> tuple[float, float]:
    return 2 * np.pi * f * math.cos(angle), 2 * np.pi * f * math.sin(angle)


def stripes(xy: np.ndarray, f: float, angle: float = 0.0, phase: float = 0.0, origin=(0.5, 0.5)) -> np.ndarray:
    """Sinusoidal stripes ``1/2 + 1/2 cos(2 pi f u + phase)`` across the direction ``angle``.

    Parameters
    ----------
    xy : ndarray, shape (N, 2)
        Image-plane positions (pixel units).
    f : float
        Frequency in cycles per pixel.
    angle : float
        Direction of the frequency vector, radians from the ``x`` axis (0:
        vertical stripes).
    phase : float
    origin : (float, float)
        Where ``u = 0``. The default, the centre of pixel (0, 0), puts a crest
        on the first pixel-centre sample, so that ``f`` and ``1 - f`` give the
        same pixel-centre samples (otherwise they differ by a phase).

    Returns
    -------
    ndarray, shape (N,)

    Notes
    -----
    ``u = (x - x_o) cos(angle) + (y - y_o) sin(angle)``.
    """
    xy = np.asarray(xy)
    ax, ay = _stripe_direction(f, angle)
    arg = ax * (xy[:, 0] - origin[0]) + ay * (xy[:, 1] - origin[1]) + phase
    return 0.5 + 0.5 * np.cos(arg)


# --------------------------------------------------------------------------- zone plate


def zone_plate(xy: np.ndarray, k: float, center) -> np.ndarray:
    """The zone plate ``1/2 + 1/2 cos(k r^2)``, ``r`` the distance from ``center``.

    Parameters
    ----------
    xy : ndarray, shape (N, 2)
    k : float
        Chirp rate, radians per pixel squared. The local frequency at
        distance ``r`` is ``k r / pi`` cycles per pixel.
    center : (float, float)

    Returns
    -------
    ndarray, shape (N,)
    """
    xy = np.asarray(xy)
    dx, dy = xy[:, 0] - center[0], xy[:, 1] - center[1]
    return 0.5 + 0.5 * np.cos(k * (dx * dx + dy * dy))


# --------------------------------------------------------------------------- edges and disks


def halfplane(xy: np.ndarray, normal, offset: float) -> np.ndarray:
    """The indicator of the half-plane ``n . p <= offset`` at the positions ``xy`` (1.0 inside, 0.0 outside).

    Parameters
    ----------
    xy : ndarray, shape (N, 2)
    normal : (float, float)
        The outward normal ``n`` (any length) in image coordinates (``y`` down).
    offset : float

    Returns
    -------
    ndarray, shape (N,)
    """
    xy = np.asarray(xy)
    return (normal[0] * xy[:, 0] + normal[1] * xy[:, 1] <= offset).astype(np.float64)


def disk(xy: np.ndarray, center, radius: float) -> np.ndarray:
    """The indicator of the disk ``|p - center| <= radius`` (1.0 inside)."""
    xy = np.asarray(xy)
    d = xy - np.asarray(center, dtype=np.float64)
    return (np.einsum("ij,ij->i", d, d) <= radius * radius).astype(np.float64)


# --------------------------------------------------------------------------- Cook's comb


def comb_vertices(n_teeth: int, tooth_width: float, tooth_height: float, origin=(0.0, None)) -> np.ndarray:
    """The outline of a comb of ``n_teeth`` triangles standing side by side on a base line.

    Parameters
    ----------
    n_teeth : int
    tooth_width, tooth_height : float
        Pixels.
    origin : (float, float or None)
        The left end of the base line; ``y`` defaults to ``tooth_height``
        (the teeth point up to ``y = 0``).

    Returns
    -------
    ndarray, shape (2 n_teeth + 1, 2)
        Base corners and apexes alternately, left to right; the closing edge
        runs back along the base.
    """
    x0 = origin[0]
    base = tooth_height if origin[1] is None else origin[1]
    x = x0 + tooth_width * np.arange(2 * n_teeth + 1) / 2
    y = np.where(np.arange(2 * n_teeth + 1) % 2 == 1, base - tooth_height, base)
    return np.stack([x, y], axis=-1)


def comb(xy: np.ndarray, n_teeth: int, tooth_width: float, tooth_height: float, origin=(0.0, None)) -> np.ndarray:
    """The indicator of the comb of :func:`comb_vertices` at the positions ``xy`` (1.0 inside).

    Notes
    -----
    With ``s = (x - x0) / w`` and ``u = s - floor(s)``, a point is inside when
    ``0 <= s < n`` and ``0 <= base - y <= h (1 - |2u - 1|)``.
    """
    xy = np.asarray(xy)
    x0 = origin[0]
    base = tooth_height if origin[1] is None else origin[1]
    s = (xy[:, 0] - x0) / tooth_width
    u = s - np.floor(s)
    up = base - xy[:, 1]
    inside = (s >= 0) & (s < n_teeth) & (up >= 0) & (up <= tooth_height * (1 - np.abs(2 * u - 1)))
    return inside.astype(np.float64)


# --------------------------------------------------------------------------- wagon wheel


def wagon_wheel(theta, t, omega: float, n_spokes: int):
    """The brightness of a wheel with ``n_spokes`` smooth spokes turning at ``omega`` rad/s.

    ``1/2 + 1/2 cos(n (theta - omega t))`` at angle ``theta`` and time ``t``.
    """
    return 0.5 + 0.5 * np.cos(n_spokes * (np.asarray(theta) - omega * np.asarray(t)))


def wagon_wheel_frames(
    omega: float,
    fps: float,
    n_spokes: int,
    n_frames: int,
    n_angles: int = 256,
    shutter: float = 0.0,
    time_samples: int = 1,
    rng=None,
) -> np.ndarray:
    """Film the wheel: ``n_frames`` frames of its brightness around a circle.

    Parameters
    ----------
    omega : float
        Angular speed, rad/s.
    fps : float
        Frames per second.
    n_spokes, n_frames, n_angles : int
    shutter : float
        The open fraction of the frame time, in ``[0, 1]``; 0 is an instant.
    time_samples : int
        Time samples per frame over the open shutter (motion blur as
        distributed ray tracing does it): regular, or jittered with ``rng``.
    rng : numpy.random.Generator, optional

    Returns
    -------
    ndarray, shape (n_frames, n_angles)
        Frame ``k`` opens at ``t = k / fps``; angle ``a`` is ``2 pi a / n_angles``.
    """
    theta = 2 * np.pi * np.arange(n_angles) / n_angles
    u = (np.arange(time_samples) + 0.5) / time_samples
    if rng is not None:
        u = (np.arange(time_samples) + rng.random((n_frames, time_samples))) / time_samples
    t = np.arange(n_frames)[:, None] / fps + np.broadcast_to(u, (n_frames, time_samples)) * shutter / fps
    return wagon_wheel(theta[None, None, :], t[:, :, None], omega, n_spokes).mean(axis=1)
