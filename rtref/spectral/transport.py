"""Spectral transport: what the tracer does differently when its rays carry wavelengths.

In a spectral render every pixel sample draws three wavelengths by hero-wavelength sampling
(:mod:`rtref.spectral.wavelengths`), and the tracer's three colour channels hold the radiance
at those wavelengths instead of red, green and blue. The bounce loop
(:mod:`rtref.integrator.whitted`) is the same; three hooks change what it reads:

- *colours* (:meth:`SpectralTransport.colors`, :meth:`SpectralTransport.background`): the
  surface colour ``C`` becomes its reflectance spectrum and every light, the ambient light and
  the background their emission spectra, read at each ray's own wavelengths
  (:mod:`rtref.spectral.colorimetry`);
- *splitting* (:meth:`SpectralTransport.split`): a ray that carries several wavelengths and
  reaches a transparent, dispersive surface becomes one ray per wavelength, each carrying its
  own channel alone (the others set to wavelength 0, where every spectrum is 0); Snell's law
  then sends each its own way;
- *indices* (:meth:`SpectralTransport.index`): a dispersive material's index is
  ``n(lambda)`` of the ray's wavelength.

Until a ray meets a dispersive surface it carries all three wavelengths along one path (that
is the point of hero sampling), and so does everything it spawns at non-dispersive surfaces.
At the end, each pixel sample's three values become CIE XYZ and linear sRGB
(:func:`trace_spectral`).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from rtref.camera import eye_rays
from rtref.samplers.dimensions import HashedDimensions, PixelDimensions
from rtref.spectral.colorimetry import reflectance, spectral_to_linear_srgb, tables
from rtref.spectral.media import formula_of
from rtref.spectral.wavelengths import HEROES, hero_wavelengths

__all__ = ["SpectralTransport", "trace_spectral", "dispersed_wavelength"]


def dispersed_wavelength(wavelength: np.ndarray) -> np.ndarray:
    """The one wavelength (nm) of each dispersed ray, NaN for a ray that carries several, (N,)."""
    carried = np.count_nonzero(wavelength, axis=-1)
    return np.where(carried == 1, wavelength.max(axis=-1), np.nan)


class SpectralTransport:
    """The spectral hooks of one scene's tracer.

    Parameters
    ----------
    scene : Scene
    materials : rtref.materials.phong.MaterialTable
    dtype : numpy dtype
    """

    def __init__(self, scene, materials, dtype):
        self.dtype = np.dtype(dtype)
        self.channels = HEROES
        self.materials = materials
        mats = [scene.materials[o.material] for o in scene.objects]
        formulas = [formula_of(m.ior) for m in mats]
        self.dispersive = np.asarray([f is not None for f in formulas], dtype=bool)
        self.splits = self.dispersive & (materials.kt > 0)
        self.formulas = {}                           # formula -> the object ids that use it
        for i, f in enumerate(formulas):
            if f is not None:
                self.formulas.setdefault(f, []).append(i)
        self.background_rgb = np.asarray(scene.render.background, dtype=np.float64)
        self._tables = tables()

    def emission(self, rgb, wavelength) -> np.ndarray:
        """``e(lambda)`` of one light colour ``rgb`` (3,) at the rays' wavelengths (N, 3), in the dtype."""
        t = self._tables
        values = reflectance(np.asarray(rgb, dtype=np.float64), wavelength) * t.at(t.illuminant, wavelength)
        return values.astype(self.dtype)

    def colors(self, rays, color, ambient, light_colors):
        """The reflectance of the hits' colours ``C`` (N, 3), the ambient light and each light's ``I``, at the rays' wavelengths."""
        lam = rays.wavelength
        rho = reflectance(color.astype(np.float64)[:, None, :], lam[:, :, None])[..., 0]   # (N, 3)
        return (rho.astype(self.dtype), self.emission(ambient, lam),
                [self.emission(c, lam) for c in light_colors])

    def background(self, rays, miss) -> np.ndarray:
        """The background's emission at the wavelengths of the rays ``miss``, (len(miss), 3)."""
        return self.emission(self.background_rgb, rays.wavelength[miss])

    def split(self, rays, hits):
        """The rays and hits with every ray that carries several wavelengths at a transparent dispersive hit split in three.

        Ray ``i`` becomes three rays of the same weight, sample and path so far, the ``k``-th
        carrying wavelength ``k`` alone (``wavelength = lambda_k e_k``).
        """
        several = np.count_nonzero(rays.wavelength, axis=1) > 1
        at = self.splits[hits.obj] & several
        if not at.any():
            return rays, hits
        keep, part = np.flatnonzero(~at), np.flatnonzero(at)
        idx = np.concatenate([keep, np.repeat(part, HEROES)])
        rays, hits = rays.take(idx), _take_hits(hits, idx)
        one = np.tile(np.eye(HEROES, dtype=rays.wavelength.dtype), (len(part), 1))
        rays.wavelength[len(keep):] *= one
        return rays, hits

    def index(self, ior, rays, obj, rows) -> np.ndarray:
        """``ior`` (the materials' ``n_d`` at the hits ``rows``) with each dispersive one's ``n(lambda)`` of the ray's wavelength."""
        if not self.formulas:
            return ior
        ior = ior.copy()
        lam = dispersed_wavelength(rays.wavelength[rows])
        for formula, ids in self.formulas.items():
            here = np.flatnonzero(np.isin(obj, ids) & np.isfinite(lam))
            if len(here):
                ior[here] = formula.index(lam[here] / 1000.0)
        return ior


def _take_hits(hits, idx):
    """The rows ``idx`` of every array of a :class:`rtref.integrator.whitted.Hits`."""
    return dataclasses.replace(hits, **{f.name: np.take(getattr(hits, f.name), idx, axis=0)
                                        for f in dataclasses.fields(hits)})


def sample_wavelengths(settings, tracer, dims) -> np.ndarray:
    """Each pixel sample's hero wavelengths (N, 3) nm, from its stratified primary number; counted in the tally."""
    lam = hero_wavelengths(dims.wavelength(HEROES))
    tracer.tally.drawn["wavelength"] += lam.size
    return lam


def trace_spectral(scene, settings, tracer, xy, rows=None, select=None):
    """Linear sRGB (N, 3) of the pixel samples at ``xy``, traced spectrally.

    The spectral counterpart of :func:`rtref.renderer.trace_positions` (same arguments): each
    sample draws its wavelengths, its eye ray carries them, and the radiance at them becomes
    CIE XYZ and then linear sRGB (:func:`rtref.spectral.colorimetry.spectral_to_linear_srgb`).
    """
    disk_map = tracer.kernels.concentric_disk
    if rows is None:
        dims = HashedDimensions(settings.seed, xy, xy.dtype, disk_map)
    else:
        dims = PixelDimensions(settings.seed, settings.width, settings.spp, rows, xy.dtype, select, disk_map)
    lam = sample_wavelengths(settings, tracer, dims)
    origin, direction = eye_rays(scene.camera, xy, settings.width, settings.height, tracer.lens_samples(dims))
    batch = tracer.start(origin, direction, tracer.time_samples(dims), dims)
    batch.wavelength = lam.astype(tracer.dtype)
    radiance = tracer.trace(batch, len(xy))
    return spectral_to_linear_srgb(radiance, lam)
