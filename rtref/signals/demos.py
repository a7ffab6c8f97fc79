"""The aliasing demos of lectures 4 and 5: each pattern rendered with the samplers, against its exact reference.

:func:`render_pattern` renders a pattern of :mod:`rtref.signals.patterns` with a sampler
of :mod:`rtref.samplers` and the box filter; :func:`compare_samplers` does it for several
samplers and measures each against the reference (:func:`rtref.signals.metrics.error_measures`).
The demos, one call each, return arrays and numbers (no plotting): :func:`nyquist_demo`,
:func:`stripes_demo`, :func:`zone_plate_demo`, :func:`jaggies_demo`, :func:`comb_demo`,
:func:`wagon_wheel_demo`.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable

import numpy as np

from rtref import samplers
from rtref.signals.metrics import aliasing_measure, error_measures, noise_peak_to_mean, rmse
from rtref.signals.patterns import comb, halfplane, stripes, wagon_wheel_frames, zone_plate
from rtref.signals.predictions import (alias_frequency, comb_alias_period, dominant_period, measured_rotation,
                                       shutter_attenuation, wheel_apparent_rotation, zone_plate_phantoms)
from rtref.signals.references import (comb_coverage, halfplane_coverage, stripes_pixel_average,
                                      zone_plate_pixel_average)

__all__ = [
    "render_pattern",
    "nyquist_demo",
    "stripes_demo",
    "zone_plate_demo",
    "jaggies_demo",
    "comb_demo",
    "wagon_wheel_demo",
]


# --------------------------------------------------------------------------- rendering patterns with the samplers


def render_pattern(
    pattern: Callable[[np.ndarray], np.ndarray],
    width: int,
    height: int,
    sampler: str = "center",
    spp: int = 1,
    rng=None,
    dtype=np.float64,
    **adaptive,
) -> tuple[np.ndarray, np.ndarray]:
    """Render a 2D pattern with one of the samplers and the box filter.

    Parameters
    ----------
    pattern : callable
        ``pattern(xy) -> (N,)`` values at image-plane positions.
    width, height : int
    sampler : {"center", "regular", "random", "jittered", "adaptive"}
    spp : int
        Samples per pixel (ignored by ``adaptive``).
    rng : numpy.random.Generator or int, optional
    dtype : float32 or float64
    **adaptive
        ``threshold``, ``max_level``, ``min_level``, ``jitter`` for
        :func:`rtref.samplers.adaptive_sample`.

    Returns
    -------
    image : ndarray, shape (height, width)
    samples_per_pixel : ndarray of int, shape (height, width)
    """
    if samplers.SAMPLERS[sampler].refines:
        return samplers.adaptive_sample(pattern, width, height, rng=rng, dtype=dtype, **adaptive)
    xy, pixel = samplers.pixel_samples(sampler, width, height, spp, rng, dtype=dtype)
    image = samplers.accumulate(pixel, pattern(xy), width, height)
    return image, np.full((height, width), spp, dtype=np.int64)


def compare_samplers(pattern, reference: np.ndarray, configs: dict, seed: int = 0, sigma: float = 2.0) -> dict:
    """Render ``pattern`` with each sampler configuration and measure it against ``reference``.

    Parameters
    ----------
    pattern : callable
        As in :func:`render_pattern`.
    reference : ndarray, shape (H, W)
        The exact box-filtered image.
    configs : dict
        ``name -> keyword arguments of render_pattern`` (``sampler``, ``spp``, ...).
    seed : int
        The seed of every random sampler.
    sigma : float
        For :func:`~rtref.signals.metrics.error_measures`.

    Returns
    -------
    dict
        ``name -> {"image", "samples_per_pixel", "mean_spp", **error_measures}``.
    """
    height, width = reference.shape
    results = {}
    for name, config in configs.items():
        image, spp = render_pattern(pattern, width, height, rng=seed, **config)
        results[name] = {
            "image": image,
            "samples_per_pixel": spp,
            "mean_spp": float(spp.mean()),
            **error_measures(image, reference, sigma),
        }
    return results


# --------------------------------------------------------------------------- demos


def nyquist_demo(frequencies=(0.1, 0.4, 0.6, 0.9), n_samples: int = 24, oversample: int = 32, phase: float = 0.0):
    """Sinusoids sampled below and above the Nyquist limit, with the alias through their samples.

    Returns
    -------
    dict
        ``frequencies`` (F,), ``alias_frequencies`` (F,) ``|f - round(f)|``;
        ``t`` (T,) a fine time axis and ``signal`` (F, T) ``cos(2 pi f t + phase)``;
        ``t_samples`` (n,) the integer sample times and ``samples`` (F, n);
        ``alias`` (F, T), the sinusoid of frequency ``f - round(f)`` that
        passes through the same samples.
    """
    f = np.asarray(frequencies, dtype=np.float64)[:, None]
    t = np.arange(n_samples * oversample) / oversample
    ts = np.arange(n_samples, dtype=np.float64)
    return {
        "frequencies": f[:, 0],
        "alias_frequencies": alias_frequency(f[:, 0]),
        "t": t,
        "signal": np.cos(2 * np.pi * f * t + phase),
        "t_samples": ts,
        "samples": np.cos(2 * np.pi * f * ts + phase),
        "alias": np.cos(2 * np.pi * (f - np.round(f)) * t + phase),
    }


def stripes_demo(width: int = 64, height: int = 16, frequencies=(0.45, 0.55), angle: float = 0.0):
    """Stripes on either side of the Nyquist limit, sampled once per pixel centre, and their exact images.

    Returns
    -------
    dict
        ``frequencies``, ``alias_frequencies``; ``sampled`` (F, H, W), one
        sample at each pixel centre (0.45 and 0.55 cycles per pixel give the
        same image); ``exact`` (F, H, W), the box-filtered references.
    """
    xy, _ = samplers.pixel_samples("center", width, height, 1)
    sampled = np.stack([stripes(xy, f, angle).reshape(height, width) for f in frequencies])
    exact = np.stack([stripes_pixel_average(width, height, f, angle) for f in frequencies])
    return {
        "frequencies": np.asarray(frequencies, dtype=np.float64),
        "alias_frequencies": alias_frequency(np.asarray(frequencies)),
        "sampled": sampled,
        "exact": exact,
    }


def zone_plate_demo(size: int = 128, k: float | None = None, spp: int = 1, seed: int = 0) -> dict:
    """The zone plate, regular versus jittered sampling, against its exact box-filtered image.

    Parameters
    ----------
    size : int
        Image width and height; the plate is centred.
    k : float, optional
        Chirp rate. Default ``pi / (3 size / 8)``: the local frequency reaches
        one cycle per pixel, and the first phantom, at ``3/8`` of the size
        from the centre.
    spp : int
        A square number of samples per pixel for both samplers.
    seed : int

    Returns
    -------
    dict
        ``k``, ``exact`` (size, size), ``phantoms`` (M, 2) the predicted
        phantom centres for the regular grid, and ``results``:
        ``{"regular": ..., "jittered": ...}`` as in :func:`compare_samplers`.
    """
    k = math.pi / (3 * size / 8) if k is None else k
    center = (size / 2, size / 2)
    exact = zone_plate_pixel_average(size, size, k, center)
    pattern = functools.partial(zone_plate, k=k, center=center)
    configs = {"regular": {"sampler": "regular", "spp": spp}, "jittered": {"sampler": "jittered", "spp": spp}}
    return {
        "k": k,
        "exact": exact,
        "phantoms": zone_plate_phantoms(k, size, size, center, spacing=1 / math.isqrt(spp)),
        "results": compare_samplers(pattern, exact, configs, seed),
    }


def jaggies_demo(size: int = 64, normal=(1.0, -0.37), spp: int = 16, seed: int = 0, max_level: int = 3) -> dict:
    """A straight edge at one sample per pixel (jaggies) and anti-aliased, against the exact coverage.

    The half-plane ``n . (p - c) <= 0`` through the image centre ``c``.

    Returns
    -------
    dict
        ``exact`` (size, size) the pixel coverage, and ``results`` for
        ``center`` (1 spp), ``regular`` and ``jittered`` (``spp``), and
        ``adaptive`` (threshold 0.1, ``max_level``), as in :func:`compare_samplers`.
    """
    offset = normal[0] * size / 2 + normal[1] * size / 2
    exact = halfplane_coverage(size, size, normal, offset)
    pattern = functools.partial(halfplane, normal=normal, offset=offset)
    configs = {
        "center": {"sampler": "center", "spp": 1},
        "regular": {"sampler": "regular", "spp": spp},
        "jittered": {"sampler": "jittered", "spp": spp},
        "adaptive": {"sampler": "adaptive", "threshold": 0.1, "max_level": max_level},
    }
    return {"exact": exact, "results": compare_samplers(pattern, exact, configs, seed)}


_COMB_CASES = {
    "a": {"n_teeth": 80, "tooth_width": 2.5, "tooth_height": 50, "sampler": "center", "spp": 1},
    "b": {"n_teeth": 200, "tooth_width": 1.01, "tooth_height": 50, "sampler": "center", "spp": 1},
    "c": {"n_teeth": 200, "tooth_width": 1.01, "tooth_height": 50, "sampler": "jittered", "spp": 1},
    "d": {"n_teeth": 200, "tooth_width": 1.01, "tooth_height": 50, "sampler": "regular", "spp": 16},
    "e": {"n_teeth": 200, "tooth_width": 1.01, "tooth_height": 50, "sampler": "jittered", "spp": 16},
}


def comb_demo(cases: str = "abcde", seed: int = 0) -> dict:
    """Cook's comb (Foley and van Dam, fig. 16.62): aliasing versus noise.

    (a) teeth ``n + 1/2`` = 2.5 pixels wide at one sample per pixel;
    (b) 200 teeth 1.01 pixels wide and 50 high, one regular sample per pixel;
    (c) the same, jittered; (d) 16 regular samples per pixel; (e) 16 jittered.

    Returns
    -------
    dict
        ``case -> {"image", "exact", "rmse", "peak_to_mean", "noise_peak_to_mean",
        "period", "predicted_period"}``, where ``peak_to_mean`` is the
        :func:`~rtref.signals.metrics.aliasing_measure` of the column sums (the comb's profile),
        ``period`` the :func:`~rtref.signals.predictions.dominant_period` of their error and
        ``predicted_period`` the :func:`~rtref.signals.predictions.comb_alias_period` (first three
        harmonics) for the regular grids, whose sample pattern repeats every
        pixel; ``None`` for the jittered ones, which do not alias.
    """
    out = {}
    for case in cases:
        c = _COMB_CASES[case]
        width = math.ceil(c["n_teeth"] * c["tooth_width"] - 1e-9)
        height = math.ceil(c["tooth_height"] - 1e-9)
        teeth = {key: c[key] for key in ("n_teeth", "tooth_width", "tooth_height")}
        exact = comb_coverage(width, height, **teeth)
        pattern = functools.partial(comb, **teeth)
        image, _ = render_pattern(pattern, width, height, c["sampler"], c["spp"], rng=seed)
        profile, exact_profile = image.sum(axis=0), exact.sum(axis=0)
        regular = c["sampler"] != "jittered"
        out[case] = {
            "image": image,
            "exact": exact,
            "rmse": rmse(image, exact),
            "peak_to_mean": aliasing_measure(profile, exact_profile),
            "noise_peak_to_mean": noise_peak_to_mean(profile.shape),
            "period": dominant_period(profile - exact_profile),
            "predicted_period": comb_alias_period(c["tooth_width"], harmonics=3) if regular else None,
        }
    return out


def wagon_wheel_demo(
    n_spokes: int = 8,
    fps: float = 24.0,
    revolutions_per_second=None,
    shutter: float = 0.5,
    n_frames: int = 8,
    time_samples: int = 64,
) -> dict:
    """Temporal aliasing: the apparent rotation of a filmed wheel, and what an open shutter does.

    Returns
    -------
    dict
        ``omega`` (S,) rad/s; ``predicted`` (S,) and ``measured`` (S,) the
        rotation per frame (mean over the frames) with an instant shutter;
        ``attenuation`` (S,) the measured spoke contrast with the shutter open
        ``shutter`` of the frame time and ``predicted_attenuation`` (S,).
    """
    rps = np.linspace(0.05, 6.0, 120) if revolutions_per_second is None else np.asarray(revolutions_per_second)
    omega = 2 * np.pi * rps
    measured, attenuation = [], []
    for w in omega:  # one wheel speed at a time: a loop over scenes, not samples
        still = wagon_wheel_frames(w, fps, n_spokes, n_frames)
        blurred = wagon_wheel_frames(w, fps, n_spokes, n_frames, shutter=shutter, time_samples=time_samples)
        measured.append(measured_rotation(still, n_spokes).mean())
        amplitude = np.abs(blurred @ np.exp(-2j * np.pi * n_spokes * np.arange(blurred.shape[1]) / blurred.shape[1]))
        attenuation.append(amplitude.mean() / (blurred.shape[1] / 4))
    return {
        "omega": omega,
        "predicted": wheel_apparent_rotation(omega, fps, n_spokes),
        "measured": np.array(measured),
        "attenuation": np.array(attenuation),
        "predicted_attenuation": shutter_attenuation(omega, fps, n_spokes, shutter),
    }
