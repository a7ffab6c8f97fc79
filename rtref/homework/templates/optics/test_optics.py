"""Visible tests of optics.py: the identities of reflection, refraction and Fresnel.

Run them with ``python -m pytest`` in this folder. Hypothesis draws rays from the easy and
the hard regions (generic angles, grazing incidence, the critical angle, normal
incidence, the normal facing either side) and, when a test fails, shrinks the input to a
small example that it prints. The grader checks the same properties, and compares your
results with rtref's own and your renders with rtref's.
"""

import math

import numpy as np
import pytest
from hypothesis import Phase, given, settings
from hypothesis import strategies as st

import optics as hw

# hypothesis: examples per test; no "explain" phase, so that a failure is reported at once
SETTINGS = settings(max_examples=60, deadline=None, phases=[p for p in Phase if p != Phase.explain])

INDEX_PAIRS = [(1.0, 1.5), (1.5, 1.0), (1.0, 1.333), (1.333, 1.0), (1.0, 2.417), (2.417, 1.0),
               (1.5, 1.33), (1.0, 1.0)]


def dot(a, b):
    return np.sum(a * b, axis=-1)


def norm(v):
    return np.sqrt(dot(v, v))


def cross(a, b):
    return np.cross(a, b)


@st.composite
def rays(draw):
    """A batch of rays: d (m, 3), n (m, 3), n1 (m,), n2 (m,), in the plane y = 0 or tilted."""
    m = draw(st.integers(1, 5))
    d, n, n1, n2 = [], [], [], []
    for _ in range(m):
        a, b = draw(st.sampled_from(INDEX_PAIRS))
        region = draw(st.sampled_from(["generic", "grazing", "critical", "normal"]))
        if region == "critical" and a > b:
            theta = math.asin(b / a) + draw(st.floats(-1e-6, 1e-6))
        elif region == "grazing":
            theta = math.pi / 2 - 10.0 ** draw(st.floats(-9, -1))
        elif region == "normal":
            theta = 0.0
        else:
            theta = draw(st.floats(0, math.pi / 2))
        phi = draw(st.floats(0, 2 * math.pi))
        normal = np.array([0.0, 0.0, 1.0])
        tangent = np.array([math.cos(phi), math.sin(phi), 0.0])
        d.append(math.sin(theta) * tangent - math.cos(theta) * normal)
        n.append(-normal if draw(st.booleans()) else normal)  # the normal may face either side
        n1.append(a)
        n2.append(b)
    return np.array(d), np.array(n), np.array(n1), np.array(n2)


# --------------------------------------------------------------------------- reflect


def test_reflect_hand_value():
    np.testing.assert_allclose(hw.reflect(np.array([[0.6, 0.0, -0.8]]), np.array([[0.0, 0.0, 1.0]])),
                               [[0.6, 0.0, 0.8]], atol=1e-12)


@SETTINGS
@given(rays())
def test_reflect_identities(batch):
    d, n, _, _ = batch
    r = np.asarray(hw.reflect(d, n))
    assert r.shape == d.shape
    np.testing.assert_allclose(norm(r), 1, atol=1e-9)            # |R| = 1
    np.testing.assert_allclose(dot(r, n), -dot(d, n), atol=1e-9)  # R.n = -d.n
    np.testing.assert_allclose(dot(r, cross(d, n)), 0, atol=1e-9)  # in the plane of d and n
    np.testing.assert_allclose(hw.reflect(d, -n), r, atol=1e-12)  # the side n faces does not matter


# --------------------------------------------------------------------------- refract


def test_refract_hand_values():
    s = math.sqrt(0.5)
    t, tir = hw.refract(np.array([[s, 0.0, -s]]), np.array([[0.0, 0.0, 1.0]]), 1.0, 1.5)
    assert round(math.degrees(math.asin(t[0, 0])), 4) == 28.1255 and not tir[0]
    t, tir = hw.refract(np.array([[s, 0.0, -s]]), np.array([[0.0, 0.0, -1.0]]), 1.5, 1.0)
    assert tir[0] and np.all(np.isnan(t[0]))  # beyond the critical angle of 41.81 degrees


@SETTINGS
@given(rays())
def test_refract_unit_length_and_nan_exactly_on_tir_rows(batch):
    d, n, n1, n2 = batch
    t, tir = hw.refract(d, n, n1, n2)
    t, tir = np.asarray(t), np.asarray(tir)
    assert t.shape == d.shape and tir.shape == d.shape[:-1] and tir.dtype == bool
    assert np.all(np.isnan(t[tir])), "rows with tir=True must be NaN"
    assert np.all(np.isfinite(t[~tir])), "rows with tir=False must be finite"
    np.testing.assert_allclose(norm(t[~tir]), 1, atol=1e-9)


