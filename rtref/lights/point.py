"""Lights: the direction and distance to a light from shading points, and its intensity there."""

from __future__ import annotations

import numpy as np

from rtref.scene import Light
from rtref.util.vecmath import norm, normalize

__all__ = ["light_directions", "light_color", "POINT_LIKE"]

POINT_LIKE = ("point", "directional")


def light_directions(light: Light, point: np.ndarray):
    """Unit vectors ``L`` from ``point`` towards the light, the distances ``r``, and ``f(r)``.

    Point light at ``Q``: ``L = (Q - P) / r``, ``r = |Q - P|``. Directional light travelling
    along ``D``: ``L = -D``, ``r = inf``. The falloff ``f(r)`` is 1, or ``1 / r^2`` with
    ``falloff = "inverse_square"`` (point lights only). The light brings
    ``I f(r)`` with ``I = intensity * color`` (:func:`light_color`).

    Parameters
    ----------
    light : Light
    point : ndarray, shape (N, 3)

    Returns
    -------
    L : ndarray, shape (N, 3)
    r : ndarray, shape (N,)
    falloff : ndarray, shape (N,), or None when ``f(r) = 1``
    """
    dtype = point.dtype
    if light.type == "directional":
        direction = normalize(-np.asarray(light.direction, dtype=dtype))
        return np.broadcast_to(direction, point.shape), np.full(len(point), np.inf, dtype=dtype), None
    to_light = np.asarray(light.position, dtype=dtype) - point
    r = norm(to_light)
    L = to_light / np.where(r > 0, r, 1)[:, None]
    falloff = 1 / (r * r) if light.falloff == "inverse_square" else None
    return L, r, falloff


def light_color(light: Light, dtype) -> np.ndarray:
    """``I = intensity * color``, (3,)."""
    return np.asarray(light.color, dtype=dtype) * light.intensity
