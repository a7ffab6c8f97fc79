"""The kernels: the formulas of the lecture that a student may replace, as one object.

The renderer receives a :class:`Kernels` (``rtref.render(scene, kernels=...)``) and calls
these functions, and only these, where the lecture's formulas are used; rtref's own are the
defaults. Nothing in rtref is replaced at run time: a student's functions reach the tracer
only as the fields of a ``Kernels`` (``rtref.homework.kernels`` builds one from a student
folder, checking each function's results as it goes).

=====================  ==================================================================
field                  signature (arrays over a batch of ``N`` rays)
=====================  ==================================================================
reflect                ``(d (N, 3), n (N, 3)) -> (N, 3)``, ``R = d - 2 (d.n) n``
refract                ``(d, n, n1 (N,), n2 (N,)) -> (t (N, 3), tir (N,) bool)``
fresnel_dielectric     ``(cos_i (N,), n1, n2) -> (N,)`` reflectance, 1 under TIR
intersect_sphere       ``(origin (N, 3), direction (N, 3), center (3,), radius) -> t (N,)``, inf on a miss
intersect_plane        ``(origin, direction, point (3,), normal (3,)) -> t (N,)``, inf on a miss
intersect_triangle     ``(origin (N, 3), direction (N, 3), v0 (N, 3), v1, v2) -> (t, u, v)`` (N,) each:
                       ray ``i`` against triangle ``i``, ``t`` inf on a miss, ``u``, ``v`` the
                       barycentrics of ``v1`` and ``v2`` (Möller-Trumbore)
phong                  ``(normal, to_light, to_eye, diffuse_color (N, 3), specular (N,), shininess (N,))
                       -> (N, 3)``: ``kd C max(0, N.L) + ks max(0, R.V)^n`` per unit of light
shadow_origin          ``(point (N, 3), normal (N, 3)) -> (N, 3)``: where shadow rays start
jittered               ``(width, height, spp, rng, rows=None, dtype=...) -> (xy (M, 2), pixel (M,))``
adaptive_sample        as :func:`rtref.samplers.adaptive_sample`
concentric_disk        ``(u (..., 2)) -> (..., 2)``: the unit square onto the unit disk
=====================  ==================================================================

Schlick's approximation is checked by the grader but has no place in the tracer: the scene
format weights glass by the exact Fresnel term (``fresnel = true``) or not at all.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, fields

from rtref.integrator.rays import shadow_origin
from rtref.materials.phong import phong
from rtref.samplers import adaptive_sample, concentric_disk, jittered
from rtref.shapes.planar import intersect_plane
from rtref.shapes.sphere import intersect_sphere
from rtref.shapes.triangle import intersect_triangle
from rtref.util.fresnel import fresnel_dielectric
from rtref.util.optics import reflect, refract

__all__ = ["Kernels", "KERNEL_NAMES"]


@dataclass(frozen=True)
class Kernels:
    """The replaceable formulas; every field defaults to rtref's own (see the module notes)."""

    reflect: Callable = reflect
    refract: Callable = refract
    fresnel_dielectric: Callable = fresnel_dielectric
    intersect_sphere: Callable = intersect_sphere
    intersect_plane: Callable = intersect_plane
    intersect_triangle: Callable = intersect_triangle
    phong: Callable = phong
    shadow_origin: Callable = shadow_origin
    jittered: Callable = jittered
    adaptive_sample: Callable = adaptive_sample
    concentric_disk: Callable = concentric_disk

    def replaced(self) -> list[str]:
        """The names of the fields that are not rtref's own."""
        own = Kernels()
        return [f.name for f in fields(self) if getattr(self, f.name) is not getattr(own, f.name)]


KERNEL_NAMES = tuple(f.name for f in fields(Kernels))
