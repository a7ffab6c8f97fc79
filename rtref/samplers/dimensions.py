"""The distributed dimensions of the pixel samples (Cook, Porter and Carpenter, 1984).

Distributed ray tracing samples more than the image plane: each pixel sample also draws a
point on the lens (depth of field), a time in the shutter interval (motion blur), points on
each area light (soft shadows) and directions in the glossy lobes (fuzzy reflection and
transmission). One pass of samples per pixel covers all these dimensions at once:

- in every dimension the samples of one pixel are *stratified*: the dimension's domain (the
  unit interval or square) is cut into as many strata as the pixel has samples, and each
  stratum holds exactly one sample, jittered uniformly inside it;
- the strata are handed to the pixel samples by an independent random permutation per
  pixel and per dimension, so the dimensions are *decorrelated*: pixel sample ``s`` (in
  image stratum ``s``) does not always look through lens stratum ``s`` at shutter stratum
  ``s``, which would tie the blur to the position in the pixel.

:class:`PixelDimensions` draws these values for a band of rows, row by row from
``chunk_rng(seed, row, stream)`` with one stream per dimension (``"lens"``, ``"time"``,
``"light/J"``, ``"reflection_lobe/D"``, ...), so that they depend on the seed and the
pixel alone: the image does not depend on the chunking, and :func:`rtref.trace_pixel`
draws the same values for its pixel as the render. The adaptive sampler traces positions
it chooses as it goes; :class:`HashedDimensions` gives those positions values that are a
hash of the position itself (uniform, not stratified).

Only the dimensions a scene calls for are ever drawn: each is made on first use.
"""

from __future__ import annotations

import numpy as np

from rtref.util.hashing import chunk_rng, splitmix64, to_unit
from rtref.util.warps import (concentric_disk, nested_strata, stratified_unit_interval,
                              stratified_unit_square)

__all__ = ["PixelDimensions", "HashedDimensions"]


class PixelDimensions:
    """The distributed dimensions of the samples of a band of rows, stratified per pixel.

    Parameters
    ----------
    seed : int
        The render's seed.
    width, spp : int
        Image width and samples per pixel; the samples come pixel by pixel, the ``spp``
        samples of a pixel next to each other (the order of :func:`rtref.samplers.pixel_samples`).
    rows : (int, int)
        The band ``r0 <= row < r1``.
    dtype : numpy dtype
    select : ndarray of int, optional
        Keep only these samples of the band (one pixel's, for a ray tree).
    disk_map : callable
        The map of the unit square onto the disk for the lens (the ``concentric_disk`` kernel).
    """

    def __init__(self, seed: int, width: int, spp: int, rows: tuple[int, int], dtype,
                 select: np.ndarray | None = None, disk_map=concentric_disk):
        self.seed, self.width, self.spp, self.rows = seed, width, spp, rows
        self.disk_map = disk_map
        self.dtype = np.dtype(dtype)
        self.select = select
        self._memo = {}

    def _draw(self, stream: str, draw_row, size: int = 0):
        """``draw_row(rng)`` for each row of the band, from ``chunk_rng(seed, row, stream)``, joined.

        Memoized per ``(stream, size)``: the same stream asked for another count is drawn anew.
        """
        key = (stream, size)
        if key not in self._memo:
            parts = [draw_row(chunk_rng(self.seed, row, stream)) for row in range(*self.rows)]
            values = np.concatenate(parts)
            self._memo[key] = values if self.select is None else values[self.select]
        return self._memo[key]

    def lens(self) -> np.ndarray:
        """Points of the unit disk (N, 2), stratified over the disk per pixel."""
        return self._draw("lens", lambda rng: self.disk_map(stratified_unit_square(self.spp, self.width, rng,
                                                                                  self.dtype)))

    def time(self) -> np.ndarray:
        """Fractions of the shutter interval (N,), stratified over ``[0, 1)`` per pixel."""
        return self._draw("time", lambda rng: stratified_unit_interval(self.spp, self.width, rng,
                                                                       self.dtype))

    def wavelength(self, heroes: int = 3) -> np.ndarray:
        """Primary numbers of the hero wavelengths (N,) float64 in ``[0, 1 / heroes)``, a shifted lattice per pixel.

        Sample ``s`` of a pixel gets ``u_s = (xi + perm[s]) / (heroes spp)``, with one uniform
        ``xi`` and one random permutation per pixel. The hero rotation
        (:func:`rtref.spectral.wavelengths.hero_wavelengths`) adds ``k / heroes``, so the
        pixel's ``heroes spp`` wavelengths are ``(xi + j) / (heroes spp)``, one in each of as
        many strata of equal probability, all at the same place in their stratum: for the
        smooth integrands of colour matching, far less noise than a jitter per stratum.
        """
        def draw(rng):
            perm = np.argsort(rng.random((self.width, self.spp)), axis=1)
            return ((rng.random((self.width, 1)) + perm) / (heroes * self.spp)).ravel()

        return self._draw("wavelength", draw, heroes)

    def light(self, j: int, m: int) -> np.ndarray:
        """``m`` points of the unit square per sample for area light ``j``, (N, m, 2).

        Stratified twice (:func:`nested_strata`): each shading point's ``m`` samples lie one
        in each cell of an ``m``-cell grid, and the pixel's samples cover every sub-cell.
        """
        def draw(rng):
            u = stratified_unit_square(self.spp, self.width * m, rng, self.dtype)
            inner = u.reshape(self.width, m, self.spp, 2).transpose(0, 2, 1, 3)
            return nested_strata(inner.reshape(-1, m, 2), m)

        return self._draw(f"light/{j}", draw, m)

    def lobe(self, kind: str, depth: int) -> np.ndarray:
        """Points of the unit square (N, 2) for the ``kind`` lobe (reflection, transmission) at ``depth``.

        Each recursion level draws its own values, so that the directions of one path are
        independent from bounce to bounce.
        """
        return self._draw(f"{kind}_lobe/{depth}",
                          lambda rng: stratified_unit_square(self.spp, self.width, rng, self.dtype))


