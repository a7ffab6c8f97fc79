"""``rtref.render``: a scene to a linear image, chunk by chunk.

The image is rendered in bands of rows ("chunks") of about ``CHUNK_SAMPLES`` pixel samples
each, so that memory stays bounded whatever the resolution and the samples per pixel, and
the arrays of a chunk stay small enough to work in cache. Random sample positions
are drawn row by row from generators derived from the seed and the row
(:func:`rtref.sampling.chunk_rng`), so the same seed gives the same image whatever the
chunking; so are the distributed dimensions of the samples (lens, time, light and lobe
samples, :mod:`rtref.distributed`), drawn only when the scene calls for them.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rtref import sampling
from rtref.camera import eye_rays
from rtref.distributed import HashedDimensions, PixelDimensions
from rtref.film import box_filter, save_image
from rtref.plan import plan_effects
from rtref.scene import Scene
from rtref.tracer import Tracer

__all__ = ["render", "RenderResult", "resolve_settings", "trace_positions", "CHUNK_SAMPLES"]

CHUNK_SAMPLES = 1 << 15


@dataclass
class RenderResult:
    """What :func:`render` returns.

    Attributes
    ----------
    image : ndarray, shape (H, W, 3)
        Linear RGB in the render's dtype.
    stats : dict
        ``rays`` (kind -> count), ``seconds``, ``effects`` (sorted names of what ran),
        ``lens_samples`` and ``time_samples`` (how many points on the lens and times in the
        shutter interval were drawn: 0 without depth of field and motion blur), and the
        settings used.
    samples_per_pixel : ndarray, shape (H, W)
        Eye-ray samples spent on each pixel (constant except with the adaptive sampler).
    """

    image: np.ndarray
    stats: dict
    samples_per_pixel: np.ndarray | None = field(default=None, repr=False)

    def save(self, path) -> Path:
        """Write the image (PNG: 8-bit sRGB; ``.npy``/``.tiff``: linear floats), atomically."""
        return save_image(path, self.image)


def resolve_settings(scene: Scene, **overrides):
    """The scene's ``[render]`` settings with the non-None ``overrides`` applied.

    They are checked exactly like the ``[render]`` table of a scene file.

    Raises
    ------
    rtref.errors.SceneError
        (a ``ValueError``) naming the setting, what was expected and what was given.
    """
    from rtref.scenefile import with_overrides

    return with_overrides(scene, **overrides).render


def render(scene, width=None, height=None, spp=None, sampler=None, max_depth=None, seed=None,
           dtype=None, weight_cutoff=None, importance=None, progress=False) -> RenderResult:
    """Render ``scene`` to a linear image.

    Parameters
    ----------
    scene : Scene, str, Path or dict
        A loaded scene, or what :func:`rtref.load_scene` takes.
    width, height, spp, sampler, max_depth, seed, dtype, weight_cutoff, importance : optional
        Override the scene's ``[render]`` settings; None keeps the scene's own.
    progress : bool
        Show a progress bar on stderr (only if it is a terminal and the render takes > 1 s).

    Returns
    -------
    RenderResult
    """
    if not isinstance(scene, Scene):
        from rtref.scenefile import load_scene

        scene = load_scene(scene)
    settings = resolve_settings(scene, width=width, height=height, spp=spp, sampler=sampler,
                                max_depth=max_depth, seed=seed, dtype=dtype,
                                weight_cutoff=weight_cutoff, importance=importance)
    effects = plan_effects(scene, max_depth=settings.max_depth, spp=settings.spp,
                           sampler=settings.sampler)
    tracer = Tracer(scene, effects, settings.max_depth, settings.weight_cutoff, settings.dtype,
                    settings.importance)
    start = time.perf_counter()
    if settings.sampler == "adaptive":
        image, spp_image = _render_adaptive(scene, settings, tracer, progress)
    else:
        image, spp_image = _render_fixed(scene, settings, tracer, progress)
    seconds = time.perf_counter() - start
    stats = {
        "rays": dict(tracer.rays),
        "rays_total": int(sum(tracer.rays.values())),
        "seconds": seconds,
        "effects": sorted(effects | tracer.events),
        "lens_samples": tracer.drawn["lens"], "time_samples": tracer.drawn["time"],
        "width": settings.width, "height": settings.height, "spp": settings.spp,
        "mean_spp": float(spp_image.mean()),
        "sampler": settings.sampler, "max_depth": settings.max_depth, "dtype": settings.dtype,
        "weight_cutoff": settings.weight_cutoff, "seed": settings.seed,
        "importance": settings.importance,
    }
    return RenderResult(image.astype(settings.dtype), stats, spp_image)


def row_chunks(width: int, height: int, spp: int):
    """Bands of rows ``(r0, r1)`` holding about ``CHUNK_SAMPLES`` samples each."""
    rows = max(1, CHUNK_SAMPLES // max(1, width * spp))
    return [(r0, min(r0 + rows, height)) for r0 in range(0, height, rows)]


def _progress(chunks, enabled: bool):
    if not enabled or not sys.stderr.isatty():
        return chunks
    from tqdm import tqdm

    return tqdm(chunks, desc="render", unit="chunk", delay=1.0, file=sys.stderr, leave=False)


def trace_positions(scene, settings, tracer, xy, rows=None, select=None, log=None):
    """Radiance (N, 3) of eye rays through the pixel-unit positions ``xy`` (N, 2).

    Parameters
    ----------
    rows : (int, int), optional
        The band of rows whose pixel samples ``xy`` are (in the order of
        :func:`rtref.sampling.pixel_samples`): their distributed dimensions are stratified per
        pixel. None: positions chosen by the adaptive sampler, whose dimensions are hashed
        from the positions.
    select : ndarray of int, optional
        ``xy`` are only these samples of the band (one pixel's, for a ray tree).
    log : TreeLog, optional
    """
    dims = None
    if tracer.distributed:
        if rows is None:
            dims = HashedDimensions(settings.seed, xy, xy.dtype)
        else:
            dims = PixelDimensions(settings.seed, settings.width, settings.spp, rows, xy.dtype, select)
    origin, direction = eye_rays(scene.camera, xy, settings.width, settings.height,
                                 tracer.lens_samples(dims))
    # the eye batch is not bound to a name here: the tracer frees it after its first compaction
    return tracer.trace(tracer.start(origin, direction, log, time=tracer.time_samples(dims)),
                        len(xy), log, dims)


def _render_fixed(scene, settings, tracer, progress):
    w, h, dtype = settings.width, settings.height, np.dtype(settings.dtype)
    image = np.zeros((h * w, 3))
    for r0, r1 in _progress(row_chunks(w, h, settings.spp), progress):
        xy, pixel = sampling.pixel_samples(settings.sampler, w, h, settings.spp, settings.seed,
                                           rows=(r0, r1), dtype=dtype)
        radiance = trace_positions(scene, settings, tracer, xy, rows=(r0, r1))
        band = slice(r0 * w, r1 * w)
        image[band] = box_filter(pixel - r0 * w, radiance, (r1 - r0) * w)
    return image.reshape(h, w, 3), np.full((h, w), settings.spp)


def _render_adaptive(scene, settings, tracer, progress):
    w, h, dtype = settings.width, settings.height, np.dtype(settings.dtype)
    image = np.zeros((h, w, 3))
    spp_image = np.zeros((h, w))

    def trace(xy):
        return trace_positions(scene, settings, tracer, np.asarray(xy, dtype=dtype))

    for r0, r1 in _progress(row_chunks(w, h, 5 * 4 ** settings.adaptive_max_level), progress):
        image[r0:r1], spp_image[r0:r1] = sampling.adaptive_sample(
            trace, w, h, settings.adaptive_threshold, settings.adaptive_max_level, dtype=dtype,
            rng=settings.seed, min_level=settings.adaptive_min_level,
            jitter=settings.adaptive_jitter, rows=(r0, r1))
    return image, spp_image
