"""The ray batch: a structure of arrays, and spawning secondary rays robustly."""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from rtref.util.vecmath import take_rows  # noqa: F401  (the gather of the wavefront, imported from here too)

__all__ = ["RayBatch", "offset_scale", "shadow_origin", "take_rows"]


@dataclass
class RayBatch:
    """``N`` rays ``P(t) = origin + t direction`` and what each carries.

    Attributes
    ----------
    origin, direction : ndarray, shape (N, 3)
        ``direction`` is of unit length.
    weight : ndarray, shape (N,)
        The product of the kr/kt (or Fresnel) factors along the ray's path: how much of
        what it finds reaches its pixel sample.
    sample : ndarray, shape (N,), int
        Index of the pixel sample (in the chunk) that the ray's radiance adds to.
    media : ndarray, shape (N, K) or None
        The stack of refractive indices the ray is inside, ``media[i, top[i]]`` the one it
        travels in; None when the scene has no transmission (every ray is in air, n = 1).
    top : ndarray, shape (N,), int, or None
    node : ndarray, shape (N,), int, or None
        Ray-tree node ids, only when a ray tree is being recorded.
    time : ndarray, shape (N,), or None
        The time each ray sees the scene at (motion blur); None when nothing moves.
    wavelength : ndarray, shape (N, 3), or None
        Spectral renders only: the wavelengths (nm) whose radiance the ray carries, one per
        channel; 0 in a channel a dispersed ray no longer carries (:mod:`rtref.spectral.transport`).
    dims : PixelDimensions, HashedDimensions or None
        The distributed dimensions of the chunk's pixel samples (lens, time, light and lobe
        samples, :mod:`rtref.samplers.dimensions`), indexed by ``sample``; shared by every
        ray of the chunk. None when the scene has no distributed effect.
    """

    origin: np.ndarray
    direction: np.ndarray
    weight: np.ndarray
    sample: np.ndarray
    media: np.ndarray | None = None
    top: np.ndarray | None = None
    node: np.ndarray | None = None
    time: np.ndarray | None = None
    wavelength: np.ndarray | None = None
    dims: object = None

    def __len__(self) -> int:
        return len(self.weight)

    def take(self, idx: np.ndarray) -> "RayBatch":
        """The rays at positions ``idx`` (compaction: index once, then work on the small batch)."""
        return RayBatch(*(_take(getattr(self, name), idx) for name in _PER_RAY), dims=self.dims)

    def children(self, rows: np.ndarray, origin, direction, weight) -> "RayBatch":
        """New rays spawned at ``rows``: they inherit the sample, the media, the tree node, the time and the wavelengths."""
        return RayBatch(origin, direction, weight, self.sample[rows], _take(self.media, rows),
                        _take(self.top, rows), _take(self.node, rows), _take(self.time, rows),
                        _take(self.wavelength, rows), self.dims)

    @staticmethod
    def concatenate(batches: list["RayBatch"]) -> "RayBatch":
        """One batch holding all rays of ``batches`` (all built with the same optional fields)."""
        def cat(name):
            parts = [getattr(b, name) for b in batches]
            return None if parts[0] is None else np.concatenate(parts)
        return RayBatch(*(cat(name) for name in _PER_RAY), dims=batches[0].dims)


_PER_RAY = tuple(f.name for f in fields(RayBatch) if f.name != "dims")


def _take(a, idx):
    return None if a is None else np.take(a, idx, axis=0)


def offset_scale(point: np.ndarray) -> np.ndarray:
    """How far to move a ray origin off a surface at ``point``: ``eps_rel (1 + max_i |P_i|)``, (N,).

    The rounding error of a computed hit point grows with the size of its coordinates, so
    the offset does too: ``eps_rel = 64`` machine epsilons of the dtype.
    """
    x, y, z = np.abs(point[:, 0]), np.abs(point[:, 1]), np.abs(point[:, 2])
    return (64 * np.finfo(point.dtype).eps) * (1 + np.maximum(np.maximum(x, y), z))


def shadow_origin(point: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """Where a shadow ray from a hit starts: ``P + eps_rel (1 + max_i |P_i|) N``, (N, 3).

    ``N`` is the normal on the side the shadow ray leaves by (the side the light must be on).
    The rounding error of a computed hit point grows with the size of its coordinates, so
    the offset does too (:func:`offset_scale`); a fixed offset along the ray
    (``P + 1e-3 L``) fails both for large coordinates and for grazing rays, and no offset at
    all gives shadow acne (the surface shadows itself).
    """
    return point + offset_scale(point)[:, None] * normal
