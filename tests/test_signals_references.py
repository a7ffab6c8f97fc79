"""The exact references of rtref.signals.references against independent numerical integrals.

Each reference is checked at a few points against a computation that shares none of its
algebra: the pattern sampled on a fine grid in each pixel, a fine midpoint grid over the
light, the lens rim traced ray by ray, a brute-force grid in (x, y, t) over a moving disk.
"""

import functools
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.integrate import quad

from rtref import samplers
from rtref.signals import patterns, references

# --------------------------------------------------------------------------- box-filtered pixel values


def brute_force(pattern, width, height, n=64):
    """The box-filtered image by an ``n x n`` regular grid per pixel (midpoint rule)."""
    xy, pixel = samplers.pixel_samples("regular", width, height, n * n)
    return samplers.accumulate(pixel, pattern(xy), width, height)


@pytest.mark.parametrize("f, angle", [(0.3, 0.0), (0.45, 0.7), (0.8, 2.0)])
def test_stripes_exact_average_matches_brute_force(f, angle):
    exact = references.stripes_pixel_average(9, 7, f, angle, phase=0.3)
    brute = brute_force(functools.partial(patterns.stripes, f=f, angle=angle, phase=0.3), 9, 7)
    assert np.abs(exact - brute).max() < 1e-3


@pytest.mark.parametrize("k, center", [(0.2, (7.3, 5.9)), (0.05, (0.0, 0.0)), (0.6, (8.0, 6.0))])
def test_zone_plate_exact_average_matches_a_fine_grid(k, center):
    exact = references.zone_plate_pixel_average(16, 12, k, center)
    brute = brute_force(functools.partial(patterns.zone_plate, k=k, center=center), 16, 12)
    assert exact.shape == (12, 16)
    assert np.abs(exact - brute).max() < 2e-3 * max(1.0, k / 0.2) ** 2


def test_halfplane_coverage_matches_brute_force():
    for normal, offset in [((0.3, -1.0), -3.0), ((-1.0, 0.4), -5.0), ((1.0, 1.0), 9.1)]:
        exact = references.halfplane_coverage(12, 9, normal, offset)
        brute = brute_force(functools.partial(patterns.halfplane, normal=normal, offset=offset), 12, 9)
        assert np.abs(exact - brute).max() < 2e-3


def test_halfplane_coverage_axis_aligned_is_exact():
    cover = references.halfplane_coverage(4, 2, (1.0, 0.0), 2.25)
    assert np.array_equal(cover, [[1, 1, 0.25, 0], [1, 1, 0.25, 0]])
    cover = references.halfplane_coverage(1, 3, (0.0, -2.0), -2.0)  # y >= 1
    assert np.array_equal(cover[:, 0], [0, 1, 1])


@given(angle=st.floats(0, 2 * np.pi), offset=st.floats(-10, 10))
def test_complementary_halfplanes_cover_each_pixel_once(angle, offset):
    n = (math.cos(angle), math.sin(angle))
    a = references.halfplane_coverage(6, 5, n, offset)
    b = references.halfplane_coverage(6, 5, (-n[0], -n[1]), -offset)
    assert np.all((a >= 0) & (a <= 1))
    assert np.allclose(a + b, 1, atol=1e-12)


def test_disk_coverage_matches_brute_force_and_sums_to_the_area():
    exact = references.disk_coverage(12, 9, (5.3, 4.1), 3.7)
    brute = brute_force(functools.partial(patterns.disk, center=(5.3, 4.1), radius=3.7), 12, 9)
    assert np.abs(exact - brute).max() < 3e-3
    assert math.isclose(exact.sum(), math.pi * 3.7**2, rel_tol=1e-12)


def test_polygon_coverage_matches_brute_force_and_sums_to_the_area():
    tri = np.array([(1.2, 0.5), (10.7, 3.3), (4.1, 8.6)])

    def inside(xy):
        sides = [(b[0] - a[0]) * (xy[:, 1] - a[1]) - (b[1] - a[1]) * (xy[:, 0] - a[0])
                 for a, b in zip(tri, np.roll(tri, -1, axis=0))]
        return np.all(np.array(sides) >= 0, axis=0).astype(float)

    for vertices in (tri, tri[::-1]):  # either orientation
        exact = references.polygon_coverage(vertices, 12, 9)
        assert math.isclose(exact.sum(), 34.415, rel_tol=1e-12)  # the shoelace area
    assert np.abs(exact - brute_force(inside, 12, 9)).max() < 2e-3


