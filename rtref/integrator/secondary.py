"""Secondary rays: the reflection and transmission rays of the next recursion level.

Each child ray carries its parent's weight times the factor of its hit (``kr``, ``kt``, or the
Fresnel split of ``kt``); a child whose weight is zero or below the cutoff is not traced (it
could change its pixel by less than the cutoff). On rough materials the rays are fuzzy
(Cook's glossy reflection and transmission, :mod:`rtref.materials.glossy`): drawn in a lobe
around the ideal direction, their weights times ``p / pdf``.
"""

from __future__ import annotations

import numpy as np

from rtref.integrator.rays import RayBatch
from rtref.materials.glossy import glossy_directions
from rtref.util.vecmath import dot, take_rows

__all__ = ["SecondaryRays", "ray_kinds"]


def ray_kinds(kind: str, rough: np.ndarray | None):
    """The kind of each new ray: ``kind``, or ``glossy_<kind>`` where ``rough`` is True (one name, or an array)."""
    if rough is None or not rough.any():
        return kind
    return np.where(rough, "glossy_" + kind, kind)


class SecondaryRays:
    """Spawns the reflection and transmission rays of one scene.

    Parameters
    ----------
    materials : rtref.materials.phong.MaterialTable
    effects : set of str
        The plan: ``reflection``, ``transmission``, ``glossy_reflection``, ``glossy_transmission``.
    weight_cutoff : float
    importance : bool
        Glossy lobes: importance sampling (True) or uniform (False).
    kernels : rtref.base.kernels.Kernels
        ``refract`` and ``fresnel_dielectric`` come from it.
    tally, recorder
        Count the rays and the events; record the ray tree.
    spectra : rtref.spectral.transport.SpectralTransport, optional
        Spectral renders: splits the rays at dispersive surfaces by wavelength and gives each
        its own index. None: RGB.
    """

    def __init__(self, materials, effects, weight_cutoff, importance, kernels, tally, recorder, spectra=None):
        self.materials, self.effects, self.weight_cutoff = materials, effects, weight_cutoff
        self.importance, self.kernels, self.tally, self.recorder = importance, kernels, tally, recorder
        self.spectra = spectra

    def spawn(self, rays: RayBatch, hits, depth: int) -> RayBatch:
        """The reflection and transmission rays of level ``depth``, weighted, cut off and compacted."""
        if self.spectra is not None:     # at a dispersive surface, each wavelength goes its own way
            rays, hits = self.spectra.split(rays, hits)
        m, obj = self.materials, hits.obj
        reflect_weight = rays.weight * m.kr[obj]
        children = []
        if "transmission" in self.effects:
            rows = np.flatnonzero(m.kt[obj] > 0)
            transmitted, fresnel_part = self.transmission(rays, hits, rows, depth)
            reflect_weight[rows] += fresnel_part
            children.append(transmitted)
        if "reflection" in self.effects or "transmission" in self.effects:
            children.insert(0, self.reflection(rays, hits, reflect_weight, depth))
        children = [c for c in children if c is not None and len(c)]
        if not children:
            return rays.take(np.zeros(0, dtype=np.intp))
        return RayBatch.concatenate(children)

    def keep(self, weight):
        """Rows whose weight can still change the image: ``w > 0`` and ``w >= cutoff``."""
        return np.flatnonzero((weight > 0) & (weight >= self.weight_cutoff))

    def count(self, kind, n, rough=None):
        """Count ``n`` new rays of ``kind``, those where ``rough`` is True as ``glossy_<kind>``."""
        if rough is None:
            self.tally.rays[kind] += n
            return
        glossy = int(np.count_nonzero(rough))
        if glossy:
            self.tally.rays["glossy_" + kind] += glossy
        if n > glossy:
            self.tally.rays[kind] += n - glossy

    def reflection(self, rays, hits, weight, depth):
        """Mirror rays ``R = D - 2 (D.N) N`` carrying ``weight`` (kr, plus any reflected kt)."""
        rows = self.keep(weight)
        if not len(rows):
            return None
        direction, weight, rough = take_rows(hits.mirror, rows), weight[rows], None
        if "glossy_reflection" in self.effects:
            direction, weight, rough = self.fuzzy("reflection", rays, hits, rows, direction, weight, depth, 1)
            again = self.keep(weight)
            rows, direction, weight, rough = rows[again], take_rows(direction, again), weight[again], rough[again]
        child = rays.children(rows, take_rows(hits.above, rows), direction, weight)
        self.count("reflection", len(rows), rough)
        child.node = self.recorder.new_rays(ray_kinds("reflection", rough), depth, child, rays, rows)
        return child

    def fuzzy(self, kind, rays, hits, rows, direction, weight, depth, side):
        """Perturb the ideal directions of the rough rows in their glossy lobes.

        Parameters
        ----------
        kind : {"reflection", "transmission"}
        rows : ndarray of int
            The hits the rays leave from; ``direction`` (len(rows), 3) and ``weight`` are theirs.
        side : {+1, -1}
            Which side of the shading normal the rays must leave by (see :mod:`rtref.materials.glossy`).

        Returns
        -------
        direction, weight : ndarray
            With the rough rows' directions drawn from the lobe (per pixel sample, from the
            ``kind`` lobe stream of this depth) and their weights times ``p / pdf``.
        rough : ndarray of bool
            Which rows are rough (their rays are ``glossy_<kind>``).
        """
        roughness = self.materials.roughness[hits.obj[rows]]
        rough = roughness > 0
        at = np.flatnonzero(rough)
        if len(at):
            u = np.take(rays.dims.lobe(kind, depth), rays.sample[rows[at]], axis=0)
            d, f = glossy_directions(take_rows(direction, at), take_rows(hits.normal, rows[at]), side,
                                     roughness[at], u, self.importance)
            direction, weight = direction.copy(), weight.copy()
            direction[at] = d
            weight[at] *= f
        return direction, weight, rough

    def interface(self, rays, hits, rows):
        """The indices ``n1``, ``n2`` on both sides of the transparent hits ``rows``.

        ``n1`` is the index of the medium the ray travels in and ``n2`` that of the medium
        beyond the surface: entering an object (front face), ``n2`` is its ``ior``; leaving it
        (back face, ``D.Ng > 0``), ``n1`` is its ``ior`` and ``n2`` the medium below it on the
        ray's stack of media.
        """
        ior, inside, top = self.materials.ior[hits.obj[rows]], hits.inside[rows], rays.top[rows]
        if self.spectra is not None:     # a dispersive medium's index at each ray's wavelength
            ior = self.spectra.index(ior, rays, hits.obj[rows], rows)
        here = rays.media[rows, top]
        below = rays.media[rows, np.maximum(top - 1, 0)]
        return np.where(inside, ior, here), np.where(inside, below, ior)

    def fresnel_split(self, d, normal, n1, n2, tir, fresnel):
        """``F``: the part of ``kt`` that is reflected, ``F_dielectric(cos_i)`` where Fresnel weighting is on, 1 under TIR."""
        cos_i = np.clip(-dot(d, normal), 0, 1)
        F = np.where(fresnel, self.kernels.fresnel_dielectric(cos_i, n1, n2), 0)
        return np.where(tir, 1, F).astype(d.dtype)

    def transmission(self, rays, hits, rows, depth):
        """Refracted rays at the transparent hits ``rows``, and the weight that goes to reflection.

        Notes
        -----
        Snell's law gives the direction (:meth:`interface` the indices). With Fresnel weighting
        the reflectance ``F`` splits ``kt``: ``kt F`` is reflected and ``kt (1 - F)``
        transmitted. Under total internal reflection ``F = 1``: the whole transmitted weight
        goes along the reflected direction. Each transmitted ray's stack of media grows when
        it enters an object and shrinks when it leaves one.
        """
        m, obj = self.materials, hits.obj[rows]
        d, normal = take_rows(hits.direction, rows), take_rows(hits.normal, rows)
        n1, n2 = self.interface(rays, hits, rows)
        direction, tir = self.kernels.refract(d, normal, n1, n2)
        F = self.fresnel_split(d, normal, n1, n2, tir, m.fresnel[obj])
        kt = rays.weight[rows] * m.kt[obj]
        if tir.any():
            self.tally.events.add("total_internal_reflection")
        self.recorder.interfaces(rays, rows, n1, n2, tir)
        keep = self.keep(kt * (1 - F))
        at, direction, weight, rough = rows[keep], take_rows(direction, keep), (kt * (1 - F))[keep], None
        if "glossy_transmission" in self.effects:
            direction, weight, rough = self.fuzzy("transmission", rays, hits, at, direction, weight, depth, -1)
            again = self.keep(weight)
            keep, at, weight, rough = keep[again], at[again], weight[again], rough[again]
            direction = take_rows(direction, again)
        child = rays.children(at, take_rows(hits.below, at), direction, weight)
        entering = ~hits.inside[rows][keep]
        child.top = np.where(entering, child.top + 1, np.maximum(child.top - 1, 0))
        child.media[entering, child.top[entering]] = n2[keep][entering]     # entering: n2 is the ior
        self.count("transmission", len(keep), rough)
        child.node = self.recorder.new_rays(ray_kinds("transmission", rough), depth, child, rays, at)
        return child, kt * F
