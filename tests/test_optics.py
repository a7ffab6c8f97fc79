"""Property tests of :mod:`rtref.optics`: the identities of reflection, refraction and Fresnel.

Each identity is checked on batches of rays drawn from the easy and the hard
regions: generic angles, grazing incidence (cos theta from 1e-12 to 1e-1),
within 1e-7 rad of the critical angle, normal incidence; with the normal
facing either side; in float64 and float32. Tolerances are in machine
epsilons of the dtype under test, and grow only where the problem itself is
ill-conditioned (near the critical angle, ``sqrt`` near 0 amplifies rounding
by ``1 / sqrt(k)``).

Every test runs under ``np.errstate(invalid="raise", divide="raise",
over="raise")``: the functions must produce their NaN rows (TIR) without a
floating-point exception.
"""

from __future__ import annotations

import math
from decimal import Decimal, localcontext
from typing import NamedTuple

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from rtref import optics
from rtref.util.vecmath import cross, dot, norm, normalize, orthonormal_basis

from tests.numerics import DTYPES, eps, strict_fp


# --------------------------------------------------------------------------
# Strategies
# --------------------------------------------------------------------------

#: Pairs (n1, n2): air, water, glass, diamond, both ways; equal and nearly equal indices.
NAMED_INDICES = [
    (1.0, 1.5),
    (1.5, 1.0),
    (1.0, 1.333),
    (1.333, 1.0),
    (1.0, 2.417),
    (2.417, 1.0),
    (1.5, 1.33),
    (1.0, 1.0),
    (1.5, 1.5),
    (1.5, 1.5 * (1 + 1e-9)),
    (1.5 * (1 + 1e-9), 1.5),
]
index_pairs = st.one_of(
    st.sampled_from(NAMED_INDICES),
    st.tuples(st.floats(1.0, 2.5), st.floats(1.0, 2.5)),
)


@st.composite
def incidence(draw, n1: float, n2: float) -> tuple[float, float]:
    """(cos theta_i, sin theta_i) in float64, from one of the regions of interest."""
    region = draw(st.sampled_from(["generic", "grazing", "critical", "normal"]))
    if region == "critical" and n1 > n2:
        theta = math.asin(n2 / n1) + draw(st.floats(-1e-7, 1e-7))
    elif region == "grazing":
        c = 10.0 ** draw(st.floats(-12, -1))
        return c, math.sqrt((1 - c) * (1 + c))
    elif region == "normal":
        theta = draw(st.one_of(st.just(0.0), st.floats(0, 1e-6)))
    else:
        theta = draw(st.floats(0, math.pi / 2))
    return math.cos(theta), math.sin(theta)


AXES = [(0.0, 0.0, 1.0), (0.0, 0.0, -1.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)]
unit_normals = st.one_of(
    st.sampled_from(AXES).map(np.array),
    st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1))
    .map(np.array)
    .filter(lambda v: float(norm(v)) > 0.1)
    .map(normalize),
)


@st.composite
def one_ray(draw):
    """One ray hitting a surface, in float64: (d, n, n1, n2).

    ``d = sin(theta) u - cos(theta) m`` travels against ``m``, the normal on
    the side it comes from, with ``u`` a tangent; the normal passed on is
    ``m`` or ``-m``.
    """
    n1, n2 = draw(index_pairs)
    c, s = draw(incidence(n1, n2))
    m = draw(unit_normals)
    u, v = orthonormal_basis(m)
    phi = draw(st.floats(0, 2 * math.pi))
    tangent = math.cos(phi) * u + math.sin(phi) * v
    d = s * tangent - c * m
    n = -m if draw(st.booleans()) else m
    return d, n, n1, n2


class Batch(NamedTuple):
    """A batch of rays in one dtype: d, n of shape (m, 3) and n1, n2 of shape (m,)."""

    d: np.ndarray
    n: np.ndarray
    n1: np.ndarray
    n2: np.ndarray

    @property
    def dtype(self):
        return self.d.dtype


@st.composite
def batches(draw, dtype=None, max_size=6):
    """A batch of 1..max_size rays, unit vectors renormalized in the dtype under test."""
    if dtype is None:
        dtype = draw(st.sampled_from(DTYPES))
    rays = draw(st.lists(one_ray(), min_size=1, max_size=max_size))
    d, n, n1, n2 = (np.array(x) for x in zip(*rays))
    return Batch(
        normalize(d.astype(dtype)),
        normalize(n.astype(dtype)),
        n1.astype(dtype),
        n2.astype(dtype),
    )


@st.composite
def cosines(draw, n1: float, n2: float, dtype):
    """cos theta_i in ``dtype`` from the regions of interest, including exactly 0 and 1."""
    c = draw(st.one_of(st.sampled_from([0.0, 1.0]), incidence(n1, n2).map(lambda cs: cs[0])))
    return dtype(c)


# --------------------------------------------------------------------------
# References
# --------------------------------------------------------------------------


