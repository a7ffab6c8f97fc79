"""Tests of rtref.samplers: sample patterns, chunking, adaptive supersampling, the box filter."""

import functools

import numpy as np
import pytest

from rtref import samplers
from rtref.signals import demos, metrics, patterns, references

W, H = 7, 5


def in_own_pixel(xy, pixel, width):
    row, col = np.divmod(pixel, width)
    return np.all((xy[:, 0] >= col) & (xy[:, 0] < col + 1) & (xy[:, 1] >= row) & (xy[:, 1] < row + 1))


# --------------------------------------------------------------------------- pixel samples


@pytest.mark.parametrize("sampler, spp", [("center", 1), ("regular", 9), ("random", 5), ("jittered", 8)])
@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_counts_dtype_and_positions_within_their_pixels(sampler, spp, dtype):
    xy, pixel = samplers.pixel_samples(sampler, W, H, spp, rng=3, dtype=dtype)
    assert xy.shape == (W * H * spp, 2) and xy.dtype == dtype
    assert pixel.dtype == np.int64
    assert np.array_equal(np.bincount(pixel, minlength=W * H), np.full(W * H, spp))
    assert np.all(np.diff(pixel) >= 0)  # pixel by pixel, row-major
    assert in_own_pixel(xy, pixel, W)


def test_center_is_the_pixel_centre_and_takes_one_sample():
    xy, pixel = samplers.pixel_samples("center", W, H, 1)
    row, col = np.divmod(pixel, W)
    assert np.array_equal(xy, np.stack([col + 0.5, row + 0.5], axis=-1))
    with pytest.raises(ValueError, match="spp"):
        samplers.pixel_samples("center", W, H, 4)


def test_regular_is_the_sub_cell_centres():
    xy, pixel = samplers.pixel_samples("regular", W, H, 16)
    row, col = np.divmod(pixel, W)
    sub = np.stack([(xy[:, 0] - col) * 4 - 0.5, (xy[:, 1] - row) * 4 - 0.5], axis=-1)
    assert np.allclose(sub, np.round(sub), atol=1e-12)  # on the centres of the 4 x 4 sub-cells
    cells = np.round(sub).astype(int)
    per_pixel = (cells[:, 1] * 4 + cells[:, 0]).reshape(W * H, 16)
    assert np.array_equal(np.sort(per_pixel, axis=1), np.tile(np.arange(16), (W * H, 1)))
    with pytest.raises(ValueError, match="square"):
        samplers.pixel_samples("regular", W, H, 8)


@pytest.mark.parametrize("spp", [16, 8, 1, 7])
def test_jittered_has_exactly_one_sample_per_stratum(spp):
    ny, nx = samplers.grid_shape(spp)
    xy, pixel = samplers.pixel_samples("jittered", W, H, spp, rng=11)
    row, col = np.divmod(pixel, W)
    a = np.floor((xy[:, 1] - row) * ny).astype(int)
    b = np.floor((xy[:, 0] - col) * nx).astype(int)
    strata = (a * nx + b).reshape(W * H, spp)
    assert np.array_equal(np.sort(strata, axis=1), np.tile(np.arange(spp), (W * H, 1)))


def test_grid_shape_is_the_most_square_factorisation():
    assert samplers.grid_shape(16) == (4, 4)
    assert samplers.grid_shape(12) == (3, 4)
    assert samplers.grid_shape(2) == (1, 2)


def test_random_is_not_stratified():
    xy, pixel = samplers.pixel_samples("random", 40, 40, 4, rng=0)
    row, col = np.divmod(pixel, 40)
    quadrant = (np.floor((xy[:, 1] - row) * 2) * 2 + np.floor((xy[:, 0] - col) * 2)).reshape(-1, 4)
    distinct = np.array([len(set(q)) for q in quadrant[:200]])
    assert np.any(distinct < 4)  # some pixel has two samples in one quadrant


