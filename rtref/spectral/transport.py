"""Spectral transport: what the tracer does differently when its rays carry wavelengths.

In a spectral render every pixel sample draws ``m = HEROES`` (8) wavelengths by hero-wavelength
sampling (:mod:`rtref.spectral.wavelengths`), and the tracer's colour channels hold the radiance
at those wavelengths instead of red, green and blue (``m`` channels instead of 3). The bounce loop
(:mod:`rtref.integrator.whitted`) is the same; three hooks change what it reads:

- *colours* (:meth:`SpectralTransport.begin`, :meth:`SpectralTransport.colors`, :meth:`SpectralTransport.background`): the
  surface colour ``C`` becomes its reflectance spectrum and every light, the ambient light and
  the background their emission spectra, read at each ray's own wavelengths
  (:mod:`rtref.spectral.colorimetry`);
- *splitting* (:meth:`SpectralTransport.split`): a ray that carries several wavelengths and
  reaches a transparent, dispersive surface becomes one ray per wavelength, each carrying its
  own channel alone (the others set to wavelength 0, where every spectrum is 0); Snell's law
  then sends each its own way;
- *indices* (:meth:`SpectralTransport.index`): a dispersive material's index is
  ``n(lambda)`` of the ray's wavelength.

Until a ray meets a dispersive surface it carries all its sample's wavelengths along one path (that
is the point of hero sampling), and so does everything it spawns at non-dispersive surfaces.
At the end, each pixel sample's ``m`` values become CIE XYZ and linear sRGB
(:func:`trace_linear_srgb`, called by :meth:`rtref.context.RenderContext.trace`).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from rtref.spectral.colorimetry import spectral_to_linear_srgb, tables
from rtref.spectral.media import formula_of
from rtref.spectral.wavelengths import HEROES, hero_wavelengths

__all__ = ["SpectralTransport", "sample_wavelengths", "trace_wavelengths", "trace_linear_srgb",
           "dispersed_wavelength"]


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

    def begin(self, wavelength, ambient, light_colors) -> None:
        """Read the spectra at a chunk's sample wavelengths (n_samples, m) once, for all its rays.

        Keeps the basis ``B(lambda)`` (n_samples, m, 3) and the emission ``e(lambda)`` of the
        ambient light, of each light's ``I`` and of the background (n_samples, m); a ray reads
        its sample's rows, times its mask (the wavelengths it carries).
        """
        t = self._tables
        self._basis = t.at(t.basis, wavelength)
        illuminant = t.at(t.illuminant, wavelength)
        emit = lambda rgb: (self._basis @ np.asarray(rgb, dtype=np.float64)) * illuminant   # noqa: E731
        self._ambient = emit(ambient)
        self._lights = [emit(c) for c in light_colors]
        self._background = emit(self.background_rgb)

    def _rows(self, table, rays, at=None):
        """``table`` (n_samples, m) at the rays' samples (or the rays ``at``), zero where a ray does not carry a wavelength."""
        sample, lam = (rays.sample, rays.wavelength) if at is None else (rays.sample[at], rays.wavelength[at])
        return np.where(lam > 0, np.take(table, sample, axis=0), 0).astype(self.dtype)

    def colors(self, rays, color, ambient, light_colors):
        """The reflectance of the hits' colours ``C`` (N, 3 -> N, m), the ambient light and each light's ``I`` (N, m), at the rays' wavelengths.

        ``ambient`` and ``light_colors`` must be those the chunk began with (:meth:`begin`).
        """
        basis = np.take(self._basis, rays.sample, axis=0)                         # (N, m, 3)
        rho = np.einsum("nmc,nc->nm", basis, color.astype(np.float64)).astype(self.dtype)
        return rho, self._rows(self._ambient, rays), [self._rows(e, rays) for e in self._lights]

    def background(self, rays, miss) -> np.ndarray:
        """The background's emission at the wavelengths of the rays ``miss``, (len(miss), m)."""
        return self._rows(self._background, rays, miss)

    def split(self, rays, hits):
        """The rays and hits with every ray that carries several wavelengths at a transparent dispersive hit split by wavelength.

        Ray ``i`` becomes ``m`` rays of the same weight, sample and path so far, the ``k``-th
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


def sample_wavelengths(tracer, dims) -> np.ndarray:
    """Each pixel sample's hero wavelengths (N, m) nm, from its stratified primary number; counted in the tally."""
    lam = hero_wavelengths(dims.wavelength(HEROES))
    tracer.tally.drawn["wavelength"] += lam.size
    return lam


def trace_wavelengths(tracer, origin, direction, wavelength, time=None, dims=None) -> np.ndarray:
    """Spectral radiance (N, m) of eye rays ``origin + t direction`` (N, 3) carrying ``wavelength`` (N, m) nm.

    ``tracer`` is a :class:`rtref.integrator.whitted.Tracer` built with ``spectral=True``;
    ``time`` and ``dims`` as for :meth:`~rtref.integrator.whitted.Tracer.start`.
    """
    lam = np.asarray(wavelength, dtype=np.float64)
    tracer.spectra.begin(lam, tracer.shading.ambient, [light.color for light in tracer.shading.lights])
    batch = tracer.start(origin, direction, time, dims)
    batch.wavelength = lam.astype(tracer.dtype)
    return tracer.trace(batch, len(origin))


def trace_linear_srgb(tracer, origin, direction, wavelength, time=None, dims=None) -> np.ndarray:
    """Linear sRGB (N, 3) of the eye rays of :func:`trace_wavelengths`: their radiance at the wavelengths as CIE XYZ, then sRGB.

    The spectral step of :meth:`rtref.context.RenderContext.trace`
    (:func:`rtref.spectral.colorimetry.spectral_to_linear_srgb`).
    """
    return spectral_to_linear_srgb(trace_wavelengths(tracer, origin, direction, wavelength, time, dims), wavelength)