def exact_refraction(d, n, n1, n2) -> tuple[float, list[np.ndarray]]:
    """``k`` and ``T`` for one ray, in 60-digit decimal arithmetic on the very same inputs.

    Every float converts to Decimal exactly, so this is the lecture formula
    evaluated (all but) exactly on the numbers the implementation received.
    Returns ``(k, candidates)``: the list of acceptable ``T`` (empty where
    ``k < 0``). It holds one ``T``, or two where ``d.n`` is within rounding of
    0: then the side ``d`` comes from is decided by the rounding of ``d.n``,
    and ``T`` may leave by either side of the surface.
    """
    with localcontext() as ctx:
        ctx.prec = 60
        D = [Decimal(float(x)) for x in d]
        N = [Decimal(float(x)) for x in n]
        dn = sum(a * b for a, b in zip(D, N))
        c1 = abs(dn)
        eta = Decimal(float(n1)) / Decimal(float(n2))
        k = 1 - eta * eta * (1 - c1 * c1)
        if k < 0:
            return float(k), []
        c2 = k.sqrt()
        sides = [-1 if dn > 0 else 1]
        if c1 <= 4 * Decimal(eps(np.asarray(d).dtype)):
            sides = [1, -1]
        return float(k), [np.array([float(eta * a + (eta * c1 - c2) * s * b) for a, b in zip(D, N)]) for s in sides]


def exact_cos_t(cos_i, n1, n2) -> tuple[float, float]:
    """``k = cos^2 theta_t`` and ``cos theta_t`` (0 under TIR), in 60-digit decimal arithmetic."""
    with localcontext() as ctx:
        ctx.prec = 60
        c1 = Decimal(float(cos_i))
        eta = Decimal(float(n1)) / Decimal(float(n2))
        k = 1 - eta * eta * (1 - c1 * c1)
        return float(k), float(k.sqrt()) if k >= 0 else 0.0


def py_dot(a, b) -> float:
    return sum(float(x) * float(y) for x, y in zip(a, b))


def py_reflect(d, n) -> list[float]:
    """The lecture's ``R = I - 2 (I.N) N`` for one ray, in plain Python."""
    dn = py_dot(d, n)
    return [float(di) - 2 * dn * float(ni) for di, ni in zip(d, n)]


def py_refract(d, n, n1, n2, into: float | None = None) -> list[float] | None:
    """The lecture's ``T = eta I - [eta (I.N) - sqrt(1 - eta^2 (1 - (I.N)^2))] N`` for one ray.

    ``N`` is turned to point into the second medium (along ``d``), the only
    orientation for which this form holds; ``into = +1`` or ``-1`` forces
    ``N = into * n``. Returns None under TIR.
    """
    if into is None:
        into = 1.0 if py_dot(d, n) > 0 else -1.0
    N = [into * float(x) for x in n]
    i_n = py_dot(d, N)
    eta = float(n1) / float(n2)
    k = 1 - eta**2 * (1 - i_n**2)
    if k < 0:
        return None
    return [eta * float(i) - (eta * i_n - math.sqrt(k)) * ni for i, ni in zip(d, N)]


def py_fresnel_sp(cos_i, n1, n2) -> tuple[float, float, float, float]:
    """Textbook Fresnel equations for one ray: (R_s, R_p, T_s, T_p), with T from the amplitudes."""
    c1, n1, n2 = float(cos_i), float(n1), float(n2)
    sin_t = n1 / n2 * math.sqrt(1 - c1**2)
    if sin_t > 1:
        return 1.0, 1.0, 0.0, 0.0
    c2 = math.sqrt(1 - sin_t**2)
    r_s = (n1 * c1 - n2 * c2) / (n1 * c1 + n2 * c2)
    r_p = (n2 * c1 - n1 * c2) / (n2 * c1 + n1 * c2)
    t_s = 2 * n1 * c1 / (n1 * c1 + n2 * c2)
    t_p = 2 * n1 * c1 / (n2 * c1 + n1 * c2)
    factor = n2 * c2 / (n1 * c1)
    return r_s**2, r_p**2, factor * t_s**2, factor * t_p**2


def py_schlick(cos_i, n1, n2) -> float:
    """Schlick's approximation for one ray, with the thinner side's cosine."""
    c1, n1, n2 = float(cos_i), float(n1), float(n2)
    r0 = ((n1 - n2) / (n1 + n2)) ** 2
    c = c1
    if n1 > n2:
        sin_t2 = (n1 / n2) ** 2 * (1 - c1**2)
        if sin_t2 > 1:
            return 1.0
        c = math.sqrt(1 - sin_t2)
    return r0 + (1 - r0) * (1 - c) ** 5


def exact_geometry(b: Batch) -> tuple[np.ndarray, list]:
    """Per ray of the batch: exact ``k`` and the acceptable exact ``T`` (see :func:`exact_refraction`)."""
    ks, ts = [], []
    for row in zip(b.d, b.n, b.n1, b.n2):
        k, t = exact_refraction(*row)
        ks.append(k)
        ts.append(t)
    return np.array(ks), ts


def sqrt_conditioning(k: np.ndarray, dtype) -> np.ndarray:
    """``1 / sqrt(max(k, eps))``: how much ``sqrt`` amplifies an error in ``k`` near the critical angle."""
    return 1 / np.sqrt(np.maximum(np.abs(k), eps(dtype)))


def tir_band(b: Batch) -> np.ndarray:
    """Half-width, in ``k``, of the band around the critical angle where rounding may decide TIR either way.

    ``k = (1 - eta^2) + (eta c1)^2`` is evaluated with an absolute error of a
    few ``eps (1 + eta^2)``; outside this band the computed sign of ``k`` is
    the exact one.
    """
    eta = b.n1.astype(np.float64) / b.n2
    return 4 * eps(b.dtype) * (1 + eta**2)


# --------------------------------------------------------------------------
# Reflection
# --------------------------------------------------------------------------


