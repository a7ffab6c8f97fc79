"""Exact references: what a perfect renderer would show, in closed form or nearly.

The lectures measure every sampler and every distributed effect against one of these.

- Box-filtered pixel values of the test signals of :mod:`rtref.signals.patterns`:
  :func:`stripes_pixel_average`, :func:`zone_plate_pixel_average` (Fresnel integrals),
  :func:`halfplane_coverage`, :func:`disk_coverage`, :func:`polygon_coverage` (Green's
  theorem), :func:`comb_coverage`.
- Area lights: :func:`lambert_polygon`, the irradiance from a polygon of unit radiance,
  and :func:`penumbra_irradiance`, the penumbra of a square light behind a straight edge.
- Motion blur: :func:`moving_disk_row` and :func:`moving_disk_coverage`, the time-averaged
  coverage of a disk moving across the pixels.
- Depth of field: :func:`circle_of_confusion`, the blur disk of a thin lens, and
  :func:`measured_blur_radius`, the blur read off an image by its second moment.
"""

from __future__ import annotations

import math

import numpy as np

from rtref.signals.patterns import comb_vertices

__all__ = [
    "stripes_pixel_average",
    "zone_plate_pixel_average",
    "halfplane_coverage",
    "disk_coverage",
    "polygon_coverage",
    "comb_coverage",
    "lambert_polygon",
    "penumbra_irradiance",
    "moving_disk_row",
    "moving_disk_coverage",
    "circle_of_confusion",
    "measured_blur_radius",
]


# --------------------------------------------------------------------------- stripes and zone plate


def stripes_pixel_average(
    width: int, height: int, f: float, angle: float = 0.0, phase: float = 0.0, origin=(0.5, 0.5)
) -> np.ndarray:
    """The exact box-filtered pixel values of :func:`~rtref.signals.patterns.stripes`.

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
    ax, ay = 2 * np.pi * f * math.cos(angle), 2 * np.pi * f * math.sin(angle)
    j, i = np.arange(width), np.arange(height)
    mean_x = np.exp(1j * ax * (j + 0.5 - origin[0])) * np.sinc(ax / (2 * np.pi))
    mean_y = np.exp(1j * ay * (i + 0.5 - origin[1])) * np.sinc(ay / (2 * np.pi))
    return 0.5 + 0.5 * np.real(np.exp(1j * phase) * mean_y[:, None] * mean_x[None, :])


def _fresnel_means(lo: np.ndarray, k: float) -> tuple[np.ndarray, np.ndarray]:
    """The means of ``cos(k u^2)`` and ``sin(k u^2)`` over ``[lo, lo + 1]``."""
    from scipy.special import fresnel

    s = math.sqrt(2 * k / math.pi)  # k u^2 = (pi/2) (s u)^2
    S0, C0 = fresnel(s * lo)
    S1, C1 = fresnel(s * (lo + 1))
    return (C1 - C0) / s, (S1 - S0) / s


def zone_plate_pixel_average(width: int, height: int, k: float, center=None) -> np.ndarray:
    """The exact box-filtered pixel values of :func:`~rtref.signals.patterns.zone_plate`.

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


def comb_coverage(width: int, height: int, n_teeth: int, tooth_width: float, tooth_height: float, origin=(0.0, None)):
    """The exact area of the comb in each pixel.

    :func:`polygon_coverage` of the outline :func:`~rtref.signals.patterns.comb_vertices`.
    """
    return polygon_coverage(comb_vertices(n_teeth, tooth_width, tooth_height, origin), width, height)


# --------------------------------------------------------------------------- area lights


def lambert_polygon(p, normal, vertices):
    """The irradiance at points ``p`` from polygons of unit radiance (Lambert's formula).

    Parameters
    ----------
    p : ndarray, shape (..., 3)
        The receiving points.
    normal : ndarray, shape (3,)
        The unit normal of the receiving surface.
    vertices : ndarray, shape (..., k, 3)
        Each polygon's vertices in order (either orientation), all on the side ``normal``
        points to.

    Returns
    -------
    ndarray, shape (...)
        ``E`` for radiance 1; multiply by the light's radiance ``L_e``.

    Notes
    -----
    ``E = (1/2) |sum_i theta_i (N . g_i)|``, where ``theta_i`` is the angle between the unit
    vectors from ``p`` to vertices ``i`` and ``i + 1`` and ``g_i`` the unit normal of the plane
    through ``p`` and that edge (their cross product, normalized).

    Examples
    --------
    A square so large that it fills the sky above the point gives ``pi``:

    >>> big = np.array([[-1e6, 1.0, -1e6], [1e6, 1.0, -1e6], [1e6, 1.0, 1e6], [-1e6, 1.0, 1e6]])
    >>> round(float(lambert_polygon(np.zeros(3), np.array([0.0, 1.0, 0.0]), big)), 4)
    3.1416
    """
    v = vertices - p[..., None, :]
    v = v / np.linalg.norm(v, axis=-1, keepdims=True)
    w = np.roll(v, -1, axis=-2)
    theta = np.arccos(np.clip((v * w).sum(-1), -1, 1))
    g = np.cross(v, w)
    g = g / np.linalg.norm(g, axis=-1, keepdims=True)
    return np.abs(0.5 * (theta * (g @ normal)).sum(-1))