@SETTINGS
@given(rays())
def test_refract_snell_law(batch):
    d, n, n1, n2 = batch
    t, tir = hw.refract(d, n, n1, n2)
    ok = ~np.asarray(tir)
    sin_i = norm(cross(d, n))[ok]
    sin_t = norm(cross(np.asarray(t)[ok], n[ok]))
    np.testing.assert_allclose(n1[ok] * sin_i, n2[ok] * sin_t, atol=1e-9)  # n1 sin_i = n2 sin_t


@SETTINGS
@given(rays())
def test_refract_continues_to_the_far_side(batch):
    d, n, n1, n2 = batch
    t, tir = hw.refract(d, n, n1, n2)
    at_critical = np.abs(n1 * norm(cross(d, n)) - n2) < 1e-7  # there T grazes the surface: T.n may round to 0
    ok = ~np.asarray(tir) & (np.abs(dot(d, n)) > 1e-6) & ~at_critical
    # sign(T.n) = sign(d.n): the refracted ray crosses the surface
    assert np.all(np.sign(dot(np.asarray(t)[ok], n[ok])) == np.sign(dot(d[ok], n[ok])))
    np.testing.assert_allclose(dot(np.asarray(t), cross(d, n))[ok], 0, atol=1e-9)  # coplanar


@SETTINGS
@given(rays())
def test_refract_tir_exactly_beyond_the_critical_angle(batch):
    d, n, n1, n2 = batch
    _, tir = hw.refract(d, n, n1, n2)
    excess = n1 * norm(cross(d, n)) - n2  # > 0: n1 sin(theta_i) > n2
    clear = np.abs(excess) > 1e-9
    assert np.array_equal(np.asarray(tir)[clear], (excess > 0)[clear])


@pytest.mark.parametrize("index", [1.0, 1.5])
def test_refract_goes_straight_on_when_indices_are_equal(index):
    d = np.array([[0.6, 0.0, -0.8], [1.0, 0.0, -1e-9], [0.0, 0.0, -1.0]])
    d /= norm(d)[:, None]
    t, tir = hw.refract(d, np.array([[0.0, 0.0, 1.0]] * 3), index, index)
    assert not np.any(tir)
    np.testing.assert_allclose(t, d, atol=1e-7)


# --------------------------------------------------------------------------- Fresnel


def py_fresnel(c1, n1, n2):
    """The textbook Fresnel equations for one ray."""
    if n1 == n2:
        return 0.0  # no interface, no reflection
    sin_t = n1 / n2 * math.sqrt(max(0.0, 1 - c1 * c1))
    if sin_t > 1:
        return 1.0
    c2 = math.sqrt(1 - sin_t * sin_t)
    if n1 * c1 + n2 * c2 == 0:
        return 0.0
    r_s = (n1 * c1 - n2 * c2) / (n1 * c1 + n2 * c2)
    r_p = (n2 * c1 - n1 * c2) / (n2 * c1 + n1 * c2)
    return (r_s * r_s + r_p * r_p) / 2


cosines = st.one_of(st.sampled_from([0.0, 1.0, 0.5]), st.floats(1e-12, 1))


def test_fresnel_hand_values():
    assert math.isclose(float(hw.fresnel_dielectric(1.0, 1.0, 1.5)), 0.04, abs_tol=1e-12)
    assert float(hw.fresnel_dielectric(0.5, 1.5, 1.0)) == 1.0  # TIR
    assert float(hw.fresnel_dielectric(0.0, 1.0, 1.5)) == pytest.approx(1.0)  # grazing


@SETTINGS
@given(cosines, st.sampled_from(INDEX_PAIRS))
def test_fresnel_agrees_with_the_textbook(c, indices):
    got = float(np.asarray(hw.fresnel_dielectric(c, *indices)))
    assert 0 <= got <= 1
    assert got == pytest.approx(py_fresnel(c, *indices), abs=1e-9)


def test_fresnel_works_on_arrays():
    c = np.linspace(0, 1, 7)
    r = np.asarray(hw.fresnel_dielectric(c, np.full(7, 1.0), np.full(7, 1.5)))
    assert r.shape == (7,)
    np.testing.assert_allclose(r, [py_fresnel(x, 1.0, 1.5) for x in c], atol=1e-9)


# --------------------------------------------------------------------------- Schlick


def test_schlick_end_points():
    assert math.isclose(float(hw.schlick(1.0, 1.0, 1.5)), 0.04, abs_tol=1e-12)  # R0
    assert float(hw.schlick(0.0, 1.0, 1.5)) == pytest.approx(1.0)  # grazing
    assert float(hw.schlick(0.5, 1.5, 1.0)) == 1.0  # 60 degrees inside glass: TIR


@SETTINGS
@given(cosines, st.sampled_from([(1.0, 1.5), (1.5, 1.0)]))
def test_schlick_is_within_004_of_exact_for_glass(c, indices):
    exact = py_fresnel(c, *indices)
    assert abs(float(np.asarray(hw.schlick(c, *indices))) - exact) <= 0.04
