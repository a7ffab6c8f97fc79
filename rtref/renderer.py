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
from collections import Counter
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path

import numpy as np

from rtref import sampling
from rtref.camera import eye_rays
from rtref.distributed import HashedDimensions, PixelDimensions
from rtref.film import box_filter, save_image
from rtref.parallel import guided_bands, run_tiles, tile_bands
from rtref.plan import plan_effects
from rtref.scene import Scene, check_film_memory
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
    from rtref.scene import with_overrides

    return with_overrides(scene, **overrides).render


def render(scene, width=None, height=None, spp=None, sampler=None, max_depth=None, seed=None,
           dtype=None, weight_cutoff=None, importance=None, progress=False, workers=1,
           tile_rows=None, scheduler=None) -> RenderResult:
    """Render ``scene`` to a linear image.

    Parameters
    ----------
    scene : Scene, str, Path or dict
        A loaded scene, or what :func:`rtref.load_scene` takes.
    width, height, spp, sampler, max_depth, seed, dtype, weight_cutoff, importance : optional
        Override the scene's ``[render]`` settings; None keeps the scene's own.
    progress : bool
        Show a progress bar of the tiles on stderr (if it is a terminal and the render takes > 1 s).
    workers : int
        Processes rendering tiles in parallel (1: this process alone). The processes are
        kept for the next render; :func:`rtref.workers.shutdown_pool` stops them.
    tile_rows : int, optional
        Rows per tile; default: one chunk of about ``CHUNK_SAMPLES`` samples (with
        ``workers`` > 1, smaller tiles at the end: :func:`rtref.parallel.guided_bands`).
    scheduler : str, optional
        Address of a Dask distributed scheduler to send the tiles to.

    Returns
    -------
    RenderResult
        The image is the same, bit for bit, for any ``workers``, ``tile_rows`` or ``scheduler``.
    """
    if not isinstance(scene, Scene):
        from rtref.scene import load_scene

        scene = load_scene(scene)
    settings = resolve_settings(scene, width=width, height=height, spp=spp, sampler=sampler,
                                max_depth=max_depth, seed=seed, dtype=dtype,
                                weight_cutoff=weight_cutoff, importance=importance)
    if not isinstance(workers, (int, np.integer)) or workers < 1:
        raise ValueError(f"workers: expected an integer >= 1, got {workers!r}")
    check_film_memory(settings, workers)
    effects = plan_effects(scene, max_depth=settings.max_depth, spp=settings.spp,
                           sampler=settings.sampler)
    bands = _tiles(settings, tile_rows, workers, scheduler)
    start = time.perf_counter()
    image, spp_image, totals = _render_tiles(scene, settings, effects, bands, workers, scheduler,
                                             progress)
    seconds = time.perf_counter() - start
    stats = {
        "rays": dict(totals.rays),
        "rays_total": int(sum(totals.rays.values())),
        "seconds": seconds,
        "effects": sorted(effects | totals.events),
        "lens_samples": totals.drawn["lens"], "time_samples": totals.drawn["time"],
        "width": settings.width, "height": settings.height, "spp": settings.spp,
        "mean_spp": float(spp_image.mean()),
        "sampler": settings.sampler, "max_depth": settings.max_depth, "dtype": settings.dtype,
        "weight_cutoff": settings.weight_cutoff, "seed": settings.seed,
        "importance": settings.importance, "workers": workers, "tiles": len(bands),
    }
    return RenderResult(image, stats, spp_image)


@dataclass
class Tally:
    """What tiles report besides pixels: rays by kind, events seen, lens and time samples drawn."""

    rays: Counter = field(default_factory=Counter)
    events: set = field(default_factory=set)
    drawn: Counter = field(default_factory=Counter)

    def add(self, other: "Tally") -> None:
        self.rays.update(other.rays)
        self.events |= other.events
        self.drawn.update(other.drawn)


