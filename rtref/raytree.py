"""The ray tree of one pixel: every ray the tracer spawns for it, with its numbers.

:func:`trace_pixel` runs the same wavefront code as :func:`rtref.render`, on the
pixel's samples alone, with the tree log switched on; the sum of the nodes'
``contribution`` equals that pixel of the render.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["RayNode", "RayTree", "trace_pixel"]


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


class TreeLog:
    """Records every ray the tracer spawns, as :class:`RayNode` objects.

    The tracer calls these hooks only when it is given a log, so rendering pays nothing
    for them. All arguments are arrays over a (small) batch; ``nodes`` are node ids.
    ``scale`` divides weights and contributions (1 / samples per pixel), so that the sum
    of the contributions is the pixel's value.
    """

    def __init__(self, scale: float = 1.0):
        self.nodes: list[RayNode] = []
        self.scale = scale

    def new_rays(self, kind, depth, batch, parents, factors):
        """``kind``: one name for the whole batch, or an array of names, one per ray."""
        ids = np.arange(len(self.nodes), len(self.nodes) + len(batch))
        kinds = np.broadcast_to(np.asarray(kind), (len(batch),))
        for i, k, parent, sample, o, d, w, f in zip(ids, kinds, parents, batch.sample, batch.origin,
                                                     batch.direction, batch.weight, factors):
            self.nodes.append(RayNode(int(i), int(parent), str(k), depth, int(sample), _v(o), _v(d),
                                      np.inf, False, weight=np.full(3, w * self.scale),
                                      factor=float(f)))
            if parent >= 0:
                self.nodes[parent].children.append(int(i))
        return ids

    def misses(self, nodes, contribution):
        for i, c in zip(nodes, contribution):
            self.nodes[i].contribution = _v(c) * self.scale

    def hits(self, nodes, hits):
        for k, i in enumerate(nodes):
            node = self.nodes[i]
            node.hit, node.t = True, float(hits.t[k])
            node.point, node.normal = _v(hits.point[k]), _v(hits.normal[k])
            node.object_index, node.inside = int(hits.obj[k]), bool(hits.inside[k])

    def contributions(self, nodes, contribution):
        for i, c in zip(nodes, contribution):
            self.nodes[i].contribution = _v(c) * self.scale

    def interfaces(self, nodes, n1, n2, tir):
        for i, a, b, t in zip(nodes, n1, n2, tir):
            node = self.nodes[i]
            node.n1, node.n2, node.tir = float(a), float(b), bool(t)

    def shadows(self, parents, light_index, origin, L, r, S, light_in, kind="shadow"):
        for parent, o, d, dist, s, amount in zip(parents, origin, L, r, S, light_in):
            p = self.nodes[parent]
            i = len(self.nodes)
            self.nodes.append(RayNode(
                i, int(parent), kind, p.depth, p.sample, _v(o), _v(d), float(dist), bool(s < 1),
                light_index=int(light_index), transmittance=np.full(3, float(s)),
                weight=p.weight.copy(), contribution=np.zeros(3), light=_v(amount) * self.scale))
            p.children.append(i)


def _v(a) -> np.ndarray:
    return np.asarray(a, dtype=np.float64).copy()


def trace_pixel(scene, x: int, y: int, **settings) -> RayTree:
    """The ray tree of pixel column ``x``, row ``y`` (row 0 at the top).

    It traces the same samples as :func:`rtref.render` with the same settings draws for that
    pixel, with the same lens, time, light and lobe samples, through the same tracer, so
    ``tree.color`` equals the rendered pixel (for the adaptive sampler the tree holds the
    centre sample only).

    Parameters
    ----------
    scene : Scene, str, Path or dict
    x, y : int
    **settings
        The overrides :func:`rtref.render` takes (``spp``, ``max_depth``, ...).

    Returns
    -------
    RayTree
    """
    from rtref import sampling
    from rtref.plan import plan_effects
    from rtref.renderer import resolve_settings, trace_positions
    from rtref.scene import Scene
    from rtref.tracer import Tracer

    if not isinstance(scene, Scene):
        from rtref.scene import load_scene

        scene = load_scene(scene)
    s = resolve_settings(scene, **settings)
    for name, value, limit in (("x", x, s.width), ("y", y, s.height)):
        if not isinstance(value, (int, np.integer)) or not 0 <= value < limit:
            raise ValueError(f"{name}: expected an integer pixel index in [0, {limit}), got {value!r}")
    dtype = np.dtype(s.dtype)
    select = None
    if s.sampler == "adaptive":
        xy = np.array([[x + 0.5, y + 0.5]], dtype=dtype)
    else:
        all_xy, pixel = sampling.pixel_samples(s.sampler, s.width, s.height, s.spp, s.seed,
                                               rows=(y, y + 1), dtype=dtype)
        select = np.flatnonzero(pixel == y * s.width + x)
        xy = all_xy[select]
    effects = plan_effects(scene, max_depth=s.max_depth, spp=s.spp, sampler=s.sampler)
    tracer = Tracer(scene, effects, s.max_depth, s.weight_cutoff, dtype, s.importance)
    log = TreeLog(scale=1.0 / len(xy))
    rows = None if s.sampler == "adaptive" else (y, y + 1)
    radiance = trace_positions(scene, s, tracer, xy, rows=rows, select=select, log=log)
    for node in log.nodes:
        if node.object_index >= 0:
            node.material = scene.objects[node.object_index].material
    return RayTree(x, y, log.nodes, radiance.mean(axis=0))
