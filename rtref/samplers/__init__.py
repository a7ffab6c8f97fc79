"""Pixel samplers, behind one interface (:class:`rtref.base.sampler.PixelSampler`).

``SAMPLERS`` is the registry: the scene format's ``sampler`` name -> its class. The renderer,
:func:`rtref.trace_pixel`, :func:`rtref.plan_effects`, the command line and the study read it.

- fixed patterns (:mod:`rtref.samplers.fixed`, their offsets in :mod:`rtref.samplers.patterns`):
  ``center``, ``regular``, ``random``, ``jittered``; their positions are chosen first, then
  box-filtered (:class:`FixedSampler`);
- ``adaptive`` (:mod:`rtref.samplers.adaptive`): Whitted's adaptive supersampling, which
  refines as it goes;
- the distributed dimensions of each sample (lens, time, light and lobe samples):
  :mod:`rtref.samplers.dimensions`.

A new sampler is a module with its class and one line in ``SAMPLERS``. The sampling helpers
that students and lectures use are importable from here too.
"""

from __future__ import annotations

import numpy as np

from rtref.film import accumulate
from rtref.samplers.adaptive import AdaptiveSampler, adaptive_sample
from rtref.samplers.fixed import CenterSampler, FixedSampler, JitteredSampler, RandomSampler, RegularSampler
from rtref.samplers.patterns import fixed_positions, jittered
from rtref.util.hashing import chunk_rng
from rtref.util.warps import concentric_disk, disk_samples, grid_shape, stratified_unit_square

__all__ = ["SAMPLERS", "FixedSampler", "AdaptiveSampler", "pixel_samples", "jittered",
           "adaptive_sample", "accumulate", "chunk_rng", "grid_shape", "stratified_unit_square",
           "concentric_disk", "disk_samples"]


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
    sampler : str
        A fixed pattern of :data:`SAMPLERS`: ``"center"``, ``"regular"``, ``"random"``, ``"jittered"``, ...
    width, height : int
        The image size in pixels.
    spp : int
        Samples per pixel. ``center`` needs 1; ``regular`` a square ``n^2``;
        ``random`` and ``jittered`` take any positive count (``jittered``
        stratifies it on the grid :func:`grid_shape`, e.g. 8 = 2 x 4).
    rng : numpy.random.Generator or int, optional
        Needed by ``random`` and ``jittered``. An integer seed makes the
        samples independent of the chunking (see :mod:`rtref.samplers.patterns`).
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
    cls = SAMPLERS.get(sampler) if isinstance(sampler, str) else None
    if cls is None or not issubclass(cls, FixedSampler):
        fixed = ", ".join(repr(name) for name, c in SAMPLERS.items() if issubclass(c, FixedSampler))
        why = f", which chooses its positions as it traces ({cls.__module__})" if cls is not None else ""
        raise ValueError(f"sampler: expected a fixed pattern, one of {fixed}, got {sampler!r}{why}")
    return fixed_positions(cls.offsets, width, height, spp, rng, rows=rows, dtype=dtype)


SAMPLERS = {"center": CenterSampler, "regular": RegularSampler, "random": RandomSampler,
            "jittered": JitteredSampler, "adaptive": AdaptiveSampler}