def render_band(scene, settings, effects, band):
    """Render the rows ``band = (r0, r1)``: ``((image (r1-r0, W, 3), samples per pixel), Tally)``.

    A module-level function of picklable arguments, so that a process pool or a Dask worker
    can run it.
    """
    tracer = Tracer(scene, effects, settings.max_depth, settings.weight_cutoff, settings.dtype,
                    settings.importance)
    if settings.sampler == "adaptive":
        image, spp_image = _render_adaptive(scene, settings, tracer, band)
    else:
        image, spp_image = _render_fixed(scene, settings, tracer, band)
    return (image, spp_image), Tally(Counter(tracer.rays), set(tracer.events), Counter(tracer.drawn))


def _render_tiles(scene, settings, effects, bands, workers, scheduler, progress):
    w, h = settings.width, settings.height
    # the film is in the render's dtype: a tile's pixels, box-filtered in float64, are rounded
    # to it once, as they arrive
    image, spp_image, totals = np.zeros((h, w, 3), settings.dtype), np.zeros((h, w)), Tally()
    task = partial(render_band, scene, settings, effects)
    bar = _progress_bar(len(bands), progress)
    try:
        for _, tally in run_tiles(task, bands, (image, spp_image), workers, scheduler,
                                  bar.update if bar else None):
            totals.add(tally)
    finally:
        if bar:
            bar.close()
    return image, spp_image, totals


def _tiles(settings, tile_rows, workers, scheduler):
    """Bands of ``tile_rows``; by default chunks, smaller at the end for a pool (guided)."""
    if tile_rows:
        return tile_bands(settings.height, tile_rows)
    if workers > 1 and not scheduler:
        return guided_bands(settings.height, chunk_rows(settings), workers)
    return tile_bands(settings.height, chunk_rows(settings))


def chunk_rows(settings) -> int:
    """Rows per chunk: about ``CHUNK_SAMPLES`` eye samples (the adaptive sampler: 4 a pixel)."""
    spp = 4 if settings.sampler == "adaptive" else settings.spp
    return max(1, CHUNK_SAMPLES // max(1, settings.width * spp))


def _progress_bar(tiles: int, enabled: bool):
    if not enabled or not sys.stderr.isatty():
        return None
    from tqdm import tqdm

    return tqdm(total=tiles, desc="render", unit="tile", delay=1.0, file=sys.stderr, leave=False)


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


def _render_fixed(scene, settings, tracer, band):
    """The rows of ``band`` with a fixed number of samples per pixel, chunk by chunk."""
    w, dtype = settings.width, np.dtype(settings.dtype)
    b0, b1 = band
    image = np.zeros(((b1 - b0) * w, 3))
    for r0, r1 in tile_bands(b1 - b0, chunk_rows(settings)):
        r0, r1 = r0 + b0, r1 + b0
        xy, pixel = sampling.pixel_samples(settings.sampler, w, settings.height, settings.spp,
                                           settings.seed, rows=(r0, r1), dtype=dtype)
        radiance = trace_positions(scene, settings, tracer, xy, rows=(r0, r1))
        image[(r0 - b0) * w:(r1 - b0) * w] = box_filter(pixel - r0 * w, radiance, (r1 - r0) * w)
    return image.reshape(b1 - b0, w, 3), np.full((b1 - b0, w), settings.spp)


def _render_adaptive(scene, settings, tracer, band):
    """The rows of ``band`` with the adaptive sampler, chunk by chunk."""
    w, dtype = settings.width, np.dtype(settings.dtype)
    b0, b1 = band
    image, spp_image = np.zeros((b1 - b0, w, 3)), np.zeros((b1 - b0, w))

    def trace(xy):
        return trace_positions(scene, settings, tracer, np.asarray(xy, dtype=dtype))

    for r0, r1 in tile_bands(b1 - b0, chunk_rows(settings)):
        image[r0:r1], spp_image[r0:r1] = sampling.adaptive_sample(
            trace, w, settings.height, settings.adaptive_threshold, settings.adaptive_max_level,
            dtype=dtype, rng=settings.seed, min_level=settings.adaptive_min_level,
            jitter=settings.adaptive_jitter, rows=(r0 + b0, r1 + b0))
    return image, spp_image