@pytest.mark.parametrize("sampler", ["random", "jittered"])
def test_same_seed_same_samples_and_chunking_does_not_matter(sampler):
    whole, pixel = samplers.pixel_samples(sampler, W, H, 4, rng=42)
    again, _ = samplers.pixel_samples(sampler, W, H, 4, rng=42)
    assert np.array_equal(whole, again)
    other, _ = samplers.pixel_samples(sampler, W, H, 4, rng=43)
    assert not np.allclose(whole, other)
    bands = [(0, 2), (2, 3), (3, H)]
    parts = [samplers.pixel_samples(sampler, W, H, 4, rng=42, rows=band) for band in bands]
    assert np.array_equal(np.concatenate([p[0] for p in parts]), whole)
    assert np.array_equal(np.concatenate([p[1] for p in parts]), pixel)


def test_a_generator_is_reproducible_for_a_given_call():
    a, _ = samplers.pixel_samples("jittered", W, H, 4, rng=np.random.default_rng(5), rows=(1, 3))
    b, _ = samplers.pixel_samples("jittered", W, H, 4, rng=np.random.default_rng(5), rows=(1, 3))
    assert np.array_equal(a, b)


def test_chunk_rng_is_a_pure_function_of_seed_row_and_stream():
    draw = lambda *args: samplers.chunk_rng(*args).random(4)  # noqa: E731
    assert np.array_equal(draw(1, 3), draw(1, 3))
    assert not np.allclose(draw(1, 3), draw(1, 4))
    assert not np.allclose(draw(1, 3), draw(2, 3))
    assert not np.allclose(draw(1, 3, "pixel"), draw(1, 3, "lens"))


def test_invalid_arguments_are_named():
    with pytest.raises(ValueError, match="sampler"):
        samplers.pixel_samples("poisson", W, H, 1)
    with pytest.raises(ValueError, match="rng"):
        samplers.pixel_samples("random", W, H, 1)
    with pytest.raises(ValueError, match="rows"):
        samplers.pixel_samples("center", W, H, 1, rows=(3, 9))
    with pytest.raises(ValueError, match="chooses its positions as it traces"):
        samplers.pixel_samples("adaptive", W, H, 1)


# --------------------------------------------------------------------------- samples for distributed effects


def test_stratified_unit_square_one_sample_per_stratum_in_random_order():
    u = samplers.stratified_unit_square(16, 500, np.random.default_rng(0))
    assert u.shape == (8000, 2) and np.all((u >= 0) & (u < 1))
    strata = (np.floor(u[:, 1] * 4) * 4 + np.floor(u[:, 0] * 4)).astype(int).reshape(500, 16)
    assert np.array_equal(np.sort(strata, axis=1), np.tile(np.arange(16), (500, 1)))
    # decorrelated from the pixel sample index: each index visits every stratum about equally
    for s in (0, 7):
        counts = np.bincount(strata[:, s], minlength=16)
        assert counts.min() > 10 and counts.max() < 60


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_disk_samples_are_uniform_on_the_unit_disk(dtype):
    d = samplers.disk_samples(16, 2000, np.random.default_rng(1), dtype=dtype)
    assert d.dtype == dtype
    r2 = np.sum(d.astype(np.float64) ** 2, axis=1)
    assert np.all(r2 <= 1 + 1e-6)
    assert abs(r2.mean() - 0.5) < 0.01  # E[r^2] = 1/2 for the uniform disk
    assert np.allclose(d.mean(axis=0), 0, atol=0.01)


# --------------------------------------------------------------------------- box filter


def test_accumulate_is_the_mean_per_pixel():
    rng = np.random.default_rng(2)
    pixel = rng.integers(0, W * H - 1, 300)  # the last pixel gets no sample
    values = rng.random((300, 3))
    image = samplers.accumulate(pixel, values, W, H)
    assert image.shape == (H, W, 3)
    for p in (0, 5, 17):
        assert np.allclose(image.reshape(-1, 3)[p], values[pixel == p].mean(axis=0))
    assert np.all(image[-1, -1] == 0)
    weights = rng.random(300)
    weighted = samplers.accumulate(pixel, values, W, H, weights=weights)
    sel = pixel == 5
    assert np.allclose(weighted.reshape(-1, 3)[5], (weights[sel, None] * values[sel]).sum(0) / weights[sel].sum())