def test_polygon_coverage_of_a_concave_polygon_clipped_by_the_image():
    l_shape = [(-1, -1), (3, -1), (3, 1), (1, 1), (1, 3), (-1, 3)]  # an L, partly outside
    cover = references.polygon_coverage(l_shape, 3, 3)
    assert np.array_equal(cover, [[1, 1, 1], [1, 0, 0], [1, 0, 0]])


def test_comb_coverage_is_the_teeth_area():
    cover = references.comb_coverage(21, 10, 20, 1.01, 10)
    assert math.isclose(cover.sum(), 20 * 1.01 * 10 / 2, rel_tol=1e-12)
    brute = brute_force(functools.partial(patterns.comb, n_teeth=20, tooth_width=1.01, tooth_height=10), 21, 10, n=32)
    assert np.abs(cover - brute).max() < 0.02


# --------------------------------------------------------------------------- area lights


def grid_irradiance(p, normal, corner, edge_u, edge_v, n=400, visible=None):
    """``int cos(theta_r) cos(theta_l) / r^2 dA`` over the parallelogram ``corner + s u + t v``, midpoint rule."""
    s = (np.arange(n) + 0.5) / n
    q = corner + s[:, None, None] * edge_u + s[None, :, None] * edge_v        # (n, n, 3)
    light_normal = np.cross(edge_u, edge_v)
    area = np.linalg.norm(light_normal)
    light_normal = light_normal / area
    d = q - p
    r2 = (d * d).sum(-1)
    cos_r = (d @ normal) / np.sqrt(r2)
    cos_l = np.abs(d @ light_normal) / np.sqrt(r2)
    f = np.where(cos_r > 0, cos_r * cos_l / r2, 0.0)
    if visible is not None:
        f = f * visible(q)
    return f.mean() * area


@pytest.mark.parametrize("p", [(0.0, 0.0, 0.0), (0.7, 0.0, -0.4), (2.5, 0.0, 1.0)])
def test_lambert_polygon_is_the_integral_over_a_square_light(p):
    p = np.array(p)
    up = np.array([0.0, 1.0, 0.0])
    square = np.array([[-1, 2, -1], [1, 2, -1], [1, 2, 1], [-1, 2, 1]], dtype=float)
    exact = references.lambert_polygon(p, up, square)
    grid = grid_irradiance(p, up, square[0], square[1] - square[0], square[3] - square[0])
    assert exact == pytest.approx(grid, rel=1e-4)


def test_lambert_polygon_of_a_tilted_triangle_and_a_tilted_receiver():
    p = np.array([0.2, -0.1, 0.3])
    normal = np.array([0.3, 1.0, 0.2]) / np.linalg.norm([0.3, 1.0, 0.2])
    a, b, c = np.array([-0.5, 1.5, 0.0]), np.array([1.0, 2.0, -0.3]), np.array([0.2, 1.2, 1.1])
    exact = references.lambert_polygon(p, normal, np.stack([a, b, c]))
    # the triangle is half of the parallelogram a + s (b - a) + t (c - a), the half with s + t <= 1
    n = 800
    grid = grid_irradiance(p, normal, a, b - a, c - a, n=n,
                           visible=lambda q: (np.add.outer(np.arange(n), np.arange(n)) + 1 < n).astype(float))
    assert exact == pytest.approx(grid, rel=2e-3)
    reversed_ = references.lambert_polygon(p, normal, np.stack([c, b, a]))
    assert reversed_ == pytest.approx(exact, rel=1e-12)                 # either orientation


