"""Assignment 4, a solution: jittered and adaptive pixel sampling.

The instructor's answer key (``rtref homework new sampling DIR --solution``), written out on
whole arrays without calling rtref's own samplers (``grid_shape`` and ``chunk_rng`` are the
helpers the assignment allows).
"""

import numpy as np

from rtref.samplers import chunk_rng, grid_shape

CORNERS_AND_CENTRE = np.array([[0, 0], [2, 0], [0, 2], [2, 2], [1, 1]])  # in half-sides of a square


def _uniforms(rng, r0, r1, per_row, dtype):
    """``(r1 - r0) * per_row`` uniform pairs: from the Generator, or row by row from a seed."""
    if isinstance(rng, np.random.Generator):
        return rng.random(((r1 - r0) * per_row, 2), dtype=dtype)
    rows = [chunk_rng(int(rng), r).random((per_row, 2), dtype=dtype) for r in range(r0, r1)]
    return np.concatenate(rows) if rows else np.empty((0, 2), dtype)


def jittered(width, height, spp, rng, rows=None, dtype=np.float64):
    """One uniform sample in each of the ``ny x nx`` strata of every pixel.

    Sample ``s`` of pixel ``(i, j)``, stratum ``(a, b) = divmod(s, nx)``, lies at
    ``(j + (b + u) / nx, i + (a + v) / ny)``, kept inside its pixel.
    """
    r0, r1 = rows if rows is not None else (0, height)
    ny, nx = grid_shape(spp)
    u = _uniforms(rng, r0, r1, width * spp, dtype).reshape((r1 - r0) * width, spp, 2)
    a, b = np.divmod(np.arange(spp), nx)
    offsets = np.stack([(b + u[..., 0]) / nx, (a + u[..., 1]) / ny], axis=-1).astype(dtype)
    flat = np.arange(r0 * width, r1 * width, dtype=np.int64)
    row, col = np.divmod(flat, width)
    corner = np.stack([col, row], axis=-1).astype(dtype)[:, None, :]
    xy = np.minimum(corner + offsets, np.nextafter(corner + 1, corner))
    return xy.reshape(-1, 2), np.repeat(flat, spp)


class _Traced:
    """The radiance of the lattice points traced so far, kept sorted by key (each traced once)."""

    def __init__(self):
        self.keys = np.empty(0, np.int64)
        self.values = None

    def new(self, keys):
        wanted = np.unique(keys)
        if len(self.keys) == 0:
            return wanted
        pos = np.minimum(np.searchsorted(self.keys, wanted), len(self.keys) - 1)
        return wanted[self.keys[pos] != wanted]

    def add(self, keys, values):
        keys = np.concatenate([self.keys, keys])
        values = values if self.values is None else np.concatenate([self.values, values])
        order = np.argsort(keys, kind="stable")
        self.keys, self.values = keys[order], values[order]

    def __getitem__(self, keys):
        return self.values[np.searchsorted(self.keys, keys)]


def adaptive_sample(trace, width, height, threshold, max_level, rng=None, min_level=0,
                    jitter=False, rows=None, dtype=np.float64):
    """Whitted's adaptive supersampling, level by level on all the squares at once.

    Positions live on the lattice of ``2^-(max_level+1)`` pixels, keyed ``Y * stride + X``.
    A square is cut in four when ``max |L - mean| > threshold`` (or its level is below
    ``min_level``) and its level is below ``max_level``; a leaf is worth
    ``(corners) / 12 + (2/3) centre`` times its area ``4^-level``.
    """
    if jitter:
        raise NotImplementedError("jitter")
    r0, r1 = rows if rows is not None else (0, height)
    n = (r1 - r0) * width
    unit = 1 << (max_level + 1)
    stride = width * unit + 1
    row, col = np.divmod(np.arange(n, dtype=np.int64), width)
    X0, Y0 = col * unit, (row + r0) * unit
    side, traced, sums, scalar = unit, _Traced(), None, False
    counts = np.zeros(n, np.int64)
    for level in range(max_level + 1):
        half = side // 2
        X = X0[:, None] + half * CORNERS_AND_CENTRE[:, 0]
        Y = Y0[:, None] + half * CORNERS_AND_CENTRE[:, 1]
        keys = Y * stride + X
        new = traced.new(keys)
        if len(new):
            Yn, Xn = np.divmod(new, stride)
            radiance = np.asarray(trace((np.stack([Xn, Yn], axis=-1) / unit).astype(dtype)))
            if sums is None:
                scalar = radiance.ndim == 1
                sums = np.zeros((n, 1 if scalar else radiance.shape[1]))
            traced.add(new, radiance.reshape(len(new), -1).astype(np.float64))
            owner = (np.minimum(Yn // unit, r1 - 1) - r0) * width + np.minimum(Xn // unit, width - 1)
            counts += np.bincount(owner, minlength=n)
        samples = traced[keys]
        contrast = np.abs(samples - samples.mean(axis=1, keepdims=True)).max(axis=(1, 2))
        value = samples[:, :4].sum(axis=1) / 12 + samples[:, 4] * (2 / 3)
        split = ((contrast > threshold) | (level < min_level)) & (level < max_level)
        pixel = (Y0[~split] // unit - r0) * width + X0[~split] // unit
        for c in range(sums.shape[1]):
            sums[:, c] += (side / unit) ** 2 * np.bincount(pixel, weights=value[~split, c], minlength=n)
        X0 = (X0[split][:, None] + half * np.array([0, 1, 0, 1])).ravel()
        Y0 = (Y0[split][:, None] + half * np.array([0, 0, 1, 1])).ravel()
        side = half
        if len(X0) == 0:
            break
    shape = (r1 - r0, width) if scalar else (r1 - r0, width, sums.shape[1])
    return sums.reshape(shape), counts.reshape(r1 - r0, width)
