"""Pixel sample patterns, adaptive supersampling and the box reconstruction filter.

A single ray through each pixel centre samples the image below its highest
frequencies, so edges alias into jaggies and fine patterns into moire. The
remedies of the lecture are here, each vectorized over a whole band of rows:

- ``center``: one sample through each pixel centre;
- ``regular``: an ``n x n`` grid through the centres of the sub-cells
  (supersampling; ``spp = n^2``);
- ``random``: ``spp`` uniform random positions in each pixel;
- ``jittered``: one uniform random position in each cell of an ``ny x nx``
  grid of strata (stratified sampling), which turns aliasing into noise;
- ``adaptive``: Whitted's adaptive supersampling, :func:`adaptive_sample`.

Conventions
-----------
Image-plane positions ``xy`` are in pixel units: ``x`` to the right from the
left edge of the image, ``y`` *down* from the top edge. Pixel ``(row i, col j)``
covers ``x`` in ``[j, j + 1)`` and ``y`` in ``[i, i + 1)``, so its centre is
``(j + 1/2, i + 1/2)``. A sample's ``pixel`` is the flat index
``row * width + col``. Samples come pixel by pixel in row-major order, the
``spp`` samples of a pixel next to each other.

Randomness
----------
Random samplers take ``rng``, either a :class:`numpy.random.Generator` or an
integer seed:

- with an integer seed, the samples of row ``i`` are drawn from
  ``chunk_rng(seed, i)``, so the samples of a pixel depend on the seed and the
  pixel alone: rendering the image whole or in any bands of rows (``rows=``)
  gives the same samples. This is what the tracer uses;
- with a ``Generator``, all samples of the call are drawn from it in order:
  reproducible for a given call, but a different chunking gives different
  samples.

The helpers for the distributed effects (:func:`stratified_unit_square`,
:func:`disk_samples`) take a ``Generator``; to make them independent of
chunking as well, draw them row by row from ``chunk_rng(seed, row, stream)``
with a stream name of their own (``"lens"``, ``"time"``, ``"light"``).
"""

from __future__ import annotations

import math
import zlib
from collections.abc import Callable

import numpy as np

__all__ = [
    "PIXEL_SAMPLERS",
    "chunk_rng",
    "grid_shape",
    "pixel_samples",
    "stratified_unit_square",
    "concentric_disk",
    "disk_samples",
    "accumulate",
    "adaptive_sample",
]

PIXEL_SAMPLERS = ("center", "regular", "random", "jittered")
"""The samplers of :func:`pixel_samples` (``adaptive`` is :func:`adaptive_sample`)."""


# --------------------------------------------------------------------------- randomness


def chunk_rng(seed: int, r0: int, stream: str = "pixel") -> np.random.Generator:
    """The random generator of the band of rows that starts at row ``r0``.

    Parameters
    ----------
    seed : int
        The render's seed (non-negative).
    r0 : int
        The first row of the band (or the row itself, when used row by row).
    stream : str
        What the numbers are for (``"pixel"``, ``"lens"``, ``"time"``,
        ``"light"``, ...), so that two uses of the same row draw independent
        numbers.

    Returns
    -------
    numpy.random.Generator
        A PCG64 generator seeded by ``SeedSequence(seed, spawn_key=(crc32(stream), r0))``.

    Notes
    -----
    :class:`numpy.random.SeedSequence` hashes the entropy ``seed`` together
    with the spawn key, so the streams of different rows and purposes are
    statistically independent, and each is a pure function of
    ``(seed, stream, r0)``. :func:`pixel_samples` draws row ``i`` from
    ``chunk_rng(seed, i)``, which makes its samples independent of the
    chunking of the image.

    Examples
    --------
    >>> a = chunk_rng(7, 3).random()
    >>> b = chunk_rng(7, 3).random()
    >>> a == b, a == chunk_rng(7, 4).random()
    (True, False)
    """
    seed = _as_seed(seed)
    key = (zlib.crc32(stream.encode("utf-8")), int(r0))
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=key))


def _as_seed(seed) -> int:
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ValueError(f"seed: expected a non-negative integer, got {seed!r}")
    return int(seed)


