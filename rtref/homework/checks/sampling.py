"""Checks of assignment 4: jittered and adaptive_sample, against rtref.samplers and exact results.

Jittered samples are checked for their structure (one per stratum, inside the pixel, the
order of the samples and pixels), their statistics (uniform within the strata) and their
reproducibility (a seed gives the same samples, whatever the bands of rows). The adaptive
sampler is deterministic: its images and sample counts are compared with rtref's on
images with edges, and checked exactly on flat images and cubic polynomials.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import strategies as st

from rtref import samplers as ref
from rtref.homework.checks import CheckList, fail, fmt
from rtref.homework.checks.render import compare_render

CHECKS = CheckList()


def call_jittered(hw, width, height, spp, rng, rows=None, dtype=np.float64):
    out = hw.jittered(width, height, spp, rng, rows=rows, dtype=dtype)
    xy, pixel = out
    return np.asarray(xy), np.asarray(pixel)


def jitter_text(width, height, spp, rng="rng", rows=None, dtype=np.float64):
    extra = "" if rows is None else f", rows={tuple(rows)}"
    return f"jittered(width={width}, height={height}, spp={spp}, rng={rng}{extra}, dtype={np.dtype(dtype).name})"


@CHECKS.add("jittered.strata", "jittered: one sample per stratum, inside its pixel, in order", "jittered", 3)
def jittered_strata(hw, ctx):
    @ctx.given(st.integers(1, 6), st.integers(1, 4), st.integers(1, 16), st.sampled_from([np.float64, np.float32]),
               st.integers(0, 2**31))
    def prop(width, height, spp, dtype, seed):
        example = jitter_text(width, height, spp, f"np.random.default_rng({seed})", None, dtype)
        xy, pixel = call_jittered(hw, width, height, spp, np.random.default_rng(seed), None, dtype)
        n = width * height * spp
        if xy.shape != (n, 2) or pixel.shape != (n,):
            fail(f"expected xy of shape {(n, 2)} and pixel of shape {(n,)}, got {xy.shape} and {pixel.shape}", example)
        if xy.dtype != dtype:
            fail(f"xy is {xy.dtype}, expected {np.dtype(dtype)} (the dtype argument)", example)
        expected_pixel = np.repeat(np.arange(width * height), spp)
        if not np.array_equal(pixel, expected_pixel):
            fail(f"pixel is {fmt(pixel[:12])}...; the samples come pixel by pixel in row-major order, the spp "
                 f"samples of a pixel next to each other: {fmt(expected_pixel[:12])}...", example)
        row, col = np.divmod(expected_pixel, width)
        fx = xy[:, 0].astype(np.float64) - col
        fy = xy[:, 1].astype(np.float64) - row
        outside = np.flatnonzero(~((fx >= 0) & (fx < 1) & (fy >= 0) & (fy < 1)))
        if len(outside):
            k = int(outside[0])
            fail(f"sample {k % spp} of pixel (row {row[k]}, col {col[k]}) is at {fmt(xy[k])}, outside the pixel "
                 f"[{col[k]}, {col[k] + 1}) x [{row[k]}, {row[k] + 1})" +
                 (" (in float32, clamp below j + 1 with np.nextafter)" if dtype == np.float32 else ""), example)
        ny, nx = ref.grid_shape(spp)
        stratum = (np.minimum(np.floor(fy * ny), ny - 1) * nx + np.minimum(np.floor(fx * nx), nx - 1)).astype(int)
        per_pixel = stratum.reshape(width * height, spp)
        not_filled = np.flatnonzero((np.sort(per_pixel, axis=1) != np.arange(spp)).any(axis=1))
        if len(not_filled):
            p = int(not_filled[0])
            got = per_pixel[p]
            missing = sorted(set(range(spp)) - set(got.tolist()))
            fail(f"pixel {p} has its {spp} samples in the strata {fmt(got)} of the {ny} x {nx} grid "
                 f"(grid_shape({spp})); every stratum must hold exactly one (empty: {fmt(np.array(missing))})",
                 example)
        out_of_order = np.flatnonzero((per_pixel != np.arange(spp)).any(axis=1))
        if len(out_of_order):
            p = int(out_of_order[0])
            fail(f"pixel {p}: sample s must lie in stratum s = a * nx + b, (a, b) = divmod(s, nx); "
                 f"the strata of its samples are {fmt(per_pixel[p])}", example)

    prop()


@CHECKS.add("jittered.uniform", "jittered: uniform within the strata, independent in x and y", "jittered", 1)
def jittered_uniform(hw, ctx):
    from scipy import stats

    xy, pixel = call_jittered(hw, 40, 40, 4, np.random.default_rng(3))
    row, col = np.divmod(np.repeat(np.arange(1600), 4), 40)
    u = ((xy[:, 0] - col) * 2) % 1
    v = ((xy[:, 1] - row) * 2) % 1
    example = jitter_text(40, 40, 4, "np.random.default_rng(3)")
    if np.ptp(u) < 1e-9 or np.ptp(v) < 1e-9:
        fail(f"every sample sits at the same place in its stratum (u = {fmt(u[0])}, v = {fmt(v[0])}): that is a "
             "regular grid, not jittering; draw each position uniformly within its stratum", example)
    for name, values in (("x", u), ("y", v)):
        p = stats.kstest(values, "uniform").pvalue
        if p < 1e-4:
            fail(f"the {name} positions within the strata are not uniform on [0, 1) (Kolmogorov-Smirnov p = {p:.2g} "
                 f"over {len(values)} samples)", example)
    r = float(np.corrcoef(u, v)[0, 1])
    if abs(r) > 0.1:
        fail(f"x and y within the strata are correlated (r = {r:.3f}): draw them independently", example)


@CHECKS.add("jittered.seed", "jittered: a seed gives the same samples, whatever the bands", "jittered", 1)
def jittered_seed(hw, ctx):
    a, _ = call_jittered(hw, 6, 5, 4, 7)
    b, _ = call_jittered(hw, 6, 5, 4, 7)
    if not np.array_equal(a, b):
        fail("two calls with the seed 7 gave different samples: with an integer seed, draw from generators "
             "made from it (rtref.samplers.chunk_rng(seed, row))", jitter_text(6, 5, 4, 7))
    c, _ = call_jittered(hw, 6, 5, 4, 8)
    if np.array_equal(a, c):
        fail("the seeds 7 and 8 gave the same samples", jitter_text(6, 5, 4, 8))
    top, pixel_top = call_jittered(hw, 6, 5, 4, 7, rows=(0, 2))
    bottom, pixel_bottom = call_jittered(hw, 6, 5, 4, 7, rows=(2, 5))
    if top.shape != (48, 2) or bottom.shape != (72, 2):
        fail(f"rows=(0, 2) and (2, 5) of a 6 x 5 image at 4 spp must give 48 and 72 samples, got "
             f"{len(top)} and {len(bottom)}", jitter_text(6, 5, 4, 7, (0, 2)))
    if not np.array_equal(np.concatenate([pixel_top, pixel_bottom]), np.repeat(np.arange(30), 4)):
        fail("pixel must hold the flat index row * width + col of the whole image, also for a band of rows",
             jitter_text(6, 5, 4, 7, (2, 5)))
    if not np.array_equal(np.concatenate([top, bottom]), a):
        fail("the bands rows=(0, 2) and rows=(2, 5) together gave other samples than the whole image: the "
             "renderer works in bands, so with an integer seed draw the numbers of row i from "
             "rtref.samplers.chunk_rng(seed, i)", jitter_text(6, 5, 4, 7, (2, 5)))


# --------------------------------------------------------------------------- adaptive


class Recorder:
    """A trace function that records the positions it is asked for."""

    def __init__(self, image):
        self.image = image
        self.positions = []

    def __call__(self, xy):
        xy = np.asarray(xy, dtype=np.float64)
        self.positions.extend(map(tuple, xy.reshape(-1, 2)))
        return self.image(xy)


def edge(angle, offset, low=0.0, high=1.0):
    """A half-plane: ``high`` where ``x cos a + y sin a > offset``, ``low`` elsewhere, in three channels."""
    c, s = math.cos(angle), math.sin(angle)

    def image(xy):
        value = np.where(xy[:, 0] * c + xy[:, 1] * s > offset, high, low)
        return np.stack([value, 0.5 * value, 0 * value + 0.25], axis=1)

    return image


def disk(cx, cy, r):
    def image(xy):
        inside = (xy[:, 0] - cx) ** 2 + (xy[:, 1] - cy) ** 2 < r * r
        return np.stack([inside * 1.0, 1 - inside * 0.7, 0 * inside + 0.5], axis=1)

    return image


def call_adaptive(hw, trace, width, height, threshold, max_level, min_level=0, rows=None):
    out = hw.adaptive_sample(trace, width, height, threshold, max_level, min_level=min_level, rows=rows)
    image, counts = out
    return np.asarray(image, dtype=np.float64), np.asarray(counts)


def adaptive_text(what, width, height, threshold, max_level, min_level=0, rows=None):
    extra = (f", min_level={min_level}" if min_level else "") + (f", rows={tuple(rows)}" if rows else "")
    return f"adaptive_sample({what}, width={width}, height={height}, threshold={fmt(threshold)}, " \
           f"max_level={max_level}{extra})"


@CHECKS.add("adaptive.flat", "adaptive_sample: a flat image; (W+1)(H+1) + WH positions, once",
            "adaptive_sample", 2)
def adaptive_flat(hw, ctx):
    for width, height, level in [(4, 3, 2), (1, 1, 0), (5, 2, 3)]:
        trace = Recorder(lambda xy: np.full((len(xy), 3), 0.25))
        example = adaptive_text("a flat image of 0.25", width, height, 0.1, level)
        image, counts = call_adaptive(hw, trace, width, height, 0.1, level)
        if image.shape != (height, width, 3):
            fail(f"the image has shape {image.shape}, expected {(height, width, 3)}", example)
        if not np.allclose(image, 0.25, atol=1e-12):
            fail(f"a flat image of 0.25 came out as {fmt(image[..., 0])}: the leaf weights (4 corners / 12 + "
                 "2/3 centre) sum to 1, and the leaves of a pixel weigh their areas 4^-level", example)
        traced = len(trace.positions)
        distinct = len(set(trace.positions))
        if distinct < traced:
            fail(f"{traced - distinct} of {traced} positions were traced more than once: corners shared by "
                 "neighbouring pixels (and sub-squares) must be traced once (remember what was traced)", example)
        expected = (width + 1) * (height + 1) + width * height
        if traced != expected:
            fail(f"a flat image needs the (W + 1)(H + 1) pixel corners and the W H centres, {expected} positions; "
                 f"{traced} were traced", example)
        if counts.shape != (height, width) or int(counts.sum()) != traced:
            fail(f"samples_per_pixel must have shape {(height, width)} and sum to the {traced} traced positions, "
                 f"got shape {counts.shape} and sum {int(np.sum(counts))}", example)
        reference = ref.adaptive_sample(lambda xy: np.full((len(xy), 3), 0.25), width, height, 0.1, level)[1]
        if not np.array_equal(counts, reference):
            fail(f"samples_per_pixel is {fmt(counts)}; a traced position belongs to the pixel it lies in, clamped "
                 f"into the image (the right and bottom edges to the last column and row): {fmt(reference)}",
                 example)


@CHECKS.add("adaptive.cubic", "adaptive_sample: leaves average cubic polynomials exactly", "adaptive_sample", 2)
def adaptive_cubic(hw, ctx):
    def cubic(xy):
        x, y = xy[:, 0], xy[:, 1]
        return np.stack([x ** 3 - 2 * x * y, y ** 2 + x, x * y * y], axis=1)

    col, row = np.meshgrid(np.arange(3), np.arange(2))
    exact = np.stack([((col + 1) ** 4 - col ** 4) / 4 - 2 * (col + 0.5) * (row + 0.5),
                      ((row + 1) ** 3 - row ** 3) / 3 + col + 0.5,
                      (col + 0.5) * ((row + 1) ** 3 - row ** 3) / 3], axis=-1)
    for threshold, level in [(1e9, 0), (0.0, 1), (0.0, 2)]:
        image, _ = call_adaptive(hw, cubic, 3, 2, threshold, level)
        example = adaptive_text("x^3 - 2xy, y^2 + x, x y^2", 3, 2, threshold, level)
        if image.shape != (2, 3, 3):
            fail(f"the image has shape {image.shape}, expected (2, 3, 3)", example)
        if not np.allclose(image, exact, atol=1e-9):
            r, c = np.unravel_index(int(np.argmax(np.abs(image - exact).max(axis=-1))), (2, 3))
            mean5 = "; the plain mean of the five samples overweights the corners" if level == 0 else ""
            fail(f"pixel (row {r}, col {c}) is {fmt(image[r, c])}, the exact mean of the polynomials over it is "
                 f"{fmt(exact[r, c])}: a leaf's value is (4 corners) / 12 + (2/3) centre{mean5}", example)


@st.composite
def edge_images(draw):
    kind = draw(st.sampled_from(["edge", "disk"]))
    width, height = draw(st.integers(1, 5)), draw(st.integers(1, 4))
    if kind == "edge":
        angle = draw(st.floats(0, 2 * math.pi))
        offset = draw(st.floats(-2, 6))
        image, what = edge(angle, offset), f"the half-plane x cos({angle:.6g}) + y sin({angle:.6g}) > {offset:.6g}"
    else:
        cx, cy, r = draw(st.floats(0, width)), draw(st.floats(0, height)), draw(st.floats(0.1, 2))
        image, what = disk(cx, cy, r), f"a disk of radius {r:.6g} at ({cx:.6g}, {cy:.6g})"
    level = draw(st.integers(0, 3))
    min_level = draw(st.integers(0, level))
    threshold = draw(st.sampled_from([0.05, 0.1, 0.3, 0.6]))
    return image, what, width, height, threshold, level, min_level


@CHECKS.add("adaptive.refine", "adaptive_sample: subdivides where contrast > threshold", "adaptive_sample", 3)
def adaptive_refine(hw, ctx):
    @ctx.given(edge_images(), max_examples=max(10, ctx.max_examples // 2))
    def prop(case):
        image, what, width, height, threshold, level, min_level = case
        example = adaptive_text(what, width, height, threshold, level, min_level)
        got, counts = call_adaptive(hw, image, width, height, threshold, level, min_level)
        expected, expected_counts = ref.adaptive_sample(image, width, height, threshold, level, min_level=min_level)
        if got.shape != expected.shape:
            fail(f"the image has shape {got.shape}, expected {expected.shape}", example)
        wrong = np.abs(got - expected).max(axis=-1) > 1e-9
        if wrong.any():
            r, c = (int(i) for i in np.argwhere(wrong)[0])
            more = np.asarray(counts).shape == expected_counts.shape
            hint = ""
            if more and counts[r, c] > expected_counts[r, c]:
                hint = (": you traced more positions there than rtref: subdivide only where "
                        "max |L_k - mean| > threshold (or level < min_level), and never below max_level")
            elif more and counts[r, c] < expected_counts[r, c]:
                hint = (": you traced fewer positions there than rtref: subdivide where the largest difference "
                        "of a sample from the mean of the five, in any channel, exceeds the threshold")
            fail(f"pixel (row {r}, col {c}) is {fmt(got[r, c])}, rtref's {fmt(expected[r, c])}{hint}", example)

    prop()


@CHECKS.add("adaptive.counts", "adaptive_sample: samples_per_pixel as rtref counts them", "adaptive_sample", 1)
def adaptive_counts(hw, ctx):
    for image, what in [(edge(0.3, 2.2), "the half-plane x cos(0.3) + y sin(0.3) > 2.2"),
                        (disk(2.5, 1.5, 1.2), "a disk of radius 1.2 at (2.5, 1.5)")]:
        trace = Recorder(image)
        example = adaptive_text(what, 5, 3, 0.1, 2)
        _, counts = call_adaptive(hw, trace, 5, 3, 0.1, 2)
        expected = ref.adaptive_sample(image, 5, 3, 0.1, 2)[1]
        if int(np.sum(counts)) != len(set(trace.positions)):
            fail(f"samples_per_pixel sums to {int(np.sum(counts))}, but {len(set(trace.positions))} distinct "
                 "positions were traced: each traced position belongs to exactly one pixel", example)
        if not np.array_equal(counts, expected):
            fail(f"samples_per_pixel is {fmt(counts)}, rtref's {fmt(expected)} (a position belongs to the pixel "
                 "it lies in, clamped into the image)", example)


@CHECKS.add("adaptive.rows", "adaptive_sample: a band of rows gives those rows of the image", "adaptive_sample", 1)
def adaptive_rows(hw, ctx):
    image = disk(2.2, 2.0, 1.4)
    whole, _ = call_adaptive(hw, image, 5, 4, 0.1, 2)
    top, _ = call_adaptive(hw, image, 5, 4, 0.1, 2, rows=(0, 1))
    bottom, _ = call_adaptive(hw, image, 5, 4, 0.1, 2, rows=(1, 4))
    example = adaptive_text("a disk of radius 1.4 at (2.2, 2)", 5, 4, 0.1, 2, rows=(1, 4))
    if top.shape != (1, 5, 3) or bottom.shape != (3, 5, 3):
        fail(f"rows=(0, 1) and (1, 4) of a 5 x 4 image must give images of shapes (1, 5, 3) and (3, 5, 3), got "
             f"{top.shape} and {bottom.shape}", example)
    if not np.allclose(np.concatenate([top, bottom]), whole, atol=1e-12):
        fail("the bands rows=(0, 1) and (1, 4) together differ from the whole image: a band covers the rows "
             "r0 <= row < r1, positions y from r0 to r1", example)


# --------------------------------------------------------------------------- renders


@CHECKS.add("render.adaptive", "render: a checkerboard and a thin pole, adaptive sampling",
            "adaptive_sample", 2, kind="render")
def render_adaptive(hw, ctx):
    return compare_render(hw, ctx, "jaggies.toml", ("adaptive_sample",), sampler="adaptive",
                          hint="Edges that are too sharp or blurred mean too little or too much subdivision.")


@CHECKS.add("render.jittered", "render: a checkerboard and a thin pole, 16 jittered spp",
            "jittered", 1, kind="render")
def render_jittered(hw, ctx):
    return compare_render(hw, ctx, "jaggies.toml", ("jittered",), sampler="jittered", spp=16,
                          psnr_min=22.0, ssim_min=0.8, max_error=None,
                          hint="Other random numbers than rtref's give other noise (about 27 dB); jaggies or "
                               "moire mean the samples are not spread over the pixel.")
