"""Sample warps: maps of uniform numbers onto the domains that sampling needs, and stratification.

- strata: :func:`grid_shape`, :func:`stratum_offsets`, :func:`stratified_unit_square`,
  :func:`stratified_unit_interval`, :func:`nested_strata`;
- the disk: :func:`concentric_disk` (Shirley and Chiu's area-preserving map),
  :func:`disk_samples`;
- the hemisphere: :func:`cosine_hemisphere` (Malley's method) and its density
  :func:`cosine_hemisphere_pdf`.

(The glossy lobe's warp, ``cos^n`` about an axis, is :func:`rtref.materials.glossy.sample_lobe`.)
"""

from __future__ import annotations

import math

import numpy as np

from rtref.util.arguments import check_dtype, check_size

__all__ = ["grid_shape", "stratum_offsets", "stratified_unit_square", "stratified_unit_interval",
           "nested_strata", "concentric_disk", "disk_samples", "cosine_hemisphere", "cosine_hemisphere_pdf"]


def grid_shape(n: int) -> tuple[int, int]:
    """The most nearly square grid of strata ``(ny, nx)`` with ``ny * nx = n`` and ``ny <= nx``.

    Examples
    --------
    >>> grid_shape(16), grid_shape(8), grid_shape(7)
    ((4, 4), (2, 4), (1, 7))
    """
    n = check_size(n, "n")
    ny = next(d for d in range(math.isqrt(n), 0, -1) if n % d == 0)
    return ny, n // ny


def stratum_offsets(n: int, u: np.ndarray, strata: np.ndarray) -> np.ndarray:
    """Positions in ``[0, 1)^2``: ``u`` moved into the cells ``strata`` of the ``grid_shape(n)`` grid.

    Stratum ``s`` is the cell in row ``s // nx`` and column ``s % nx``.
    """
    ny, nx = grid_shape(n)
    a, b = np.divmod(strata, nx)
    x = (b + u[..., 0]) / nx
    y = (a + u[..., 1]) / ny
    return np.stack([x, y], axis=-1).astype(u.dtype, copy=False)


def stratified_unit_square(n_per_item: int, count: int, rng: np.random.Generator, dtype=np.float64) -> np.ndarray:
    """``n_per_item`` stratified samples of the unit square for each of ``count`` items (pixels).

    The samples of one item fall one in each stratum of the ``grid_shape(n_per_item)``
    grid, in a random order: sample ``s`` of item ``p`` lies in stratum
    ``perm_p[s]`` for an independent random permutation ``perm_p`` per item.

    Parameters
    ----------
    n_per_item : int
        Samples per item, e.g. the pixel's samples per pixel.
    count : int
        Number of items (non-negative).
    rng : numpy.random.Generator
    dtype : float32 or float64

    Returns
    -------
    ndarray, shape (count * n_per_item, 2)
        In ``[0, 1)^2``, item by item, in the order of :func:`pixel_samples`,
        so row ``k`` belongs with pixel sample ``k``.

    Notes
    -----
    This is Cook's (1984) assignment: each pixel sample gets a different
    (random) block of the lens, the light or the shutter interval. Without the
    shuffle, pixel sample ``s`` (in pixel stratum ``s``) would always look
    through lens stratum ``s``, and the two dimensions would be correlated.
    """
    n = check_size(n_per_item, "n_per_item")
    if count < 0:
        raise ValueError(f"count: expected a non-negative integer, got {count!r}")
    dtype = check_dtype(dtype)
    strata = rng.permuted(np.tile(np.arange(n), (count, 1)), axis=1)
    u = rng.random((count, n, 2), dtype=dtype)
    return stratum_offsets(n, u, strata).reshape(-1, 2)


def stratified_unit_interval(n_per_item: int, count: int, rng: np.random.Generator,
                             dtype=np.float64) -> np.ndarray:
    """``n_per_item`` stratified samples of ``[0, 1)`` for each of ``count`` items, in random order.

    Sample ``s`` of item ``p`` is ``(perm_p[s] + xi) / n`` with ``xi`` uniform in ``[0, 1)`` and
    ``perm_p`` an independent random permutation of ``0 .. n-1`` per item.

    Returns
    -------
    ndarray, shape (count * n_per_item,)

    Examples
    --------
    >>> t = stratified_unit_interval(4, 1, np.random.default_rng(0))
    >>> sorted((t * 4).astype(int).tolist())
    [0, 1, 2, 3]
    """
    strata = rng.permuted(np.tile(np.arange(n_per_item), (count, 1)), axis=1)
    xi = rng.random((count, n_per_item), dtype=dtype)
    return ((strata + xi) * (1 / n_per_item)).astype(dtype).ravel()


def nested_strata(inner: np.ndarray, m: int) -> np.ndarray:
    """Put ``m`` samples per shading point into the ``m`` cells of a grid, ``inner`` within each cell.

    Parameters
    ----------
    inner : ndarray, shape (N, m, 2)
        Points of the unit square; ``inner[:, k]`` goes into cell ``k``.
    m : int
        Samples per shading point, on the grid ``grid_shape(m) = (ny, nx)``.

    Returns
    -------
    ndarray, shape (N, m, 2)
        Sample ``k`` lies in cell ``(a, b) = divmod(k, nx)``: ``((b + x) / nx, (a + y) / ny)``.

    Notes
    -----
    With ``inner[p, s, k]`` stratified over the ``spp`` samples ``s`` of pixel ``p`` (a
    random stratum per sample), each shading point's ``m`` samples cover the ``m`` cells, and
    the pixel's ``spp * m`` samples cover the ``spp * m`` sub-cells once each.
    """
    ny, nx = grid_shape(m)
    a, b = np.divmod(np.arange(m), nx)
    x = (b + inner[..., 0]) * (1 / nx)
    y = (a + inner[..., 1]) * (1 / ny)
    return np.stack([x, y], axis=-1).astype(inner.dtype, copy=False)


