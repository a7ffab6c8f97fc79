"""Property tests of :mod:`rtref.util.vecmath`: dot, norm, normalize, cross, orthonormal_basis."""

from __future__ import annotations


import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from rtref.util.vecmath import as_vectors, cross, dot, norm, normalize, orthonormal_basis

from tests.numerics import DTYPES, eps, strict_fp


# Coordinates in [-1e3, 1e3], tiny ones flushed to 0 so that no product underflows (in float32 either).
coordinates = st.floats(-1e3, 1e3).map(lambda x: x if abs(x) >= 1e-6 else 0.0)
vectors = st.tuples(coordinates, coordinates, coordinates).map(np.array)


@st.composite
def vector_batches(draw, min_length=0.0):
    """(m, 3) arrays of one dtype, each row at least ``min_length`` long."""
    dtype = draw(st.sampled_from(DTYPES))
    rows = draw(st.lists(vectors.filter(lambda v: float(norm(v)) >= min_length), min_size=1, max_size=6))
    return np.array(rows).astype(dtype)


@st.composite
def vector_pairs(draw):
    """Two (m, 3) arrays of the same shape and dtype."""
    dtype = draw(st.sampled_from(DTYPES))
    rows = draw(st.lists(st.tuples(vectors, vectors), min_size=1, max_size=6))
    a, b = (np.array(x).astype(dtype) for x in zip(*rows))
    return a, b


@st.composite
def unit_batches(draw):
    """(m, 3) unit vectors of one dtype, including the axes and the troublesome -z."""
    v = draw(vector_batches(min_length=1e-3))
    axes = np.array([[0.0, 0.0, -1.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, -1.0, 0.0]], v.dtype)
    pick = draw(st.lists(st.integers(0, len(axes) - 1), max_size=2))
    return np.concatenate([normalize(v), axes[pick]])


@given(vector_pairs())
@strict_fp
def test_dot_and_norm(pair):
    a, b = pair
    dtype = a.dtype
    assert dot(a, b).dtype == dtype and dot(a, b).shape == a.shape[:-1]
    expected = np.sum(a.astype(np.float64) * b, axis=-1)
    scale = np.sum(np.abs(a.astype(np.float64) * b), axis=-1)
    assert np.all(np.abs(dot(a, b) - expected) <= 4 * eps(dtype) * scale)
    assert np.allclose(norm(a) ** 2, dot(a, a), rtol=8 * eps(a.dtype), atol=0)
    assert np.all(norm(a) >= 0)


@given(vector_batches())
@strict_fp
def test_normalize(v):
    u = normalize(v)
    assert u.dtype == v.dtype and u.shape == v.shape
    long_enough = norm(v) > 1e-3
    assert np.all(np.abs(norm(u[long_enough]) - 1) <= 4 * eps(v.dtype))
    # the same direction: parallel (cross product 0) and not reversed
    assert np.all(np.abs(cross(u, v)[long_enough]) <= 8 * eps(v.dtype) * norm(v)[long_enough, None])
    assert np.all(dot(u, v)[long_enough] > 0)


@pytest.mark.parametrize("dtype", DTYPES)
@strict_fp
def test_normalize_keeps_zero_vectors_zero(dtype):
    v = np.array([[0.0, 0.0, 0.0], [0.0, 3.0, 4.0]], dtype)
    u = normalize(v)
    assert u.dtype == dtype
    assert np.array_equal(u[0], [0.0, 0.0, 0.0]) and not np.isnan(u).any()
    assert np.allclose(u[1], [0.0, 0.6, 0.8], rtol=0, atol=eps(dtype))


@given(vector_pairs())
@strict_fp
def test_cross(pair):
    a, b = pair
    c = cross(a, b)
    dtype = a.dtype
    assert c.dtype == dtype and c.shape == a.shape
    scale = norm(a.astype(np.float64)) * norm(b.astype(np.float64))
    assert np.all(np.abs(c - np.cross(a.astype(np.float64), b)) <= 4 * eps(dtype) * scale[:, None])
    assert np.array_equal(cross(b, a), -c)  # anti-commutative, exactly
    # orthogonal to both factors
    assert np.all(np.abs(dot(c, a)) <= 8 * eps(dtype) * scale * norm(a))
    assert np.all(np.abs(dot(c, b)) <= 8 * eps(dtype) * scale * norm(b))


@given(unit_batches())
@strict_fp
def test_orthonormal_basis_is_right_handed_and_orthonormal(n):
    u, v = orthonormal_basis(n)
    tol = 16 * eps(n.dtype)
    assert u.dtype == n.dtype and v.dtype == n.dtype
    for a in (u, v):
        assert np.all(np.abs(norm(a) - 1) <= tol)
        assert np.all(np.abs(dot(a, n)) <= tol)
    assert np.all(np.abs(dot(u, v)) <= tol)
    assert np.all(np.abs(cross(u, v) - n) <= tol)  # (u, v, n) is right-handed


@pytest.mark.parametrize("dtype", DTYPES)
@strict_fp
def test_orthonormal_basis_near_minus_z(dtype):
    """The construction divides by 1 + |z|, never by something near 0."""
    n = normalize(np.array([[0.0, 0.0, -1.0], [1e-20, 0.0, -1.0], [-1e-7, 1e-7, -1.0], [0.0, 0.0, -0.0]], dtype))
    n[3] = [0.0, 0.0, 1.0]
    u, v = orthonormal_basis(n)
    assert np.all(np.isfinite(u)) and np.all(np.isfinite(v))
    assert np.all(np.abs(cross(u, v) - n) <= 16 * eps(dtype))


def test_as_vectors():
    assert as_vectors([1, 2, 3]).dtype == np.float64
    assert as_vectors(np.zeros((2, 3), np.float32)).dtype == np.float32
    assert as_vectors(np.zeros(3, np.float16)).dtype == np.float64
    assert as_vectors(np.zeros(3, np.float32), dtype=np.float64).dtype == np.float64
    with pytest.raises(ValueError, match=r"d: expected an array of shape \(\.\.\., 3\), got shape \(2, 4\)"):
        as_vectors(np.zeros((2, 4)), "d")
    with pytest.raises(ValueError, match=r"v: .*got shape \(\)"):
        as_vectors(1.0)
