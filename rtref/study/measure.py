"""Measuring one setting: wall time, rays by kind, peak memory, and the error against the reference."""

from __future__ import annotations

import json
import math

import numpy as np

from rtref.bench.timing import peak_memory_mib, repeat_timed
from rtref.study.model import Setting

__all__ = ["image_errors", "measure_setting"]

DATA_RANGE = 1.0
"""The white of the linear images: PSNR and SSIM are computed for values in ``[0, 1]``."""

LUMINANCE = (0.2126, 0.7152, 0.0722)
"""Rec. 709 weights of linear RGB: the aliasing measure is taken on the luminance."""


def image_errors(image, reference, sigma: float = 2.0) -> dict:
    """RMSE, PSNR, SSIM and the aliasing measure of ``image`` against ``reference``.

    Parameters
    ----------
    image, reference : ndarray, shape (H, W) or (H, W, 3)
        Linear values, white = 1.
    sigma : float
        The low-pass of :func:`rtref.signals.metrics.error_measures`, pixels.

    Returns
    -------
    dict
        ``rmse``; ``psnr`` ``= 20 log10(1 / rmse)`` dB (inf for a perfect image,
        :func:`rtref.signals.metrics.psnr`); ``ssim`` (:func:`rtref.signals.metrics.ssim`,
        data range 1, colour channels averaged); ``aliasing``, the peak-to-mean ratio of the
        error's power spectrum (:func:`rtref.signals.metrics.aliasing_measure`) and
        ``aliasing_noise`` its value for white noise; ``structured`` and ``noise``, the RMS
        of the error's low-passed part and of the rest. The aliasing measures are taken on the luminance.

    Notes
    -----
    A high ``aliasing`` with respect to ``aliasing_noise`` means that the error is
    periodic (aliasing), a value near it that the error is noise.
    """
    from rtref.signals import metrics

    img = np.asarray(image, dtype=np.float64)
    ref = np.asarray(reference, dtype=np.float64)
    if img.shape != ref.shape:
        raise ValueError(f"image: expected the reference's shape {ref.shape}, got {img.shape}")
    rmse = metrics.rmse(img, ref)
    psnr, ssim = metrics.psnr(img, ref, DATA_RANGE), metrics.ssim(img, ref, DATA_RANGE)
    if img.ndim == 3:
        img, ref = img @ np.asarray(LUMINANCE), ref @ np.asarray(LUMINANCE)
    m = metrics.error_measures(img, ref, sigma)
    return {
        "rmse": rmse,
        "psnr": psnr,
        "ssim": ssim,
        "aliasing": m["peak_to_mean"],
        "aliasing_noise": m["noise_peak_to_mean"],
        "structured": m["structured"],
        "noise": m["noise"],
    }


def _spectral_columns(target, setting: Setting, mean_spp: float) -> dict:
    """``spectral`` (``""`` for the scene's default, ``"True"``, ``"False"``) and the wavelengths a pixel carried (0 in RGB)."""
    from rtref.spectral.wavelengths import HEROES

    spectral = setting.spectral
    if spectral is None:
        spectral = "dispersion" in target.effects()
    return {"spectral": "" if setting.spectral is None else str(setting.spectral),
            "wavelengths_per_pixel": HEROES * mean_spp if spectral else 0.0}


def measure_setting(target, setting: Setting, reference: np.ndarray, repeat: int = 3,
                    memory: bool = True) -> dict:
    """Render one setting ``repeat`` times and measure it: one row of the study.

    Parameters
    ----------
    target : SceneTarget or PatternTarget
    setting : Setting
    reference : ndarray
        The target's reference image.
    repeat : int
        Timed renders; the median wall time is reported, and the minimum. The median
        CPU time of the process is reported too: on a shared machine it stays close to
        what the render costs when other processes slow the wall clock down.
    memory : bool
        Measure the peak memory in one more, untimed render under ``tracemalloc``.

    Returns
    -------
    dict
        The :data:`COLUMNS` of the row.
    """
    run = target.runner(setting)
    runs = repeat_timed(run, repeat)
    image, rays, mean_spp = runs.result
    peak = peak_memory_mib(run) if memory else math.nan
    return {
        "scene": target.name, "scene_hash": target.hash, "reference_hash": target.reference_hash,
        "key": setting.key, "groups": "+".join(setting.groups),
        "sampler": setting.sampler, "spp": setting.spp, "mean_spp": mean_spp,
        "adaptive_threshold": setting.adaptive_threshold, "adaptive_max_level": setting.adaptive_max_level,
        "max_depth": setting.max_depth, "weight_cutoff": setting.weight_cutoff, "dtype": setting.dtype,
        "knob": setting.knob, "knob_value": setting.knob_value, "off": setting.off,
        **_spectral_columns(target, setting, mean_spp),
        "width": target.width, "height": target.height,
        "seconds": runs.median, "seconds_min": runs.min, "cpu_seconds": runs.median_cpu,
        "repeat": len(runs.wall),
        "rays_total": int(sum(rays.values())), "rays": json.dumps(rays, sort_keys=True),
        "peak_mib": peak,
        **image_errors(image, reference),
    }
