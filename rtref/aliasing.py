"""The aliasing demos of the lecture, each with its exact reference.

Aliasing is a high frequency masquerading as a lower one: sampling at a rate
of one sample per pixel can only represent frequencies up to the Nyquist
limit of 1/2 cycle per pixel, and a frequency ``f`` above it shows up as
``|f - round(f)|``. This module holds:

- the patterns, evaluated at arbitrary image-plane positions ``xy`` (the
  convention of :mod:`rtref.samplers`: pixel units, ``y`` down), so that any
  sampler can be run on them: :func:`stripes`, :func:`zone_plate`,
  :func:`halfplane`, :func:`disk`, :func:`comb`, :func:`wagon_wheel`;
- their exact box-filtered pixel values (the reference a perfect
  anti-aliasing would reach): :func:`stripes_pixel_average`,
  :func:`zone_plate_pixel_average` (Fresnel integrals),
  :func:`halfplane_coverage`, :func:`disk_coverage`,
  :func:`polygon_coverage` (Green's theorem);
- the predictions: :func:`alias_frequency`, :func:`zone_plate_phantoms`,
  :func:`comb_alias_period`, :func:`wheel_apparent_rotation`,
  :func:`shutter_attenuation`;
- the measures, which tell aliasing (structured error) from noise:
  :func:`rmse`, :func:`aliasing_measure`, :func:`error_measures`;
- the demos, one call each, returning arrays and numbers (no plotting):
  :func:`nyquist_demo`, :func:`stripes_demo`, :func:`zone_plate_demo`,
  :func:`jaggies_demo`, :func:`comb_demo`, :func:`wagon_wheel_demo`.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable

import numpy as np

from rtref import samplers

__all__ = [
    "alias_frequency",
    "stripes",
    "stripes_pixel_average",
    "zone_plate",
    "zone_plate_pixel_average",
    "zone_plate_phantoms",
    "halfplane",
    "halfplane_coverage",
    "disk",
    "disk_coverage",
    "polygon_coverage",
    "comb_vertices",
    "comb",
    "comb_coverage",
    "comb_alias_period",
    "wagon_wheel",
    "wagon_wheel_frames",
    "wheel_apparent_rotation",
    "measured_rotation",
    "shutter_attenuation",
    "rmse",
    "aliasing_measure",
    "noise_peak_to_mean",
    "error_measures",
    "dominant_period",
    "render_pattern",
    "compare_samplers",
    "nyquist_demo",
    "stripes_demo",
    "zone_plate_demo",
    "jaggies_demo",
    "comb_demo",
    "wagon_wheel_demo",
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


def stripes_pixel_average(
    width: int, height: int, f: float, angle: float = 0.0, phase: float = 0.0, origin=(0.5, 0.5)
) -> np.ndarray:
    """The exact box-filtered pixel values of :func:`stripes`.

    Returns
    -------
    ndarray, shape (height, width)

    Notes
    -----
    With ``a = 2 pi f cos(angle)`` and ``b = 2 pi f sin(angle)`` the integral
    separates: the mean of ``exp(i a x)`` over ``[j, j + 1]`` is
    ``exp(i a (j + 1/2)) sinc(a / 2 pi)`` (``sinc(t) = sin(pi t) / (pi t)``), so
    the pixel value is ``1/2 + 1/2 Re(exp(i phi') X_j Y_i)`` with ``phi'`` the
    phase at the origin.
    """
    ax, ay = _stripe_direction(f, angle)
    j, i = np.arange(width), np.arange(height)
    mean_x = np.exp(1j * ax * (j + 0.5 - origin[0])) * np.sinc(ax / (2 * np.pi))
    mean_y = np.exp(1j * ay * (i + 0.5 - origin[1])) * np.sinc(ay / (2 * np.pi))
    return 0.5 + 0.5 * np.real(np.exp(1j * phase) * mean_y[:, None] * mean_x[None, :])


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


def _fresnel_means(lo: np.ndarray, k: float) -> tuple[np.ndarray, np.ndarray]:
    """The means of ``cos(k u^2)`` and ``sin(k u^2)`` over ``[lo, lo + 1]``."""
    from scipy.special import fresnel

    s = math.sqrt(2 * k / math.pi)  # k u^2 = (pi/2) (s u)^2
    S0, C0 = fresnel(s * lo)
    S1, C1 = fresnel(s * (lo + 1))
    return (C1 - C0) / s, (S1 - S0) / s


def zone_plate_pixel_average(width: int, height: int, k: float, center=None) -> np.ndarray:
    """The exact box-filtered pixel values of :func:`zone_plate`.

    Parameters
    ----------
    width, height : int
    k : float
        Positive chirp rate.
    center : (float, float), optional
        Default: the image centre ``(width/2, height/2)``.

    Returns
    -------
    ndarray, shape (height, width)

    Notes
    -----
    ``cos(k (x^2 + y^2)) = cos(k x^2) cos(k y^2) - sin(k x^2) sin(k y^2)``, so
    the pixel mean is ``1/2 + 1/2 (Cx_j Cy_i - Sx_j Sy_i)``, where ``Cx_j`` is
    the mean of ``cos(k x^2)`` over column ``j`` (shifted by the centre). With
    ``s = sqrt(2k/pi)``, ``int_a^b cos(k x^2) dx = (C(s b) - C(s a)) / s`` for
    the Fresnel integral ``C(z) = int_0^z cos(pi t^2 / 2) dt``, likewise ``S``
    for the sine (``scipy.special.fresnel``).
    """
    if not k > 0:
        raise ValueError(f"k: expected a positive chirp rate, got {k!r}")
    cx, cy = (width / 2, height / 2) if center is None else center
    cos_x, sin_x = _fresnel_means(np.arange(width) - cx, k)
    cos_y, sin_y = _fresnel_means(np.arange(height) - cy, k)
    return 0.5 + 0.5 * (cos_y[:, None] * cos_x[None, :] - sin_y[:, None] * sin_x[None, :])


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


# --------------------------------------------------------------------------- exact coverage


def _clamped_line_integral(u0, u1, v0, v1, lo, hi):
    """``int_{u0}^{u1} (clamp(v(u), lo, hi) - lo) du`` for ``v`` linear from ``v0`` at ``u0`` to ``v1`` at ``u1``.

    The clamped line is linear between the parameters where it crosses ``lo``
    and ``hi``, so the trapezoid rule over those breakpoints is exact.
    """
    dv = v1 - v0
    flat = dv == 0
    safe = np.where(flat, 1.0, dv)
    with np.errstate(over="ignore"):  # a nearly flat line crosses far outside [0, 1]: clipped
        t_lo = np.where(flat, 0.0, np.clip((lo - v0) / safe, 0.0, 1.0))
        t_hi = np.where(flat, 0.0, np.clip((hi - v0) / safe, 0.0, 1.0))
    ts = [0.0, np.minimum(t_lo, t_hi), np.maximum(t_lo, t_hi), 1.0]
    g = [np.clip(v0 + t * dv, lo, hi) - lo for t in ts]
    total = sum(0.5 * (g[n] + g[n + 1]) * (ts[n + 1] - ts[n]) for n in range(3))
    return (u1 - u0) * total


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


def _halfplane_in_unit_squares(s0, t0, p: float, q: float, c: float):
    """Area of ``p s + q t <= c`` in the unit squares ``[s0, s0+1] x [t0, t0+1]``, ``q != 0``.

    Called with ``|q| >= |p|``, so that the boundary ``t(s)`` has a slope of at most 1.
    """
    v0 = (c - p * s0) / q  # the boundary's t at s = s0 and s = s0 + 1
    v1 = (c - p * (s0 + 1)) / q
    below = _clamped_line_integral(s0, s0 + 1.0, v0, v1, t0, t0 + 1.0)  # area with t under the boundary
    return below if q > 0 else 1.0 - below


def halfplane_coverage(width: int, height: int, normal, offset: float) -> np.ndarray:
    """The exact area of the half-plane ``n . p <= offset`` inside each pixel.

    Parameters
    ----------
    width, height : int
    normal : (float, float)
        Not zero.
    offset : float

    Returns
    -------
    ndarray, shape (height, width)
        In ``[0, 1]``.

    Notes
    -----
    For ``n = (a, b)`` with ``|b| >= |a|`` the boundary is ``y(x) = (c - a x)/b``;
    for ``b > 0`` the covered height of column ``x`` in pixel row ``i`` is
    ``clamp(y(x), i, i+1) - i`` (``1 -`` that for ``b < 0``), and its integral
    over ``x in [j, j+1]`` is exact by the trapezoid rule between the points
    where ``y(x)`` crosses ``i`` and ``i + 1``. For ``|a| > |b|`` the roles of
    ``x`` and ``y`` swap, so the slope of the boundary is always at most 1.

    Examples
    --------
    >>> halfplane_coverage(2, 1, (1.0, 1.0), 1.0).tolist()   # x + y <= 1 cuts pixel 0 in half
    [[0.5, 0.0]]
    """
    a, b = float(normal[0]), float(normal[1])
    if a == 0 and b == 0:
        raise ValueError("normal: expected a non-zero vector, got (0, 0)")
    x0 = np.arange(width, dtype=np.float64)[None, :]
    y0 = np.arange(height, dtype=np.float64)[:, None]
    if abs(b) >= abs(a):
        area = _halfplane_in_unit_squares(x0, y0, a, b, offset)
    else:
        area = _halfplane_in_unit_squares(y0, x0, b, a, offset)
    return np.clip(np.broadcast_to(area, (height, width)), 0.0, 1.0)


def disk(xy: np.ndarray, center, radius: float) -> np.ndarray:
    """The indicator of the disk ``|p - center| <= radius`` (1.0 inside)."""
    xy = np.asarray(xy)
    d = xy - np.asarray(center, dtype=np.float64)
    return (np.einsum("ij,ij->i", d, d) <= radius * radius).astype(np.float64)


def _disk_quadrant(X, Y, r: float):
    """Signed area of the disk of radius ``r`` at the origin inside ``[0, X] x [0, Y]``."""
    sign = np.sign(X) * np.sign(Y)
    X, Y = np.minimum(np.abs(X), r), np.minimum(np.abs(Y), r)

    def F(x):  # int_0^x sqrt(r^2 - u^2) du
        return 0.5 * (x * np.sqrt(np.maximum(r * r - x * x, 0)) + r * r * np.arcsin(np.clip(x / r, -1, 1)))

    x_meet = np.minimum(X, np.sqrt(np.maximum(r * r - Y * Y, 0)))  # where the circle's height drops below Y
    return sign * (Y * x_meet + F(X) - F(x_meet))


def disk_coverage(width: int, height: int, center, radius: float) -> np.ndarray:
    """The exact area of the disk ``|p - center| <= radius`` inside each pixel.

    Returns
    -------
    ndarray, shape (height, width)

    Notes
    -----
    With ``G(X, Y)`` the signed area of the disk in ``[0, X] x [0, Y]``
    (coordinates relative to the centre), the area in a pixel
    ``[x0, x1] x [y0, y1]`` is ``G(x1, y1) - G(x0, y1) - G(x1, y0) + G(x0, y0)``.
    For ``0 <= X, Y <= r``, ``G = Y x_m + F(X) - F(x_m)`` with
    ``x_m = min(X, sqrt(r^2 - Y^2))`` and ``F(x) = (x sqrt(r^2 - x^2) + r^2 asin(x/r)) / 2``.
    """
    if not radius > 0:
        raise ValueError(f"radius: expected a positive number, got {radius!r}")
    x = np.arange(width + 1, dtype=np.float64)[None, :] - center[0]
    y = np.arange(height + 1, dtype=np.float64)[:, None] - center[1]
    G = _disk_quadrant(x, y, float(radius))
    area = G[1:, 1:] - G[:-1, 1:] - G[1:, :-1] + G[:-1, :-1]
    return np.clip(area, 0.0, 1.0)


def polygon_coverage(vertices, width: int, height: int) -> np.ndarray:
    """The exact area of a polygon inside each pixel.

    Parameters
    ----------
    vertices : array_like, shape (V, 2)
        The polygon's vertices ``(x, y)`` in order (either orientation); it is
        closed implicitly. Any simple polygon, convex or not.
    width, height : int

    Returns
    -------
    ndarray, shape (height, width)

    Notes
    -----
    By Green's theorem, for a polygon ``P`` oriented counterclockwise in
    ``(x, y)`` and the pixel ``R = [x0, x1] x [y0, y1]``,
    ``area(P n R) = - sum_edges int_edge 1[x0 <= x <= x1] (clamp(y, y0, y1) - y0) dx``.
    Each edge is clipped to the columns it crosses; the clamped integral is
    exact (:func:`halfplane_coverage`'s rule). The sign of the shoelace area
    fixes the orientation. The work is (columns crossed by the edges) x height.

    Examples
    --------
    >>> polygon_coverage([(0, 0), (2, 0), (0, 2)], 2, 2).tolist()
    [[1.0, 0.5], [0.5, 0.0]]
    """
    v = np.asarray(vertices, dtype=np.float64)
    a, b = v, np.roll(v, -1, axis=0)
    signed_area = 0.5 * np.sum(a[:, 0] * b[:, 1] - b[:, 0] * a[:, 1])
    a, b = a[a[:, 0] != b[:, 0]], b[a[:, 0] != b[:, 0]]  # vertical edges add nothing
    lo = np.clip(np.floor(np.minimum(a[:, 0], b[:, 0])), 0, width).astype(np.int64)
    hi = np.clip(np.ceil(np.maximum(a[:, 0], b[:, 0])), 0, width).astype(np.int64)
    n_cols = hi - lo
    edge = np.repeat(np.arange(len(a)), n_cols)
    col = lo[edge] + np.arange(len(edge)) - np.repeat(np.cumsum(n_cols) - n_cols, n_cols)
    # the part of each edge inside its column, in the edge's direction
    xa, ya, xb, yb = a[edge, 0], a[edge, 1], b[edge, 0], b[edge, 1]
    dx = xb - xa
    t0, t1 = (col - xa) / dx, (col + 1 - xa) / dx
    ta, tb = np.clip(np.minimum(t0, t1), 0, 1), np.clip(np.maximum(t0, t1), 0, 1)
    xs, xe = np.clip(xa + ta * dx, col, col + 1), np.clip(xa + tb * dx, col, col + 1)
    ys, ye = ya + ta * (yb - ya), ya + tb * (yb - ya)
    rows = np.arange(height, dtype=np.float64)[None, :]
    part = -_clamped_line_integral(xs[:, None], xe[:, None], ys[:, None], ye[:, None], rows, rows + 1)
    index = (np.arange(height)[None, :] * width + col[:, None]).ravel()
    area = np.bincount(index, weights=part.ravel(), minlength=width * height).reshape(height, width)
    return np.clip(np.sign(signed_area) * area, 0.0, 1.0)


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


def comb_coverage(width: int, height: int, n_teeth: int, tooth_width: float, tooth_height: float, origin=(0.0, None)):
    """The exact area of the comb in each pixel (:func:`polygon_coverage` of :func:`comb_vertices`)."""
    return polygon_coverage(comb_vertices(n_teeth, tooth_width, tooth_height, origin), width, height)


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
        From :func:`wagon_wheel_frames`.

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


# --------------------------------------------------------------------------- measures


def rmse(rendered, reference) -> float:
    """Root mean square error ``sqrt(mean((rendered - reference)^2))``."""
    e = np.asarray(rendered, dtype=np.float64) - np.asarray(reference, dtype=np.float64)
    return float(np.sqrt(np.mean(e * e)))


def aliasing_measure(rendered, reference) -> float:
    """Peak-to-mean ratio of the power spectrum of the error: how periodic (aliased) the error is.

    Parameters
    ----------
    rendered, reference : array_like, same shape (1D profile or 2D image)

    Returns
    -------
    float
        ``max_f P(f) / mean_f P(f)`` over the frequencies ``f != 0``, where
        ``P = |FFT(e - mean(e))|^2`` and ``e = rendered - reference``; 0 for a
        zero error.

    Notes
    -----
    Aliasing is *structured* error: a few frequencies carry most of its
    energy, and the ratio is large (up to the number of frequencies for a
    pure sinusoid). *Noise* spreads evenly: for white noise the ratio is the
    maximum of about ``M/2`` independent exponential variables (``M`` the
    number of values), whose mean is near ``ln(M/2) + 0.577``
    (:func:`noise_peak_to_mean`). A low RMSE can hide a high ratio, which is
    why both are reported.
    """
    e = np.asarray(rendered, dtype=np.float64) - np.asarray(reference, dtype=np.float64)
    power = np.abs(np.fft.fftn(e - e.mean())) ** 2
    power = power.ravel()[1:]
    mean = power.mean() if power.size else 0.0
    return float(power.max() / mean) if mean > 0 else 0.0


def noise_peak_to_mean(shape) -> float:
    """The expected :func:`aliasing_measure` of white noise of that shape: ``ln(M/2) + 0.577``."""
    m = max(int(np.prod(shape)) // 2, 1)
    return float(math.log(m) + 0.5772156649)


def error_measures(rendered, reference, sigma: float = 2.0) -> dict:
    """RMSE, and the error split into its structured (low-frequency) part and noise.

    Parameters
    ----------
    rendered, reference : array_like, shape (H, W) or (N,)
    sigma : float
        Width of the Gaussian low-pass, pixels.

    Returns
    -------
    dict
        ``rmse``; ``structured``: RMS of the error low-passed by a Gaussian of
        standard deviation ``sigma`` (the pattern a viewer sees); ``noise``:
        RMS of the rest; ``peak_to_mean``: :func:`aliasing_measure`;
        ``noise_peak_to_mean``: its value for white noise.

    Notes
    -----
    White noise keeps a fraction ``1 / (4 pi sigma^2)`` of its variance
    through a 2D Gaussian low-pass (``1 / (2 sqrt(pi) sigma)`` in 1D), so for
    pure noise ``structured / noise`` is about 0.14 at ``sigma = 2``; aliasing
    into low frequencies passes the filter and makes it large.
    """
    from scipy.ndimage import gaussian_filter

    e = np.asarray(rendered, dtype=np.float64) - np.asarray(reference, dtype=np.float64)
    low = gaussian_filter(e, sigma, mode="reflect")
    return {
        "rmse": rmse(rendered, reference),
        "structured": float(np.sqrt(np.mean(low * low))),
        "noise": float(np.sqrt(np.mean((e - low) ** 2))),
        "peak_to_mean": aliasing_measure(rendered, reference),
        "noise_peak_to_mean": noise_peak_to_mean(e.shape),
    }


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


# --------------------------------------------------------------------------- rendering patterns with the samplers


def render_pattern(
    pattern: Callable[[np.ndarray], np.ndarray],
    width: int,
    height: int,
    sampler: str = "center",
    spp: int = 1,
    rng=None,
    dtype=np.float64,
    **adaptive,
) -> tuple[np.ndarray, np.ndarray]:
    """Render a 2D pattern with one of the samplers and the box filter.

    Parameters
    ----------
    pattern : callable
        ``pattern(xy) -> (N,)`` values at image-plane positions.
    width, height : int
    sampler : {"center", "regular", "random", "jittered", "adaptive"}
    spp : int
        Samples per pixel (ignored by ``adaptive``).
    rng : numpy.random.Generator or int, optional
    dtype : float32 or float64
    **adaptive
        ``threshold``, ``max_level``, ``min_level``, ``jitter`` for
        :func:`rtref.samplers.adaptive_sample`.

    Returns
    -------
    image : ndarray, shape (height, width)
    samples_per_pixel : ndarray of int, shape (height, width)
    """
    if sampler == "adaptive":
        return samplers.adaptive_sample(pattern, width, height, rng=rng, dtype=dtype, **adaptive)
    xy, pixel = samplers.pixel_samples(sampler, width, height, spp, rng, dtype=dtype)
    image = samplers.accumulate(pixel, pattern(xy), width, height)
    return image, np.full((height, width), spp, dtype=np.int64)


def compare_samplers(pattern, reference: np.ndarray, configs: dict, seed: int = 0, sigma: float = 2.0) -> dict:
    """Render ``pattern`` with each sampler configuration and measure it against ``reference``.

    Parameters
    ----------
    pattern : callable
        As in :func:`render_pattern`.
    reference : ndarray, shape (H, W)
        The exact box-filtered image.
    configs : dict
        ``name -> keyword arguments of render_pattern`` (``sampler``, ``spp``, ...).
    seed : int
        The seed of every random sampler.
    sigma : float
        For :func:`error_measures`.

    Returns
    -------
    dict
        ``name -> {"image", "samples_per_pixel", "mean_spp", **error_measures}``.
    """
    height, width = reference.shape
    results = {}
    for name, config in configs.items():
        image, spp = render_pattern(pattern, width, height, rng=seed, **config)
        results[name] = {
            "image": image,
            "samples_per_pixel": spp,
            "mean_spp": float(spp.mean()),
            **error_measures(image, reference, sigma),
        }
    return results


# --------------------------------------------------------------------------- demos


def nyquist_demo(frequencies=(0.1, 0.4, 0.6, 0.9), n_samples: int = 24, oversample: int = 32, phase: float = 0.0):
    """Sinusoids sampled below and above the Nyquist limit, with the alias through their samples.

    Returns
    -------
    dict
        ``frequencies`` (F,), ``alias_frequencies`` (F,) ``|f - round(f)|``;
        ``t`` (T,) a fine time axis and ``signal`` (F, T) ``cos(2 pi f t + phase)``;
        ``t_samples`` (n,) the integer sample times and ``samples`` (F, n);
        ``alias`` (F, T), the sinusoid of frequency ``f - round(f)`` that
        passes through the same samples.
    """
    f = np.asarray(frequencies, dtype=np.float64)[:, None]
    t = np.arange(n_samples * oversample) / oversample
    ts = np.arange(n_samples, dtype=np.float64)
    return {
        "frequencies": f[:, 0],
        "alias_frequencies": alias_frequency(f[:, 0]),
        "t": t,
        "signal": np.cos(2 * np.pi * f * t + phase),
        "t_samples": ts,
        "samples": np.cos(2 * np.pi * f * ts + phase),
        "alias": np.cos(2 * np.pi * (f - np.round(f)) * t + phase),
    }


def stripes_demo(width: int = 64, height: int = 16, frequencies=(0.45, 0.55), angle: float = 0.0):
    """Stripes on either side of the Nyquist limit, sampled once per pixel centre, and their exact images.

    Returns
    -------
    dict
        ``frequencies``, ``alias_frequencies``; ``sampled`` (F, H, W), one
        sample at each pixel centre (0.45 and 0.55 cycles per pixel give the
        same image); ``exact`` (F, H, W), the box-filtered references.
    """
    xy, _ = samplers.pixel_samples("center", width, height, 1)
    sampled = np.stack([stripes(xy, f, angle).reshape(height, width) for f in frequencies])
    exact = np.stack([stripes_pixel_average(width, height, f, angle) for f in frequencies])
    return {
        "frequencies": np.asarray(frequencies, dtype=np.float64),
        "alias_frequencies": alias_frequency(np.asarray(frequencies)),
        "sampled": sampled,
        "exact": exact,
    }


def zone_plate_demo(size: int = 128, k: float | None = None, spp: int = 1, seed: int = 0) -> dict:
    """The zone plate, regular versus jittered sampling, against its exact box-filtered image.

    Parameters
    ----------
    size : int
        Image width and height; the plate is centred.
    k : float, optional
        Chirp rate. Default ``pi / (3 size / 8)``: the local frequency reaches
        one cycle per pixel, and the first phantom, at ``3/8`` of the size
        from the centre.
    spp : int
        A square number of samples per pixel for both samplers.
    seed : int

    Returns
    -------
    dict
        ``k``, ``exact`` (size, size), ``phantoms`` (M, 2) the predicted
        phantom centres for the regular grid, and ``results``:
        ``{"regular": ..., "jittered": ...}`` as in :func:`compare_samplers`.
    """
    k = math.pi / (3 * size / 8) if k is None else k
    center = (size / 2, size / 2)
    exact = zone_plate_pixel_average(size, size, k, center)
    pattern = functools.partial(zone_plate, k=k, center=center)
    configs = {"regular": {"sampler": "regular", "spp": spp}, "jittered": {"sampler": "jittered", "spp": spp}}
    return {
        "k": k,
        "exact": exact,
        "phantoms": zone_plate_phantoms(k, size, size, center, spacing=1 / math.isqrt(spp)),
        "results": compare_samplers(pattern, exact, configs, seed),
    }


def jaggies_demo(size: int = 64, normal=(1.0, -0.37), spp: int = 16, seed: int = 0, max_level: int = 3) -> dict:
    """A straight edge at one sample per pixel (jaggies) and anti-aliased, against the exact coverage.

    The half-plane ``n . (p - c) <= 0`` through the image centre ``c``.

    Returns
    -------
    dict
        ``exact`` (size, size) the pixel coverage, and ``results`` for
        ``center`` (1 spp), ``regular`` and ``jittered`` (``spp``), and
        ``adaptive`` (threshold 0.1, ``max_level``), as in :func:`compare_samplers`.
    """
    offset = normal[0] * size / 2 + normal[1] * size / 2
    exact = halfplane_coverage(size, size, normal, offset)
    pattern = functools.partial(halfplane, normal=normal, offset=offset)
    configs = {
        "center": {"sampler": "center", "spp": 1},
        "regular": {"sampler": "regular", "spp": spp},
        "jittered": {"sampler": "jittered", "spp": spp},
        "adaptive": {"sampler": "adaptive", "threshold": 0.1, "max_level": max_level},
    }
    return {"exact": exact, "results": compare_samplers(pattern, exact, configs, seed)}


_COMB_CASES = {
    "a": {"n_teeth": 80, "tooth_width": 2.5, "tooth_height": 50, "sampler": "center", "spp": 1},
    "b": {"n_teeth": 200, "tooth_width": 1.01, "tooth_height": 50, "sampler": "center", "spp": 1},
    "c": {"n_teeth": 200, "tooth_width": 1.01, "tooth_height": 50, "sampler": "jittered", "spp": 1},
    "d": {"n_teeth": 200, "tooth_width": 1.01, "tooth_height": 50, "sampler": "regular", "spp": 16},
    "e": {"n_teeth": 200, "tooth_width": 1.01, "tooth_height": 50, "sampler": "jittered", "spp": 16},
}


def comb_demo(cases: str = "abcde", seed: int = 0) -> dict:
    """Cook's comb (Foley and van Dam, fig. 16.62): aliasing versus noise.

    (a) teeth ``n + 1/2`` = 2.5 pixels wide at one sample per pixel;
    (b) 200 teeth 1.01 pixels wide and 50 high, one regular sample per pixel;
    (c) the same, jittered; (d) 16 regular samples per pixel; (e) 16 jittered.

    Returns
    -------
    dict
        ``case -> {"image", "exact", "rmse", "peak_to_mean", "noise_peak_to_mean",
        "period", "predicted_period"}``, where ``peak_to_mean`` is the
        :func:`aliasing_measure` of the column sums (the comb's profile),
        ``period`` the :func:`dominant_period` of their error and
        ``predicted_period`` the :func:`comb_alias_period` (first three
        harmonics) for the regular grids, whose sample pattern repeats every
        pixel; ``None`` for the jittered ones, which do not alias.
    """
    out = {}
    for case in cases:
        c = _COMB_CASES[case]
        width = math.ceil(c["n_teeth"] * c["tooth_width"] - 1e-9)
        height = math.ceil(c["tooth_height"] - 1e-9)
        teeth = {key: c[key] for key in ("n_teeth", "tooth_width", "tooth_height")}
        exact = comb_coverage(width, height, **teeth)
        pattern = functools.partial(comb, **teeth)
        image, _ = render_pattern(pattern, width, height, c["sampler"], c["spp"], rng=seed)
        profile, exact_profile = image.sum(axis=0), exact.sum(axis=0)
        regular = c["sampler"] != "jittered"
        out[case] = {
            "image": image,
            "exact": exact,
            "rmse": rmse(image, exact),
            "peak_to_mean": aliasing_measure(profile, exact_profile),
            "noise_peak_to_mean": noise_peak_to_mean(profile.shape),
            "period": dominant_period(profile - exact_profile),
            "predicted_period": comb_alias_period(c["tooth_width"], harmonics=3) if regular else None,
        }
    return out


def wagon_wheel_demo(
    n_spokes: int = 8,
    fps: float = 24.0,
    revolutions_per_second=None,
    shutter: float = 0.5,
    n_frames: int = 8,
    time_samples: int = 64,
) -> dict:
    """Temporal aliasing: the apparent rotation of a filmed wheel, and what an open shutter does.

    Returns
    -------
    dict
        ``omega`` (S,) rad/s; ``predicted`` (S,) and ``measured`` (S,) the
        rotation per frame (mean over the frames) with an instant shutter;
        ``attenuation`` (S,) the measured spoke contrast with the shutter open
        ``shutter`` of the frame time and ``predicted_attenuation`` (S,).
    """
    rps = np.linspace(0.05, 6.0, 120) if revolutions_per_second is None else np.asarray(revolutions_per_second)
    omega = 2 * np.pi * rps
    measured, attenuation = [], []
    for w in omega:  # one wheel speed at a time: a loop over scenes, not samples
        still = wagon_wheel_frames(w, fps, n_spokes, n_frames)
        blurred = wagon_wheel_frames(w, fps, n_spokes, n_frames, shutter=shutter, time_samples=time_samples)
        measured.append(measured_rotation(still, n_spokes).mean())
        amplitude = np.abs(blurred @ np.exp(-2j * np.pi * n_spokes * np.arange(blurred.shape[1]) / blurred.shape[1]))
        attenuation.append(amplitude.mean() / (blurred.shape[1] / 4))
    return {
        "omega": omega,
        "predicted": wheel_apparent_rotation(omega, fps, n_spokes),
        "measured": np.array(measured),
        "attenuation": np.array(attenuation),
        "predicted_attenuation": shutter_attenuation(omega, fps, n_spokes, shutter),
    }