class HashedDimensions:
    """Distributed dimensions for arbitrary image positions (the adaptive sampler), by hashing.

    Each value is a uniform number that is a pure function of ``(seed, stream, the position's
    bits, the coordinate)``: a position traced twice (by two bands of rows) gets the same
    values, so the image does not depend on the chunking. The values are independent
    uniform samples, not stratified: the adaptive sampler does not know in advance how
    many samples a pixel will take. Area-light samples are still stratified per shading
    point (:func:`nested_strata`).

    Parameters
    ----------
    seed : int
    xy : ndarray, shape (N, 2)
        The image-plane positions of the samples.
    dtype : numpy dtype
    disk_map : callable
        The map of the unit square onto the disk for the lens (the ``concentric_disk`` kernel).
    """

    def __init__(self, seed: int, xy: np.ndarray, dtype, disk_map=concentric_disk):
        self.disk_map = disk_map
        bits = np.ascontiguousarray(xy, dtype=np.float64).view(np.uint64)
        self.key = splitmix64(bits[:, 0] ^ splitmix64(bits[:, 1] ^ np.uint64(seed)))
        self.dtype = np.dtype(dtype)

    def _uniforms(self, stream: str, n: int) -> np.ndarray:
        """(N, n) uniform numbers in ``[0, 1)`` for ``stream``."""
        salt = np.uint64(sum(ord(c) << (8 * (i % 7)) for i, c in enumerate(stream)))
        z = splitmix64(self.key[:, None] ^ splitmix64(salt + np.arange(n, dtype=np.uint64)))
        return to_unit(z).astype(self.dtype)

    def lens(self) -> np.ndarray:
        return self.disk_map(self._uniforms("lens", 2))

    def time(self) -> np.ndarray:
        return self._uniforms("time", 1)[:, 0]

    def wavelength(self, heroes: int = 3) -> np.ndarray:
        return self._uniforms("wavelength", 1)[:, 0].astype(np.float64) / heroes

    def light(self, j: int, m: int) -> np.ndarray:
        return nested_strata(self._uniforms(f"light/{j}", 2 * m).reshape(-1, m, 2), m)

    def lobe(self, kind: str, depth: int) -> np.ndarray:
        return self._uniforms(f"{kind}_lobe/{depth}", 2)