@pytest.mark.parametrize("x", [-1.5, -0.5, 0.0, 0.5, 1.5])
def test_penumbra_irradiance_is_the_integral_of_what_passes_the_edge(x):
    p = np.array([x, 0.0, 0.3])
    up = np.array([0.0, 1.0, 0.0])

    def passes_the_edge(q):  # the segment p -> q crosses height 1 at x >= 0 (the occluder is x < 0)
        t = 1.0 / q[..., 1]
        return (p[0] + t * (q[..., 0] - p[0]) >= 0).astype(float)

    corner, u, v = np.array([-1.0, 2.0, -1.0]), np.array([2.0, 0, 0]), np.array([0, 0, 2.0])
    seen, full = references.penumbra_irradiance(x, 0.3)
    assert float(full) == pytest.approx(grid_irradiance(p, up, corner, u, v), rel=1e-4)
    assert float(seen) == pytest.approx(grid_irradiance(p, up, corner, u, v, n=2000, visible=passes_the_edge),
                                        abs=2e-4)


def brute_moving_disk(x0, dx, y0, dy, center, radius, speed, shutter, n=120):
    """The coverage of the pixel ``[x0, x0+dx] x [y0, y0+dy]`` on a regular grid in x, y and t."""
    s = (np.arange(n) + 0.5) / n
    x, y, t = x0 + dx * s[:, None, None], y0 + dy * s[None, :, None], shutter[0] + (shutter[1] - shutter[0]) * s
    inside = (x - center[0] - speed * t) ** 2 + (y - center[1]) ** 2 <= radius**2
    return inside.mean()


@pytest.mark.parametrize("x0, y0", [(-0.55, 0.05), (-0.3, 0.3), (0.25, -0.2), (0.6, 0.1)])
def test_moving_disk_coverage_against_a_grid_in_x_y_and_t(x0, y0):
    center, radius, speed, shutter, px = (-0.5, 0.1), 0.3, 1.0, (0.0, 1.0), 0.1
    exact = references.moving_disk_coverage(x0, y0 + px, px, 1, 1, center, radius, speed, shutter,
                                            rows_per_pixel=256)[0, 0]
    assert exact == pytest.approx(brute_moving_disk(x0, px, y0, px, center, radius, speed, shutter), abs=3e-3)
    # the row formula integrated over y by adaptive quadrature instead of the midpoint rule
    row = quad(lambda y: float(references.moving_disk_row(x0, px, y, center, radius, speed, shutter)),
               y0, y0 + px, limit=200)[0] / px
    assert exact == pytest.approx(row, abs=1e-4)


def test_moving_disk_keeps_the_disks_area_for_every_shutter():
    for shutter in [(0.0, 0.25), (0.0, 1.0), (0.5, 0.7)]:
        image = references.moving_disk_coverage(-2.0, 1.0, 0.05, 80, 40, (-0.5, 0.1), 0.3, 1.0, shutter)
        assert image.sum() * 0.05**2 == pytest.approx(np.pi * 0.3**2, rel=1e-3)


def test_moving_disk_rejects_a_closed_shutter_and_no_motion():
    with pytest.raises(ValueError, match="shutter"):
        references.moving_disk_row(0.0, 1.0, 0.0, (0, 0), 1.0, 1.0, (0.5, 0.5))
    with pytest.raises(ValueError, match="speed"):
        references.moving_disk_row(0.0, 1.0, 0.0, (0, 0), 1.0, 0.0, (0.0, 1.0))


@pytest.mark.parametrize("depth", [2.0, 5.0, 12.0])
def test_circle_of_confusion_by_tracing_the_lens_rim(depth):
    aperture, focus = 0.25, 5.0
    point = np.array([0.0, 0.0, -depth])                 # on the axis of a camera looking down -z
    angles = np.linspace(0, 2 * np.pi, 16, endpoint=False)
    rim = aperture * np.stack([np.cos(angles), np.sin(angles), np.zeros_like(angles)], -1)
    # each ray from a rim point through the point meets the plane in focus z = -focus at:
    hits = rim + (point - rim) * (focus / depth)
    diameter = 2 * np.linalg.norm(hits[:, :2], axis=-1).max()
    assert references.circle_of_confusion(aperture, focus, depth) == pytest.approx(diameter, abs=1e-12)


@pytest.mark.parametrize("radius", [4.0, 10.0])
def test_measured_blur_radius_of_an_exact_disk_image(radius):
    image = references.disk_coverage(61, 61, (30.5, 30.5), radius)     # a blur disk, box-filtered
    # the moment is summed at the pixel centres: 0.3 % off at a radius of 4 pixels, 0.02 % at 10
    assert references.measured_blur_radius(image, 0.0) == pytest.approx(radius, rel=5e-3)