@given(batches())
@strict_fp
def test_reflect_identities(b):
    r = optics.reflect(b.d, b.n)
    tol = 16 * eps(b.dtype)
    assert r.dtype == b.dtype and r.shape == b.d.shape
    assert np.all(np.abs(norm(r) - 1) <= tol)  # |R| = 1
    assert np.all(np.abs(dot(r, b.n) + dot(b.d, b.n)) <= tol)  # R.n = -d.n
    assert np.all(np.abs(dot(r, cross(b.d, b.n))) <= tol)  # R in the plane of d and n
    assert np.all(np.abs(optics.reflect(r, b.n) - b.d) <= tol)  # reflecting twice gives d back
    assert np.array_equal(optics.reflect(b.d, -b.n), r)  # the side n faces does not matter


@given(batches())
@strict_fp
def test_reflect_agrees_with_scalar_reference(b):
    r = optics.reflect(b.d, b.n)
    for d, n, r_row in zip(b.d, b.n, r):
        np.testing.assert_allclose(r_row, py_reflect(d, n), rtol=0, atol=16 * eps(b.dtype))


def test_reflect_hand_value():
    np.testing.assert_allclose(optics.reflect([0.6, 0.0, -0.8], [0.0, 0.0, 1.0]), [0.6, 0.0, 0.8], atol=1e-15)
    np.testing.assert_allclose(optics.reflect([0.6, 0.0, -0.8], [0.0, 0.0, -1.0]), [0.6, 0.0, 0.8], atol=1e-15)


# --------------------------------------------------------------------------
# Refraction: identities
# --------------------------------------------------------------------------


@given(batches())
@strict_fp
def test_refract_unit_length_and_nan_exactly_on_tir_rows(b):
    t, tir = optics.refract(b.d, b.n, b.n1, b.n2)
    assert t.dtype == b.dtype and t.shape == b.d.shape
    assert tir.dtype == bool and tir.shape == b.d.shape[:-1]
    assert np.all(np.isnan(t[tir]))
    assert np.all(np.isfinite(t[~tir]))  # no NaN or Inf in any other row
    assert np.all(np.abs(norm(t[~tir]) - 1) <= 16 * eps(b.dtype))  # |T| = 1


@given(batches())
@strict_fp
def test_refract_snell_law_from_cross_products(b):
    t, tir = optics.refract(b.d, b.n, b.n1, b.n2)
    ok = ~tir
    sin_i = norm(cross(b.d, b.n))[ok]
    sin_t = norm(cross(t, b.n))[ok]
    n1, n2 = b.n1[ok], b.n2[ok]
    # n1 |d x n| = n2 |T x n|
    assert np.all(np.abs(n1 * sin_i - n2 * sin_t) <= 16 * eps(b.dtype) * np.maximum(n1, n2))


@given(batches())
@strict_fp
def test_refract_coplanar_and_on_the_far_side(b):
    t, tir = optics.refract(b.d, b.n, b.n1, b.n2)
    ok = ~tir
    tol = 16 * eps(b.dtype)
    assert np.all(np.abs(dot(t, cross(b.d, b.n))[ok]) <= tol)  # T in the plane of d and n
    # sign(T.n) = sign(d.n): T continues to the far side. Where the refracted ray
    # grazes the surface (k within the rounding band of 0) T.n may round to either sign.
    k, _ = exact_geometry(b)
    side = np.sign(dot(b.d, b.n)) * dot(t, b.n)
    clear = ok & (k > tir_band(b)) & (dot(b.d, b.n) != 0)
    assert np.all(side[clear] > 0)
    assert np.all(side[ok] >= -tol)


@given(batches(), st.sampled_from([1.0, 1.333, 1.5, 2.417]))
@strict_fp
def test_refract_goes_straight_on_when_indices_are_equal(b, index):
    nn = b.dtype.type(index)
    t, tir = optics.refract(b.d, b.n, nn, nn)
    assert not tir.any()
    assert np.all(np.abs(t - b.d) <= 16 * eps(b.dtype))


@given(unit_normals, index_pairs, st.booleans(), st.sampled_from(DTYPES))
@strict_fp
def test_refract_goes_straight_on_at_normal_incidence(m, indices, flip, dtype):
    n = normalize(m.astype(dtype))
    d = -n
    t, tir = optics.refract(d, -n if flip else n, dtype(indices[0]), dtype(indices[1]))
    assert not tir
    assert np.all(np.abs(t - d) <= 16 * eps(dtype))


@given(batches())
@strict_fp
def test_refract_tir_exactly_beyond_the_critical_angle(b):
    _, tir = optics.refract(b.d, b.n, b.n1, b.n2)
    d, n = b.d.astype(np.float64), b.n.astype(np.float64)
    n1, n2 = b.n1.astype(np.float64), b.n2.astype(np.float64)
    excess = n1 * norm(cross(d, n)) - n2  # > 0 beyond the critical angle: n1 sin(theta_i) > n2
    band = tir_band(b) * n2  # the same rounding band, translated from k to n1 sin(theta_i) - n2
    assert np.all(tir[excess > band])
    assert not np.any(tir[excess < -band])
    # and the mask is exactly k < 0, outside the band where rounding decides
    k, _ = exact_geometry(b)
    assert np.array_equal(tir[np.abs(k) > tir_band(b)], (k < 0)[np.abs(k) > tir_band(b)])


