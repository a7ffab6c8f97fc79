"""Recording the ray tree: what the tracer tells a recorder about every ray it traces.

The tracer holds one recorder and calls its hooks at each stage of the bounce loop. A render
holds :class:`Recorder`, whose hooks do nothing (so rendering pays one method call per stage
and level); :func:`rtref.trace_pixel` holds a :class:`TreeLog`, which keeps every ray as a
:class:`rtref.integrator.raytree.RayNode`. The hooks receive the tracer's own arrays and
compute what they keep themselves: no work is done for a recorder that keeps nothing.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["Recorder", "TreeLog", "RayNode", "RayTree"]


@dataclass
class RayNode:
    """One ray of a pixel's tree.

    Attributes
    ----------
    index : int
        Position in ``RayTree.nodes``.
    parent : int
        Index of the ray that spawned it, -1 for an eye ray.
    kind : str
        ``eye``, ``shadow``, ``reflection``, ``transmission``, and the distributed kinds
        ``area_shadow`` (to a sampled point of an area light), ``glossy_reflection`` and
        ``glossy_transmission`` (fuzzy rays, drawn in a lobe around the ideal ray).
    depth : int
        Recursion level: 0 for eye rays; a shadow ray has its parent's depth.
    sample : int
        Which of the pixel's samples it belongs to.
    origin, direction : ndarray, shape (3,)
        The ray ``P(t) = origin + t direction``, ``direction`` of unit length.
    t : float
        Distance to the hit; ``inf`` for a miss. Shadow rays: the distance to the light
        (``inf`` for a directional light).
    hit : bool
        Whether it hit a surface (shadow rays: whether something blocks or attenuates it).
    point, normal : ndarray, shape (3,), or None
        Hit point and unit shading normal (turned towards the incoming ray); None on a miss.
    object_index : int
        Index into ``scene.objects`` of the surface hit, -1 for none.
    material : str or None
    n1, n2 : float
        Refractive indices on the incoming side and on the far side of the surface hit.
    inside : bool
        True when the ray travels inside a dielectric (it hit the surface from the back).
    tir : bool
        True when the transmission attempt at this ray's hit was totally internally
        reflected: no transmission child exists, and the reflection child carries the
        transmitted weight too.
    light_index : int
        Shadow rays: index into ``scene.lights``; -1 otherwise.
    transmittance : ndarray, shape (3,), or None
        Shadow rays: the product of the occluders' transmission coefficients (1: unblocked, 0: blocked).
    weight : ndarray, shape (3,)
        The weight the ray carries to the pixel: the product of the kr/kt (or Fresnel) factors
        along its path, divided by the pixel's sample count.
    factor : float
        The factor applied at its spawning hit (kr, kt or the Fresnel weight); 1 for eye rays.
    contribution : ndarray, shape (3,)
        What this ray adds to the pixel: ``weight`` times the local shading at its hit
        (or the background on a miss). Shadow rays: the light they bring, already inside
        their parent's contribution, so they are 0 here and ``light`` holds the amount.
    light : ndarray, shape (3,), or None
        Shadow rays: the pixel-weighted light this ray lets through (diffuse plus specular).
    wavelength : float
        Spectral renders: the one wavelength (nm) a ray carries after a dispersive surface
        split its sample's wavelengths; NaN for a ray that carries all of them (and in RGB).
    """

    index: int
    parent: int
    kind: str
    depth: int
    sample: int
    origin: np.ndarray
    direction: np.ndarray
    t: float
    hit: bool
    point: np.ndarray | None = None
    normal: np.ndarray | None = None
    object_index: int = -1
    material: str | None = None
    n1: float = 1.0
    n2: float = 1.0
    inside: bool = False
    tir: bool = False
    light_index: int = -1
    transmittance: np.ndarray | None = None
    weight: np.ndarray = field(default_factory=lambda: np.ones(3))
    factor: float = 1.0
    contribution: np.ndarray = field(default_factory=lambda: np.zeros(3))
    light: np.ndarray | None = None
    wavelength: float = float("nan")
    children: list[int] = field(default_factory=list)


@dataclass
class RayTree:
    """All rays of one pixel. ``color`` is the sum of the contributions, the pixel's value."""

    x: int
    y: int
    nodes: list[RayNode]
    color: np.ndarray

    def max_depth(self) -> int:
        return max((n.depth for n in self.nodes), default=0)

    def by_kind(self, kind: str) -> list[RayNode]:
        return [n for n in self.nodes if n.kind == kind]


