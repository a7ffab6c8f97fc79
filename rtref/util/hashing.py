"""Random numbers that are pure functions of what they are for: seeded streams and a hash.

- :func:`chunk_rng`: a generator per ``(seed, stream, row)``, so that the samples of a pixel
  depend on the seed and the pixel alone, whatever the chunking of the image;
- :func:`splitmix64` and :func:`hash_uniform`: uniform numbers that are a pure function of
  a 64-bit key (the adaptive sampler's jitter, the distributed dimensions of positions it
  chooses as it goes).
"""

from __future__ import annotations

import zlib

import numpy as np

from rtref.util.arguments import as_seed

__all__ = ["chunk_rng", "splitmix64", "to_unit", "hash_uniform", "GOLDEN"]

GOLDEN = np.uint64(0x9E3779B97F4A7C15)
"""The splitmix64 increment, ``2^64 / phi``."""


def chunk_rng(seed: int, r0: int, stream: str = "pixel") -> np.random.Generator:
    """The random generator of the band of rows that starts at row ``r0``.

    Parameters
    ----------
    seed : int
        The render's seed (non-negative).
    r0 : int
        The first row of the band (or the row itself, when used row by row).
    stream : str
        What the numbers are for (``"pixel"``, ``"lens"``, ``"time"``,
        ``"light"``, ...), so that two uses of the same row draw independent
        numbers.

    Returns
    -------
    numpy.random.Generator
        A PCG64 generator seeded by ``SeedSequence(seed, spawn_key=(crc32(stream), r0))``.

    Notes
    -----
    :class:`numpy.random.SeedSequence` hashes the entropy ``seed`` together
    with the spawn key, so the streams of different rows and purposes are
    statistically independent, and each is a pure function of
    ``(seed, stream, r0)``. :func:`pixel_samples` draws row ``i`` from
    ``chunk_rng(seed, i)``, which makes its samples independent of the
    chunking of the image.

    Examples
    --------
    >>> a = chunk_rng(7, 3).random()
    >>> b = chunk_rng(7, 3).random()
    >>> a == b, a == chunk_rng(7, 4).random()
    (True, False)
    """
    seed = as_seed(seed)
    key = (zlib.crc32(stream.encode("utf-8")), int(r0))
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=key))


def splitmix64(z: np.ndarray) -> np.ndarray:
    """The splitmix64 finalizer: a bijective mixing of 64-bit integers (wrapping arithmetic).

    ``z += GOLDEN; z = (z ^ z >> 30) * 0xBF58476D1CE4E5B9; z = (z ^ z >> 27) * 0x94D049BB133111EB;
    z ^ z >> 31`` (Steele, Lea and Flood 2014).
    """
    z = z + GOLDEN
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


def to_unit(z: np.ndarray) -> np.ndarray:
    """64-bit integers to float64 numbers in ``[0, 1)``: their top 53 bits times ``2^-53``."""
    return (z >> np.uint64(11)).astype(np.float64) * 2.0**-53


def hash_uniform(keys: np.ndarray, seed: int, dim: int) -> np.ndarray:
    """A uniform number in ``[0, 1)`` that is a pure function of ``(seed, key, dim)``."""
    salt = splitmix64(np.array([(seed * 2 + dim) % 2**64], dtype=np.uint64))
    return to_unit(splitmix64(keys.astype(np.uint64) ^ salt))