@given(batches())
@strict_fp
def test_refract_back_gives_minus_d(b):
    t, tir = optics.refract(b.d, b.n, b.n1, b.n2)
    cos_i = np.abs(dot(b.d, b.n))
    cos_t = np.abs(dot(t, b.n))
    # Going back, k' = cos^2(theta_i) must stay clear of 0 for the return trip to exist,
    # and cos(theta_t) clear of 0 for -T to know which side it comes from.
    floor = 4 * np.sqrt(eps(b.dtype))
    ok = ~tir & (cos_i > floor) & (cos_t > floor)
    back, back_tir = optics.refract(-t[ok], b.n[ok], b.n2[ok], b.n1[ok])
    assert not back_tir.any()
    tol = 16 * eps(b.dtype) / cos_i[ok]  # the return trip is ill-conditioned as 1 / cos(theta_i)
    assert np.all(np.abs(back + b.d[ok]) <= tol[:, None])


@given(batches())
@strict_fp
def test_refract_agrees_with_high_precision_reference(b):
    """T within 4 eps / sqrt(max(k, eps)) of the exact result on the same inputs."""
    t, tir = optics.refract(b.d, b.n, b.n1, b.n2)
    k, t_exact = exact_geometry(b)
    tol = 4 * eps(b.dtype) * sqrt_conditioning(k, b.dtype)
    for row in range(len(k)):
        if abs(k[row]) <= tir_band(b)[row]:
            continue  # within rounding of the critical angle: either answer is right
        assert tir[row] == (not t_exact[row])
        if not tir[row]:
            err = min(np.max(np.abs(t[row].astype(np.float64) - candidate)) for candidate in t_exact[row])
            assert err <= tol[row], (row, err / eps(b.dtype), k[row])


@given(batches())
@strict_fp
def test_refract_agrees_with_scalar_reference(b):
    """The vectorized function against the lecture formula, one ray at a time in plain Python."""
    t, tir = optics.refract(b.d, b.n, b.n1, b.n2)
    k, _ = exact_geometry(b)
    tol = 16 * eps(b.dtype) * sqrt_conditioning(k, b.dtype)
    for row, (d, n, n1, n2) in enumerate(zip(b.d, b.n, b.n1, b.n2)):
        if abs(k[row]) <= tir_band(b)[row]:
            continue  # within rounding of the critical angle: either answer is right
        expected = py_refract(d, n, n1, n2)
        assert tir[row] == (expected is None)
        if expected is None:
            continue
        if abs(py_dot(d, n)) <= 4 * eps(b.dtype):  # grazing: the rounding of d.n picks the side
            expected = min((expected, py_refract(d, n, n1, n2, into=-1.0), py_refract(d, n, n1, n2, into=1.0)),
                           key=lambda e: np.max(np.abs(t[row] - e)))
        np.testing.assert_allclose(t[row], expected, rtol=0, atol=tol[row])


@given(batches())
@strict_fp
def test_lecture_form_needs_the_normal_into_the_second_medium(b):
    """``T = eta I - [eta (I.N) - sqrt(...)] N``: right with N into medium 2, a mirror image of T otherwise."""
    t, tir = optics.refract(b.d, b.n, b.n1, b.n2)
    ok = ~tir
    d, n = b.d[ok].astype(np.float64), b.n[ok].astype(np.float64)
    eta = (b.n1[ok].astype(np.float64) / b.n2[ok])[:, None]
    # the side is decided by d.n in the dtype under test, as the implementation decides it
    into_medium_2 = np.where((dot(b.d, b.n)[ok] > 0)[:, None], n, -n)

    def lecture(N):
        i_n = dot(d, N)[:, None]
        k = np.maximum(1 - eta**2 * (1 - i_n**2), 0)
        return eta * d - (eta * i_n - np.sqrt(k)) * N

    k, _ = exact_geometry(b)
    tol = (16 * eps(b.dtype) * sqrt_conditioning(k[ok], b.dtype))[:, None]
    assert np.all(np.abs(lecture(into_medium_2) - t[ok]) <= tol)
    outward = -into_medium_2
    mirrored = lecture(outward)
    t_mirror = t[ok] - 2 * dot(t[ok], outward)[:, None] * outward  # T reflected in the surface
    assert np.all(np.abs(mirrored - t_mirror) <= tol)


# --------------------------------------------------------------------------
# Refraction: hand values, hard single cases, shapes and dtypes
# --------------------------------------------------------------------------

#: Mitsuba's published test values: (theta_i / deg, n1, n2, R, theta_t / deg), as strings to read the precision.
MITSUBA = [
    ("45", 1.0, 1.5, "0.0502399110122", "28.1255057021"),
    ("10", 1.5, 1.0, "0.0400829591551", "15.0980866052"),
    ("80", 1.0, 1.5, "0.387704354691", "41.0364105252"),
]


def half_unit_of_last_digit(text: str) -> float:
    return 0.5 * 10.0 ** -len(text.split(".")[1])


def ray_at(theta_deg: float, dtype=np.float64) -> tuple[np.ndarray, np.ndarray]:
    """A ray in the xz plane falling onto the plane z = 0 from above at ``theta_deg``; normal +z."""
    th = math.radians(theta_deg)
    return np.array([math.sin(th), 0.0, -math.cos(th)], dtype), np.array([0.0, 0.0, 1.0], dtype)


