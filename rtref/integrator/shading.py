"""Local illumination at the hits of a batch: ambient, and for each light its shadow rays and Phong terms.

``I_local = ka Ia C + sum_j S_j I_j f_j (kd C max(0, N.L_j) + ks max(0, R.V)^n)``

with ``C`` the surface colour, ``S_j`` the shadow ray's transmittance towards light ``j``,
``I_j = intensity * color`` and ``f_j`` its falloff (1, ``1/r^2``, or an area light's
estimator factor). A delta light (point, directional) is seen along one direction; an area
light's term is the mean over its ``m`` samples per shading point of such terms
(:mod:`rtref.lights.area`). Shadow rays are cast only where ``N.L > 0`` and the surface has a
diffuse or specular term: elsewhere the light adds nothing, so a shadow ray could not change
the image. A moving object's texture moves with it.
"""

from __future__ import annotations

import numpy as np

from rtref.integrator.rays import take_rows
from rtref.materials.phong import phong_terms
from rtref.util.vecmath import dot

__all__ = ["Shading"]


class Shading:
    """The local illumination of one scene.

    Parameters
    ----------
    world : rtref.shapes.world.World
    materials : rtref.materials.phong.MaterialTable
    lights : list of rtref.base.light.Light
    ambient : ndarray, shape (3,)
        ``Ia``.
    kernels : rtref.base.kernels.Kernels
        ``phong`` and ``shadow_origin`` come from it.
    shadows : bool
        Whether shadow rays are traced at all (the plan's ``shadows``); False: ``S = 1``.
    importance : bool
        Area lights: importance sampling (True) or uniform (False).
    tally : rtref.integrator.whitted.Tally
        Counts the shadow rays.
    recorder : rtref.integrator.recorder.Recorder
    spectra : rtref.spectral.transport.SpectralTransport, optional
        Spectral renders: gives the colours at each ray's wavelengths. None: RGB.
    """

    def __init__(self, world, materials, lights, ambient, kernels, shadows, importance, tally, recorder,
                 spectra=None):
        self.world, self.materials, self.lights, self.ambient = world, materials, lights, ambient
        self.kernels, self.shadows, self.importance = kernels, shadows, importance
        self.tally, self.recorder, self.spectra = tally, recorder, spectra
        # rtref's own Phong and reflect share the hits' mirror directions over the lights (phong_of)
        self.shared_mirror = kernels.own("phong", "reflect")

    def shade(self, rays, hits) -> np.ndarray:
        """``I_local`` (N, 3) at every hit of ``rays``."""
        m, obj = self.materials, hits.obj
        color = m.surface_color(self.world.at_rest(hits.point, obj, rays.time), obj, hits.geometric_normal)
        ambient, light_colors = self.ambient, [light.color for light in self.lights]
        if self.spectra is not None:                # the spectra at each ray's wavelengths
            color, ambient, light_colors = self.spectra.colors(rays, color, ambient, light_colors)
        local = m.ka[obj, None] * ambient * color
        receives = (m.kd[obj] > 0) | (m.ks[obj] > 0)
        diffuse_color = m.kd[obj, None] * color
        terms = self.phong_of(hits, diffuse_color, m.ks[obj], m.shininess[obj])
        origin = self.shadow_origins(hits)
        for j, light in enumerate(self.lights):
            seen = light.towards(hits.point, hits.normal, self.importance)
            u = None if light.delta else np.take(rays.dims.light(j, light.samples), rays.sample, axis=0)
            for k in range(light.samples):                # a loop over light samples, not rays
                sample = seen.sample(None if u is None else u[:, k])
                local += self.light_term(rays, hits, origin, receives, terms, j, light, sample, light_colors[j])
        return local

    def phong_of(self, hits, diffuse_color, ks, shininess):
        """The Phong terms of the hits for one light: ``(N.L, L, S f) -> S f (kd C N.L + ks (R.V)^n)``, (N, 3).

        The ``phong`` kernel, scaled by the light that reaches each hit. Where the kernels say
        that ``phong`` and ``reflect`` are rtref's own (:meth:`rtref.base.kernels.Kernels.own`),
        the mirror directions of the hits (``reflect``'s, which do not depend on the light) are
        taken once for all lights, and the scale is applied inside
        (:func:`rtref.materials.phong.phong_terms`, which rtref's ``phong`` calls too): the same
        formula, fewer passes, and numbers that differ from ``phong(...) * scale`` by an ulp.
        """
        if self.shared_mirror:
            glossy = np.flatnonzero(ks > 0)
            mirror, ks, shininess = take_rows(hits.mirror, glossy), ks[glossy], shininess[glossy]
            return lambda n_dot_l, L, scale: phong_terms(n_dot_l, L, diffuse_color, glossy, mirror, ks,
                                                         shininess, scale)
        to_eye = -hits.direction
        return lambda n_dot_l, L, scale: (self.kernels.phong(hits.normal, L, to_eye, diffuse_color, ks, shininess)
                                          * scale[:, None])

    def shadow_origins(self, hits) -> np.ndarray:
        """Where the shadow rays of the hits start: the ``shadow_origin`` kernel."""
        return self.kernels.shadow_origin(hits.point, hits.normal)

    def light_term(self, rays, hits, origin, receives, terms, j, light, sample, color) -> np.ndarray:
        """``S I f phong`` of one light sample at every hit, (N, 3), with its shadow rays.

        ``color`` is ``I``: ``light.color``, or in a spectral render the light's spectrum at
        each ray's wavelengths (N, m).

        ``terms(N.L, L, S f)``: the Phong terms times the light received (:meth:`phong_of`).
        Area-light samples cast no shadow ray where ``f = 0`` (the sampled point faces away).
        """
        L, r, f = sample
        n_dot_l = dot(hits.normal, L)
        lit = (n_dot_l > 0) & receives
        if not light.delta:
            lit &= f > 0
        lit = np.flatnonzero(lit)
        S = np.zeros(len(hits.obj), dtype=n_dot_l.dtype)
        S[lit] = self.transmittance(take_rows(origin, lit), take_rows(L, lit), r[lit],
                                    None if rays.time is None else rays.time[lit], light.kind)
        received = S if f is None else S * f              # S_j f_j
        term = terms(n_dot_l, L, received)
        term *= color
        self.recorder.shadows(rays, lit, j, take_rows(origin, lit), L, r, S[lit], term, light.kind)
        return term

    def transmittance(self, origin, L, r, time, kind) -> np.ndarray:
        """``S``: 1 unblocked, 0 behind opaque objects, the product of the occluders' kt otherwise."""
        self.tally.rays[kind] += len(origin)
        if not self.shadows:
            return np.ones(len(origin), dtype=origin.dtype)
        return self.world.transmittance(origin, L, r, self.materials.kt, time)
