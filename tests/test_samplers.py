"""Every pixel sampler of the registry ``rtref.samplers.SAMPLERS`` against the PixelSampler interface.

The render settings are drawn at random (size, band of rows, ``spp``, seed, dtype, the
adaptive levels); combinations the scene format refuses (``center`` with ``spp > 1``,
``regular`` with a non-square ``spp``) are rejected the way the loader rejects them.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, reject, settings, strategies as st

from rtref import samplers
from rtref.integrator.kernels import Kernels
from rtref.samplers import SAMPLERS, FixedSampler
from rtref.scene import RenderSettings
from rtref.base.schema import Invalid

CLASSES = list(SAMPLERS.values())
IDS = list(SAMPLERS)
FIXED = [cls for cls in CLASSES if issubclass(cls, FixedSampler)]
FIXED_IDS = [cls.type_name for cls in FIXED]
SOME = settings(max_examples=max(5, settings().max_examples // 10))   # 10 by default, 100 in ci

# the effect names of the public contract (DESIGN.md)
EFFECT_NAMES = {"shadows", "transparent_shadows", "reflection", "transmission", "total_internal_reflection",
                "glossy_reflection", "glossy_transmission", "soft_shadows", "depth_of_field", "motion_blur",
                "supersampling", "adaptive_sampling", "attenuation"}


@st.composite
def render_settings(draw, cls):
    """Valid render settings for the sampler class ``cls``, and a band of rows ``(r0, r1)``."""
    width, height = draw(st.integers(1, 9)), draw(st.integers(1, 7))
    r0 = draw(st.integers(0, height - 1))
    r1 = draw(st.integers(r0 + 1, height))
    max_level = draw(st.integers(0, 3))
    spp = draw(st.integers(1, 16))
    s = RenderSettings(width=width, height=height, sampler=cls.type_name, spp=spp,
                       seed=draw(st.integers(0, 2**63 - 1)), dtype=draw(st.sampled_from(["float64", "float32"])),
                       adaptive_max_level=max_level, adaptive_min_level=draw(st.integers(0, max_level)),
                       adaptive_threshold=draw(st.sampled_from([1e-3, 0.1, 10.0])),
                       adaptive_jitter=draw(st.booleans()))
    for n in (spp, math.isqrt(spp) ** 2, 1):      # the drawn spp, else a square, else 1 (center)
        try:
            return dataclasses.replace(s, spp=n).checked("render", {}), (r0, r1)
        except Invalid:
            pass
    reject()


class Recording:
    """A trace that returns ``value(xy)`` and keeps the positions it was asked for."""

    def __init__(self, value):
        self.value, self.positions = value, []

    def __call__(self, xy, rows):
        self.positions.append(np.array(xy))
        return self.value(xy)

    def all(self):
        return np.concatenate(self.positions) if self.positions else np.empty((0, 2))


@pytest.mark.parametrize("cls", CLASSES, ids=IDS)
@given(data=st.data(), color=st.tuples(*[st.floats(0, 10, width=32, allow_subnormal=False)] * 3))
@SOME
def test_a_constant_trace_renders_that_constant(cls, data, color):
    """render_rows of a constant radiance is that constant; the samples per pixel sum to the
    positions traced (``spp`` each for a fixed pattern), all of them in the image and in the band
    of rows (the adaptive sampler's jittered corners may move half a pixel out of it)."""
    s, (r0, r1) = data.draw(render_settings(cls))
    dtype = np.dtype(s.dtype)
    trace = Recording(lambda xy: np.broadcast_to(np.asarray(color, dtype=dtype), (len(xy), 3)))
    image, counts = cls(s, Kernels()).render_rows(trace, (r0, r1))
    assert image.shape == (r1 - r0, s.width, 3) and counts.shape == (r1 - r0, s.width)
    np.testing.assert_allclose(image, np.broadcast_to(color, image.shape), rtol=16 * np.finfo(dtype).eps)
    xy = trace.all()
    assert xy.dtype == dtype
    assert counts.sum() == len(xy) and (counts >= 1).all()
    assert ((xy >= 0) & (xy <= [s.width, s.height])).all()                # in the image
    assert ((xy[:, 1] >= r0 - 0.5) & (xy[:, 1] <= r1 + 0.5)).all()          # (adaptive jitter: +-1/2 pixel)
    if issubclass(cls, FixedSampler):
        assert (counts == s.spp).all()
        assert ((xy[:, 1] >= r0) & (xy[:, 1] < r1)).all()


@pytest.mark.parametrize("cls", CLASSES, ids=IDS)
@given(data=st.data())
@SOME
def test_each_pixel_averages_its_own_samples(cls, data):
    """With the radiance ``x`` (the position's column), pixel ``j`` lies in ``[j, j + 1]``: the
    samples of a pixel are its own (exactly ``j + 1/2`` for the adaptive sampler without jitter,
    whose weights integrate a linear function exactly)."""
    s, rows = data.draw(render_settings(cls))
    dtype = np.dtype(s.dtype)
    trace = Recording(lambda xy: np.repeat(xy[:, :1].astype(dtype), 3, axis=1))
    image, _ = cls(s, Kernels()).render_rows(trace, rows)
    column = np.arange(s.width)[None, :]
    slack = 8 * np.finfo(dtype).eps * s.width
    if cls.refines and not s.adaptive_jitter:
        np.testing.assert_allclose(image[..., 0], np.broadcast_to(column + 0.5, image.shape[:2]), atol=slack)
    elif not cls.refines:
        assert ((image[..., 0] >= column - slack) & (image[..., 0] <= column + 1 + slack)).all()
    assert (image[..., 0] == image[..., 2]).all()


@pytest.mark.parametrize("cls", CLASSES, ids=IDS)
@given(data=st.data())
@SOME
def test_pixel_positions_lie_in_the_pixel(cls, data):
    """pixel_positions(x, y) lie inside pixel (x, y) (the adaptive sampler: its centre alone); a
    fixed sampler's are its ``spp`` positions of row ``y`` for that pixel."""
    s, _ = data.draw(render_settings(cls))
    x, y = data.draw(st.integers(0, s.width - 1)), data.draw(st.integers(0, s.height - 1))
    sampler = cls(s, Kernels())
    xy, select, rows = sampler.pixel_positions(x, y)
    assert xy.dtype == np.dtype(s.dtype)
    assert ((xy[:, 0] >= x) & (xy[:, 0] < x + 1) & (xy[:, 1] >= y) & (xy[:, 1] < y + 1)).all()
    if issubclass(cls, FixedSampler):
        assert len(xy) == s.spp and rows == (y, y + 1)
        row_xy, _ = sampler.positions((y, y + 1))
        np.testing.assert_array_equal(row_xy[select], xy)
    else:
        np.testing.assert_array_equal(xy, [[x + 0.5, y + 0.5]])


@pytest.mark.parametrize("cls", FIXED, ids=FIXED_IDS)
@given(data=st.data())
@SOME
def test_fixed_positions_lie_in_their_pixels(cls, data):
    """positions(rows): ``spp`` positions per pixel of the band, each inside its pixel, in pixel order."""
    s, (r0, r1) = data.draw(render_settings(cls))
    xy, pixel = cls(s, Kernels()).positions((r0, r1))
    band = np.arange(r0 * s.width, r1 * s.width)
    np.testing.assert_array_equal(pixel, np.repeat(band, s.spp))
    row, col = np.divmod(pixel, s.width)
    assert ((xy[:, 0] >= col) & (xy[:, 0] < col + 1) & (xy[:, 1] >= row) & (xy[:, 1] < row + 1)).all()


@pytest.mark.parametrize("cls", FIXED, ids=FIXED_IDS)
@given(data=st.data())
@SOME
def test_fixed_offsets_lie_within_the_pixel_and_name_the_pattern(cls, data):
    """offsets(...) is (P or 1, spp, 2) in ``[0, 1)``, of the render's dtype, and
    ``pixel_samples(name)`` places exactly the positions that the sampler traces."""
    s, (r0, r1) = data.draw(render_settings(cls))
    dtype = np.dtype(s.dtype)
    within = cls.offsets(s.spp, s.width, (r0, r1), s.seed, dtype)
    assert within.dtype == dtype and within.shape[1:] == (s.spp, 2)
    assert within.shape[0] in (1, (r1 - r0) * s.width)
    assert ((within >= 0) & (within < 1)).all()
    xy, pixel = samplers.pixel_samples(cls.type_name, s.width, s.height, s.spp, s.seed, rows=(r0, r1), dtype=dtype)
    traced, traced_pixel = cls(s, Kernels()).positions((r0, r1))
    np.testing.assert_array_equal(xy, traced)
    np.testing.assert_array_equal(pixel, traced_pixel)


@pytest.mark.parametrize("cls", CLASSES, ids=IDS)
def test_the_counts_a_study_sweeps_suit_the_sampler(cls):
    """sweep_spp keeps counts that the scene format accepts with the sampler, in their order."""
    counts = [1, 2, 4, 9, 16, 64]
    swept = cls.sweep_spp(counts)
    assert swept == [n for n in counts if n in swept]
    assert all(cls.spp_problem(n) is None for n in swept)


def test_the_counts_a_study_sweeps_by_sampler():
    counts = [1, 4, 16, 64]
    assert {name: SAMPLERS[name].sweep_spp(counts) for name in ("center", "regular", "random", "jittered")} == {
        "center": [1], "regular": [4, 16, 64], "random": counts, "jittered": counts}   # regular at 1 is center


@pytest.mark.parametrize("cls", CLASSES, ids=IDS)
def test_effects_and_costs(cls):
    """effect(spp) is None or an effect name of the contract; eye_rays_per_pixel(spp) >= 1."""
    for spp in range(1, 65):
        effect = cls.effect(spp)
        assert effect is None or effect in EFFECT_NAMES
        assert cls.eye_rays_per_pixel(spp) >= 1
    assert cls.type_name in RenderSettings.__dataclass_fields__["sampler"].metadata["key"].checker.options