def angle_from_normal_deg(t: np.ndarray) -> float:
    """Angle between ``t`` and the -z axis, from a cross and a dot product (no acos near 1)."""
    t = t.astype(np.float64)
    return math.degrees(math.atan2(math.hypot(t[0], t[1]), -t[2]))


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize(("theta", "n1", "n2", "R", "theta_t"), MITSUBA)
@strict_fp
def test_mitsuba_reference_values(theta, n1, n2, R, theta_t, dtype):
    d, n = ray_at(float(theta), dtype)
    t, tir = optics.refract(d, n, n1, n2)
    assert not tir
    e = eps(dtype)
    tol_angle = half_unit_of_last_digit(theta_t) + math.degrees(16 * e)
    assert abs(angle_from_normal_deg(t) - float(theta_t)) <= tol_angle
    cos_i = dtype(math.cos(math.radians(float(theta))))
    r = optics.fresnel_dielectric(cos_i, n1, n2)
    assert r.dtype == dtype
    assert abs(float(r) - float(R)) <= half_unit_of_last_digit(R) + 16 * e
    assert abs(float(optics.fresnel_dielectric_sp(cos_i, n1, n2).R) - float(R)) <= half_unit_of_last_digit(R) + 16 * e


def test_doc_example_45_degrees_into_glass():
    d, n = ray_at(45.0)
    t, _ = optics.refract(d, n, 1.0, 1.5)
    assert round(angle_from_normal_deg(t), 4) == 28.1255
    assert math.isclose(math.sin(math.radians(45)), 1.5 * math.hypot(t[0], t[1]), rel_tol=1e-15)


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize(("n1", "n2"), [(1.5, 1.0), (2.417, 1.0), (1.333, 1.0), (1.5, 1.33)])
@strict_fp
def test_refract_at_and_around_the_critical_angle(n1, n2, dtype):
    theta_c = math.degrees(float(optics.critical_angle(n1, n2)))
    step = 1e-3 if dtype == np.float32 else 1e-9  # degrees, well outside the rounding band
    grazing = math.sqrt(8 * eps(dtype) * (1 + (n1 / n2) ** 2))  # cos(theta_t) when k is within rounding of 0
    for theta, expect_tir in [(theta_c - step, False), (theta_c, None), (theta_c + step, True)]:
        d, n = ray_at(theta, dtype)
        for normal in (n, -n):
            t, tir = optics.refract(d, normal, n1, n2)
            if expect_tir is not None:
                assert bool(tir) == expect_tir
            if not tir:
                assert np.all(np.isfinite(t))
                assert abs(float(norm(t)) - 1) <= 16 * eps(dtype)
            if expect_tir is None and not tir:  # at the critical angle T grazes the surface
                assert abs(float(t[2])) <= grazing


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize(("n1", "n2"), [(1.0, 1.5), (1.5, 1.0), (1.5, 1.5)])
@strict_fp
def test_refract_exactly_grazing_and_exactly_normal(n1, n2, dtype):
    grazing = np.array([1.0, 0.0, 0.0], dtype)
    normal = np.array([0.0, 0.0, 1.0], dtype)
    for n in (normal, -normal):
        t, tir = optics.refract(grazing, n, n1, n2)
        assert bool(tir) == (n1 > n2)
        if not tir:
            assert np.all(np.isfinite(t)) and abs(float(norm(t)) - 1) <= 16 * eps(dtype)
        if n1 == n2:
            assert np.array_equal(t, grazing)
        t, tir = optics.refract(-normal, n, n1, n2)
        assert not tir and np.allclose(t, -normal, rtol=0, atol=16 * eps(dtype))


def test_refract_broadcasts():
    d = normalize(np.array([[0.3, 0.0, -1.0], [0.0, 0.2, -1.0], [1.0, 1.0, -1.0], [0.0, 0.0, 1.0]]))
    t, tir = optics.refract(d, [0.0, 0.0, 1.0], 1.0, np.array([1.5, 1.2, 1.0, 2.0]))
    assert t.shape == (4, 3) and tir.shape == (4,)
    for row in range(4):
        t_row, tir_row = optics.refract(d[row], [0.0, 0.0, 1.0], 1.0, [1.5, 1.2, 1.0, 2.0][row])
        assert np.array_equal(t_row, t[row]) and tir_row == tir[row]
    t, tir = optics.refract(d[:2, None, :], d[None, 2:, :], 1.5, 1.0)
    assert t.shape == (2, 2, 3) and tir.shape == (2, 2)
    t, tir = optics.refract(d[0], [0.0, 0.0, 1.0], 1.0, 1.5)
    assert t.shape == (3,) and tir.shape == ()


@pytest.mark.parametrize("index", [1.5, np.float64(1.5), np.float32(1.5), np.array(1.5), np.array([1.5, 1.5])])
def test_float32_stays_float32(index):
    d = normalize(np.array([[0.3, 0.0, -1.0], [0.9, 0.0, -0.1]], np.float32))
    n = np.array([0.0, 0.0, 1.0], np.float32)
    t, tir = optics.refract(d, n, 1.0, index)
    assert t.dtype == np.float32 and tir.dtype == bool
    t, tir = optics.refract(d, n, index, 1.0)
    assert t.dtype == np.float32
    assert optics.reflect(d, n).dtype == np.float32
    c = np.abs(dot(d, n))
    assert c.dtype == np.float32
    assert optics.fresnel_dielectric(c, 1.0, index).dtype == np.float32
    assert optics.schlick(c, index, 1.0).dtype == np.float32
    assert all(x.dtype == np.float32 for x in optics.fresnel_dielectric_sp(c, index, 1.0))
    assert optics.fresnel_dielectric(np.float32(0.5), 1.0, index).dtype == np.float32
    assert optics.critical_angle(np.float32(1.5), np.float32(1.0)).dtype == np.float32


