"""The aliasing demos of rtref.signals: predictions against measurements, and the samplers' errors.

The exact references themselves are tested in ``test_signals_references.py``.
"""

import functools
import math

import numpy as np
import pytest

from rtref.signals import demos, metrics, patterns, predictions, references


def edge_slope(sampler, seed, spps=(4, 16, 64, 256), size=32):
    normal = (1.0, -0.37)
    offset = normal[0] * size / 2 + normal[1] * size / 2 + 0.123
    exact = references.halfplane_coverage(size, size, normal, offset)
    edge = (exact > 0) & (exact < 1)
    pattern = functools.partial(patterns.halfplane, normal=normal, offset=offset)
    errors = [metrics.rmse(demos.render_pattern(pattern, size, size, sampler, spp, rng=seed)[0][edge], exact[edge])
              for spp in spps]
    return np.polyfit(np.log(spps), np.log(errors), 1)[0]


# --------------------------------------------------------------------------- Nyquist and stripes


def test_alias_frequency_formula():
    f = np.array([0.1, 0.3, 0.5, 0.7, 0.9, 1.01, 1.6, 2.0])
    assert np.allclose(predictions.alias_frequency(f), [0.1, 0.3, 0.5, 0.3, 0.1, 0.01, 0.4, 0.0])


def test_nyquist_demo_alias_passes_through_the_samples():
    demo = demos.nyquist_demo(frequencies=(0.2, 0.8, 1.3), n_samples=20, oversample=8, phase=0.4)
    on_samples = demo["alias"][:, ::8]
    assert np.allclose(on_samples, demo["samples"], atol=1e-12)
    assert np.allclose(demo["alias_frequencies"], [0.2, 0.2, 0.3])
    assert not np.allclose(demo["alias"][1], demo["signal"][1])  # between samples they differ


def test_stripes_045_and_055_look_the_same_at_one_sample_per_pixel():
    demo = demos.stripes_demo(width=48, height=8)
    assert np.allclose(demo["sampled"][0], demo["sampled"][1], atol=1e-12)
    assert np.ptp(demo["sampled"][0]) > 0.9  # a strong pattern, not a flat grey
    assert not np.allclose(demo["exact"][0], demo["exact"][1], atol=0.05)  # the true images differ


# --------------------------------------------------------------------------- zone plate


def test_zone_plate_phantoms_appear_with_regular_sampling_not_with_jittered():
    from scipy.ndimage import gaussian_filter

    demo = demos.zone_plate_demo(size=128, seed=0)
    yy, xx = np.mgrid[:128, :128] + 0.5
    predicted = demo["phantoms"]
    assert any(np.allclose(p, [112, 64]) for p in predicted)  # 3/8 of the size right of the centre

    def structured_near(name, point):
        low = gaussian_filter(demo["results"][name]["image"] - demo["exact"], 2.0)
        near = (xx - point[0]) ** 2 + (yy - point[1]) ** 2 < 64
        return np.sqrt(np.mean(low[near] ** 2))

    for point in [(112, 64), (64, 16)]:
        regular, jittered = structured_near("regular", point), structured_near("jittered", point)
        assert regular > 0.1 and regular > 2.5 * jittered
    assert structured_near("regular", (98, 98)) < 0.02  # no phantom predicted there
    results = demo["results"]
    assert results["regular"]["peak_to_mean"] > 2 * results["jittered"]["peak_to_mean"]


# --------------------------------------------------------------------------- sampler error convergence


def test_edge_error_falls_like_n_to_minus_one_half_for_random_and_faster_for_jittered():
    assert -0.65 < edge_slope("random", seed=0) < -0.35
    assert edge_slope("jittered", seed=0) < -0.6


def test_smooth_error_falls_like_n_to_minus_one_for_regular_and_jittered():
    k, c, spps = 0.004, (16.3, 15.7), (4, 16, 64, 256)
    exact = references.zone_plate_pixel_average(32, 32, k, c)
    pattern = functools.partial(patterns.zone_plate, k=k, center=c)
    for sampler in ("regular", "jittered"):
        errors = [metrics.rmse(demos.render_pattern(pattern, 32, 32, sampler, n, rng=0)[0], exact) for n in spps]
        assert -1.2 < np.polyfit(np.log(spps), np.log(errors), 1)[0] < -0.85


# --------------------------------------------------------------------------- Cook's comb


