"""The fixed pixel sample patterns: where each pixel's ``spp`` eye rays go, chosen before tracing.

A single ray through each pixel centre samples the image below its highest frequencies, so
edges alias into jaggies and fine patterns into moire. The remedies of the lecture, each
vectorized over a whole band of rows:

- ``center``: one sample through each pixel centre;
- ``regular``: an ``n x n`` grid through the centres of the sub-cells (supersampling;
  ``spp = n^2``);
- ``random``: ``spp`` uniform random positions in each pixel;
- ``jittered``: one uniform random position in each cell of an ``ny x nx`` grid of strata
  (stratified sampling), which turns aliasing into noise.

(``adaptive``, Whitted's adaptive supersampling, refines as it goes: :mod:`rtref.samplers.adaptive`.)

Conventions
-----------
Image-plane positions ``xy`` are in pixel units: ``x`` to the right from the left edge of the
image, ``y`` *down* from the top edge. Pixel ``(row i, col j)`` covers ``x`` in ``[j, j + 1)``
and ``y`` in ``[i, i + 1)``, so its centre is ``(j + 1/2, i + 1/2)``. A sample's ``pixel`` is
the flat index ``row * width + col``. Samples come pixel by pixel in row-major order, the
``spp`` samples of a pixel next to each other.

Randomness
----------
Random patterns take ``rng``, either a :class:`numpy.random.Generator` or an integer seed:
with an integer seed, the samples of row ``i`` are drawn from
:func:`rtref.util.hashing.chunk_rng` ``(seed, i)``, so the samples of a pixel depend on the
seed and the pixel alone: rendering the image whole or in any bands of rows (``rows=``)
gives the same samples. This is what the tracer uses. With a ``Generator``, all samples of
the call are drawn from it in order: reproducible for a given call, but a different
chunking gives different samples.
"""

from __future__ import annotations

import math

import numpy as np

from rtref.util.arguments import as_seed, check_dtype, check_rows, check_size
from rtref.util.hashing import chunk_rng
from rtref.util.warps import stratum_offsets

__all__ = ["PATTERNS", "PIXEL_SAMPLERS", "pixel_samples", "jittered"]


def _row_uniforms(rng, r0: int, r1: int, per_row: int, dtype) -> np.ndarray:
    """``(r1 - r0) * per_row`` uniform pairs in ``[0, 1)^2``, row by row (see the module notes)."""
    if isinstance(rng, np.random.Generator):
        return rng.random(((r1 - r0) * per_row, 2), dtype=dtype)
    if rng is None:
        raise ValueError("rng: a random sampler needs a numpy Generator or an integer seed, got None")
    seed = as_seed(rng)
    rows = [chunk_rng(seed, r).random((per_row, 2), dtype=dtype) for r in range(r0, r1)]
    return np.concatenate(rows) if rows else np.empty((0, 2), dtype)


def _square_side(spp: int, sampler: str) -> int:
    n = math.isqrt(spp)
    if n * n != spp:
        raise ValueError(
            f"spp: the {sampler!r} sampler needs a square number of samples per pixel "
            f"(1, 4, 9, 16, ...), got {spp}"
        )
    return n


def center_offsets(spp, width, rows, rng, dtype):
    """One sample through the pixel centre: ``(1/2, 1/2)``."""
    if spp != 1:
        raise ValueError(f"spp: the 'center' sampler takes one sample per pixel, got {spp}")
    return np.full((1, 1, 2), 0.5, dtype)


def regular_offsets(spp, width, rows, rng, dtype):
    """The ``n x n`` grid ``((b + 1/2)/n, (a + 1/2)/n)``, ``n = sqrt(spp)``."""
    n = _square_side(spp, "regular")
    c = (np.arange(n) + 0.5) / n
    cx, cy = np.meshgrid(c, c)
    return np.stack([cx.ravel(), cy.ravel()], axis=-1).astype(dtype)[None]


def random_offsets(spp, width, rows, rng, dtype):
    """``spp`` uniform positions in each pixel."""
    r0, r1 = rows
    return _row_uniforms(rng, r0, r1, width * spp, dtype).reshape((r1 - r0) * width, spp, 2)


def jittered_offsets(spp, width, rows, rng, dtype):
    """One uniform position in each stratum ``divmod(s, nx)`` of the ``grid_shape(spp)`` grid."""
    u = random_offsets(spp, width, rows, rng, dtype)
    return stratum_offsets(spp, u, np.arange(spp))


PATTERNS = {"center": center_offsets, "regular": regular_offsets, "random": random_offsets,
            "jittered": jittered_offsets}
"""The fixed patterns: name -> the offsets ``(P or 1, spp, 2)`` of the samples within their pixels."""

PIXEL_SAMPLERS = tuple(PATTERNS)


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
    width = check_size(width, "width")
    height = check_size(height, "height")
    spp = check_size(spp, "spp")
    dtype = check_dtype(dtype)
    r0, r1 = check_rows(rows, height)

    if sampler not in PATTERNS:
        hint = " (use adaptive_sample)" if sampler == "adaptive" else ""
        raise ValueError(f"sampler: expected one of {PIXEL_SAMPLERS}{hint}, got {sampler!r}")
    offsets = PATTERNS[sampler](spp, width, (r0, r1), rng, dtype)

    flat = np.arange(r0 * width, r1 * width, dtype=np.int64)
    row, col = np.divmod(flat, width)
    corner = np.stack([col, row], axis=-1).astype(dtype)[:, None, :]  # (P, 1, 2)
    xy = np.minimum(corner + offsets, np.nextafter(corner + 1, corner))
    return xy.reshape(-1, 2), np.repeat(flat, spp)


def jittered(width, height, spp, rng, rows=None, dtype=np.float64):
    """The jittered pattern, ``pixel_samples("jittered", ...)``: the kernel a student may replace."""
    return pixel_samples("jittered", width, height, spp, rng, rows=rows, dtype=dtype)
