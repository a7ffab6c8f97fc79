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

__all__ = ["center_offsets", "regular_offsets", "random_offsets", "jittered_offsets", "fixed_positions",
           "jittered"]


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


def fixed_positions(offsets, width: int, height: int, spp: int, rng=None, rows: tuple[int, int] | None = None,
                    dtype=np.float64) -> tuple[np.ndarray, np.ndarray]:
    """The image-plane positions of a fixed pattern, for every pixel of the image or of a band of rows.

    Parameters
    ----------
    offsets : callable
        ``offsets(spp, width, rows, rng, dtype) -> (P or 1, spp, 2)``: where the samples lie
        within their pixels, in ``[0, 1)^2`` (one of the ``*_offsets`` above, or a sampler's
        :meth:`rtref.samplers.FixedSampler.offsets`); ``P`` the pixels of ``rows``.
    width, height, spp, rng, rows, dtype
        As in :func:`rtref.samplers.pixel_samples`.

    Returns
    -------
    xy : ndarray, shape (N, 2)
        ``corner + offset`` of each sample, ``N = (r1 - r0) * width * spp``, clamped below
        the pixel's far edges so that rounding in float32 never moves a sample into the next pixel.
    pixel : ndarray of int64, shape (N,)
        The flat index ``row * width + col`` of each sample's pixel.

    Examples
    --------
    >>> xy, pixel = fixed_positions(center_offsets, 2, 1, 1)
    >>> xy.tolist(), pixel.tolist()
    ([[0.5, 0.5], [1.5, 0.5]], [0, 1])
    """
    width = check_size(width, "width")
    height = check_size(height, "height")
    spp = check_size(spp, "spp")
    dtype = check_dtype(dtype)
    r0, r1 = check_rows(rows, height)
    within = offsets(spp, width, (r0, r1), rng, dtype)

    flat = np.arange(r0 * width, r1 * width, dtype=np.int64)
    row, col = np.divmod(flat, width)
    corner = np.stack([col, row], axis=-1).astype(dtype)[:, None, :]  # (P, 1, 2)
    xy = np.minimum(corner + within, np.nextafter(corner + 1, corner))
    return xy.reshape(-1, 2), np.repeat(flat, spp)


def jittered(width, height, spp, rng, rows=None, dtype=np.float64):
    """The jittered pattern, ``pixel_samples("jittered", ...)``: the kernel a student may replace."""
    return fixed_positions(jittered_offsets, width, height, spp, rng, rows=rows, dtype=dtype)
