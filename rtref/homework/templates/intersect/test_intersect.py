"""Visible tests of intersect.py: ray-sphere and ray-plane hits, misses and hard cases.

Run them with ``python -m pytest`` in this folder. The grader checks the same properties,
compares your ``t`` with rtref's, and your renders with rtref's.
"""

import math

import numpy as np
from hypothesis import Phase, given, settings
from hypothesis import strategies as st

import intersect as hw

# hypothesis: examples per test; no "explain" phase, so that a failure is reported at once
SETTINGS = settings(max_examples=60, deadline=None, phases=[p for p in Phase if p != Phase.explain])

coord = st.floats(-10, 10)
vectors = st.tuples(coord, coord, coord).map(np.array)
units = vectors.filter(lambda v: np.linalg.norm(v) > 0.1).map(lambda v: v / np.linalg.norm(v))


def rows(vs):
    return np.array(vs, dtype=float).reshape(-1, 3)


# --------------------------------------------------------------------------- spheres


def test_sphere_hand_values():
    o = rows([[0, 0, 5], [0, 0, 0], [0, 3, 5], [0, 0, 5]])
    d = rows([[0, 0, -1], [0, 0, -1], [0, 0, -1], [0, 0, 1]])
    t = np.asarray(hw.intersect_sphere(o, d, np.zeros(3), 1.0))
    assert t.shape == (4,)
    np.testing.assert_allclose(t[:2], [4.0, 1.0])  # from outside: the near root; from inside: the far one
    assert t[2] == np.inf and t[3] == np.inf  # a miss, and a sphere behind the origin


@SETTINGS
@given(vectors, units, vectors, st.floats(0.1, 5))
def test_sphere_hit_is_on_the_sphere_and_first(o, d, c, r):
    t = float(np.asarray(hw.intersect_sphere(o[None], d[None], c, r))[0])
    f = o - c
    b = f @ d
    delta = r * r - np.sum((f - b * d) ** 2)
    roots = sorted([-b - math.sqrt(max(delta, 0)), -b + math.sqrt(max(delta, 0))])
    assert not math.isnan(t)
    if delta < -1e-9:
        assert t == math.inf, "the ray misses the sphere: expected inf"
    elif delta > 1e-9 and min(abs(x) for x in roots) > 1e-6:  # clear of tangents and of the surface
        if roots[1] < 0:
            assert t == math.inf, "the sphere is behind the origin: expected inf"
        else:
            first = roots[0] if roots[0] > 0 else roots[1]
            assert abs(np.linalg.norm(o + t * d - c) - r) <= 1e-7 * (1 + r + np.linalg.norm(f))
            assert math.isclose(t, first, rel_tol=1e-7, abs_tol=1e-7), "t must be the first hit t > 0"


def test_sphere_tangent_and_far_rays_give_no_nan():
    o = rows([[1, 0, 5], [0, 0, 1e6], [0, 0, 1e6]])
    d = rows([[0, 0, -1], [0, 0, -1], [0, 1e-3, -1]])
    d /= np.linalg.norm(d, axis=1)[:, None]
    t = np.asarray(hw.intersect_sphere(o, d, np.zeros(3), 1.0))
    assert not np.isnan(t).any()
    assert math.isclose(t[1], 1e6 - 1, rel_tol=1e-12)  # a far sphere, straight on
    assert t[2] == np.inf  # passes 1000 units beside it


def test_sphere_works_on_a_batch():
    rng = np.random.default_rng(1)
    o = rng.normal(size=(50, 3)) * 5
    d = rng.normal(size=(50, 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    t = np.asarray(hw.intersect_sphere(o, d, np.array([0.5, 0, 0]), 2.0))
    one = [float(np.asarray(hw.intersect_sphere(o[i:i + 1], d[i:i + 1], np.array([0.5, 0, 0]), 2.0))[0])
           for i in range(50)]
    np.testing.assert_allclose(t, one)


# --------------------------------------------------------------------------- planes


def test_plane_hand_values():
    o = rows([[0, 2, 0], [0, 2, 0], [0, 2, 0], [0, -2, 0]])
    d = rows([[0, -1, 0], [0, 1, 0], [1, 0, 0], [0, 1, 0]])
    t = np.asarray(hw.intersect_plane(o, d, np.zeros(3), np.array([0.0, 1.0, 0.0])))
    assert t[0] == 2.0 and t[1] == np.inf and t[2] == np.inf  # hit, behind, parallel
    assert t[3] == 2.0  # from below: planes are hit from either side


@SETTINGS
@given(vectors, units, vectors, units)
def test_plane_hit_is_on_the_plane(o, d, q, n):
    t = float(np.asarray(hw.intersect_plane(o[None], d[None], q, n))[0])
    assert not math.isnan(t)
    denom = d @ n
    if abs(denom) <= 1e-9:
        return  # parallel within rounding: a very far hit or a miss are both fine
    expected = ((q - o) @ n) / denom
    if expected < -1e-9:
        assert t == math.inf, "the plane is behind the origin: expected inf"
    elif expected > 1e-9:
        assert math.isclose(t, expected, rel_tol=1e-9, abs_tol=1e-9)
        assert abs((o + t * d - q) @ n) <= 1e-7 * (1 + np.abs(o).max() + np.abs(q).max())
