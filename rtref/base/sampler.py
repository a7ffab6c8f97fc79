"""The pixel Sampler interface: where the eye rays of each pixel go, and how they make the pixel.

A sampler renders a band of rows given ``trace(xy, rows)``, which traces eye rays through the
image-plane positions ``xy`` (N, 2) (pixel units, ``y`` down) and returns their radiance
(N, 3). Fixed patterns (center, regular, random, jittered) choose all positions first and
box-filter them (:class:`rtref.samplers.FixedSampler`); the adaptive one refines as it goes.

What a tool needs to know of a sampler, it asks the class: the effect it adds to the plan
(:meth:`PixelSampler.effect`), the sample counts that suit it (:meth:`PixelSampler.spp_problem`,
which the scene loader checks, and :meth:`PixelSampler.sweep_spp`, which the study sweeps),
whether it refines as it goes (:attr:`PixelSampler.refines`) and what a pixel costs
(:meth:`PixelSampler.eye_rays_per_pixel`). Each has a default here.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import ClassVar

import numpy as np

__all__ = ["PixelSampler"]


class PixelSampler(ABC):
    """One sampler of the scene format's ``sampler`` key.

    Parameters
    ----------
    settings : rtref.scene.RenderSettings
        The render's settings (size, ``spp``, seed, the adaptive thresholds, dtype).
    kernels : rtref.base.kernels.Kernels
        The sampler's own formula comes from it (``jittered``, ``adaptive_sample``).
    """

    type_name: ClassVar[str]
    refines: ClassVar[bool] = False
    """True for a sampler that chooses its positions while it traces (the adaptive one): its
    knobs are its thresholds and levels, not ``spp``."""

    def __init__(self, settings, kernels):
        self.settings, self.kernels = settings, kernels

    @staticmethod
    def effect(spp: int) -> str | None:
        """The effect name it adds to :func:`rtref.plan_effects` for ``spp`` samples per pixel, or None."""
        return "supersampling" if spp > 1 else None

    @staticmethod
    def spp_problem(spp: int) -> str | None:
        """Why ``spp`` samples per pixel do not suit this sampler (the end of a scene error), or None."""
        return None

    @classmethod
    def sweep_spp(cls, counts: list[int]) -> list[int]:
        """The sample counts of ``counts`` that a study sweeps it at: those that suit it (:meth:`spp_problem`).

        A sampler that refines (:attr:`refines`) is swept by its thresholds and levels instead.
        """
        return [n for n in counts if cls.spp_problem(n) is None]

    @staticmethod
    def eye_rays_per_pixel(spp: int) -> int:
        """About how many eye rays a pixel costs (it sizes the chunks of a render)."""
        return spp

    @abstractmethod
    def render_rows(self, trace, rows: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
        """The pixels of ``rows = (r0, r1)``: image (r1 - r0, W, 3) float64, samples per pixel (r1 - r0, W)."""

    @abstractmethod
    def pixel_positions(self, x: int, y: int):
        """The positions of pixel ``(x, y)``'s samples, for its ray tree: ``(xy, select, rows)``.

        ``select``: their indices among the samples of row ``y`` (None where positions are not
        drawn per row); ``rows``: the band their distributed dimensions are drawn for, or None.
        """
