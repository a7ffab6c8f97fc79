"""Lights: the direction and distance to a light from shading points, and its intensity there."""

from __future__ import annotations

import numpy as np

from rtref.scene import Light
from rtref.vecmath import normalize

__all__ = ["light_directions", "POINT_LIKE"]

POINT_LIKE = ("point", "directional")


def light_directions(light: Light, point: np.ndarray):
    """Unit vectors ``L`` from ``point`` towards the light, distances ``r`` and ``I f(r)``.

    Point light at ``Q``: ``L = (Q - P) / r``, ``r = |Q - P|``. Directional light travelling
    along ``D``: ``L = -D``, ``r = inf``. The falloff ``f(r)`` is 1, or ``1 / r^2`` with
    ``falloff = "inverse_square"`` (point lights only).

    Parameters
    ----------
    light : Light
    point : ndarray, shape (N, 3)

    Returns
    -------
    L : ndarray, shape (N, 3)
    r : ndarray, shape (N,)
    radiance : ndarray, shape (N, 3)
        ``intensity * color * f(r)``.
    """
    dtype = point.dtype
    color = np.asarray(light.color, dtype=dtype) * light.intensity
    if light.type == "directional":
        direction = normalize(-np.asarray(light.direction, dtype=dtype))
        L = np.broadcast_to(direction, point.shape)
        r = np.full(len(point), np.inf, dtype=dtype)
        return L, r, np.broadcast_to(color, point.shape)
    to_light = np.asarray(light.position, dtype=dtype) - point
    r = np.sqrt(np.einsum("ij,ij->i", to_light, to_light))
    L = to_light / np.where(r > 0, r, 1)[:, None]
    falloff = 1 / (r * r) if light.falloff == "inverse_square" else np.ones_like(r)
    return L, r, color * falloff[:, None]