class Recorder:
    """The recorder of a render: every hook does nothing."""

    def new_rays(self, kind, depth, child, parent=None, rows=None):
        """``child`` rays of ``kind`` (a name, or one per ray) spawned at ``parent.take(rows)``; their node ids."""
        return None

    def misses(self, rays, miss, background):
        """The rays ``rays[miss]`` met nothing: each brings ``weight * background``."""

    def hits(self, rays, hits):
        """Every ray of ``rays`` reached the surface point of the same row of ``hits``."""

    def contributions(self, rays, contribution):
        """What each ray adds to its pixel sample (its weight times the local shading)."""

    def interfaces(self, rays, rows, n1, n2, tir):
        """Transmission at the hits ``rows``: the indices on both sides and where TIR happened."""

    def shadows(self, rays, lit, light_index, origin, L, r, S, term, kind="shadow"):
        """Shadow rays from the hits ``lit`` towards light ``light_index``, with transmittance ``S``."""


def _v(a) -> np.ndarray:
    return np.asarray(a, dtype=np.float64).copy()


class TreeLog(Recorder):
    """Keeps every ray the tracer spawns, as :class:`rtref.integrator.raytree.RayNode` objects.

    All arrays are over a (small) batch: the samples of one pixel. ``scale`` divides weights
    and contributions (1 / samples per pixel), so that the sum of the contributions is the
    pixel's value.
    """

    def __init__(self, scale: float = 1.0):
        self.nodes = []
        self.scale = scale

    def new_rays(self, kind, depth, child, parent=None, rows=None):
        parents = np.full(len(child), -1) if parent is None else parent.node[rows]
        factors = np.ones(len(child)) if parent is None else child.weight / parent.weight[rows]
        ids = np.arange(len(self.nodes), len(self.nodes) + len(child))
        kinds = np.broadcast_to(np.asarray(kind), (len(child),))
        for i, k, p, sample, o, d, w, f in zip(ids, kinds, parents, child.sample, child.origin,
                                               child.direction, child.weight, factors):
            self.nodes.append(RayNode(int(i), int(p), str(k), depth, int(sample), _v(o), _v(d),
                                      np.inf, False, weight=np.full(3, w * self.scale),
                                      factor=float(f)))
            if p >= 0:
                self.nodes[p].children.append(int(i))
        if child.wavelength is not None:         # a dispersed ray carries one wavelength alone
            one = np.count_nonzero(child.wavelength, axis=1) == 1
            for i, lam in zip(ids[one], child.wavelength[one].max(axis=1)):
                self.nodes[i].wavelength = float(lam)
        return ids

    def misses(self, rays, miss, background):
        for i, c in zip(rays.node[miss], rays.weight[miss, None] * background):
            self.nodes[i].contribution = _v(c) * self.scale

    def hits(self, rays, hits):
        for k, i in enumerate(rays.node):
            node = self.nodes[i]
            node.hit, node.t = True, float(hits.t[k])
            node.point, node.normal = _v(hits.point[k]), _v(hits.normal[k])
            node.object_index, node.inside = int(hits.obj[k]), bool(hits.inside[k])

    def contributions(self, rays, contribution):
        for i, c in zip(rays.node, contribution):
            self.nodes[i].contribution = _v(c) * self.scale

    def interfaces(self, rays, rows, n1, n2, tir):
        for i, a, b, t in zip(rays.node[rows], n1, n2, tir):
            node = self.nodes[i]
            node.n1, node.n2, node.tir = float(a), float(b), bool(t)

    def shadows(self, rays, lit, light_index, origin, L, r, S, term, kind="shadow"):
        light_in = rays.weight[lit, None] * term[lit]
        for parent, o, d, dist, s, amount in zip(rays.node[lit], origin, L[lit], r[lit], S, light_in):
            p = self.nodes[parent]
            i = len(self.nodes)
            self.nodes.append(RayNode(
                i, int(parent), kind, p.depth, p.sample, _v(o), _v(d), float(dist), bool(s < 1),
                light_index=int(light_index), transmittance=np.full(3, float(s)),
                weight=p.weight.copy(), contribution=np.zeros(3), light=_v(amount) * self.scale))
            p.children.append(i)