def test_float64_is_the_default():
    t, _ = optics.refract([0, 0, -1], [0, 0, 1], 1, 2)  # integer input
    assert t.dtype == np.float64
    t, _ = optics.refract(np.array([0, 0, -1], np.float32), np.array([0, 0, 1.0]), 1, 2)  # mixed
    assert t.dtype == np.float64
    assert optics.fresnel_dielectric(1, 1, 2).dtype == np.float64
    assert optics.critical_angle(2, 1).dtype == np.float64


# --------------------------------------------------------------------------
# Fresnel
# --------------------------------------------------------------------------


@st.composite
def fresnel_cases(draw):
    """(cos_i, n1, n2, dtype): a cosine in the regions of interest, scalars of the dtype."""
    dtype = draw(st.sampled_from(DTYPES))
    n1, n2 = draw(index_pairs)
    return draw(cosines(n1, n2, dtype)), dtype(n1), dtype(n2), dtype


@given(index_pairs, st.sampled_from(DTYPES))
@strict_fp
def test_fresnel_at_normal_incidence(indices, dtype):
    n1, n2 = (dtype(x) for x in indices)
    f = optics.fresnel_dielectric_sp(dtype(1.0), n1, n2)
    r0 = ((float(n1) - float(n2)) / (float(n1) + float(n2))) ** 2
    tol = 16 * eps(dtype)
    assert abs(float(f.R_s) - r0) <= tol and abs(float(f.R_p) - r0) <= tol
    assert abs(float(optics.fresnel_dielectric(dtype(1.0), n1, n2)) - r0) <= tol
    assert abs(float(optics.schlick(dtype(1.0), n1, n2)) - r0) <= tol


@given(index_pairs, st.sampled_from(DTYPES))
@strict_fp
def test_fresnel_p_vanishes_at_brewsters_angle(indices, dtype):
    n1, n2 = (dtype(x) for x in indices)
    assume(n1 != n2)
    theta_b = math.atan2(float(n2), float(n1))  # tan(theta_B) = n2 / n1; always below the critical angle
    f = optics.fresnel_dielectric_sp(dtype(math.cos(theta_b)), n1, n2)
    assert float(f.R_p) <= (16 * eps(dtype)) ** 2  # |r_p| within rounding of 0
    assert float(f.R_s) > 0  # s light is still reflected


@given(fresnel_cases())
@strict_fp
def test_fresnel_energy_is_conserved(case):
    cos_i, n1, n2, dtype = case
    f = optics.fresnel_dielectric_sp(cos_i, n1, n2)
    assert all(x.dtype == dtype and np.isfinite(x) for x in f)
    tol = 16 * eps(dtype)
    assert all(0 <= x <= 1 + tol for x in f)
    assert abs(float(f.R_s) + float(f.T_s) - 1) <= tol  # T from the transmission amplitudes
    assert abs(float(f.R_p) + float(f.T_p) - 1) <= tol
    assert float(optics.fresnel_dielectric(cos_i, n1, n2)) == float(f.R)


@given(fresnel_cases())
@strict_fp
def test_fresnel_agrees_with_scalar_reference(case):
    cos_i, n1, n2, dtype = case
    assume(cos_i > 0)  # the textbook T divides by cos(theta_i)
    k, cos_t = exact_cos_t(cos_i, n1, n2)
    assume(abs(k) > 4 * eps(dtype) * (1 + (float(n1) / float(n2)) ** 2))  # else TIR is decided by rounding
    # k's terms are of size 1 + eta^2, and the textbook's 1 - sin^2(theta_t) errs by that many
    # eps, so c2 = cos(theta_t) by that over c2; R and T change with c2 as 1 / (c1 + c2).
    # Near the critical angle at grazing incidence (n1 close to n2) both cosines are small.
    eta = float(n1) / float(n2)
    c2 = math.sqrt(max(abs(k), eps(dtype)))
    tol = 4 * eps(dtype) * (1 + eta**2) * max(1.0, 1 / (c2 * (float(cos_i) + c2)))
    f = optics.fresnel_dielectric_sp(cos_i, n1, n2)
    for got, expected in zip(f, py_fresnel_sp(cos_i, n1, n2)):
        assert abs(float(got) - expected) <= tol
    assert abs(float(optics.schlick(cos_i, n1, n2)) - py_schlick(cos_i, n1, n2)) <= tol


@given(fresnel_cases())
@strict_fp
def test_fresnel_reciprocity(case):
    """F(theta_i; n1 -> n2) = F(theta_t; n2 -> n1)."""
    cos_i, n1, n2, dtype = case
    k, cos_t = exact_cos_t(cos_i, n1, n2)
    # Both sides must be clear of grazing: at cos -> 0 the other side sits on its critical angle.
    assume(min(float(cos_i), cos_t) > 4 * math.sqrt(eps(dtype)))
    forward = optics.fresnel_dielectric_sp(cos_i, n1, n2)
    back = optics.fresnel_dielectric_sp(dtype(cos_t), n2, n1)
    # Each side computes the other side's cosine from k, whose terms are of size 1 + eta^2,
    # so with an error of about eps (1 + eta^2) / cos; R changes with it by about as much.
    eta2 = max(float(n1) / float(n2), float(n2) / float(n1)) ** 2
    tol = 8 * eps(dtype) * (1 + eta2) / min(float(cos_i), cos_t)
    assert abs(float(forward.R_s) - float(back.R_s)) <= tol
    assert abs(float(forward.R_p) - float(back.R_p)) <= tol
    assert abs(float(forward.T_s) - float(back.T_s)) <= tol
    assert abs(float(forward.T_p) - float(back.T_p)) <= tol


