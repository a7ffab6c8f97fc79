"""Whitted's adaptive supersampling: corners and centre, subdivided where they differ."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from rtref.base.sampler import PixelSampler
from rtref.util.arguments import as_seed, check_dtype, check_rows, check_size
from rtref.util.hashing import hash_uniform

__all__ = ["adaptive_sample", "AdaptiveSampler"]

_CORNERS_AND_CENTRE = np.array([[0, 0], [2, 0], [0, 2], [2, 2], [1, 1]])  # in half-sides of a square


class _Memo:
    """Radiance of the lattice points traced so far, as a sorted key array (no point is traced twice)."""

    def __init__(self):
        self.keys = np.empty(0, np.int64)
        self.values = None

    def missing(self, keys: np.ndarray) -> np.ndarray:
        """The distinct ``keys`` not traced yet, sorted."""
        wanted = np.unique(keys)
        if len(self.keys) == 0:
            return wanted
        pos = np.minimum(np.searchsorted(self.keys, wanted), len(self.keys) - 1)
        return wanted[self.keys[pos] != wanted]

    def add(self, keys: np.ndarray, values: np.ndarray) -> None:
        all_keys = np.concatenate([self.keys, keys])
        all_values = values if self.values is None else np.concatenate([self.values, values])
        order = np.argsort(all_keys, kind="stable")
        self.keys, self.values = all_keys[order], all_values[order]

    def lookup(self, keys: np.ndarray) -> np.ndarray:
        return self.values[np.searchsorted(self.keys, keys)]


def _jitter_seed(rng) -> int:
    """The seed of the jitter hash: the integer itself, or one drawn from a Generator."""
    if isinstance(rng, np.random.Generator):
        return int(rng.integers(2**62))
    if rng is None:
        raise ValueError("rng: jitter=True needs a numpy Generator or an integer seed, got None")
    return as_seed(rng)


def _lattice_positions(X, Y, keys, unit: int, width: int, height: int, seed) -> np.ndarray:
    """Image-plane positions of the lattice points ``(X, Y)``, jittered by a hash of their keys if seeded.

    A point's jitter cell is its native spacing ``g``: the largest power of two
    (at most one pixel) that divides both of its lattice coordinates.
    """
    xy = np.stack([X, Y], axis=-1) / unit
    if seed is not None:
        bits = X | Y
        lowbit = bits & -bits
        spacing = np.where(lowbit == 0, unit, np.minimum(lowbit, unit)) / unit
        for dim in (0, 1):
            xy[:, dim] += (hash_uniform(keys, seed, dim) - 0.5) * spacing
        xy = np.clip(xy, 0, [width, height])
    return xy


def adaptive_sample(
    trace: Callable[[np.ndarray], np.ndarray],
    width: int,
    height: int,
    threshold: float,
    max_level: int,
    rng=None,
    min_level: int = 0,
    jitter: bool = False,
    rows: tuple[int, int] | None = None,
    dtype=np.float64,
) -> tuple[np.ndarray, np.ndarray]:
    """Whitted's adaptive supersampling: corners and centre, subdivided where they differ.

    Parameters
    ----------
    trace : callable
        ``trace(xy) -> radiance``: ``xy`` is an ``(N, 2)`` array of image-plane
        positions (the convention of :func:`pixel_samples`), the result
        ``(N, C)`` (usually ``C = 3``) or ``(N,)``. Called once per level, on
        all the positions that level needs and that were not traced before.
    width, height : int
        The image size.
    threshold : float
        Subdivide a square where its contrast (see Notes) exceeds this.
    max_level : int
        The deepest subdivision: squares of side ``2^-max_level`` pixels.
    rng : numpy.random.Generator or int, optional
        Needed with ``jitter=True``.
    min_level : int
        Subdivide every square down to this level, whatever its contrast.
    jitter : bool
        Displace each lattice point once, at random (see Notes).
    rows : (int, int), optional
        Only the rows ``r0 <= row < r1``.
    dtype : float32 or float64
        The dtype of the positions passed to ``trace``.

    Returns
    -------
    image : ndarray, shape (r1 - r0, width, C) (or (r1 - r0, width) for scalar radiance)
    samples_per_pixel : ndarray of int64, shape (r1 - r0, width)
        How many traced positions each pixel owns; the sum is the number of
        positions passed to ``trace`` (see Notes).

    Notes
    -----
    *Sampling.* A square of side ``s`` is sampled at its four corners and its
    centre. All positions lie on the lattice of spacing ``2^-(max_level+1)``
    pixels and are memoized by their integer lattice coordinates, so corners
    shared by neighbouring pixels and sub-squares are traced once. A flat
    image costs ``(W + 1)(H + 1)`` corners plus ``W H`` centres.

    *Contrast.* With ``L_1 .. L_5`` the five samples and ``m`` their mean, the
    square is subdivided into four when ``max_k max_c |L_kc - m_c| > threshold``
    (or its level is below ``min_level``), and its level is below ``max_level``.

    *Reconstruction.* Each leaf square's value is
    ``(L_corner1 + .. + L_corner4) / 12 + (2/3) L_centre``, the weights of
    corners and centre that average every cubic polynomial over the square
    exactly (the plain mean of the five samples overweights the corners: for
    ``u^2``, with ``u`` from the centre in units of the side, it gives 1/5
    instead of 1/12). A pixel is the sum of its leaves' values weighted by
    their areas ``4^-level`` (which sum to 1): a box filter over the pixel.

    *Counting.* A traced position is owned by the pixel its nominal lattice
    position lies in (``[j, j+1) x [i, i+1)``), clamped into the image (or
    band), so the right and bottom edge corners belong to the last column and
    row. A flat image gives 2 per interior pixel. Bands of rows are sampled
    independently: the corners on the boundary between two bands are traced
    by both, although the image does not depend on the chunking (a pixel
    only uses positions on its own closed square).

    *Bias and its remedies.* The scheme only refines where a sample sees a
    difference: an object that falls between the samples of a pixel (thinner
    than about half a pixel) is missed entirely, and it is missed in the same
    way in every pixel, so thin repeated objects alias. Two remedies:

    - ``min_level = l`` subdivides everything to level ``l``: the gap between
      samples shrinks to ``2^-(l+1)`` pixels at a cost of about
      ``2 * 4^l`` samples per pixel everywhere (no longer adaptive below ``l``).
    - ``jitter=True`` moves each lattice point, once, uniformly within
      ``+-g/2`` in ``x`` and ``y``, where ``g`` is the spacing of the coarsest
      lattice it belongs to (1 pixel for pixel corners, 1/2 for pixel centres
      and edge midpoints, ... ); positions are clipped to the image. Pixel
      corners then form a jittered grid that covers the plane, so any object
      of area ``A`` is hit with probability about ``A`` per corner, and the
      systematic miss becomes noise. The displacement is a hash of the lattice
      point and the seed, so shared points stay shared and, with an integer
      seed, the result does not depend on the chunking (a Generator gives
      one seed per call). The cost is noise in the image, and leaves whose
      samples moved off their nominal positions.
    """
    width = check_size(width, "width")
    height = check_size(height, "height")
    r0, r1 = check_rows(rows, height)
    dtype = check_dtype(dtype)
    if max_level < 0 or min_level < 0 or min_level > max_level:
        raise ValueError(f"min_level, max_level: expected 0 <= min_level <= max_level, got {min_level}, {max_level}")
    if not threshold >= 0:
        raise ValueError(f"threshold: expected a non-negative number, got {threshold!r}")
    seed = _jitter_seed(rng) if jitter else None
    n_band = (r1 - r0) * width
    if n_band == 0:
        return np.zeros((0, width, 3)), np.zeros((0, width), np.int64)

    unit = 1 << (max_level + 1)  # lattice points per pixel along an axis
    stride = width * unit + 1  # lattice columns: key = Y * stride + X
    row, col = np.divmod(np.arange(n_band, dtype=np.int64), width)
    X0, Y0 = col * unit, (row + r0) * unit  # top-left corners of the active squares, lattice units
    side = unit
    memo = _Memo()
    sums = None
    counts = np.zeros(n_band, np.int64)
    for level in range(max_level + 1):
        half = side // 2
        X = X0[:, None] + half * _CORNERS_AND_CENTRE[:, 0]
        Y = Y0[:, None] + half * _CORNERS_AND_CENTRE[:, 1]
        keys = Y * stride + X  # (S, 5)
        new = memo.missing(keys)
        if len(new):
            Yn, Xn = np.divmod(new, stride)
            xy = _lattice_positions(Xn, Yn, new, unit, width, height, seed)
            radiance = np.asarray(trace(xy.astype(dtype)))
            if radiance.shape[0] != len(new):
                raise ValueError(f"trace: expected {len(new)} radiance values, got shape {radiance.shape}")
            if sums is None:
                scalar = radiance.ndim == 1
                out_dtype = radiance.dtype if radiance.dtype == np.float32 else np.float64
                sums = np.zeros((n_band, 1 if scalar else radiance.shape[1]))
            memo.add(new, radiance.reshape(len(new), -1).astype(np.float64))
            owner = (np.minimum(Yn // unit, r1 - 1) - r0) * width + np.minimum(Xn // unit, width - 1)
            counts += np.bincount(owner, minlength=n_band)
        samples = memo.lookup(keys)  # (S, 5, C)
        mean = samples.mean(axis=1)
        contrast = np.abs(samples - mean[:, None, :]).max(axis=(1, 2))
        value = samples[:, :4].sum(axis=1) / 12 + samples[:, 4] * (2 / 3)
        split = ((contrast > threshold) | (level < min_level)) & (level < max_level)
        leaf = ~split
        pix = (Y0[leaf] // unit - r0) * width + X0[leaf] // unit
        area = (side / unit) ** 2
        for c in range(sums.shape[1]):
            sums[:, c] += area * np.bincount(pix, weights=value[leaf, c], minlength=n_band)
        X0 = (X0[split][:, None] + half * np.array([0, 1, 0, 1])).ravel()
        Y0 = (Y0[split][:, None] + half * np.array([0, 0, 1, 1])).ravel()
        side = half
        if len(X0) == 0:
            break

    shape = (r1 - r0, width) if scalar else (r1 - r0, width, sums.shape[1])
    return sums.reshape(shape).astype(out_dtype), counts.reshape(r1 - r0, width)


class AdaptiveSampler(PixelSampler):
    """Whitted's adaptive supersampling (the ``adaptive_sample`` kernel); ``spp`` is not used."""

    type_name = "adaptive"
    refines = True

    @staticmethod
    def effect(spp):
        return "adaptive_sampling"

    @staticmethod
    def eye_rays_per_pixel(spp):
        return 4

    def render_rows(self, trace, rows):
        s = self.settings
        dtype = np.dtype(s.dtype)
        image, spp_image = self.kernels.adaptive_sample(
            lambda xy: trace(np.asarray(xy, dtype=dtype), None), s.width, s.height, s.adaptive_threshold,
            s.adaptive_max_level, dtype=dtype, rng=s.seed, min_level=s.adaptive_min_level,
            jitter=s.adaptive_jitter, rows=rows)
        return image, spp_image

    def pixel_positions(self, x, y):
        """The pixel's centre sample alone (the adaptive sampler's positions depend on their neighbours)."""
        return np.array([[x + 0.5, y + 0.5]], dtype=np.dtype(self.settings.dtype)), None, None
