"""Assignment 6, a solution: ray-triangle intersection (Moller-Trumbore).

The instructor's answer key (``rtref homework new triangle DIR --solution``), written out
on whole arrays without calling rtref's own.

The comments in capitals (``# PARALLEL``, ...) mark the lines where the grader's tests seed
the classic mistakes into this solution (``tests/test_homework.py``).
"""

import numpy as np


def intersect_triangle(origin, direction, v0, v1, v2):
    """Each ray ``O + t D`` against its own triangle: ``(t, u, v)``, ``t = inf`` on a miss.

    With ``E1 = V1 - V0``, ``E2 = V2 - V0``, ``P = D x E2``, ``det = E1.P``, ``S = O - V0``
    and ``Q = S x E1``: ``u = S.P / det``, ``v = D.Q / det``, ``t = E2.Q / det``; a hit
    has ``u >= 0``, ``v >= 0``, ``u + v <= 1`` and ``t > 0`` (either side facing the ray).
    """
    e1, e2 = v1 - v0, v2 - v0
    p = np.cross(direction, e2)
    det = np.sum(e1 * p, axis=1)
    ok = det != 0  # PARALLEL
    inv = 1 / np.where(ok, det, 1)
    s = origin - v0
    u = np.sum(s * p, axis=1) * inv
    q = np.cross(s, e1)
    v = np.sum(direction * q, axis=1) * inv
    t = np.sum(e2 * q, axis=1) * inv
    hit = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0)  # INSIDE
    return np.where(hit, t, np.inf), u, v  # RESULT