def test_accumulate_keeps_float32_and_takes_a_band():
    xy, pixel = samplers.pixel_samples("regular", W, H, 4, rows=(2, 4))
    image = samplers.accumulate(pixel, xy.astype(np.float32), W, H, rows=(2, 4))
    assert image.shape == (2, W, 2) and image.dtype == np.float32
    assert np.allclose(image[0, 0], [0.5, 2.5])


# --------------------------------------------------------------------------- adaptive supersampling


class Recorder:
    """A trace callback that records every batch of positions it is given."""

    def __init__(self, pattern):
        self.pattern = pattern
        self.calls = []

    def __call__(self, xy):
        self.calls.append(np.array(xy))
        v = self.pattern(xy)
        return np.stack([v, v, v], axis=-1)

    @property
    def positions(self):
        return np.concatenate(self.calls)


def flat(xy):
    return np.full(len(xy), 0.25)


EDGE_NORMAL, EDGE_OFFSET = (1.0, -0.37), 1.0 * 8 - 0.37 * 6 + 0.123  # through about the image centre
edge_pattern = functools.partial(patterns.halfplane, normal=EDGE_NORMAL, offset=EDGE_OFFSET)


def test_adaptive_flat_image_costs_corners_plus_centres_in_one_call():
    trace = Recorder(flat)
    image, spp = samplers.adaptive_sample(trace, 16, 12, threshold=0.01, max_level=4)
    assert len(trace.calls) == 1
    assert len(trace.positions) == 17 * 13 + 16 * 12
    assert spp.sum() == len(trace.positions) and spp.dtype == np.int64
    assert np.all(spp[:-1, :-1] == 2) and spp[-1, -1] == 5
    assert image.shape == (12, 16, 3) and np.allclose(image, 0.25)


def test_adaptive_reconstruction_rule_by_hand():
    # level 0 only: corners / 12 + 2/3 centre averages x^2 + y^3 exactly over each pixel
    image, _ = samplers.adaptive_sample(lambda xy: xy[:, 0] ** 2 + xy[:, 1] ** 3, 3, 2, threshold=0.0, max_level=0)
    j, i = np.arange(3)[None, :], np.arange(2)[:, None]
    assert np.allclose(image, (j**2 + j + 1 / 3) + ((i + 1) ** 4 - i**4) / 4)
    # one pixel, the edge x = 0.3: each left leaf sees corners 1, 1, 0, 0 and centre 1,
    # 2/12 + 2/3 = 5/6, area 1/4; the right leaves see nothing: 5/12.
    # Traced: 5 at level 0, then 4 edge midpoints and 4 centres.
    trace = Recorder(lambda xy: (xy[:, 0] < 0.3).astype(float))
    image, spp = samplers.adaptive_sample(trace, 1, 1, threshold=0.1, max_level=1)
    assert np.allclose(image, 5 / 12) and spp[0, 0] == 13 == len(trace.positions)


@pytest.mark.parametrize("jitter", [False, True])
def test_adaptive_never_traces_a_position_twice(jitter):
    trace = Recorder(edge_pattern)
    _, spp = samplers.adaptive_sample(trace, 16, 12, threshold=0.1, max_level=4, rng=9, jitter=jitter)
    xy = trace.positions
    assert len(np.unique(xy, axis=0)) == len(xy)
    assert spp.sum() == len(xy)
    assert len(trace.calls) == 5  # one call per level


