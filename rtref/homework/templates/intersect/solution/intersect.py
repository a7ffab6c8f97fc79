"""Assignment 2, a solution: ray-sphere and ray-plane intersection.

The instructor's answer key (``rtref homework new intersect DIR --solution``), written out
on whole arrays without calling rtref's own.

The comments in capitals (``# TIR``, ...) mark the lines where the grader's tests seed the
classic mistakes into this solution (``tests/test_homework.py``).
"""

import numpy as np


def intersect_sphere(origin, direction, center, radius):
    """The first ``t > 0`` of each ray with the sphere, ``inf`` on a miss.

    The stable quadratic: with ``f = O - C`` and ``b = f.D``, the discriminant is taken from
    the distance of the centre to the line, ``h = f - b D``, ``delta = r^2 - |h|^2``; the
    root of larger magnitude ``q = -b - sign(b) sqrt(delta)``, the other ``(|f|^2 - r^2) / q``.
    """
    f = origin - center
    b = np.sum(f * direction, axis=1)
    h = f - b[:, None] * direction
    delta = radius ** 2 - np.sum(h * h, axis=1)
    q = -b - np.copysign(np.sqrt(np.maximum(delta, 0)), b)
    with np.errstate(divide="ignore", invalid="ignore"):
        other = (np.sum(f * f, axis=1) - radius ** 2) / q
    near, far = np.fmin(q, other), np.fmax(q, other)
    t = np.where(near > 0, near, far)  # FIRST HIT
    return np.where((delta >= 0) & (t > 0), t, np.inf)


def intersect_plane(origin, direction, point, normal):
    """``t = ((Q - O).n) / (D.n)`` where it is positive, else ``inf``."""
    with np.errstate(divide="ignore", invalid="ignore"):
        t = ((point - origin) @ normal) / (direction @ normal)
    return np.where(t > 0, t, np.inf)
