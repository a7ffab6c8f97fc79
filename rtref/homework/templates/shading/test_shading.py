"""Visible tests of shading.py: the Phong terms, and shadow rays without shadow acne.

Run them with ``python -m pytest`` in this folder. The grader checks the same properties,
compares your numbers with rtref's, and your renders with rtref's.
"""

import math

import numpy as np
from hypothesis import Phase, given, settings
from hypothesis import strategies as st

import shading as hw

# hypothesis: examples per test; no "explain" phase, so that a failure is reported at once
SETTINGS = settings(max_examples=60, deadline=None, phases=[p for p in Phase if p != Phase.explain])


def dot(a, b):
    return np.sum(a * b, axis=-1)


def unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


units = (st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1)).map(np.array)
         .filter(lambda v: np.linalg.norm(v) > 0.1).map(unit))


def reference_phong(N, L, V, kdC, ks, n):
    """``kd C max(0, N.L) + ks max(0, R.V)^n`` for one point, in plain Python."""
    nl = float(N @ L)
    if nl <= 0:
        return np.zeros(3)
    R = 2 * nl * N - L
    rv = max(0.0, float(R @ V))
    return kdC * nl + ks * (rv ** n if n > 0 else 1.0)


# --------------------------------------------------------------------------- phong


def test_phong_hand_value():
    N = np.array([[0.0, 0.0, 1.0]])
    V = np.array([[math.sqrt(0.5), 0.0, math.sqrt(0.5)]])
    got = hw.phong(N, N, V, np.array([[0.5, 0.25, 0.0]]), np.array([0.5]), np.array([2.0]))
    np.testing.assert_allclose(got, [[0.75, 0.5, 0.25]], atol=1e-12)


@SETTINGS
@given(units, units, units, st.floats(0, 1), st.floats(0, 1), st.sampled_from([0.0, 1.0, 10.0, 50.0, 1000.0]))
def test_phong_agrees_with_the_formula(N, L, V, kd, ks, n):
    kdC = kd * np.array([1.0, 0.5, 0.25])
    got = np.asarray(hw.phong(N[None], L[None], V[None], kdC[None], np.array([ks]), np.array([n])))
    assert got.shape == (1, 3)
    np.testing.assert_allclose(got[0], reference_phong(N, L, V, kdC, ks, n), atol=1e-9)


def test_phong_light_behind_the_surface_gives_nothing():
    N = np.array([[0.0, 0.0, 1.0]] * 2)
    L = np.array([[0.0, 0.6, -0.8], [0.0, 1.0, 0.0]])  # below the surface, and grazing
    got = np.asarray(hw.phong(N, L, N, np.ones((2, 3)), np.ones(2), np.full(2, 3.5)))
    np.testing.assert_array_equal(got, 0.0)


def test_phong_highlight_peaks_in_the_mirror_direction():
    N = np.array([0.0, 0.0, 1.0])
    L = unit(np.array([-1.0, 0.0, 1.0]))
    angles = np.linspace(0, math.pi / 2, 91)
    V = np.stack([np.sin(angles), np.zeros_like(angles), np.cos(angles)], axis=1)
    k = len(V)
    got = np.asarray(hw.phong(np.tile(N, (k, 1)), np.tile(L, (k, 1)), V, np.zeros((k, 3)),
                              np.ones(k), np.full(k, 20.0)))
    assert abs(angles[np.argmax(got[:, 0])] - math.pi / 4) < 1e-9  # R = (1, 0, 1)/sqrt(2)


# --------------------------------------------------------------------------- shadow rays


def first_hit_sphere(o, d, c, r):
    """The smallest root t > 0 of each ray with a sphere, inf on a miss (stable formulas)."""
    f = o - c
    b = dot(f, d)
    h = f - b[:, None] * d
    delta = r * r - dot(h, h)
    q = -b - np.copysign(np.sqrt(np.maximum(delta, 0)), b)
    with np.errstate(divide="ignore", invalid="ignore"):
        other = (dot(f, f) - r * r) / q
    t0, t1 = np.fmin(q, other), np.fmax(q, other)
    t = np.where(t0 > 0, t0, t1)
    return np.where((delta >= 0) & (t > 0), t, np.inf)


@SETTINGS
@given(st.sampled_from([np.float64, np.float32]), st.sampled_from([0.01, 1.0, 100.0]), st.integers(0, 2**32 - 1))
def test_shadow_rays_do_not_hit_their_own_sphere(dtype, scale, seed):
    """Rays from a camera hit a sphere; the shadow rays towards lights above the surface
    must not find the same sphere again (shadow acne)."""
    rng = np.random.default_rng(seed)
    c, r = np.array([0.3, -0.2, 0.1]) * scale, 1.0 * scale
    eye = np.array([0.0, 0.0, 5.0]) * scale
    aim = c + rng.uniform(-0.7, 0.7, size=(200, 3)) * r
    d = unit(aim - eye)
    t = first_hit_sphere(eye, d, c, r)
    d, t = d[np.isfinite(t)], t[np.isfinite(t)]  # the rays that hit the sphere
    p = (eye + t[:, None] * d).astype(dtype)
    n = unit(p.astype(np.float64) - c).astype(dtype)
    L = unit(n + 0.5 * unit(rng.normal(size=n.shape))).astype(dtype)  # towards the side of n, mostly
    ok = dot(n, L) > 0.05
    origin = np.asarray(hw.shadow_origin(p, n))
    assert origin.shape == p.shape and origin.dtype == p.dtype
    again = first_hit_sphere(origin[ok].astype(dtype), L[ok], c.astype(dtype), dtype(r))
    assert np.all(np.isinf(again)), f"{np.isfinite(again).sum()} of {ok.sum()} shadow rays hit their own sphere"


def test_shadow_origin_is_close_to_the_point():
    p = np.array([[1e-3, 0.0, 0.0], [1.0, 2.0, 3.0], [1e4, 0.0, 0.0]])
    n = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])
    moved = np.asarray(hw.shadow_origin(p, n)) - p
    assert np.all(dot(moved, n) > 0), "move the origin towards the side of the normal"
    size = 1 + np.abs(p).max(axis=1)
    assert np.all(np.linalg.norm(moved, axis=1) <= 1e-6 * size), "the offset is too large"