def _light_strip(lo):
    """The part ``q in [lo, 1], z in [-1, 1]`` of the square light at height 2, for each ``lo`` (...)."""
    lo = np.asarray(lo, dtype=float)
    one, two = np.ones_like(lo), np.full_like(lo, 2.0)
    return np.stack([np.stack([lo, two, -one], -1), np.stack([one, two, -one], -1),
                     np.stack([one, two, one], -1), np.stack([lo, two, one], -1)], -2)


def penumbra_irradiance(x, z=0.0):
    """The penumbra of a square light behind a straight edge: irradiance on the floor, seen and unoccluded.

    The light is the square ``[-1, 1]^2`` at height 2 facing down, of unit radiance; the
    occluder the half-plane ``x < 0`` at height 1; the receiver the floor ``y = 0``.

    Parameters
    ----------
    x, z : array_like
        Floor points ``(x, 0, z)``; broadcast together.

    Returns
    -------
    seen : ndarray
        The irradiance from the part of the light seen past the edge.
    full : ndarray
        The irradiance with the whole light seen.

    Notes
    -----
    A light point ``(q, 2, z')`` is seen from ``(x, 0, z)`` when the segment between them
    passes height 1 at ``(x + q) / 2 >= 0``, so the visible part is the strip
    ``q >= max(-1, -x)``: all of the light for ``x >= 1``, none for ``x <= -1`` (the umbra).
    Both are :func:`lambert_polygon` of a rectangle.

    Examples
    --------
    >>> [round(float(e), 4) for e in penumbra_irradiance([-1.0, -0.5, 0.0, 0.5])[0]]
    [0.0, 0.1164, 0.3761, 0.5841]
    """
    x, z = np.broadcast_arrays(np.asarray(x, float), np.asarray(z, float))
    p = np.stack([x, np.zeros_like(x), z], -1)
    up = np.array([0.0, 1.0, 0.0])
    lo = np.maximum(-1.0, -x)
    seen = np.where(lo < 1, lambert_polygon(p, up, _light_strip(np.minimum(lo, 1 - 1e-12))), 0.0)
    return seen, lambert_polygon(p, up, _light_strip(np.full_like(x, -1.0)))


# --------------------------------------------------------------------------- motion blur


def moving_disk_row(x0, dx, y, center, radius: float, speed: float, shutter):
    """The time-averaged fraction of the segment ``[x0, x0 + dx]`` at height ``y`` that a moving disk covers.

    Parameters
    ----------
    x0, dx, y : array_like
        The segment's left end, length (positive) and height; broadcast together.
    center : (float, float)
        The disk's centre at ``t = 0``; at time ``t`` it is ``(c_x + speed t, c_y)``.
    radius, speed : float
        ``speed`` is not zero.
    shutter : (float, float)
        ``(t_open, t_close)``, ``t_close > t_open``.

    Returns
    -------
    ndarray
        In ``[0, 1]``.

    Notes
    -----
    The point ``(X, y)`` is covered for the times with ``|X - c_x - v t| <= h``,
    ``h = sqrt(R^2 - (y - c_y)^2)``: one interval, clipped to the shutter. With ``Q`` the
    antiderivative of ``clip(s, t0, t1) - t0``, its length integrated over ``X`` in
    ``[x0, x1]`` is ``v (Q(s1) - Q(s0) - Q(s1 - w) + Q(s0 - w))`` with
    ``s = (x - c_x + h) / v`` at the two ends and ``w = 2 h / v``; the fraction divides it by
    ``T dx``, ``T = t1 - t0``.

    Examples
    --------
    A disk of radius 1 centred on the segment ``[-1, 1]``, moving at speed 1 for a time 1,
    covers ``[t - 1, 1]`` of it, ``2 - t`` long: on average 1.5 of 2.

    >>> float(moving_disk_row(-1.0, 2.0, 0.0, (0.0, 0.0), 1.0, 1.0, (0.0, 1.0)))
    0.75
    """
    t0, t1 = shutter
    T = t1 - t0
    if not T > 0:
        raise ValueError(f"shutter: expected t_close > t_open, got {tuple(shutter)!r}")
    if speed == 0:
        raise ValueError("speed: expected a non-zero speed, got 0")
    x0, dx, y = (np.asarray(a, dtype=np.float64) for a in (x0, dx, y))
    h = np.sqrt(np.maximum(radius**2 - (y - center[1]) ** 2, 0))

    def Q(s):  # the antiderivative of clip(s, t0, t1) - t0
        return np.where(s < t0, 0.0, np.where(s <= t1, (s - t0) ** 2 / 2, T**2 / 2 + T * (s - t1)))

    s0, s1, w = (x0 - center[0] + h) / speed, (x0 + dx - center[0] + h) / speed, 2 * h / speed
    return speed * (Q(s1) - Q(s0) - Q(s1 - w) + Q(s0 - w)) / (T * dx)


