"""The recursive (Whitted) ray tracer as a wavefront.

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
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass

import numpy as np

from rtref import optics
from rtref.geometry import World
from rtref.lights import light_color, light_directions
from rtref.materials import MaterialTable
from rtref.rays import RayBatch, offset_scale, take_rows
from rtref.vecmath import dot
from rtref.scene import Scene

__all__ = ["Tracer", "Hits", "accumulate", "phong_power"]


def phong_power(cos_alpha: np.ndarray, n: np.ndarray) -> np.ndarray:
    """The Phong highlight ``max(0, cos alpha)^n``, as ``exp(n ln cos alpha)``.

    The same number as ``cos_alpha ** n`` (``0^n = 0`` for ``n > 0``, ``x^0 = 1``), computed
    through ``exp`` and ``log``, which NumPy runs about ten times faster than ``power`` with
    an array exponent.
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        value = np.exp(n * np.log(cos_alpha))
    return np.where(n == 0, 1, np.where(cos_alpha > 0, value, 0)).astype(cos_alpha.dtype)


def accumulate(radiance: np.ndarray, sample: np.ndarray, values: np.ndarray) -> None:
    """``radiance[sample[i]] += values[i]`` for every ``i``, repeated samples summed (bincount)."""
    n = len(radiance)
    for c in range(3):
        radiance[:, c] += np.bincount(sample, weights=values[:, c], minlength=n)


@dataclass
class Hits:
    """The surface points that a batch of rays reached.

    ``normal`` is the shading normal ``N``, turned to face the incoming ray;
    ``geometric_normal`` is the outward ``Ng``; ``inside`` is True where the ray met the
    surface from the back (it was travelling inside the object). ``mirror`` is the mirror
    direction ``R = D - 2 (D.N) N``. ``above`` and ``below`` are the hit points moved off the
    surface to the side of ``N`` (where reflection and shadow rays leave) and to the other
    side (where transmission rays leave), see :func:`rtref.rays.offset_scale`.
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
    """

    def __init__(self, scene: Scene, effects, max_depth: int, weight_cutoff: float, dtype):
        self.dtype = np.dtype(dtype)
        self.world = World(scene, self.dtype)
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

    # -- the wavefront loop -------------------------------------------------------------

    def start(self, origin, direction, log=None) -> RayBatch:
        """A batch of eye rays, one per pixel sample, each of weight 1 and in air (n = 1)."""
        n = len(origin)
        batch = RayBatch(origin, direction, np.ones(n, self.dtype), np.arange(n))
        if "transmission" in self.effects:
            batch.media = np.ones((n, self.media_depth), dtype=self.dtype)
            batch.top = np.zeros(n, dtype=np.intp)
        self.rays["eye"] += n
        if log is not None:
            batch.node = log.new_rays("eye", 0, batch, np.full(n, -1), np.ones(n))
        return batch

    def trace(self, rays: RayBatch, n_samples: int, log=None) -> np.ndarray:
        """Radiance of each pixel sample, (n_samples, 3) float64, from the batch of eye rays."""
        radiance = np.zeros((n_samples, 3))
        for depth in range(self.max_depth + 1):
            t, obj = self.world.nearest(rays.origin, rays.direction)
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
        point, ng = self.world.refine(rays.origin + t[:, None] * rays.direction, obj)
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
        """
        m, obj = self.materials, hits.obj
        color = m.surface_color(hits.point, obj, hits.geometric_normal)
        local = m.ka[obj, None] * self.ambient * color
        diffuse_color = m.kd[obj, None] * color
        receives = (m.kd[obj] > 0) | (m.ks[obj] > 0)
        glossy = np.flatnonzero(m.ks[obj] > 0)
        mirror, ks, shininess = take_rows(hits.mirror, glossy), m.ks[obj[glossy]], m.shininess[obj[glossy]]
        for j, light in enumerate(self.lights):
            L, r, falloff = light_directions(light, hits.point)
            n_dot_l = dot(hits.normal, L)
            lit = np.flatnonzero((n_dot_l > 0) & receives)
            S = np.zeros(len(obj), dtype=self.dtype)
            S[lit] = self.shadow_transmittance(take_rows(hits.above, lit), take_rows(L, lit), r[lit])
            received = S if falloff is None else S * falloff     # S_j f(r_j)
            specular = np.zeros_like(S)
            r_dot_v = np.maximum(dot(mirror, take_rows(L, glossy)), 0)
            specular[glossy] = ks * received[glossy] * phong_power(r_dot_v, shininess)
            term = (diffuse_color * (received * n_dot_l)[:, None] + specular[:, None])
            term *= light_color(light, self.dtype)
            local += term
            if log is not None:
                log.shadows(rays.node[lit], j, hits.above[lit], L[lit], r[lit], S[lit],
                            rays.weight[lit, None] * term[lit])
        return local

    def shadow_transmittance(self, origin, L, r) -> np.ndarray:
        """``S``: 1 unblocked, 0 behind opaque objects, the product of the occluders' kt otherwise."""
        self.rays["shadow"] += len(origin)
        if "shadows" not in self.effects:
            return np.ones(len(origin), dtype=self.dtype)
        return self.world.transmittance(origin, L, r, self.materials.kt)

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
        """Mirror rays ``R = D - 2 (D.N) N`` carrying ``weight`` (kr, plus any reflected kt)."""
        rows = self.keep(weight)
        if not len(rows):
            return None
        child = rays.children(rows, take_rows(hits.above, rows), take_rows(hits.mirror, rows),
                              weight[rows])
        self.rays["reflection"] += len(rows)
        if log is not None:
            child.node = log.new_rays("reflection", depth, child, rays.node[rows],
                                      weight[rows] / rays.weight[rows])
        return child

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
        at = rows[keep]
        child = rays.children(at, take_rows(hits.below, at), take_rows(direction, keep),
                              (kt * (1 - F))[keep])
        entering = ~inside[keep]
        child.top = np.where(entering, child.top + 1, np.maximum(child.top - 1, 0))
        child.media[entering, child.top[entering]] = m.ior[obj[keep]][entering]
        self.rays["transmission"] += len(keep)
        if log is not None:
            child.node = log.new_rays("transmission", depth, child, rays.node[at],
                                      child.weight / rays.weight[at])
        return child, kt * F
