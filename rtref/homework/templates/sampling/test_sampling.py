"""Visible tests of sampling.py: strata, pixels, reproducibility, and adaptive refinement.

Run them with ``python -m pytest`` in this folder. The grader checks the same properties,
compares your adaptive images with rtref's, and your renders with rtref's.
"""

import numpy as np
from hypothesis import Phase, given, settings
from hypothesis import strategies as st

import sampling as hw
from rtref.samplers import grid_shape

# hypothesis: examples per test; no "explain" phase, so that a failure is reported at once
SETTINGS = settings(max_examples=40, deadline=None, phases=[p for p in Phase if p != Phase.explain])


# --------------------------------------------------------------------------- jittered


@SETTINGS
@given(st.integers(1, 5), st.integers(1, 4), st.integers(1, 16), st.sampled_from([np.float64, np.float32]))
def test_jittered_one_sample_per_stratum_inside_its_pixel(width, height, spp, dtype):
    xy, pixel = hw.jittered(width, height, spp, np.random.default_rng(0), dtype=dtype)
    xy, pixel = np.asarray(xy), np.asarray(pixel)
    n = width * height * spp
    assert xy.shape == (n, 2) and pixel.shape == (n,) and xy.dtype == dtype
    np.testing.assert_array_equal(pixel, np.repeat(np.arange(width * height), spp))
    row, col = np.divmod(pixel, width)
    fx, fy = xy[:, 0] - col, xy[:, 1] - row  # position inside the pixel, in [0, 1)
    assert np.all((fx >= 0) & (fx < 1) & (fy >= 0) & (fy < 1)), "a sample is outside its pixel"
    ny, nx = grid_shape(spp)
    stratum = np.floor(fy * ny).astype(int) * nx + np.floor(fx * nx).astype(int)
    per_pixel = np.sort(stratum.reshape(width * height, spp), axis=1)
    assert np.all(per_pixel == np.arange(spp)), "not one sample per stratum in every pixel"


def test_jittered_is_reproducible_and_independent_of_the_bands():
    a, _ = hw.jittered(6, 5, 4, 7)
    b, _ = hw.jittered(6, 5, 4, 7)
    np.testing.assert_array_equal(a, b)
    top, pixel_top = hw.jittered(6, 5, 4, 7, rows=(0, 2))
    bottom, pixel_bottom = hw.jittered(6, 5, 4, 7, rows=(2, 5))
    np.testing.assert_array_equal(np.concatenate([top, bottom]), a)
    np.testing.assert_array_equal(np.concatenate([pixel_top, pixel_bottom]), np.repeat(np.arange(30), 4))
    c, _ = hw.jittered(6, 5, 4, 8)
    assert not np.array_equal(a, c), "another seed must give other samples"


def test_jittered_is_uniform_within_the_strata():
    xy, pixel = hw.jittered(40, 40, 4, np.random.default_rng(3))
    xy, pixel = np.asarray(xy), np.asarray(pixel)
    row, col = np.divmod(pixel, 40)
    u = (xy[:, 0] - col) * 2 % 1  # position inside the stratum, uniform in [0, 1)
    counts, _ = np.histogram(u, bins=10, range=(0, 1))
    assert counts.min() > 0.8 * len(u) / 10 and counts.max() < 1.2 * len(u) / 10


# --------------------------------------------------------------------------- adaptive


def counting(trace):
    """A trace function that records every position it is asked for."""
    seen = []

    def wrapped(xy):
        seen.extend(map(tuple, np.asarray(xy)))
        return trace(np.asarray(xy))

    return wrapped, seen


def test_adaptive_flat_image():
    trace, seen = counting(lambda xy: np.full((len(xy), 3), 0.25))
    image, spp = hw.adaptive_sample(trace, 4, 3, 0.1, 2)
    np.testing.assert_allclose(image, 0.25)
    assert len(seen) == len(set(seen)), "a position was traced twice"
    assert len(seen) == 5 * 4 + 4 * 3 and int(np.sum(spp)) == len(seen)


def test_adaptive_reconstruction_is_exact_for_cubics():
    def cubic(xy):
        x, y = xy[:, 0], xy[:, 1]
        return np.stack([x ** 3 - 2 * x * y, y ** 2, 0 * x + 1], axis=1)

    image, _ = hw.adaptive_sample(cubic, 3, 2, 1e9, 0)  # one level: no subdivision
    col, row = np.meshgrid(np.arange(3), np.arange(2))
    # the mean of x^3 - 2xy over [j, j+1) x [i, i+1), exactly
    mean_x3 = ((col + 1) ** 4 - col ** 4) / 4
    mean_xy = (col + 0.5) * (row + 0.5)
    np.testing.assert_allclose(image[..., 0], mean_x3 - 2 * mean_xy, atol=1e-9)
    np.testing.assert_allclose(image[..., 1], ((row + 1) ** 3 - row ** 3) / 3, atol=1e-9)


def test_adaptive_refines_at_an_edge_only():
    edge = lambda xy: np.where(xy[:, :1] < 2.3, 0.0, 1.0) * np.ones((1, 3))  # noqa: E731
    image, spp = hw.adaptive_sample(edge, 5, 2, 0.1, 3)
    spp = np.asarray(spp)
    assert np.all(spp[:, 2] > spp[:, 0]) and np.all(spp[:, 2] > spp[:, 4]), "refine at the edge"
    np.testing.assert_allclose(image[:, 0], 0.0)
    np.testing.assert_allclose(image[:, 4], 1.0)
    assert np.all(np.abs(image[:, 2, 0] - 0.7) < 0.1)  # 70 % of the pixel is bright