def moving_disk_coverage(left: float, top: float, pixel: float, width: int, height: int, center, radius: float,
                         speed: float, shutter, rows_per_pixel: int = 64) -> np.ndarray:
    """Each pixel's time-averaged coverage by a disk moving along ``+x``.

    Parameters
    ----------
    left, top : float
        The image's left edge ``x`` and top edge ``y`` (``y`` up: the rows go down from ``top``).
    pixel : float
        The side of the square pixels.
    width, height : int
    center, radius, speed, shutter
        As in :func:`moving_disk_row`.
    rows_per_pixel : int
        Rows of the midpoint rule in ``y``.

    Returns
    -------
    ndarray, shape (height, width)

    Notes
    -----
    Exact in ``x`` and ``t`` (:func:`moving_disk_row`), the midpoint rule in ``y``.
    """
    x0 = left + np.arange(width) * pixel
    y = top - (np.arange(height * rows_per_pixel) + 0.5) * pixel / rows_per_pixel
    cover = moving_disk_row(x0[None, :], pixel, y[:, None], center, radius, speed, shutter)
    return cover.reshape(height, rows_per_pixel, width).mean(axis=1)


# --------------------------------------------------------------------------- depth of field


def circle_of_confusion(aperture, focus_distance, depth):
    """The diameter of the blur disk of a point at ``depth``, on the plane in focus: ``2 A |z - z_f| / z``.

    Parameters
    ----------
    aperture : float or array_like
        The lens radius ``A``.
    focus_distance : float
        ``z_f``, the depth of the plane in focus.
    depth : float or array_like
        ``z``, the point's depth along the view direction.

    Notes
    -----
    The eye ray through lens point ``l`` (``|l| <= A``) passes through the pinhole ray's
    point on the plane in focus; at depth ``z`` it is off the pinhole ray by
    ``l (z_f - z) / z_f``, which the camera sees at ``z_f / z`` of that on the plane in focus:
    a disk of radius ``A |z - z_f| / z``. It tends to the lens diameter ``2 A`` far away.

    Examples
    --------
    >>> float(circle_of_confusion(0.25, 5.0, 10.0))
    0.25
    """
    depth = np.asarray(depth, dtype=np.float64)
    return 2 * np.asarray(aperture) * np.abs(depth - focus_distance) / depth


def measured_blur_radius(image, sphere_radius: float) -> float:
    """The radius of the blur disk in a render of a small glowing sphere, from the image's second moment.

    Parameters
    ----------
    image : ndarray, shape (H, W)
        The render's brightness.
    sphere_radius : float
        The radius of the sphere's pinhole image, pixels.

    Returns
    -------
    float
        Pixels; 0 where the second moment is below what the sphere and the pixels make.

    Notes
    -----
    Through each lens point the image is the pinhole image shifted in proportion to the
    point, so the render is the pinhole image convolved with the blur disk and the pixel's
    box, and their second moments about the centroid add:
    ``<r^2> = R_blur^2 / 2 + R_sphere^2 / 2 + 1/6`` (a uniform disk of radius ``R`` has
    ``R^2 / 2``, the pixel box ``1/12`` per axis).
    """
    height, width = image.shape
    yy, xx = np.mgrid[0:height, 0:width] + 0.5
    total = image.sum()
    cx, cy = (image * xx).sum() / total, (image * yy).sum() / total
    second = (image * ((xx - cx) ** 2 + (yy - cy) ** 2)).sum() / total
    return math.sqrt(max(2 * (second - sphere_radius**2 / 2 - 1 / 6), 0))