def test_adaptive_subdivides_only_near_the_edge():
    trace = Recorder(edge_pattern)
    _, spp = samplers.adaptive_sample(trace, 16, 12, threshold=0.1, max_level=3)
    refined = np.concatenate(trace.calls[1:])
    distance = (refined @ np.array(EDGE_NORMAL) - EDGE_OFFSET) / np.hypot(*EDGE_NORMAL)
    assert len(refined) > 0 and np.all(np.abs(distance) <= np.sqrt(2))
    coverage = references.halfplane_coverage(16, 12, EDGE_NORMAL, EDGE_OFFSET)
    crossed = (coverage > 0) & (coverage < 1)
    assert spp[crossed].min() > 5 and spp[~crossed].max() <= 5 + 4  # a neighbour may own shared edge points


def test_adaptive_converges_to_the_exact_coverage():
    exact = references.halfplane_coverage(16, 12, EDGE_NORMAL, EDGE_OFFSET)
    errors = []
    for level in (0, 1, 2, 3, 4, 5):
        image, _ = samplers.adaptive_sample(edge_pattern, 16, 12, threshold=0.1, max_level=level)
        errors.append(np.abs(image - exact).max())
    assert np.all(np.diff(errors) < 0)
    assert errors[-1] < 0.03


def test_adaptive_beats_a_4x4_grid_with_fewer_samples():
    exact = references.halfplane_coverage(32, 32, EDGE_NORMAL, EDGE_OFFSET)
    regular, _ = demos.render_pattern(edge_pattern, 32, 32, "regular", 16)
    adaptive, spp = demos.render_pattern(edge_pattern, 32, 32, "adaptive", threshold=0.1, max_level=2)
    assert metrics.rmse(adaptive, exact) <= metrics.rmse(regular, exact)
    assert spp.sum() < 0.25 * 16 * 32 * 32


def thin_lines(xy):
    """Horizontal lines 0.03 pixel thick at y = i + 0.30, between the samples of level 0."""
    f = xy[:, 1] % 1.0
    return ((f >= 0.30) & (f < 0.33)).astype(np.float64)


def test_jitter_and_min_level_find_what_the_plain_scheme_misses():
    plain, spp = samplers.adaptive_sample(thin_lines, 16, 16, threshold=0.1, max_level=3)
    assert np.all(plain == 0) and spp.sum() == 17 * 17 + 16 * 16
    forced, _ = samplers.adaptive_sample(thin_lines, 16, 16, threshold=0.1, max_level=3, min_level=3)
    assert np.all(forced > 0)
    jittered, _ = samplers.adaptive_sample(thin_lines, 16, 16, threshold=0.1, max_level=3, rng=1, jitter=True)
    assert np.count_nonzero(jittered) >= 10


def test_adaptive_jitter_does_not_depend_on_chunking():
    whole, _ = samplers.adaptive_sample(edge_pattern, 16, 12, 0.1, 3, rng=4, jitter=True)
    bands = [samplers.adaptive_sample(edge_pattern, 16, 12, 0.1, 3, rng=4, jitter=True, rows=r)[0]
             for r in [(0, 5), (5, 6), (6, 12)]]
    assert np.array_equal(np.concatenate(bands), whole)


def test_adaptive_band_and_float32():
    def trace(xy):
        assert xy.dtype == np.float32
        return np.stack([edge_pattern(xy)] * 3, axis=-1).astype(np.float32)

    image, spp = samplers.adaptive_sample(trace, 16, 12, 0.1, 2, rows=(3, 7), dtype=np.float32)
    assert image.shape == (4, 16, 3) and image.dtype == np.float32 and spp.shape == (4, 16)
    whole, _ = samplers.adaptive_sample(edge_pattern, 16, 12, 0.1, 2)
    assert np.allclose(image[..., 0], whole[3:7], atol=1e-6)


def test_adaptive_argument_errors():
    with pytest.raises(ValueError, match="rng"):
        samplers.adaptive_sample(flat, 4, 4, 0.1, 2, jitter=True)
    with pytest.raises(ValueError, match="min_level"):
        samplers.adaptive_sample(flat, 4, 4, 0.1, 2, min_level=3)