def _row_uniforms(rng, r0: int, r1: int, per_row: int, dtype) -> np.ndarray:
    """``(r1 - r0) * per_row`` uniform pairs in ``[0, 1)^2``, row by row (see the module notes)."""
    if isinstance(rng, np.random.Generator):
        return rng.random(((r1 - r0) * per_row, 2), dtype=dtype)
    if rng is None:
        raise ValueError("rng: a random sampler needs a numpy Generator or an integer seed, got None")
    seed = _as_seed(rng)
    rows = [chunk_rng(seed, r).random((per_row, 2), dtype=dtype) for r in range(r0, r1)]
    return np.concatenate(rows) if rows else np.empty((0, 2), dtype)


# --------------------------------------------------------------------------- argument checks


def _check_size(value, name: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
        raise ValueError(f"{name}: expected a positive integer, got {value!r}")
    return int(value)


def _check_rows(rows, height: int) -> tuple[int, int]:
    if rows is None:
        return 0, height
    r0, r1 = (int(r) for r in rows)
    if not 0 <= r0 <= r1 <= height:
        raise ValueError(f"rows: expected (r0, r1) with 0 <= r0 <= r1 <= height={height}, got {tuple(rows)}")
    return r0, r1


def _check_dtype(dtype) -> np.dtype:
    dtype = np.dtype(dtype)
    if dtype not in (np.float32, np.float64):
        raise ValueError(f"dtype: expected float32 or float64, got {dtype}")
    return dtype


def _square_side(spp: int, sampler: str) -> int:
    n = math.isqrt(spp)
    if n * n != spp:
        raise ValueError(
            f"spp: the {sampler!r} sampler needs a square number of samples per pixel "
            f"(1, 4, 9, 16, ...), got {spp}"
        )
    return n


# --------------------------------------------------------------------------- pixel samples


def grid_shape(n: int) -> tuple[int, int]:
    """The most nearly square grid of strata ``(ny, nx)`` with ``ny * nx = n`` and ``ny <= nx``.

    Examples
    --------
    >>> grid_shape(16), grid_shape(8), grid_shape(7)
    ((4, 4), (2, 4), (1, 7))
    """
    n = _check_size(n, "n")
    ny = next(d for d in range(math.isqrt(n), 0, -1) if n % d == 0)
    return ny, n // ny


def _stratum_offsets(n: int, u: np.ndarray, strata: np.ndarray) -> np.ndarray:
    """Positions in ``[0, 1)^2``: ``u`` moved into the cells ``strata`` of the ``grid_shape(n)`` grid.

    Stratum ``s`` is the cell in row ``s // nx`` and column ``s % nx``.
    """
    ny, nx = grid_shape(n)
    a, b = np.divmod(strata, nx)
    x = (b + u[..., 0]) / nx
    y = (a + u[..., 1]) / ny
    return np.stack([x, y], axis=-1).astype(u.dtype, copy=False)


def pixel_samples(
    sampler: str,
    width: int,
    height: int,
    spp: int,
    rng=None,
    rows: tuple[int, int] | None = None,
    dtype=np.float64,
) -> tuple[np.ndarray, np.ndarray]:
    """Sample positions on the image plane for every pixel of the image, or of a band of rows.

    Parameters
    ----------
    sampler : {"center", "regular", "random", "jittered"}
    width, height : int
        The image size in pixels.
    spp : int
        Samples per pixel. ``center`` needs 1; ``regular`` a square ``n^2``;
        ``random`` and ``jittered`` take any positive count (``jittered``
        stratifies it on the grid :func:`grid_shape`, e.g. 8 = 2 x 4).
    rng : numpy.random.Generator or int, optional
        Needed by ``random`` and ``jittered``. An integer seed makes the
        samples independent of the chunking (see the module notes).
    rows : (int, int), optional
        Only the rows ``r0 <= row < r1``. Default: the whole image.
    dtype : float32 or float64
        The dtype of ``xy``.

    Returns
    -------
    xy : ndarray, shape (N, 2)
        Positions ``(x, y)`` in pixel units, ``x`` right from the left edge,
        ``y`` down from the top edge; ``N = (r1 - r0) * width * spp``.
    pixel : ndarray of int64, shape (N,)
        The flat index ``row * width + col`` of the pixel each sample lies in.

    Notes
    -----
    Pixel ``(i, j)`` covers ``[j, j + 1) x [i, i + 1)``. With ``n = sqrt(spp)``
    the regular grid is ``(j + (b + 1/2)/n, i + (a + 1/2)/n)`` for
    ``a, b = 0 .. n-1``. Jittered sampling with ``(ny, nx) = grid_shape(spp)``
    puts sample ``s`` of a pixel in stratum ``(a, b) = divmod(s, nx)``, at
    ``(j + (b + u)/nx, i + (a + v)/ny)`` with ``u, v`` uniform in ``[0, 1)``,
    so each of the ``spp`` strata holds exactly one sample (a prime ``spp``
    stratifies in ``x`` only, ``1 x spp`` strips; prefer square counts).
    Positions are clamped below ``j + 1`` and ``i + 1`` so that rounding in
    float32 never moves a sample into the next pixel.

    Examples
    --------
    >>> xy, pixel = pixel_samples("regular", 2, 1, 4)
    >>> xy[:4].tolist()
    [[0.25, 0.25], [0.75, 0.25], [0.25, 0.75], [0.75, 0.75]]
    >>> pixel.tolist()
    [0, 0, 0, 0, 1, 1, 1, 1]
    """
    width = _check_size(width, "width")
    height = _check_size(height, "height")
    spp = _check_size(spp, "spp")
    dtype = _check_dtype(dtype)
    r0, r1 = _check_rows(rows, height)
    n_pixels = (r1 - r0) * width

    if sampler == "center":
        if spp != 1:
            raise ValueError(f"spp: the 'center' sampler takes one sample per pixel, got {spp}")
        offsets = np.full((1, 1, 2), 0.5, dtype)
    elif sampler == "regular":
        n = _square_side(spp, sampler)
        c = (np.arange(n) + 0.5) / n
        cx, cy = np.meshgrid(c, c)
        offsets = np.stack([cx.ravel(), cy.ravel()], axis=-1).astype(dtype)[None]
    elif sampler == "random":
        offsets = _row_uniforms(rng, r0, r1, width * spp, dtype).reshape(n_pixels, spp, 2)
    elif sampler == "jittered":
        u = _row_uniforms(rng, r0, r1, width * spp, dtype).reshape(n_pixels, spp, 2)
        offsets = _stratum_offsets(spp, u, np.arange(spp))
    else:
        hint = " (use adaptive_sample)" if sampler == "adaptive" else ""
        raise ValueError(f"sampler: expected one of {PIXEL_SAMPLERS}{hint}, got {sampler!r}")

    flat = np.arange(r0 * width, r1 * width, dtype=np.int64)
    row, col = np.divmod(flat, width)
    corner = np.stack([col, row], axis=-1).astype(dtype)[:, None, :]  # (P, 1, 2)
    xy = np.minimum(corner + offsets, np.nextafter(corner + 1, corner))
    return xy.reshape(-1, 2), np.repeat(flat, spp)


# --------------------------------------------------------------------------- samples for distributed effects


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
    n = _check_size(n_per_item, "n_per_item")
    if count < 0:
        raise ValueError(f"count: expected a non-negative integer, got {count!r}")
    dtype = _check_dtype(dtype)
    strata = rng.permuted(np.tile(np.arange(n), (count, 1)), axis=1)
    u = rng.random((count, n, 2), dtype=dtype)
    return _stratum_offsets(n, u, strata).reshape(-1, 2)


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


# --------------------------------------------------------------------------- reconstruction


def accumulate(
    pixel: np.ndarray,
    values: np.ndarray,
    width: int,
    height: int,
    weights: np.ndarray | None = None,
    rows: tuple[int, int] | None = None,
) -> np.ndarray:
    """Box-filter reconstruction: the (weighted) mean of the samples of each pixel.

    Parameters
    ----------
    pixel : ndarray of int, shape (N,)
        Flat pixel index ``row * width + col`` of each sample.
    values : ndarray, shape (N, C) or (N,)
        The samples' radiance.
    width, height : int
        The image size.
    weights : ndarray, shape (N,), optional
        Sample weights. Default: all 1.
    rows : (int, int), optional
        The band of rows the samples belong to; the result is then that band.

    Returns
    -------
    ndarray, shape (r1 - r0, width, C) or (r1 - r0, width)
        ``I_p = sum_k w_k L_k / sum_k w_k`` over the samples ``k`` of pixel
        ``p``; 0 where a pixel has no sample (or zero total weight). The dtype
        of ``values`` (float32 stays float32).

    Notes
    -----
    The box filter is the reference reconstruction of the lecture: each pixel
    is the average of the samples that fall inside it. It is computed with one
    ``np.bincount`` per channel.

    Examples
    --------
    >>> accumulate(np.array([0, 0, 1]), np.array([1.0, 3.0, 5.0]), 2, 1).tolist()
    [[2.0, 5.0]]
    """
    width = _check_size(width, "width")
    height = _check_size(height, "height")
    r0, r1 = _check_rows(rows, height)
    values = np.asarray(values)
    dtype = values.dtype if values.dtype == np.float32 else np.float64
    channels = values.reshape(len(values), -1)
    index = np.asarray(pixel, dtype=np.int64) - r0 * width
    n = (r1 - r0) * width
    w = np.ones(len(index)) if weights is None else np.asarray(weights, dtype=np.float64)
    total = np.bincount(index, weights=w, minlength=n)
    sums = np.stack([np.bincount(index, weights=w * c, minlength=n) for c in channels.T], axis=-1)
    mean = sums / np.where(total > 0, total, 1)[:, None]
    shape = (r1 - r0, width) + values.shape[1:]
    return mean.reshape(shape).astype(dtype, copy=False)


# --------------------------------------------------------------------------- adaptive supersampling

_CORNERS_AND_CENTRE = np.array([[0, 0], [2, 0], [0, 2], [2, 2], [1, 1]])  # in half-sides of a square


def _splitmix64(z: np.ndarray) -> np.ndarray:
    """The splitmix64 finalizer: a bijective mixing of 64-bit integers (wrapping arithmetic)."""
    z = z + np.uint64(0x9E3779B97F4A7C15)
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


def _hash_uniform(keys: np.ndarray, seed: int, dim: int) -> np.ndarray:
    """A uniform number in ``[0, 1)`` that is a pure function of ``(seed, key, dim)``."""
    salt = _splitmix64(np.array([(seed * 2 + dim) % 2**64], dtype=np.uint64))
    z = _splitmix64(keys.astype(np.uint64) ^ salt)
    return (z >> np.uint64(11)).astype(np.float64) * 2.0**-53


class _Memo:
    """Radiance of the lattice points traced so far, as a sorted key array (no point is traced twice)."""

    def __init__(self):
        self.keys = np.empty(0, np.int64)
        self.values = None

    def missing(self, keys: np.ndarray) -> np.ndarray:
        """The distinct ``keys`` not traced yet, sorted."""
        wanted = np.unique(keys)
        if len(self.keys) == 0:
            return wanted
        pos = np.minimum(np.searchsorted(self.keys, wanted), len(self.keys) - 1)
        return wanted[self.keys[pos] != wanted]

    def add(self, keys: np.ndarray, values: np.ndarray) -> None:
        all_keys = np.concatenate([self.keys, keys])
        all_values = values if self.values is None else np.concatenate([self.values, values])
        order = np.argsort(all_keys, kind="stable")
        self.keys, self.values = all_keys[order], all_values[order]

    def lookup(self, keys: np.ndarray) -> np.ndarray:
        return self.values[np.searchsorted(self.keys, keys)]


def _jitter_seed(rng) -> int:
    """The seed of the jitter hash: the integer itself, or one drawn from a Generator."""
    if isinstance(rng, np.random.Generator):
        return int(rng.integers(2**62))
    if rng is None:
        raise ValueError("rng: jitter=True needs a numpy Generator or an integer seed, got None")
    return _as_seed(rng)


def _lattice_positions(X, Y, keys, unit: int, width: int, height: int, seed) -> np.ndarray:
    """Image-plane positions of the lattice points ``(X, Y)``, jittered by a hash of their keys if seeded.

    A point's jitter cell is its native spacing ``g``: the largest power of two
    (at most one pixel) that divides both of its lattice coordinates.
    """
    xy = np.stack([X, Y], axis=-1) / unit
    if seed is not None:
        bits = X | Y
        lowbit = bits & -bits
        spacing = np.where(lowbit == 0, unit, np.minimum(lowbit, unit)) / unit
        for dim in (0, 1):
            xy[:, dim] += (_hash_uniform(keys, seed, dim) - 0.5) * spacing
        xy = np.clip(xy, 0, [width, height])
    return xy


def adaptive_sample(
    trace: Callable[[np.ndarray], np.ndarray],
    width: int,
    height: int,
    threshold: float,
    max_level: int,
    rng=None,
    min_level: int = 0,
    jitter: bool = False,
    rows: tuple[int, int] | None = None,
    dtype=np.float64,
) -> tuple[np.ndarray, np.ndarray]:
    """Whitted's adaptive supersampling: corners and centre, subdivided where they differ.

    Parameters
    ----------
    trace : callable
        ``trace(xy) -> radiance``: ``xy`` is an ``(N, 2)`` array of image-plane
        positions (the convention of :func:`pixel_samples`), the result
        ``(N, C)`` (usually ``C = 3``) or ``(N,)``. Called once per level, on
        all the positions that level needs and that were not traced before.
    width, height : int
        The image size.
    threshold : float
        Subdivide a square where its contrast (see Notes) exceeds this.
    max_level : int
        The deepest subdivision: squares of side ``2^-max_level`` pixels.
    rng : numpy.random.Generator or int, optional
        Needed with ``jitter=True``.
    min_level : int
        Subdivide every square down to this level, whatever its contrast.
    jitter : bool
        Displace each lattice point once, at random (see Notes).
    rows : (int, int), optional
        Only the rows ``r0 <= row < r1``.
    dtype : float32 or float64
        The dtype of the positions passed to ``trace``.

    Returns
    -------
    image : ndarray, shape (r1 - r0, width, C) (or (r1 - r0, width) for scalar radiance)
    samples_per_pixel : ndarray of int64, shape (r1 - r0, width)
        How many traced positions each pixel owns; the sum is the number of
        positions passed to ``trace`` (see Notes).

    Notes
    -----
    *Sampling.* A square of side ``s`` is sampled at its four corners and its
    centre. All positions lie on the lattice of spacing ``2^-(max_level+1)``
    pixels and are memoized by their integer lattice coordinates, so corners
    shared by neighbouring pixels and sub-squares are traced once. A flat
    image costs ``(W + 1)(H + 1)`` corners plus ``W H`` centres.

    *Contrast.* With ``L_1 .. L_5`` the five samples and ``m`` their mean, the
    square is subdivided into four when ``max_k max_c |L_kc - m_c| > threshold``
    (or its level is below ``min_level``), and its level is below ``max_level``.

    *Reconstruction.* Each leaf square's value is
    ``(L_corner1 + .. + L_corner4) / 12 + (2/3) L_centre``, the weights of
    corners and centre that average every cubic polynomial over the square
    exactly (the plain mean of the five samples overweights the corners: for
    ``u^2``, with ``u`` from the centre in units of the side, it gives 1/5
    instead of 1/12). A pixel is the sum of its leaves' values weighted by
    their areas ``4^-level`` (which sum to 1): a box filter over the pixel.

    *Counting.* A traced position is owned by the pixel its nominal lattice
    position lies in (``[j, j+1) x [i, i+1)``), clamped into the image (or
    band), so the right and bottom edge corners belong to the last column and
    row. A flat image gives 2 per interior pixel. Bands of rows are sampled
    independently: the corners on the boundary between two bands are traced
    by both, although the image does not depend on the chunking (a pixel
    only uses positions on its own closed square).

    *Bias and its remedies.* The scheme only refines where a sample sees a
    difference: an object that falls between the samples of a pixel (thinner
    than about half a pixel) is missed entirely, and it is missed in the same
    way in every pixel, so thin repeated objects alias. Two remedies:

    - ``min_level = l`` subdivides everything to level ``l``: the gap between
      samples shrinks to ``2^-(l+1)`` pixels at a cost of about
      ``2 * 4^l`` samples per pixel everywhere (no longer adaptive below ``l``).
    - ``jitter=True`` moves each lattice point, once, uniformly within
      ``+-g/2`` in ``x`` and ``y``, where ``g`` is the spacing of the coarsest
      lattice it belongs to (1 pixel for pixel corners, 1/2 for pixel centres
      and edge midpoints, ... ); positions are clipped to the image. Pixel
      corners then form a jittered grid that covers the plane, so any object
      of area ``A`` is hit with probability about ``A`` per corner, and the
      systematic miss becomes noise. The displacement is a hash of the lattice
      point and the seed, so shared points stay shared and, with an integer
      seed, the result does not depend on the chunking (a Generator gives
      one seed per call). The cost is noise in the image, and leaves whose
      samples moved off their nominal positions.
    """
    width = _check_size(width, "width")
    height = _check_size(height, "height")
    r0, r1 = _check_rows(rows, height)
    dtype = _check_dtype(dtype)
    if max_level < 0 or min_level < 0 or min_level > max_level:
        raise ValueError(f"min_level, max_level: expected 0 <= min_level <= max_level, got {min_level}, {max_level}")
    if not threshold >= 0:
        raise ValueError(f"threshold: expected a non-negative number, got {threshold!r}")
    seed = _jitter_seed(rng) if jitter else None
    n_band = (r1 - r0) * width
    if n_band == 0:
        return np.zeros((0, width, 3)), np.zeros((0, width), np.int64)

    unit = 1 << (max_level + 1)  # lattice points per pixel along an axis
    stride = width * unit + 1  # lattice columns: key = Y * stride + X
    row, col = np.divmod(np.arange(n_band, dtype=np.int64), width)
    X0, Y0 = col * unit, (row + r0) * unit  # top-left corners of the active squares, lattice units
    side = unit
    memo = _Memo()
    sums = None
    counts = np.zeros(n_band, np.int64)
    for level in range(max_level + 1):
        half = side // 2
        X = X0[:, None] + half * _CORNERS_AND_CENTRE[:, 0]
        Y = Y0[:, None] + half * _CORNERS_AND_CENTRE[:, 1]
        keys = Y * stride + X  # (S, 5)
        new = memo.missing(keys)
        if len(new):
            Yn, Xn = np.divmod(new, stride)
            xy = _lattice_positions(Xn, Yn, new, unit, width, height, seed)
            radiance = np.asarray(trace(xy.astype(dtype)))
            if radiance.shape[0] != len(new):
                raise ValueError(f"trace: expected {len(new)} radiance values, got shape {radiance.shape}")
            if sums is None:
                scalar = radiance.ndim == 1
                out_dtype = radiance.dtype if radiance.dtype == np.float32 else np.float64
                sums = np.zeros((n_band, 1 if scalar else radiance.shape[1]))
            memo.add(new, radiance.reshape(len(new), -1).astype(np.float64))
            owner = (np.minimum(Yn // unit, r1 - 1) - r0) * width + np.minimum(Xn // unit, width - 1)
            counts += np.bincount(owner, minlength=n_band)
        samples = memo.lookup(keys)  # (S, 5, C)
        mean = samples.mean(axis=1)
        contrast = np.abs(samples - mean[:, None, :]).max(axis=(1, 2))
        value = samples[:, :4].sum(axis=1) / 12 + samples[:, 4] * (2 / 3)
        split = ((contrast > threshold) | (level < min_level)) & (level < max_level)
        leaf = ~split
        pix = (Y0[leaf] // unit - r0) * width + X0[leaf] // unit
        area = (side / unit) ** 2
        for c in range(sums.shape[1]):
            sums[:, c] += area * np.bincount(pix, weights=value[leaf, c], minlength=n_band)
        X0 = (X0[split][:, None] + half * np.array([0, 1, 0, 1])).ravel()
        Y0 = (Y0[split][:, None] + half * np.array([0, 0, 1, 1])).ravel()
        side = half
        if len(X0) == 0:
            break

    shape = (r1 - r0, width) if scalar else (r1 - r0, width, sums.shape[1])
    return sums.reshape(shape).astype(out_dtype), counts.reshape(r1 - r0, width)