def concentric_disk(u: np.ndarray) -> np.ndarray:
    """Map points of the unit square to the unit disk by Shirley and Chiu's concentric map.

    Parameters
    ----------
    u : ndarray, shape (..., 2)
        Points in ``[0, 1]^2``.

    Returns
    -------
    ndarray, shape (..., 2)
        Points in the unit disk, same dtype. The map preserves area ratios
        (uniform in, uniform out) and is continuous, so strata stay compact.

    Notes
    -----
    With ``(a, b) = 2u - 1``: where ``|a| > |b|``, ``r = a`` and
    ``phi = (pi/4) b/a``; otherwise ``r = b`` and ``phi = pi/2 - (pi/4) a/b``.
    The point is ``r (cos phi, sin phi)``.

    Examples
    --------
    >>> concentric_disk(np.array([[1.0, 0.5], [0.5, 0.5]])).round(12).tolist()
    [[1.0, 0.0], [0.0, 0.0]]
    """
    u = np.asarray(u)
    dtype = np.dtype(np.float32 if u.dtype == np.float32 else np.float64)
    a = (2 * u[..., 0] - 1).astype(dtype, copy=False)
    b = (2 * u[..., 1] - 1).astype(dtype, copy=False)
    first = np.abs(a) > np.abs(b)
    r = np.where(first, a, b)
    safe_a = np.where(a == 0, 1, a)
    safe_b = np.where(b == 0, 1, b)
    quarter = dtype.type(np.pi / 4)
    phi = np.where(first, quarter * b / safe_a, 2 * quarter - quarter * a / safe_b)
    return np.stack([r * np.cos(phi), r * np.sin(phi)], axis=-1)


def disk_samples(n_per_item: int, count: int, rng: np.random.Generator, dtype=np.float64) -> np.ndarray:
    """Stratified uniform samples of the unit disk (a lens, a disk light), ``n_per_item`` per item.

    The :func:`stratified_unit_square` samples mapped by :func:`concentric_disk`.

    Returns
    -------
    ndarray, shape (count * n_per_item, 2)
        Points ``(u, v)`` with ``u^2 + v^2 <= 1``.
    """
    return concentric_disk(stratified_unit_square(n_per_item, count, rng, dtype))


def cosine_hemisphere(u: np.ndarray) -> np.ndarray:
    """Map points of the unit square to directions of the hemisphere ``z >= 0``, cosine-weighted.

    Parameters
    ----------
    u : ndarray, shape (..., 2)
        Points in ``[0, 1]^2``.

    Returns
    -------
    ndarray, shape (..., 3)
        Unit directions ``(x, y, z)`` with ``z = cos(theta) >= 0``, in the local frame whose
        ``z`` axis is the normal; same dtype as :func:`concentric_disk` gives. Their density
        over solid angle is :func:`cosine_hemisphere_pdf` of ``z``.

    Notes
    -----
    Malley's method: a point ``(x, y)`` drawn uniformly in the unit disk
    (:func:`concentric_disk`) is lifted straight up onto the hemisphere,
    ``z = sqrt(1 - x^2 - y^2) = sqrt(1 - r^2)``. The disk is the hemisphere projected onto its base, and the
    projection shrinks a patch of solid angle ``dw`` to the area ``cos(theta) dw``; so a
    density ``1 / pi`` over the disk (of area ``pi``) is the density ``cos(theta) / pi`` over
    the hemisphere, the one that importance-samples the cosine of the rendering equation.

    Examples
    --------
    The centre of the square goes to the pole, its right edge's midpoint to the rim, and the
    disk point ``(0.6, 0)`` (from ``u = (0.8, 0.5)``) lifts to ``(0.6, 0, 0.8)``:

    >>> cosine_hemisphere(np.array([[0.5, 0.5], [1.0, 0.5], [0.8, 0.5]])).round(12).tolist()
    [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.6, 0.0, 0.8]]
    """
    u = np.asarray(u)
    disk = concentric_disk(u)
    # the disk radius r = max(|2 u1 - 1|, |2 u2 - 1|) of the concentric map, exactly: z = sqrt((1 - r)(1 + r))
    # is 0 on the rim, where 1 - x^2 - y^2 would leave a rounding error of 1e-16 and z = 1e-8
    r = np.maximum(np.abs(2 * u[..., 0] - 1), np.abs(2 * u[..., 1] - 1)).astype(disk.dtype, copy=False)
    z = np.sqrt(np.maximum((1 - r) * (1 + r), 0))
    return np.stack([disk[..., 0], disk[..., 1], z], axis=-1)


def cosine_hemisphere_pdf(cos_theta: np.ndarray) -> np.ndarray:
    """The density of :func:`cosine_hemisphere` over solid angle: ``max(cos(theta), 0) / pi``.

    Examples
    --------
    At the pole ``1 / pi``; at 60 degrees from it half that; below the horizon 0:

    >>> cosine_hemisphere_pdf(np.array([1.0, 0.5, -0.5])).round(6).tolist()
    [0.31831, 0.159155, 0.0]
    """
    c = np.asarray(cos_theta)
    c = c.astype(np.float32 if c.dtype == np.float32 else np.float64, copy=False)
    return np.maximum(c, 0) * (1 / np.pi)
