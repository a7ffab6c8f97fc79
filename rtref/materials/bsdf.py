"""BSDFs: how a surface scatters light, the interface that the path tracer asks.

The rendering equation (Kajiya 1986) at a surface point::

    L_o(wo) = L_e(wo) + integral over the sphere of f(wo, wi) L_i(wi) |cos theta_i| dwi

``f`` is the bidirectional scattering distribution function (BSDF): reflection (a BRDF) and
transmission together. A path tracer estimates the integral with one direction ``wi`` drawn
with density ``pdf(wi)``, and multiplies the path's throughput by ``f |cos theta_i| / pdf``,
the *weight* of the sample.

Conventions (every BSDF of :mod:`rtref.materials`):

- ``wo`` is the unit direction from the surface towards the viewer: the reverse of the ray
  that arrived, ``wo = -d``.
- ``wi`` is the unit direction from the surface towards the light: where the next ray of the
  path goes.
- ``n`` is the unit shading normal, pointing out of the object (as the shapes give it).
  Opaque lobes are two-sided: they turn it to the side of ``wo``,
  ``n_o = sign(wo . n) n`` (with ``sign(0) = +1``, :func:`facing`), and reflect only into that
  hemisphere (``f = 0`` where ``wi . n_o <= 0``). The dielectric reads the side instead:
  ``wo . n >= 0`` means the viewer is outside the object, ``wo . n < 0`` inside it.
  (Whether ``wo`` lies on the side of the *geometric* normal that the ray came from is the
  integrator's business.)
- ``cos theta_i = wi . n_o``; ``f`` is RGB, ``(N, 3)``.
- Delta lobes (the mirror, smooth glass) scatter into single directions: their ``f`` and
  ``pdf`` hold a Dirac delta. :meth:`BSDF.evaluate` and :meth:`BSDF.pdf` return 0 for them (a
  direction chosen otherwise, towards a light, never meets the delta), and
  :meth:`BSDF.sample` returns the ratio of the two deltas' coefficients as the weight, the
  discrete probability of the event it chose as ``pdf`` (1 for the mirror, ``F`` or ``1 - F``
  for glass), and ``delta = True``: such a ``pdf`` is a probability, not a density, and is
  never weighed against a light's density by MIS.
- Batches: the methods are vectorized over the ``N`` hits of one material, ``wo``, ``wi``,
  ``n`` of shape ``(N, 3)`` and ``u`` of shape ``(N, 2)`` in ``[0, 1)^2``. The results have the
  dtype of ``wo`` (float32 stays float32); a BSDF's parameters are stored as float64 numbers
  and cast at each call.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import NamedTuple

import numpy as np

from rtref.util.vecmath import dot, orthonormal_basis

__all__ = ["BSDF", "BSDFSample", "facing", "to_world", "mirror_direction", "float_type", "grey"]


class BSDFSample(NamedTuple):
    """The result of :meth:`BSDF.sample` for ``N`` hits."""

    wi: np.ndarray
    """(N, 3) unit directions towards the light (the next ray's direction)."""
    weight: np.ndarray
    """(N, 3) ``f |cos theta_i| / pdf``: the factor the path's throughput is multiplied by."""
    pdf: np.ndarray
    """(N,) the solid-angle density of ``wi``; for a delta sample the probability of its event."""
    delta: np.ndarray
    """(N,) bool: True where ``wi`` came from a delta lobe (no MIS with a light sample)."""


class BSDF(ABC):
    """A surface's scattering: evaluated, sampled, and the density of its sampling.

    Subclasses are the lobes (:mod:`rtref.materials.lobes`, :mod:`rtref.materials.specular`)
    and their sum (:class:`rtref.materials.mixture.Mixture`).
    """

    #: True for a lobe that is all delta (its evaluate and pdf are 0 everywhere).
    delta: bool = False

    @abstractmethod
    def evaluate(self, wo: np.ndarray, wi: np.ndarray, n: np.ndarray) -> np.ndarray:
        """``f(wo, wi)``, (N, 3) RGB per steradian; 0 for a delta lobe."""

    @abstractmethod
    def sample(self, wo: np.ndarray, n: np.ndarray, u: np.ndarray) -> BSDFSample:
        """Directions ``wi`` drawn from points ``u`` (N, 2) of the unit square, with their weights."""

    @abstractmethod
    def pdf(self, wo: np.ndarray, wi: np.ndarray, n: np.ndarray) -> np.ndarray:
        """The solid-angle density (N,) with which :meth:`sample` draws ``wi``; 0 for a delta lobe."""

    @abstractmethod
    def selection_weight(self) -> np.ndarray:
        """How often a :class:`~rtref.materials.mixture.Mixture` picks this lobe, relative to the others.

        Its scale: the most light it can scatter (the albedo's largest channel, ``ks``,
        ``kr``, ``kt``); shape () or (N,) for a lobe with a parameter per hit.
        """

    def take(self, rows: np.ndarray) -> BSDF:
        """The BSDF of the hits ``rows`` only (a lobe with a parameter per hit takes its rows)."""
        return self


def float_type(a: np.ndarray) -> np.dtype:
    """float32 if ``a`` is float32, else float64: the dtype of a BSDF's results."""
    return np.dtype(np.float32 if np.asarray(a).dtype == np.float32 else np.float64)


def grey(x: np.ndarray) -> np.ndarray:
    """(N,) -> (N, 3): a scalar per hit, the same in the three channels."""
    return np.repeat(x[:, None], 3, axis=1)


def facing(n: np.ndarray, wo: np.ndarray) -> np.ndarray:
    """``n_o = sign(wo . n) n``: the normal turned to the side of ``wo`` (``sign(0) = +1``).

    Examples
    --------
    >>> facing(np.array([[0.0, 0.0, 1.0]]), np.array([[0.0, 0.6, -0.8]])).tolist()
    [[-0.0, -0.0, -1.0]]
    """
    return np.where((dot(wo, n) < 0)[:, None], -n, n)


def mirror_direction(wo: np.ndarray, n: np.ndarray) -> np.ndarray:
    """``R = 2 (wo . n) n - wo``: the mirror image of ``wo`` about ``n``, the same as ``reflect(-wo, n)``.

    Examples
    --------
    >>> mirror_direction(np.array([[0.6, 0.0, 0.8]]), np.array([[0.0, 0.0, 1.0]])).round(12).tolist()
    [[-0.6, 0.0, 0.8]]
    """
    return (2 * dot(wo, n))[:, None] * n - wo


def to_world(local: np.ndarray, n: np.ndarray) -> np.ndarray:
    """Directions given in the frame ``(e1, e2, n)`` of each normal, in world coordinates.

    ``w = x e1 + y e2 + z n``, with ``(e1, e2)`` of :func:`rtref.util.vecmath.orthonormal_basis`.
    """
    e1, e2 = orthonormal_basis(n)
    return local[:, 0:1] * e1 + local[:, 1:2] * e2 + local[:, 2:3] * n
