"""Assignment 3, a solution: Phong shading and the origin of shadow rays.

The instructor's answer key (``rtref homework new shading DIR --solution``), written out on
whole arrays without calling rtref's own.

The comments in capitals (``# TIR``, ...) mark the lines where the grader's tests seed the
classic mistakes into this solution (``tests/test_homework.py``).
"""

import numpy as np


def phong(normal, to_light, to_eye, diffuse_color, specular, shininess):
    """``kd C max(0, N.L) + ks max(0, R.V)^n`` with ``R = 2 (N.L) N - L``; 0 where ``N.L <= 0``."""
    nl = np.sum(normal * to_light, axis=1)
    R = 2 * nl[:, None] * normal - to_light
    rv = np.maximum(np.sum(R * to_eye, axis=1), 0)
    out = diffuse_color * nl[:, None] + (specular * rv ** shininess)[:, None]
    return np.where((nl > 0)[:, None], out, 0.0)


def shadow_origin(point, normal):
    """The hit point moved off the surface along N, by a few ulps of its coordinates."""
    scale = 64 * np.finfo(point.dtype).eps * (1 + np.abs(point).max(axis=1))
    return point + (scale[:, None] * normal).astype(point.dtype)  # OFFSET
