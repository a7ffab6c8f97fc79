"""The Light interface: where a light is seen from shading points, and what it brings.

A light is either a *delta* light (point, directional: one direction per shading point, one
shadow ray, ``kind = "shadow"``) or an *area* light (``kind = "area_shadow"``: ``samples``
points drawn on its surface per shading point, each with its own shadow ray). Both answer
:meth:`Light.towards`: a :class:`LightSample` per shading point for each sample ``u``.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import ClassVar, NamedTuple

import numpy as np

__all__ = ["Light", "LightSample"]


class LightSample(NamedTuple):
    """One sample of a light for ``N`` shading points.

    ``L`` (N, 3): unit vectors towards the light; ``r`` (N,): the distance along ``L`` (the
    shadow ray's length, ``inf`` for a directional light); ``f`` (N,) or None: the factor that
    multiplies ``I = intensity * color`` (the falloff ``f(r)``, or an area light's estimator
    factor; None means 1).
    """

    L: np.ndarray
    r: np.ndarray
    f: np.ndarray | None


class Light(ABC):
    """One light of a scene, in the render's dtype.

    Class attributes: ``type_name`` (the scene format's ``type``), ``record`` (the scene's
    dataclass), ``delta`` (True: one direction per shading point, no samples drawn),
    ``stand_in``; what a tool needs to know of a light beyond these it asks the class
    (:meth:`falls_off`).
    """

    type_name: ClassVar[str]
    record: ClassVar[type]
    delta: ClassVar[bool]
    stand_in: ClassVar[str | None] = None
    """The type of the delta light that takes this light's place, with the keys they share, where
    soft shadows are switched off (the study's ``soft_shadows`` switch); None: none does."""

    def __init__(self, light, dtype, kernels=None):
        self.light = light
        self.dtype = np.dtype(dtype)
        self.color = np.asarray(light.color, dtype=self.dtype) * light.intensity   # I
        self.samples = getattr(light, "samples", 1)

    @staticmethod
    def falls_off(light) -> bool:
        """Whether the light of record ``light`` falls off with distance as ``1 / r^2`` (the plan's
        ``attenuation``); a light without a ``falloff`` key (a directional light) does not."""
        return False

    @property
    def kind(self) -> str:
        """The ray kind of its shadow rays: ``shadow`` or ``area_shadow``."""
        return "shadow" if self.delta else "area_shadow"

    @abstractmethod
    def towards(self, point: np.ndarray, normal: np.ndarray, importance: bool = True):
        """A sampler of this light for the shading points ``point`` (N, 3) with normals ``normal``.

        The result has ``sample(u) -> LightSample`` with ``u`` (N, 2) in ``[0, 1)^2`` (None
        for a delta light).
        """