@given(
    st.sampled_from([p for p in NAMED_INDICES if p[0] > p[1]]) | st.tuples(st.floats(1.2, 2.5), st.floats(1.0, 1.15)),
    st.floats(-12, -1),
    st.sampled_from(DTYPES),
)
@strict_fp
def test_fresnel_is_one_beyond_and_tends_to_one_at_the_critical_angle(indices, log_delta, dtype):
    n1, n2 = (dtype(x) for x in indices)
    theta_c = math.asin(float(n2) / float(n1))
    e = eps(dtype)
    eta = float(n1) / float(n2)
    delta = 10.0**log_delta
    # beyond: F = 1 exactly, T = 0
    cos_beyond = dtype(math.cos(min(theta_c + delta, math.pi / 2)))
    k, _ = exact_cos_t(cos_beyond, n1, n2)
    if k < -4 * e * (1 + eta**2):
        f = optics.fresnel_dielectric_sp(cos_beyond, n1, n2)
        assert float(f.R_s) == float(f.R_p) == 1.0 and float(f.T_s) == float(f.T_p) == 0.0
        assert float(optics.fresnel_dielectric(cos_beyond, n1, n2)) == 1.0
        assert float(optics.schlick(cos_beyond, n1, n2)) == 1.0
    # below: 1 - F <= 2 (1 + eta^2) cos(theta_t) / (eta cos(theta_i)), which tends to 0 as theta -> theta_c
    # (from 1 - r^2 = 4 a c2 / (a + c2)^2 <= 4 c2 / a). The computed cos^2(theta_t) = k may exceed
    # the exact one by the rounding band.
    cos_below = dtype(math.cos(theta_c - delta))
    k, _ = exact_cos_t(cos_below, n1, n2)
    cos_t_max = math.sqrt(max(k + 4 * e * (1 + eta**2), 0.0))
    r = float(optics.fresnel_dielectric(cos_below, n1, n2))
    assert 1 - r <= 2 * (1 + eta**2) * cos_t_max / (eta * float(cos_below)) + 16 * e
    assert r <= 1


@given(st.floats(0, 1), st.sampled_from([(1.0, 1.5), (1.5, 1.0)]), st.sampled_from(DTYPES))
@strict_fp
def test_schlick_is_within_004_of_exact_for_glass(cos_i, indices, dtype):
    c = dtype(cos_i)
    exact = float(optics.fresnel_dielectric(c, *indices))
    approx = float(optics.schlick(c, *indices))
    assert abs(approx - exact) <= 0.04


def test_schlick_end_points():
    assert optics.schlick(0.0, 1.0, 1.5) == 1.0  # grazing
    assert math.isclose(optics.schlick(1.0, 1.5, 1.0), 0.04, rel_tol=1e-14)
    assert optics.schlick(0.5, 1.5, 1.0) == 1.0  # 60 degrees inside glass: TIR
    # just below the critical angle the exact and the Schlick reflectance both approach 1
    c = math.cos(float(optics.critical_angle(1.5, 1.0)) - 1e-6)
    assert optics.schlick(c, 1.5, 1.0) > 0.95 and optics.fresnel_dielectric(c, 1.5, 1.0) > 0.95


def test_fresnel_at_exactly_grazing_incidence():
    for n1, n2 in [(1.0, 1.5), (1.5, 1.0)]:
        f = optics.fresnel_dielectric_sp(0.0, n1, n2)
        assert (float(f.R_s), float(f.R_p), float(f.T_s), float(f.T_p)) == (1.0, 1.0, 0.0, 0.0)
    f = optics.fresnel_dielectric_sp(0.0, 1.5, 1.5)  # no interface
    assert (float(f.R_s), float(f.R_p), float(f.T_s), float(f.T_p)) == (0.0, 0.0, 1.0, 1.0)


def test_fresnel_broadcasts():
    c = np.linspace(0, 1, 5)
    r = optics.fresnel_dielectric(c[:, None], 1.0, np.array([1.2, 1.5, 2.0]))
    assert r.shape == (5, 3)
    assert r[2, 1] == optics.fresnel_dielectric(c[2], 1.0, 1.5)
    assert optics.fresnel_dielectric_sp(c, 1.5, 1.0).R.shape == (5,)


# --------------------------------------------------------------------------
# Critical angle
# --------------------------------------------------------------------------


def test_critical_angle_values():
    assert math.isclose(float(optics.critical_angle(1.5, 1.0)), math.asin(1 / 1.5), rel_tol=1e-15)
    assert round(math.degrees(float(optics.critical_angle(1.5, 1.0))), 4) == 41.8103
    assert math.isclose(float(optics.critical_angle(2.0, 1.0)), math.pi / 6, rel_tol=1e-15)
    got = optics.critical_angle(np.array([1.5, 1.0, 1.0, 1.333]), np.array([1.0, 1.5, 1.0, 1.0]))
    assert np.isnan(got[1]) and np.isnan(got[2])  # no TIR into a denser or an equal medium
    assert np.allclose(got[[0, 3]], [math.asin(1 / 1.5), math.asin(1 / 1.333)], rtol=1e-15)


