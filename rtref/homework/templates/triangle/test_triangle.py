"""Visible tests of triangle.py: hits and barycentrics, misses, edges, back faces, parallel rays.

Run them with ``python -m pytest`` in this folder. The grader checks the same properties on
more inputs, and renders a mesh with your function against rtref's render.
"""

import math

import numpy as np
from hypothesis import Phase, given, settings
from hypothesis import strategies as st

import triangle as hw

# hypothesis: examples per test; no "explain" phase, so that a failure is reported at once
SETTINGS = settings(max_examples=60, deadline=None, phases=[p for p in Phase if p != Phase.explain])

coord = st.floats(-10, 10)
vectors = st.tuples(coord, coord, coord).map(np.array)


def rows(vs):
    return np.array(vs, dtype=float).reshape(-1, 3)


def call(o, d, v0, v1, v2):
    """The student's function on rows, as arrays of shape (N,)."""
    t, u, v = hw.intersect_triangle(rows(o), rows(d), rows(v0), rows(v1), rows(v2))
    return np.asarray(t, float), np.asarray(u, float), np.asarray(v, float)


V0, V1, V2 = [0, 0, 0], [1, 0, 0], [0, 1, 0]  # the unit right triangle in the plane z = 0
DOWN, UP = [0, 0, -1], [0, 0, 1]


def test_hand_values():
    t, u, v = call([[0.25, 0.5, 2]], [DOWN], [V0], [V1], [V2])
    assert t.shape == u.shape == v.shape == (1,)
    assert (t[0], u[0], v[0]) == (2.0, 0.25, 0.5)


def test_misses_give_inf_never_nan():
    o = [[2, 2, 1], [0.25, 0.25, 1], [0.25, 0.25, 1], [0.25, 0.25, 0]]
    d = [DOWN, UP, [1, 0, 0], [1, 0, 0]]  # beside it, behind the origin, parallel above it, in its plane
    t, _, _ = call(o, d, [V0] * 4, [V1] * 4, [V2] * 4)
    assert not np.isnan(t).any()
    assert t.tolist() == [math.inf] * 4


def test_edges_and_corners_are_part_of_the_triangle():
    points = [[0.5, 0, 1], [0, 0.5, 1], [0.5, 0.5, 1], [0, 0, 1], [1, 0, 1], [0, 1, 1]]
    t, u, v = call(points, [DOWN] * 6, [V0] * 6, [V1] * 6, [V2] * 6)
    assert t.tolist() == [1.0] * 6, "a ray through an edge or a corner must hit (u >= 0, not u > 0)"
    np.testing.assert_allclose(u, [0.5, 0, 0.5, 0, 1, 0])
    np.testing.assert_allclose(v, [0, 0.5, 0.5, 0, 0, 1])


def test_back_faces_are_hit():
    t, u, v = call([[0.25, 0.5, -3]], [UP], [V0], [V1], [V2])  # from below: det < 0
    assert (t[0], u[0], v[0]) == (3.0, 0.25, 0.5)


def test_small_triangles_are_hit():
    s = 1e-4  # a fixed epsilon on the determinant (|det| < 1e-8) would miss this one
    t, u, v = call([[0.25 * s, 0.5 * s, 1]], [DOWN], [V0], [[s, 0, 0]], [[0, s, 0]])
    assert math.isclose(t[0], 1.0) and math.isclose(u[0], 0.25) and math.isclose(v[0], 0.5)


@SETTINGS
@given(vectors, vectors, vectors, vectors, st.floats(0.01, 0.98), st.floats(0.01, 0.98), st.floats(0.5, 20))
def test_a_ray_aimed_inside_hits_at_its_barycentrics(o, a, b, c, uu, vv, dist):
    if uu + vv > 0.99 or np.linalg.norm(np.cross(b - a, c - a)) < 1e-2:
        return  # outside the triangle, or a sliver
    p = (1 - uu - vv) * a + uu * b + vv * c
    n = np.cross(b - a, c - a)
    n /= np.linalg.norm(n)
    d = -n if o @ n > p @ n else n  # from whichever side o is on
    d = d + 0.3 * np.cross(n, b - a) / np.linalg.norm(b - a)  # not straight on
    d /= np.linalg.norm(d)
    o = p - dist * d
    t, u, v = call([o], [d], [a], [b], [c])
    assert math.isclose(t[0], dist, rel_tol=1e-6), f"t: expected {dist}, got {t[0]}"
    assert math.isclose(u[0], uu, abs_tol=1e-6) and math.isclose(v[0], vv, abs_tol=1e-6), (u[0], v[0])


def test_works_on_a_batch():
    rng = np.random.default_rng(1)
    o, d = rng.normal(size=(50, 3)) * 3, rng.normal(size=(50, 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    v0, v1, v2 = (rng.normal(size=(50, 3)) for _ in range(3))
    t, u, v = call(o, d, v0, v1, v2)
    assert t.shape == (50,) and not np.isnan(t).any()
    for i in range(50):
        one = call(o[i], d[i], v0[i], v1[i], v2[i])
        assert one[0][0] == t[i] and (t[i] == math.inf or (one[1][0] == u[i] and one[2][0] == v[i]))
