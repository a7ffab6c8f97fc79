"""The samplers of the fixed patterns: positions chosen before tracing, then the box filter.

Each is a :class:`FixedSampler` that names its pattern (:meth:`FixedSampler.offsets`, the
functions of :mod:`rtref.samplers.patterns`) and says which sample counts suit it
(:meth:`rtref.base.sampler.PixelSampler.spp_problem`).
"""

from __future__ import annotations

import math
from abc import abstractmethod

import numpy as np

from rtref.base.sampler import PixelSampler
from rtref.film import box_filter
from rtref.samplers.patterns import (center_offsets, fixed_positions, jittered_offsets, random_offsets,
                                     regular_offsets)

__all__ = ["FixedSampler", "CenterSampler", "RegularSampler", "RandomSampler", "JitteredSampler"]


class FixedSampler(PixelSampler):
    """A sampler whose positions are known before tracing: :meth:`positions`, then a box filter."""

    @staticmethod
    @abstractmethod
    def offsets(spp: int, width: int, rows: tuple[int, int], rng, dtype) -> np.ndarray:
        """Where the ``spp`` samples of each pixel of ``rows`` lie within it: (P or 1, spp, 2) in ``[0, 1)^2``.

        ``P = (r1 - r0) * width`` pixels, row-major (1: the same offsets in every pixel);
        ``rng`` is the seed of a random pattern (see :mod:`rtref.samplers.patterns`).
        """

    def positions(self, rows: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
        """``(xy (N, 2), pixel (N,))`` of every sample of ``rows``, in the order of :func:`fixed_positions`."""
        s = self.settings
        return fixed_positions(self.offsets, s.width, s.height, s.spp, s.seed, rows=rows, dtype=np.dtype(s.dtype))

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
    offsets = staticmethod(center_offsets)

    @staticmethod
    def spp_problem(spp):
        if spp != 1:
            return (f"must be 1 with sampler 'center' (one ray through each pixel centre), "
                    f"got {spp} (set sampler to 'regular', 'random' or 'jittered')")
        return None


class RegularSampler(FixedSampler):
    """An ``n x n`` grid per pixel (``spp = n^2``)."""

    type_name = "regular"
    offsets = staticmethod(regular_offsets)

    @staticmethod
    def spp_problem(spp):
        n = math.isqrt(spp)
        if n * n != spp:
            return (f"must be a square number (an n x n grid) with sampler 'regular', "
                    f"got {spp} (try {n * n} or {(n + 1) ** 2})")
        return None

    @classmethod
    def sweep_spp(cls, counts):
        """The square counts above 1: with one sample the grid is the pixel centre (``center``)."""
        return [n for n in super().sweep_spp(counts) if n > 1]


class RandomSampler(FixedSampler):
    """``spp`` uniform random positions per pixel."""

    type_name = "random"
    offsets = staticmethod(random_offsets)


class JitteredSampler(FixedSampler):
    """One random position in each of ``spp`` strata per pixel (the ``jittered`` kernel)."""

    type_name = "jittered"
    offsets = staticmethod(jittered_offsets)

    def positions(self, rows):
        s = self.settings
        return self.kernels.jittered(s.width, s.height, s.spp, s.seed, rows=rows, dtype=np.dtype(s.dtype))
