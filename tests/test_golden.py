"""Renders of the bundled scenes stay as they were when last looked at (``make golden`` to renew)."""

import imageio.v3 as iio
import numpy as np
import pytest
from skimage.metrics import peak_signal_noise_ratio, structural_similarity

from rtref.film import encode_srgb
from tests.make_golden import GOLDEN_DIR, GOLDEN_SCENES, render_golden


@pytest.mark.parametrize("name", GOLDEN_SCENES)
def test_render_matches_golden_image(name):
    golden = iio.imread(GOLDEN_DIR / f"{name}.png")
    image = encode_srgb(render_golden(name).image)
    assert image.shape == golden.shape
    if np.array_equal(image, golden):
        return
    psnr = peak_signal_noise_ratio(golden, image, data_range=255)
    ssim = structural_similarity(golden, image, channel_axis=2, data_range=255)
    assert psnr > 40 and ssim > 0.98, f"{name}: PSNR {psnr:.1f} dB, SSIM {ssim:.4f}"


def test_golden_images_differ_from_each_other():
    images = [iio.imread(GOLDEN_DIR / f"{n}.png").astype(float) for n in GOLDEN_SCENES]
    for i in range(len(images)):
        for j in range(i + 1, len(images)):
            assert np.abs(images[i] - images[j]).mean() > 5
