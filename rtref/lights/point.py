"""Delta lights: the point light and the directional light.

Each is seen from a shading point ``P`` along one direction ``L``, at one distance ``r``: one
shadow ray per shading point, and the light brings ``I f(r)`` with ``I = intensity * color``.
"""

from __future__ import annotations

import numpy as np

from rtref.base.light import Light, LightSample
import rtref.scene.model as model
from rtref.util.vecmath import norm, normalize

__all__ = ["PointLight", "DirectionalLight"]


class _Seen:
    """A delta light as seen from a batch of shading points: its one sample, whatever ``u``."""

    def __init__(self, sample: LightSample):
        self.seen = sample

    def sample(self, u=None) -> LightSample:
        return self.seen


class DeltaLight(Light):
    """A light seen from each shading point along one direction (no samples are drawn)."""

    delta = True

    def towards(self, point, normal=None, importance=True):
        return _Seen(self.seen_from(point))


class PointLight(DeltaLight):
    """A point light at ``Q``: ``L = (Q - P) / r``, ``r = |Q - P|``.

    The falloff ``f(r)`` is 1, or ``1 / r^2`` with ``falloff = "inverse_square"``.
    """

    type_name = "point"
    record = model.PointLight

    @staticmethod
    def falls_off(light):
        return light.falloff == "inverse_square"

    def seen_from(self, point: np.ndarray) -> LightSample:
        """The direction, distance and falloff from each of the shading points ``point`` (N, 3)."""
        to_light = np.asarray(self.light.position, dtype=point.dtype) - point
        r = norm(to_light)
        L = to_light / np.where(r > 0, r, 1)[:, None]
        falloff = 1 / (r * r) if self.falls_off(self.light) else None
        return LightSample(L, r, falloff)


class DirectionalLight(DeltaLight):
    """A light at infinity travelling along ``D``: ``L = -D``, ``r = inf``, no falloff."""

    type_name = "directional"
    record = model.DirectionalLight

    def seen_from(self, point: np.ndarray) -> LightSample:
        dtype = point.dtype
        direction = normalize(-np.asarray(self.light.direction, dtype=dtype))
        return LightSample(np.broadcast_to(direction, point.shape),
                           np.full(len(point), np.inf, dtype=dtype), None)
