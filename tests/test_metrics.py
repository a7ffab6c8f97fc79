"""rtref.signals.metrics against the formulas written out directly, and the grader's use of them."""

import math

import numpy as np
import pytest

from rtref.film import encode_srgb
from rtref.homework.checks.render import srgb_comparison
from rtref.signals import metrics


@pytest.fixture
def pair():
    rng = np.random.default_rng(3)
    reference = rng.random((9, 11, 3))
    return np.clip(reference + rng.normal(0, 0.05, reference.shape), 0, 1), reference


def test_rmse_and_psnr_are_the_formulas(pair):
    image, reference = pair
    mse = np.mean((image - reference) ** 2)
    assert metrics.rmse(image, reference) == pytest.approx(math.sqrt(mse), rel=1e-14)
    assert metrics.psnr(image, reference) == pytest.approx(10 * math.log10(1 / mse), rel=1e-14)
    assert metrics.psnr(255 * image, 255 * reference, data_range=255) == pytest.approx(
        metrics.psnr(image, reference), rel=1e-12)
    assert metrics.psnr(reference, reference) == math.inf


def direct_ssim(x, y, data_range=1.0, win=7):
    """Mean SSIM over the windows that fit inside the image, with sample (co)variances."""
    c1, c2 = (0.01 * data_range) ** 2, (0.03 * data_range) ** 2
    values = []
    for i in range(x.shape[0] - win + 1):
        for j in range(x.shape[1] - win + 1):
            a, b = x[i:i + win, j:j + win].ravel(), y[i:i + win, j:j + win].ravel()
            mx, my = a.mean(), b.mean()
            vx, vy, cxy = a.var(ddof=1), b.var(ddof=1), np.cov(a, b)[0, 1]
            values.append((2 * mx * my + c1) * (2 * cxy + c2) / ((mx**2 + my**2 + c1) * (vx + vy + c2)))
    return float(np.mean(values))


def test_ssim_is_the_mean_over_the_windows(pair):
    image, reference = pair
    gray_image, gray_reference = image[..., 0], reference[..., 0]
    assert metrics.ssim(gray_image, gray_reference) == pytest.approx(direct_ssim(gray_image, gray_reference),
                                                                    rel=1e-9)
    per_channel = [direct_ssim(image[..., c], reference[..., c]) for c in range(3)]
    assert metrics.ssim(image, reference) == pytest.approx(np.mean(per_channel), rel=1e-9)
    assert metrics.ssim(reference, reference) == pytest.approx(1.0)


def test_ssim_window_shrinks_with_the_image_and_is_nan_below_three_pixels():
    rng = np.random.default_rng(0)
    a, b = rng.random((5, 6)), rng.random((5, 6))
    assert metrics.ssim(a, b) == pytest.approx(direct_ssim(a, b, win=5), rel=1e-9)
    assert math.isnan(metrics.ssim(a[:2], b[:2]))


def test_aliasing_measure_of_a_pure_sinusoid_and_of_no_error():
    m = 64
    error = np.cos(2 * np.pi * 5 * np.arange(m) / m)
    # all the power is in the bins +5 and -5: the peak over the mean of the m - 1 other bins
    assert metrics.aliasing_measure(error, np.zeros(m)) == pytest.approx((m - 1) / 2, rel=1e-9)
    assert metrics.aliasing_measure(np.ones(m), np.ones(m)) == 0.0
    assert metrics.noise_peak_to_mean((64, 64)) == pytest.approx(math.log(64 * 64 / 2) + 0.5772156649)


def test_error_measures_put_a_constant_error_in_the_structured_part():
    reference = np.zeros((16, 16))
    m = metrics.error_measures(reference + 0.2, reference)
    assert m["rmse"] == pytest.approx(0.2)
    assert m["structured"] == pytest.approx(0.2) and m["noise"] == pytest.approx(0.0, abs=1e-12)


def test_image_errors_take_the_rendered_image_first():
    reference = np.zeros((16, 16, 3))
    rendered = reference.copy()
    rendered[::2, :, 1] = 0.5                                       # stripes along the rows: aliasing
    m = metrics.image_errors(rendered, reference)
    assert m["rmse"] == metrics.rmse(rendered, reference) and m["psnr"] == metrics.psnr(rendered, reference)
    assert m["ssim"] == metrics.ssim(rendered, reference)
    luminance = metrics.error_measures(rendered @ np.asarray(metrics.LUMINANCE), reference[..., 0])
    assert m["aliasing"] == luminance["peak_to_mean"] and m["noise"] == luminance["noise"]
    assert m["aliasing"] > 10 * m["aliasing_noise"]
    with pytest.raises(ValueError, match=r"rendered: expected the reference's shape \(16, 16, 3\), got \(8, 16, 3\)"):
        metrics.image_errors(rendered[:8], reference)


def test_the_graders_metrics_are_taken_in_8_bit_srgb():
    rng = np.random.default_rng(1)
    reference = rng.random((10, 12, 3))
    reference[2, 3] = 0.5                                           # level 188
    same = srgb_comparison(reference.copy(), reference)
    assert same["psnr"] == math.inf and same["ssim"] == pytest.approx(1.0) and same["max_error"] == 0
    broken = reference.copy()
    broken[2, 3] = np.nan
    broken[5, 5] = reference[5, 5] + 1e-9                          # below half a level: not seen
    m = srgb_comparison(broken, reference)
    assert m["nonfinite"] == 1
    a, b = encode_srgb(reference) / 255, encode_srgb(np.nan_to_num(broken)) / 255     # NaN compared as black
    assert m["psnr"] == pytest.approx(10 * math.log10(1 / np.mean((a - b) ** 2)), rel=1e-12)
    assert m["max_error"] == 188 / 255 and m["errors"][1] == 0 and m["differ"] == 1 / 120   # one pixel of 120 is off