def test_comb_aliases_with_period_101_and_jittering_removes_the_peak():
    demo = demos.comb_demo("bcd", seed=0)
    b, c = demo["b"], demo["c"]
    assert b["predicted_period"] == pytest.approx(101.0)
    assert abs(b["period"] - 101) < 2
    assert b["peak_to_mean"] > 10 * b["noise_peak_to_mean"]
    assert c["peak_to_mean"] < 3 * c["noise_peak_to_mean"]
    assert math.isclose(b["rmse"], c["rmse"], rel_tol=0.1)  # the same error energy: aliasing became noise
    assert demo["d"]["rmse"] < b["rmse"] / 3


def test_comb_alias_period_prediction():
    assert predictions.comb_alias_period(1.01) == pytest.approx(101.0)
    assert predictions.comb_alias_period(2.5, harmonics=3) == pytest.approx(5.0)
    assert predictions.comb_alias_period(1.0) == math.inf


# --------------------------------------------------------------------------- wagon wheel


def test_wagon_wheel_apparent_rotation_matches_the_prediction():
    n, fps = 8, 24.0
    rps = np.array([0.5, 1.0, 2.9, 3.1, 4.4, 5.5])  # away from half a spoke per frame
    omega = 2 * np.pi * rps
    predicted = predictions.wheel_apparent_rotation(omega, fps, n)
    measured = [predictions.measured_rotation(patterns.wagon_wheel_frames(w, fps, n, 5), n) for w in omega]
    assert np.allclose(np.array(measured), predicted[:, None], atol=1e-9)
    assert predicted[2] < 0 < predicted[3]  # 2.9 rev/s turns backwards on film, 3.1 forwards
    assert predictions.wheel_apparent_rotation(2 * np.pi * 3.0, fps, n) == pytest.approx(0.0)  # stands still


def test_wagon_wheel_turns_at_omega_and_repeats_every_spoke_spacing():
    theta = np.linspace(0, 2 * np.pi, 50)
    assert np.allclose(patterns.wagon_wheel(theta, 0.3, 2.0, 8), patterns.wagon_wheel(theta - 0.6, 0.0, 2.0, 8))
    turned = patterns.wagon_wheel(theta + 2 * np.pi / 8, 0.0, 2.0, 8)            # by one spoke spacing
    assert np.allclose(turned, patterns.wagon_wheel(theta, 0.0, 2.0, 8))
    assert patterns.wagon_wheel(0.0, 0.0, 2.0, 8) == 1.0 and patterns.wagon_wheel(np.pi / 8, 0.0, 2.0, 8) < 1e-15


def test_open_shutter_attenuates_the_spokes_as_predicted():
    demo = demos.wagon_wheel_demo(revolutions_per_second=[0.5, 1.2, 4.1, 6.0], shutter=0.5, time_samples=64)
    assert np.allclose(demo["measured"], demo["predicted"], atol=1e-9)
    assert np.allclose(demo["attenuation"], demo["predicted_attenuation"], atol=2e-3)
    assert demo["predicted_attenuation"][3] < 1e-12  # a whole spoke spacing while the shutter is open
    assert demo["attenuation"][3] < 2e-3


# --------------------------------------------------------------------------- measures and demos


def test_aliasing_measure_tells_structure_from_noise():
    rng = np.random.default_rng(0)
    reference = np.zeros((64, 64))
    noise = rng.normal(0, 0.1, (64, 64))
    x = np.arange(64)
    pattern = 0.1 * np.sqrt(2) * np.cos(2 * np.pi * 3 * x / 64)[None, :] * np.ones((64, 1))
    baseline = metrics.noise_peak_to_mean((64, 64))
    assert metrics.aliasing_measure(noise, reference) < 2 * baseline
    assert metrics.aliasing_measure(pattern, reference) > 100 * baseline
    assert math.isclose(metrics.rmse(noise, reference), metrics.rmse(pattern, reference), rel_tol=0.05)
    m_noise, m_pattern = metrics.error_measures(noise, reference), metrics.error_measures(pattern, reference)
    assert m_noise["structured"] < 0.25 * m_noise["noise"]
    assert m_pattern["structured"] > 2 * m_pattern["noise"]


def test_jaggies_demo_reports_every_sampler():
    demo = demos.jaggies_demo(size=32)
    results = demo["results"]
    assert set(results) == {"center", "regular", "jittered", "adaptive"}
    assert results["regular"]["rmse"] < results["center"]["rmse"] / 3
    assert results["adaptive"]["rmse"] < results["regular"]["rmse"]
    assert results["adaptive"]["mean_spp"] < 16
