"""The recursive (Whitted) ray tracer as a wavefront, with the distributed effects.

The lecture's trace algorithm is recursive, one ray at a time::

    Trace(ray):
        find the nearest intersection; if none, return the background
        colour = local illumination (ambient + for each light: shadow ray, Phong terms)
        if depth < max_depth:
            colour += kr * Trace(reflection ray)
            colour += kt * Trace(transmission ray)
        return colour

Here the recursion is unrolled into levels: level 0 holds all eye rays of a chunk, level
``k + 1`` all reflection and transmission rays spawned at level ``k``. Each ray carries the
product of the factors along its path (its ``weight``) and the pixel sample it belongs to, so
what it finds is added straight into that sample: the sum over the tree equals the
recursive result. Every stage works on a whole batch; rays that are done are compacted
away (``flatnonzero`` once, then ``take``).

Distributed ray tracing (Cook 1984) adds, only where the scene calls for it: shadow rays
to sampled points of area lights (``area_shadow``, :mod:`rtref.lights.area`), reflection and
transmission rays perturbed in a lobe around the ideal ray (``glossy_reflection``,
``glossy_transmission``, :mod:`rtref.materials.glossy`), eye rays from points on a lens
(:func:`rtref.camera.thin_lens`) and at times in the shutter interval, which every ray of
the sample keeps (its shadow and reflection rays see the scene at that same time). The
sampled values come per pixel sample from :mod:`rtref.samplers.dimensions`.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from rtref import optics
from rtref.lights.area import AREA_LIGHT_TYPES, AreaLight, LightSampler
from rtref.camera import shutter_times
from rtref.shapes.world import World
from rtref.materials.glossy import glossy_directions
from rtref.lights.point import light_color, light_directions
from rtref.materials.phong import MaterialTable, phong_power
from rtref.integrator.rays import RayBatch, offset_scale, take_rows
from rtref.util.vecmath import dot
from rtref.scene import Scene

__all__ = ["Tracer", "Hits", "accumulate", "phong_power", "DISTRIBUTED_EFFECTS"]

DISTRIBUTED_EFFECTS = frozenset({"glossy_reflection", "glossy_transmission", "soft_shadows",
                                 "depth_of_field", "motion_blur"})


def accumulate(radiance: np.ndarray, sample: np.ndarray, values: np.ndarray) -> None:
    """``radiance[sample[i]] += values[i]`` for every ``i``, repeated samples summed (bincount)."""
    n = len(radiance)
    for c in range(3):
        radiance[:, c] += np.bincount(sample, weights=values[:, c], minlength=n)


def _rows_of(a, idx):
    return None if a is None else a[idx]


@dataclass
class Hits:
    """The surface points that a batch of rays reached.

    ``normal`` is the shading normal ``N``, turned to face the incoming ray;
    ``geometric_normal`` is the outward ``Ng``; ``inside`` is True where the ray met the
    surface from the back (it was travelling inside the object). ``mirror`` is the mirror
    direction ``R = D - 2 (D.N) N``. ``above`` and ``below`` are the hit points moved off the
    surface to the side of ``N`` (where reflection and shadow rays leave) and to the other
    side (where transmission rays leave), see :func:`rtref.integrator.rays.offset_scale`.
    """

    point: np.ndarray
    direction: np.ndarray
    normal: np.ndarray
    geometric_normal: np.ndarray
    inside: np.ndarray
    obj: np.ndarray
    t: np.ndarray
    mirror: np.ndarray
    above: np.ndarray
    below: np.ndarray


class Phong(NamedTuple):
    """The per-hit Phong coefficients that every light's terms use.

    ``diffuse_color = kd C`` (N, 3); ``receives``: rows with a diffuse or specular term;
    ``glossy``: the rows with ``ks > 0``, and their mirror directions, ``ks`` and exponents.
    """

    diffuse_color: np.ndarray
    receives: np.ndarray
    glossy: np.ndarray
    mirror: np.ndarray
    ks: np.ndarray
    shininess: np.ndarray


class Tracer:
    """Traces ray batches through one scene.

    Parameters
    ----------
    scene : Scene
    effects : set of str
        What :func:`rtref.plan.plan_effects` decided; stages outside it do not run.
    max_depth : int
        The deepest recursion level (0: eye rays and local shading only).
    weight_cutoff : float
        Child rays whose weight is below it are not traced (0: only zero-weight rays are dropped).
    dtype : numpy dtype
    importance : bool
        Sample area lights and glossy lobes by importance (True) or uniformly (False).
    """

    def __init__(self, scene: Scene, effects, max_depth: int, weight_cutoff: float, dtype,
                 importance: bool = True):
        self.dtype = np.dtype(dtype)
        self.camera = scene.camera
        self.importance = importance
        self.area_lights = {j: AreaLight(light, self.dtype) for j, light in enumerate(scene.lights)
                            if light.type in AREA_LIGHT_TYPES}
        # without motion blur the picture is taken at one instant, the shutter's opening time
        instant = 0.0 if "motion_blur" in effects else scene.camera.shutter[0]
        self.world = World(scene, self.dtype, instant)
        self.materials = MaterialTable(scene, self.dtype)
        self.lights = scene.lights
        self.background = np.asarray(scene.render.background, dtype=self.dtype)
        self.ambient = np.asarray(scene.render.ambient, dtype=self.dtype)
        self.effects = set(effects)
        self.max_depth = max_depth
        self.weight_cutoff = weight_cutoff
        self.media_depth = max_depth + 2
        self.rays = Counter()         # rays traced, by kind
        self.events = set()           # effects seen while tracing, e.g. total_internal_reflection
        self.drawn = Counter()        # distributed samples drawn: lens, time
        self.distributed = bool(self.effects & DISTRIBUTED_EFFECTS)
        self.dims = None              # the distributed dimensions of the batch being traced

    # -- the wavefront loop -------------------------------------------------------------

    def lens_samples(self, dims):
        """Points of the unit disk (N, 2) for the eye rays' lens, or None without depth of field."""
        if "depth_of_field" not in self.effects:
            return None
        lens = dims.lens()
        self.drawn["lens"] += len(lens)
        return lens

    def time_samples(self, dims):
        """The eye rays' times (N,) in the shutter interval, or None without motion blur."""
        if "motion_blur" not in self.effects:
            return None
        fraction = dims.time()
        self.drawn["time"] += len(fraction)
        return shutter_times(self.camera, fraction)

    def start(self, origin, direction, log=None, time=None) -> RayBatch:
        """A batch of eye rays, one per pixel sample, each of weight 1 and in air (n = 1)."""
        n = len(origin)
        batch = RayBatch(origin, direction, np.ones(n, self.dtype), np.arange(n), time=time)
        if "transmission" in self.effects:
            batch.media = np.ones((n, self.media_depth), dtype=self.dtype)
            batch.top = np.zeros(n, dtype=np.intp)
        self.rays["eye"] += n
        if log is not None:
            batch.node = log.new_rays("eye", 0, batch, np.full(n, -1), np.ones(n))
        return batch

    def trace(self, rays: RayBatch, n_samples: int, log=None, dims=None) -> np.ndarray:
        """Radiance of each pixel sample, (n_samples, 3) float64, from the batch of eye rays.

        ``dims``: the samples' distributed dimensions (:mod:`rtref.samplers.dimensions`), needed when
        the effects include area lights or glossy lobes.
        """
        if dims is None and self.effects & {"soft_shadows", "glossy_reflection", "glossy_transmission"}:
            raise ValueError("dims: this scene has area lights or rough materials; pass the samples' "
                             "distributed dimensions (rtref.samplers.dimensions.PixelDimensions), got None")
        self.dims = dims
        radiance = np.zeros((n_samples, 3))
        for depth in range(self.max_depth + 1):
            t, obj = self.world.nearest(rays.origin, rays.direction, rays.time)
            hit = np.isfinite(t)
            miss = np.flatnonzero(~hit)
            accumulate(radiance, rays.sample[miss], rays.weight[miss, None] * self.background)
            if log is not None:
                log.misses(rays.node[miss], rays.weight[miss, None] * self.background)
            idx = np.flatnonzero(hit)
            rays = rays.take(idx)
            hits = self.surface(rays, t[idx], obj[idx])
            if log is not None:
                log.hits(rays.node, hits)
            local = self.shade(rays, hits, log)
            contribution = rays.weight[:, None] * local
            accumulate(radiance, rays.sample, contribution)
            if log is not None:
                log.contributions(rays.node, contribution)
            if depth == self.max_depth:
                break
            rays = self.spawn(rays, hits, depth + 1, log)
            if not len(rays):
                break
        return radiance

    def surface(self, rays: RayBatch, t, obj) -> Hits:
        """Hit points ``P = O + t D``, their normals, mirror directions and offset origins."""
        point, ng = self.world.refine(rays.origin + t[:, None] * rays.direction, obj, rays.time)
        inside = dot(rays.direction, ng) > 0
        normal = np.where(inside[:, None], -ng, ng)
        offset = offset_scale(point)[:, None] * normal
        mirror = optics.reflect(rays.direction, normal)
        return Hits(point, rays.direction, normal, ng, inside, obj, t, mirror,
                    point + offset, point - offset)

    # -- local illumination ---------------------------------------------------------------

    def shade(self, rays: RayBatch, hits: Hits, log=None) -> np.ndarray:
        """Phong local illumination with shadow rays, at every hit (N, 3).

        Notes
        -----
        ``I_local = ka Ia C + sum_j S_j I_j f(r_j) (kd C max(0, N.L_j) + ks max(0, R.V)^n)``

        with ``C`` the surface colour, ``S_j`` the shadow ray's transmittance towards light
        ``j``, and ``R.V`` computed as ``R_V.L`` (``R_V`` the mirror image of the incoming
        ray: the same number). Shadow rays are cast only where ``N.L > 0`` and the surface
        has a diffuse or specular term: elsewhere the light adds nothing, so a shadow ray
        could not change the image. The highlight is computed only on glossy rows (ks > 0).
        An area light's term is the mean over its samples of such terms
        (:meth:`area_light`). A moving object's texture moves with it.
        """
        m, obj = self.materials, hits.obj
        color = m.surface_color(self.world.at_rest(hits.point, obj, rays.time), obj,
                                hits.geometric_normal)
        local = m.ka[obj, None] * self.ambient * color
        glossy = np.flatnonzero(m.ks[obj] > 0)
        phong = Phong(m.kd[obj, None] * color, (m.kd[obj] > 0) | (m.ks[obj] > 0), glossy,
                      take_rows(hits.mirror, glossy), m.ks[obj[glossy]], m.shininess[obj[glossy]])
        for j, light in enumerate(self.lights):
            if j in self.area_lights:
                local += self.area_light(rays, hits, phong, j, log)
            else:
                L, r, falloff = light_directions(light, hits.point)
                local += self.light_term(rays, hits, phong, j, L, r, falloff, "shadow", log)
        return local

    def light_term(self, rays, hits, phong: Phong, j: int, L, r, falloff, kind="shadow", log=None):
        """The Phong terms of light ``j`` seen along ``L`` at distance ``r``, with their shadow rays, (N, 3).

        ``S I f (kd C max(0, N.L) + ks max(0, R.L)^n)``; ``falloff`` is ``f`` (None: 1).
        Area-light samples (``kind = "area_shadow"``) cast no shadow ray where ``f = 0``.
        """
        n_dot_l = dot(hits.normal, L)
        lit = (n_dot_l > 0) & phong.receives
        if kind == "area_shadow":
            lit &= falloff > 0
        lit = np.flatnonzero(lit)
        S = np.zeros(len(hits.obj), dtype=self.dtype)
        S[lit] = self.shadow_transmittance(take_rows(hits.above, lit), take_rows(L, lit), r[lit],
                                           _rows_of(rays.time, lit), kind)
        received = S if falloff is None else S * falloff     # S_j f(r_j)
        specular = np.zeros_like(S)
        r_dot_v = np.maximum(dot(phong.mirror, take_rows(L, phong.glossy)), 0)
        specular[phong.glossy] = phong.ks * received[phong.glossy] * phong_power(r_dot_v, phong.shininess)
        term = (phong.diffuse_color * (received * n_dot_l)[:, None] + specular[:, None])
        term *= light_color(self.lights[j], self.dtype)
        if log is not None:
            log.shadows(rays.node[lit], j, hits.above[lit], L[lit], r[lit], S[lit],
                        rays.weight[lit, None] * term[lit], kind)
        return term

    def area_light(self, rays, hits, phong: Phong, j: int, log=None) -> np.ndarray:
        """The terms of area light ``j``: the mean over its ``m`` samples per shading point, (N, 3).

        Sample ``k`` of each shading point is a point ``Q_k`` on the light, towards which a
        shadow ray is cast; its term is :meth:`light_term` with ``f = f_k``, the estimator
        factor of :class:`rtref.lights.area.LightSampler` (which includes the ``1/m``).
        """
        source = self.area_lights[j]
        u = np.take(self.dims.light(j, source.samples), rays.sample, axis=0)   # (N, m, 2)
        sampler = LightSampler(source, hits.point, hits.normal, self.importance)
        total = np.zeros((len(hits.obj), 3), dtype=self.dtype)
        for k in range(source.samples):                   # a loop over light samples, not rays
            L, r, f = sampler.sample(u[:, k])
            total += self.light_term(rays, hits, phong, j, L, r, f, "area_shadow", log)
        return total

    def shadow_transmittance(self, origin, L, r, time=None, kind="shadow") -> np.ndarray:
        """``S``: 1 unblocked, 0 behind opaque objects, the product of the occluders' kt otherwise."""
        self.rays[kind] += len(origin)
        if "shadows" not in self.effects:
            return np.ones(len(origin), dtype=self.dtype)
        return self.world.transmittance(origin, L, r, self.materials.kt, time)

    # -- secondary rays -----------------------------------------------------------------

    def spawn(self, rays: RayBatch, hits: Hits, depth: int, log=None) -> RayBatch:
        """The reflection and transmission rays of the next level, weighted, cut off and compacted."""
        m, obj = self.materials, hits.obj
        reflect_weight = rays.weight * m.kr[obj]
        children = []
        if "transmission" in self.effects:
            rows = np.flatnonzero(m.kt[obj] > 0)
            transmitted, fresnel_part = self.transmission_rays(rays, hits, rows, depth, log)
            reflect_weight[rows] += fresnel_part
            children.append(transmitted)
        if "reflection" in self.effects or "transmission" in self.effects:
            children.insert(0, self.reflection_rays(rays, hits, reflect_weight, depth, log))
        children = [c for c in children if c is not None and len(c)]
        if not children:
            return rays.take(np.zeros(0, dtype=np.intp))
        return RayBatch.concatenate(children)

    def keep(self, weight):
        """Rows whose weight can still change the image: ``w > 0`` and ``w >= cutoff``."""
        return np.flatnonzero((weight > 0) & (weight >= self.weight_cutoff))

    def reflection_rays(self, rays, hits, weight, depth, log=None):
        """Mirror rays ``R = D - 2 (D.N) N`` carrying ``weight`` (kr, plus any reflected kt).

        On rough materials the rays are fuzzy (``glossy_reflection``): spread in the lobe
        around ``R`` (:meth:`fuzzy`).
        """
        rows = self.keep(weight)
        if not len(rows):
            return None
        direction, weight, rough = take_rows(hits.mirror, rows), weight[rows], None
        if "glossy_reflection" in self.effects:
            direction, weight, rough = self.fuzzy("reflection", rays, hits, rows, direction,
                                                  weight, depth, side=1)
            again = self.keep(weight)
            rows, direction, weight, rough = rows[again], take_rows(direction, again), weight[again], rough[again]
        child = rays.children(rows, take_rows(hits.above, rows), direction, weight)
        kinds = self.count("reflection", len(rows), rough)
        if log is not None:
            child.node = log.new_rays(kinds, depth, child, rays.node[rows], weight / rays.weight[rows])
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
            u = np.take(self.dims.lobe(kind, depth), rays.sample[rows[at]], axis=0)
            d, f = glossy_directions(take_rows(direction, at), take_rows(hits.normal, rows[at]), side,
                                     roughness[at], u, self.importance)
            direction, weight = direction.copy(), weight.copy()
            direction[at] = d
            weight[at] *= f
        return direction, weight, rough

    def count(self, kind, n, rough=None):
        """Count ``n`` new rays of ``kind``, those where ``rough`` is True as ``glossy_<kind>``.

        Returns the kind of each ray (one name, or an array of names), for the ray tree.
        """
        if rough is None:
            self.rays[kind] += n
            return kind
        glossy = int(np.count_nonzero(rough))
        if not glossy:
            if n:
                self.rays[kind] += n
            return kind
        self.rays["glossy_" + kind] += glossy
        if n > glossy:
            self.rays[kind] += n - glossy
        return np.where(rough, "glossy_" + kind, kind)

    def transmission_rays(self, rays, hits, rows, depth, log=None):
        """Refracted rays at the transparent hits ``rows``, and the weight that goes to reflection.

        Notes
        -----
        ``n1`` is the index of the medium the ray travels in and ``n2`` that of the medium
        beyond the surface: entering an object (front face), ``n2`` is its ``ior``; leaving it
        (back face, ``D.Ng > 0``), ``n1`` is its ``ior`` and ``n2`` the medium below it on the
        ray's stack of media. With Fresnel weighting the reflectance ``F`` splits ``kt``:
        ``kt F`` is reflected and ``kt (1 - F)`` transmitted. Under total internal
        reflection ``F = 1``: the whole transmitted weight goes along the reflected direction.
        On rough materials the transmitted rays are fuzzy (``glossy_transmission``), spread
        in the lobe around the refracted direction.
        """
        m, obj = self.materials, hits.obj[rows]
        d, normal, inside = take_rows(hits.direction, rows), take_rows(hits.normal, rows), hits.inside[rows]
        top = rays.top[rows]
        here = rays.media[rows, top]
        below = rays.media[rows, np.maximum(top - 1, 0)]
        n1 = np.where(inside, m.ior[obj], here)
        n2 = np.where(inside, below, m.ior[obj])
        direction, tir = optics.refract(d, normal, n1, n2)
        cos_i = np.clip(-dot(d, normal), 0, 1)
        F = np.where(m.fresnel[obj], optics.fresnel_dielectric(cos_i, n1, n2), 0)
        F = np.where(tir, 1, F).astype(self.dtype)
        kt = rays.weight[rows] * m.kt[obj]
        if tir.any():
            self.events.add("total_internal_reflection")
        if log is not None:
            log.interfaces(rays.node[rows], n1, n2, tir)
        keep = self.keep(kt * (1 - F))
        at, direction, weight, rough = rows[keep], take_rows(direction, keep), (kt * (1 - F))[keep], None
        if "glossy_transmission" in self.effects:
            direction, weight, rough = self.fuzzy("transmission", rays, hits, at, direction,
                                                  weight, depth, side=-1)
            again = self.keep(weight)
            keep, at, weight, rough = keep[again], at[again], weight[again], rough[again]
            direction = take_rows(direction, again)
        child = rays.children(at, take_rows(hits.below, at), direction, weight)
        entering = ~inside[keep]
        child.top = np.where(entering, child.top + 1, np.maximum(child.top - 1, 0))
        child.media[entering, child.top[entering]] = m.ior[obj[keep]][entering]
        kinds = self.count("transmission", len(keep), rough)
        if log is not None:
            child.node = log.new_rays(kinds, depth, child, rays.node[at],
                                      child.weight / rays.weight[at])
        return child, kt * F
