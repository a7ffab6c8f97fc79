"""The tracer's fast paths give the numbers of the plain formulas they stand for, bit for bit."""

import numpy as np
import pytest

from rtref.shapes.planar import intersect_plane
from rtref.shapes.sphere import intersect_sphere, sphere_roots


def plain_sphere_roots(origin, direction, center, radius):
    """The formulas of :func:`rtref.shapes.sphere.sphere_roots`'s notes, as plain expressions."""
    (ox, oy, oz), (dx, dy, dz) = origin.T, direction.T
    (cx, cy, cz), r2 = center, radius ** 2
    fx, fy, fz = ox - cx, oy - cy, oz - cz
    b = fx * dx + fy * dy + fz * dz
    hx, hy, hz = fx - b * dx, fy - b * dy, fz - b * dz
    delta = r2 - (hx * hx + hy * hy + hz * hz)
    q = -b - np.copysign(np.sqrt(np.maximum(delta, 0)), b)
    c = (fx * fx + fy * fy + fz * fz) - r2
    with np.errstate(divide="ignore", invalid="ignore"):
        other = c / q
    return np.fmin(q, other), np.fmax(q, other), delta


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_sphere_roots_and_intersection_are_the_plain_formulas_bit_for_bit(dtype):
    rng = np.random.default_rng(7)
    n = 4000
    origin = (rng.normal(size=(n, 3)) * 5).astype(dtype)
    direction = rng.normal(size=(n, 3))
    direction = (direction / np.linalg.norm(direction, axis=1, keepdims=True)).astype(dtype)
    center, radius = np.asarray([0.5, -1.0, 2.0], dtype), dtype(1.5)
    # rays that start on the sphere, tangent rays and rays through its centre: the hard cases
    on = center + radius * direction[:100]
    origin[:100] = on
    origin[100:200] = center - 4 * direction[100:200]
    tangent = np.cross(direction[200:300], rng.normal(size=(100, 3))).astype(dtype)
    origin[200:300] = center + radius * tangent / np.linalg.norm(tangent, axis=1, keepdims=True) - 3 * direction[200:300]
    for layout in (np.ascontiguousarray, np.asfortranarray):
        got = sphere_roots(layout(origin), layout(direction), center, radius)
        want = plain_sphere_roots(origin, direction, center, radius)
        for g, w in zip(got, want):
            assert g.dtype == dtype
            np.testing.assert_array_equal(g, w)
        t_near, t_far, delta = want
        t = np.where(t_near > 0, t_near, t_far)
        np.testing.assert_array_equal(intersect_sphere(layout(origin), layout(direction), center, radius),
                                      np.where((delta >= 0) & (t > 0), t, np.inf))
    assert np.isfinite(got[0]).sum() > n // 10        # some rays hit, so the roots were compared


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_plane_intersection_is_the_plain_formula_bit_for_bit(dtype):
    rng = np.random.default_rng(3)
    origin = (rng.normal(size=(3000, 3)) * 4).astype(dtype)
    direction = rng.normal(size=(3000, 3))
    direction[:50, 1] = 0                           # parallel to the plane: D.n = 0
    origin[50:100, 1] = 0.25                        # on the plane
    direction = (direction / np.linalg.norm(direction, axis=1, keepdims=True)).astype(dtype)
    point, normal = np.asarray([0.0, 0.25, 0.0], dtype), np.asarray([0.0, 1.0, 0.0], dtype)
    (ox, oy, oz), (dx, dy, dz) = origin.T, direction.T
    with np.errstate(divide="ignore", invalid="ignore"):
        t = ((point @ normal) - (ox * normal[0] + oy * normal[1] + oz * normal[2])) / (
            dx * normal[0] + dy * normal[1] + dz * normal[2])
    want = np.where(t > 0, t, np.inf)
    for layout in (np.ascontiguousarray, np.asfortranarray):
        got = intersect_plane(layout(origin), layout(direction), point, normal)
        assert got.dtype == dtype
        np.testing.assert_array_equal(got, want)
    assert 0 < np.isfinite(want).sum() < len(want)
