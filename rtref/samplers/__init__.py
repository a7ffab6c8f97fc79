"""Pixel samplers, behind one interface (:class:`rtref.base.sampler.PixelSampler`).

``SAMPLERS`` is the registry: the scene format's ``sampler`` name -> its class. The renderer,
:func:`rtref.trace_pixel`, :func:`rtref.plan_effects`, the command line and the study read it.

- fixed patterns (:mod:`rtref.samplers.patterns`): ``center``, ``regular``, ``random``,
  ``jittered``; their positions are chosen first, then box-filtered (:class:`FixedSampler`);
- ``adaptive`` (:mod:`rtref.samplers.adaptive`): Whitted's adaptive supersampling, which
  refines as it goes;
- the distributed dimensions of each sample (lens, time, light and lobe samples):
  :mod:`rtref.samplers.dimensions`.

The sampling helpers that students and lectures use are importable from here too.
"""

from __future__ import annotations

import math

import numpy as np

from rtref.base.sampler import PixelSampler
from rtref.film import accumulate, box_filter
from rtref.samplers.adaptive import adaptive_sample
from rtref.samplers.patterns import PIXEL_SAMPLERS, jittered, pixel_samples
from rtref.util.hashing import chunk_rng
from rtref.util.warps import concentric_disk, disk_samples, grid_shape, stratified_unit_square

__all__ = ["SAMPLERS", "FixedSampler", "AdaptiveSampler", "PIXEL_SAMPLERS", "pixel_samples", "jittered",
           "adaptive_sample", "accumulate", "chunk_rng", "grid_shape", "stratified_unit_square",
           "concentric_disk", "disk_samples"]


class FixedSampler(PixelSampler):
    """A sampler whose positions are known before tracing: :meth:`positions`, then a box filter."""

    def positions(self, rows: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
        """``(xy (N, 2), pixel (N,))`` of every sample of ``rows``, in the order of :func:`pixel_samples`."""
        s = self.settings
        return pixel_samples(self.type_name, s.width, s.height, s.spp, s.seed, rows=rows, dtype=np.dtype(s.dtype))

    def render_rows(self, trace, rows):
        s = self.settings
        r0, r1 = rows
        xy, pixel = self.positions(rows)
        image = box_filter(pixel - r0 * s.width, trace(xy, rows), (r1 - r0) * s.width)
        return image.reshape(r1 - r0, s.width, 3), np.full((r1 - r0, s.width), s.spp)

    def pixel_positions(self, x, y):
        xy, pixel = self.positions((y, y + 1))
        select = np.flatnonzero(pixel == y * self.settings.width + x)
        return xy[select], select, (y, y + 1)


class CenterSampler(FixedSampler):
    """One ray through each pixel centre."""

    type_name = "center"

    @staticmethod
    def spp_problem(spp):
        if spp != 1:
            return (f"must be 1 with sampler 'center' (one ray through each pixel centre), "
                    f"got {spp} (set sampler to 'regular', 'random' or 'jittered')")
        return None


class RegularSampler(FixedSampler):
    """An ``n x n`` grid per pixel (``spp = n^2``)."""

    type_name = "regular"

    @staticmethod
    def spp_problem(spp):
        n = math.isqrt(spp)
        if n * n != spp:
            return (f"must be a square number (an n x n grid) with sampler 'regular', "
                    f"got {spp} (try {n * n} or {(n + 1) ** 2})")
        return None


class RandomSampler(FixedSampler):
    """``spp`` uniform random positions per pixel."""

    type_name = "random"


class JitteredSampler(FixedSampler):
    """One random position in each of ``spp`` strata per pixel (the ``jittered`` kernel)."""

    type_name = "jittered"

    def positions(self, rows):
        s = self.settings
        return self.kernels.jittered(s.width, s.height, s.spp, s.seed, rows=rows, dtype=np.dtype(s.dtype))


class AdaptiveSampler(PixelSampler):
    """Whitted's adaptive supersampling (the ``adaptive_sample`` kernel); ``spp`` is not used."""

    type_name = "adaptive"
    refines = True

    @staticmethod
    def effect(spp):
        return "adaptive_sampling"

    @staticmethod
    def eye_rays_per_pixel(spp):
        return 4

    def render_rows(self, trace, rows):
        s = self.settings
        dtype = np.dtype(s.dtype)
        image, spp_image = self.kernels.adaptive_sample(
            lambda xy: trace(np.asarray(xy, dtype=dtype), None), s.width, s.height, s.adaptive_threshold,
            s.adaptive_max_level, dtype=dtype, rng=s.seed, min_level=s.adaptive_min_level,
            jitter=s.adaptive_jitter, rows=rows)
        return image, spp_image

    def pixel_positions(self, x, y):
        """The pixel's centre sample alone (the adaptive sampler's positions depend on their neighbours)."""
        return np.array([[x + 0.5, y + 0.5]], dtype=np.dtype(self.settings.dtype)), None, None


SAMPLERS = {"center": CenterSampler, "regular": RegularSampler, "random": RandomSampler,
            "jittered": JitteredSampler, "adaptive": AdaptiveSampler}
