"""``rtref.render``: a scene to a linear image, chunk by chunk.

The image is rendered in bands of rows ("chunks") of about ``CHUNK_SAMPLES`` pixel samples
each, so that memory stays bounded whatever the resolution and the samples per pixel, and
the arrays of a chunk stay small enough to work in cache. Random sample positions
are drawn row by row from generators derived from the seed and the row
(:func:`rtref.samplers.chunk_rng`), so the same seed gives the same image whatever the
chunking; so are the distributed dimensions of the samples (lens, time, light and lobe
samples, :mod:`rtref.samplers.dimensions`), drawn only when the scene calls for them.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path

import numpy as np

from rtref.base.kernels import Kernels
from rtref.camera import eye_rays
from rtref.film import save_image
from rtref.integrator.whitted import Tally, Tracer
from rtref.parallel import guided_bands, run_tiles, tile_bands
from rtref.plan import plan_effects
from rtref.samplers import SAMPLERS
from rtref.samplers.dimensions import HashedDimensions, PixelDimensions
from rtref.scene import Scene, check_film_memory

__all__ = ["render", "RenderResult", "resolve_settings", "trace_positions", "CHUNK_SAMPLES"]

CHUNK_SAMPLES = 1 << 16   # of 2^13 to 2^17 the fastest on scenes/bench_spheres.toml (float32 and float64)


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

    def _repr_png_(self) -> bytes:
        """In a notebook (or IPython's display), the image as 8-bit sRGB PNG."""
        from rtref.display import render_png

        return render_png(self.image)

    def _repr_html_(self) -> str:
        """In a notebook, the image with a caption: size, spp, seconds, rays by kind."""
        from rtref.display import render_html

        return render_html(self.image, self.stats)


def resolve_settings(scene: Scene, **overrides):
    """The scene's ``[render]`` settings with the non-None ``overrides`` applied.

    They are checked exactly like the ``[render]`` table of a scene file.

    Raises
    ------
    rtref.SceneError
        (a ``ValueError``) naming the setting, what was expected and what was given.
    """
    from rtref.scene import with_overrides

    return with_overrides(scene, **overrides).render


def render(scene, width=None, height=None, spp=None, sampler=None, max_depth=None, seed=None,
           dtype=None, weight_cutoff=None, importance=None, progress=False, workers=1,
           tile_rows=None, scheduler=None, kernels=None, spectral=None) -> RenderResult:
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
        kept for the next render; :func:`rtref.parallel.workers.shutdown_pool` stops them.
    tile_rows : int, optional
        Rows per tile; default: one chunk of about ``CHUNK_SAMPLES`` samples (with
        ``workers`` > 1, smaller tiles at the end: :func:`rtref.parallel.guided_bands`).
    scheduler : str, optional
        Address of a Dask distributed scheduler to send the tiles to.
    kernels : rtref.base.kernels.Kernels, optional
        The formulas to render with (rtref's own by default). Kernels that are not all
        rtref's own (a student's) render in this process: ``workers`` and ``scheduler`` are
        then not used, as other processes could not import a student's functions.
    spectral : bool, optional
        None: render spectrally exactly when some material disperses (the plan's
        ``dispersion``); True: spectrally in any case; False: in RGB, a dispersive material
        then refracting with its index at the helium d line (587.56 nm). See :mod:`rtref.spectral`.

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
    kernels = Kernels() if kernels is None else kernels
    if not isinstance(kernels, Kernels):
        raise ValueError(f"kernels: expected an rtref.base.kernels.Kernels, got {type(kernels).__name__}")
    if kernels.replaced():
        workers, scheduler = 1, None
    check_film_memory(settings, workers)
    effects = plan_effects(scene, max_depth=settings.max_depth, spp=settings.spp,
                           sampler=settings.sampler)
    spectral = spectral_render(effects, spectral)
    bands = _tiles(settings, tile_rows, workers, scheduler)
    accelerators = prepare_shapes(scene)
    start = time.perf_counter()
    image, spp_image, totals = _render_tiles(scene, settings, effects, kernels, bands, workers, scheduler,
                                             progress, spectral)
    seconds = time.perf_counter() - start
    stats = {
        "rays": dict(totals.rays),
        "rays_total": int(sum(totals.rays.values())),
        "seconds": seconds,
        "effects": sorted(effects | totals.events),
        "lens_samples": totals.drawn["lens"], "time_samples": totals.drawn["time"],
        "spectral": spectral, "wavelength_samples": totals.drawn["wavelength"],
        "width": settings.width, "height": settings.height, "spp": settings.spp,
        "mean_spp": float(spp_image.mean()),
        "sampler": settings.sampler, "max_depth": settings.max_depth, "dtype": settings.dtype,
        "weight_cutoff": settings.weight_cutoff, "seed": settings.seed,
        "importance": settings.importance, "workers": workers, "tiles": len(bands),
        "kernels_replaced": kernels.replaced(),
    }
    if accelerators:
        stats["meshes"] = accelerators
    return RenderResult(image, stats, spp_image)


def prepare_shapes(scene) -> dict:
    """What the shapes build before the tiles (a mesh's BVH), once, so that every tile shares it; its stats.

    Each shape class builds in its ``prepare(records)`` (:meth:`rtref.base.shape.Shape.prepare`);
    the built structures travel with the scene to the tiles and the worker processes. The
    shapes that need nothing (spheres, planes) build nothing and add no stats.
    """
    from rtref.shapes import SHAPES

    stats = {}
    for name, cls in SHAPES.items():
        records = [o for o in scene.objects if o.type == name]
        if records:
            stats.update(cls.prepare(records))
    return stats


def spectral_render(effects: set, spectral) -> bool:
    """Whether to render spectrally (``spectral`` None: where the plan has ``dispersion``).

    Without it, ``dispersion`` leaves the plan: nothing disperses in an RGB render.
    """
    if spectral is not None and not isinstance(spectral, (bool, np.bool_)):
        raise ValueError(f"spectral: expected None, True or False, got {spectral!r}")
    spectral = "dispersion" in effects if spectral is None else bool(spectral)
    if not spectral:
        effects.discard("dispersion")
    return spectral


def render_band(scene, settings, effects, kernels, band, spectral=False):
    """Render the rows ``band = (r0, r1)``: ``((image (r1-r0, W, 3), samples per pixel), Tally)``.

    A module-level function of picklable arguments, so that a process pool or a Dask worker
    can run it. The band is rendered chunk by chunk, by the scene's sampler.
    """
    tracer = Tracer(scene, effects, settings.max_depth, settings.weight_cutoff, settings.dtype,
                    settings.importance, kernels, spectral=spectral)
    sampler = SAMPLERS[settings.sampler](settings, kernels)
    trace_samples = trace_positions
    if spectral:
        from rtref.spectral.transport import trace_spectral as trace_samples

    def trace(xy, rows):
        return trace_samples(scene, settings, tracer, xy, rows=rows)

    b0, b1 = band
    image, spp_image = np.zeros((b1 - b0, settings.width, 3)), np.zeros((b1 - b0, settings.width))
    for r0, r1 in tile_bands(b1 - b0, chunk_rows(settings)):
        image[r0:r1], spp_image[r0:r1] = sampler.render_rows(trace, (r0 + b0, r1 + b0))
    return (image, spp_image), tracer.tally


def _render_tiles(scene, settings, effects, kernels, bands, workers, scheduler, progress, spectral=False):
    w, h = settings.width, settings.height
    # the film is in the render's dtype: a tile's pixels, box-filtered in float64, are rounded
    # to it once, as they arrive
    image, spp_image, totals = np.zeros((h, w, 3), settings.dtype), np.zeros((h, w)), Tally()
    task = partial(render_band, scene, settings, effects, kernels)
    if spectral:
        task = partial(task, spectral=True)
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
    """Rows per chunk: about ``CHUNK_SAMPLES`` eye samples (the sampler says how many a pixel costs)."""
    spp = SAMPLERS[settings.sampler].eye_rays_per_pixel(settings.spp)
    return max(1, CHUNK_SAMPLES // max(1, settings.width * spp))


def _progress_bar(tiles: int, enabled: bool):
    """A bar of the tiles: in a notebook a notebook bar, on a terminal a terminal bar, else None."""
    from rtref.display import progress_bar

    return progress_bar(tiles, "render", "tile", enabled, delay=1.0, leave=False)


def trace_positions(scene, settings, tracer, xy, rows=None, select=None):
    """Radiance (N, 3) of eye rays through the pixel-unit positions ``xy`` (N, 2).

    Parameters
    ----------
    rows : (int, int), optional
        The band of rows whose pixel samples ``xy`` are (in the order of
        :func:`rtref.samplers.pixel_samples`): their distributed dimensions are stratified per
        pixel. None: positions chosen by the adaptive sampler, whose dimensions are hashed
        from the positions.
    select : ndarray of int, optional
        ``xy`` are only these samples of the band (one pixel's, for a ray tree).
    """
    dims = None
    if tracer.distributed:
        disk_map = tracer.kernels.concentric_disk
        if rows is None:
            dims = HashedDimensions(settings.seed, xy, xy.dtype, disk_map)
        else:
            dims = PixelDimensions(settings.seed, settings.width, settings.spp, rows, xy.dtype, select, disk_map)
    origin, direction = eye_rays(scene.camera, xy, settings.width, settings.height,
                                 tracer.lens_samples(dims))
    # the eye batch is not bound to a name here: the tracer frees it after its first compaction
    return tracer.trace(tracer.start(origin, direction, tracer.time_samples(dims), dims), len(xy))