@given(index_pairs.filter(lambda p: p[0] > p[1] * (1 + 1e-9)))  # closer indices: theta_c within rounding of 90 deg
@strict_fp
def test_critical_angle_is_where_tir_begins(indices):
    n1, n2 = indices
    theta_c = float(optics.critical_angle(n1, n2))
    for theta, expect in [(theta_c * (1 - 1e-9), False), (theta_c * (1 + 1e-9), True)]:
        d, n = ray_at(math.degrees(theta))
        assert bool(optics.refract(d, n, n1, n2)[1]) == expect
        assert (float(optics.fresnel_dielectric(math.cos(theta), n1, n2)) == 1.0) == expect


# --------------------------------------------------------------------------
# Bad input
# --------------------------------------------------------------------------

D, N = [0.6, 0.0, -0.8], [0.0, 0.0, 1.0]


@pytest.mark.parametrize(
    ("call", "words"),
    [
        (lambda: optics.reflect([1.0, 0.0], N), ["d", "(..., 3)", "(2,)"]),
        (lambda: optics.reflect(D, np.zeros((2, 4))), ["n", "(..., 3)", "(2, 4)"]),
        (lambda: optics.reflect(np.zeros((4, 3)), np.zeros((5, 3))), ["reflect", "broadcast", "(4, 3)", "(5, 3)"]),
        (lambda: optics.refract(5.0, N, 1.0, 1.5), ["d", "(..., 3)", "()"]),
        (lambda: optics.refract(D, [0.0, 1.0], 1.0, 1.5), ["n", "(..., 3)", "(2,)"]),
        (lambda: optics.refract(D, N, 0.0, 1.5), ["n1", "positive finite", "0.0"]),
        (lambda: optics.refract(D, N, 1.0, -1.5), ["n2", "positive finite", "-1.5"]),
        (lambda: optics.refract(D, N, np.nan, 1.5), ["n1", "nan"]),
        (lambda: optics.refract(D, N, 1.0, np.inf), ["n2", "inf"]),
        (lambda: optics.refract(D, N, [1.0, 0.0, 1.0], 1.5), ["n1", "0.0", "index (1,)"]),
        (lambda: optics.refract(D, N, "glass", 1.5), ["n1", "'glass'"]),
        (lambda: optics.refract(np.zeros((4, 3)), N, np.ones(5), 1.5), ["refract", "broadcast", "d (4, 3)", "n1 (5,)"]),
        (lambda: optics.fresnel_dielectric(-0.1, 1.0, 1.5), ["cos_i", "[0, 1]", "-0.1"]),
        (lambda: optics.fresnel_dielectric(1.1, 1.0, 1.5), ["cos_i", "[0, 1]", "1.1"]),
        (lambda: optics.fresnel_dielectric(np.nan, 1.0, 1.5), ["cos_i", "nan"]),
        (lambda: optics.fresnel_dielectric([0.5, 2.0], 1.0, 1.5), ["cos_i", "2.0", "index (1,)"]),
        (lambda: optics.fresnel_dielectric(0.5, 0.0, 1.5), ["n1", "positive finite"]),
        (lambda: optics.fresnel_dielectric(np.ones(3), np.ones(2), 1.5), ["fresnel_dielectric", "cos_i (3,)", "n1 (2,)"]),
        (lambda: optics.fresnel_dielectric_sp(1.5, 1.0, 1.5), ["cos_i", "[0, 1]", "1.5"]),
        (lambda: optics.fresnel_dielectric_sp(0.5, 1.0, np.inf), ["n2", "inf"]),
        (lambda: optics.schlick(-1.0, 1.0, 1.5), ["cos_i", "[0, 1]"]),
        (lambda: optics.schlick(0.5, 1.0, -2.0), ["n2", "positive finite", "-2.0"]),
        (lambda: optics.schlick(np.ones(3), 1.0, np.ones(2)), ["schlick", "cos_i (3,)", "n2 (2,)"]),
        (lambda: optics.critical_angle(-1.0, 1.0), ["n1", "positive finite", "-1.0"]),
        (lambda: optics.critical_angle(np.ones(2), np.ones(3)), ["critical_angle", "n1 (2,)", "n2 (3,)"]),
    ],
)
def test_bad_input_raises_value_error_naming_the_argument(call, words):
    with pytest.raises(ValueError) as info:
        call()
    message = str(info.value)
    for word in words:
        assert word in message, (word, message)


# --------------------------------------------------------------------------
# The demo
# --------------------------------------------------------------------------


def test_demo_prints_the_table(capsys):
    from rtref.cli import optics_table as optics_demo

    assert optics_demo.main([]) == 0
    out = capsys.readouterr().out
    assert "28.1255" in out  # 45 degrees into glass
    assert "41.810315" in out  # where TIR begins, glass into air
    assert "No total internal reflection" in out
    assert "nan" not in out.lower()


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_no_interface_reflects_nothing_even_at_tiny_cosines(dtype):
    # (eta c1)^2 underflows for c1 below about 1e-160 (1e-23 in float32); with n1 = n2 there
    # is still no interface: R = 0 and T = d.
    tiny = np.array([1e-200 if dtype == np.float64 else 1e-30, 1e-3, 1.0], dtype=dtype)
    np.testing.assert_array_equal(optics.fresnel_dielectric(tiny, 1.3, 1.3), 0)
