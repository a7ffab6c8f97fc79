"""Vector maths on batches of 3-vectors.

Every function broadcasts over arrays of shape ``(..., 3)`` and keeps the
floating dtype of its input (float32 stays float32, anything else becomes
float64). They are the building blocks of :mod:`rtref.optics` and of the
tracer.
"""

from __future__ import annotations

import numpy as np

__all__ = ["as_vectors", "dot", "norm", "normalize", "cross", "orthonormal_basis", "take_rows"]


def as_vectors(v, name: str = "v", dtype=None) -> np.ndarray:
    """Return ``v`` as a float array whose last axis has length 3.

    Parameters
    ----------
    v : array_like, shape (..., 3)
    name : str
        The argument's name, used in the error message.
    dtype : numpy dtype, optional
        Default: float32 if ``v`` is float32, otherwise float64.

    Raises
    ------
    ValueError
        If the last axis is not of length 3.
    """
    a = np.asarray(v)
    if dtype is None:
        dtype = np.float32 if a.dtype == np.float32 else np.float64
    a = a.astype(dtype, copy=False)
    if a.ndim == 0 or a.shape[-1] != 3:
        raise ValueError(f"{name}: expected an array of shape (..., 3), got shape {a.shape}")
    return a


def dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Dot product over the last axis: ``a.b = a_x b_x + a_y b_y + a_z b_z``.

    Parameters
    ----------
    a, b : ndarray, shape (..., 3)

    Returns
    -------
    ndarray, shape (...)

    Examples
    --------
    >>> float(dot(np.array([1.0, 2.0, 3.0]), np.array([4.0, 5.0, 6.0])))
    32.0
    """
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1] + a[..., 2] * b[..., 2]


def norm(v: np.ndarray) -> np.ndarray:
    """Euclidean length over the last axis, ``|v| = sqrt(v.v)``.

    Examples
    --------
    >>> float(norm(np.array([3.0, 4.0, 0.0])))
    5.0
    """
    return np.sqrt(dot(v, v))


def normalize(v: np.ndarray) -> np.ndarray:
    """Unit vectors ``v / |v|``, guarded: a zero vector stays zero (never NaN).

    Parameters
    ----------
    v : ndarray, shape (..., 3)

    Returns
    -------
    ndarray, shape (..., 3)
        Same dtype as ``v``.

    Examples
    --------
    >>> normalize(np.array([0.0, 3.0, 4.0])).tolist()
    [0.0, 0.6, 0.8]
    >>> normalize(np.zeros(3)).tolist()
    [0.0, 0.0, 0.0]
    """
    length = norm(v)[..., None]
    safe = np.where(length > 0, length, 1)
    return v / safe


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product ``a x b`` over the last axis (component-wise, cheaper than ``np.cross``).

    Examples
    --------
    >>> cross(np.array([1.0, 0, 0]), np.array([0, 1.0, 0])).tolist()
    [0.0, 0.0, 1.0]
    """
    ax, ay, az = a[..., 0], a[..., 1], a[..., 2]
    bx, by, bz = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx], axis=-1)


def orthonormal_basis(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors ``(u, v)`` with ``(u, v, n)`` a right-handed orthonormal frame.

    Uses the branchless construction of Duff et al. (2017), stable for every
    unit ``n`` including ``n = (0, 0, -1)``.

    Parameters
    ----------
    n : ndarray, shape (..., 3)
        Unit vectors.

    Returns
    -------
    u, v : ndarray, shape (..., 3)
    """
    x, y, z = n[..., 0], n[..., 1], n[..., 2]
    sign = np.where(z >= 0, 1, -1).astype(n.dtype)
    a = -1 / (sign + z)
    b = x * y * a
    u = np.stack([1 + sign * x * x * a, sign * b, -sign * x], axis=-1)
    v = np.stack([b, sign + y * y * a, -y], axis=-1)
    return u, v


def take_rows(a: np.ndarray, idx: np.ndarray) -> np.ndarray:
    """The rows ``a[idx]`` of an array, through ``np.take``.

    Same result as ``a[idx]``; for 2-D arrays such as ``(N, 3)`` vectors NumPy's ``take``
    runs several times faster than fancy indexing, and gathers are everywhere in a wavefront.
    """
    return np.take(a, idx, axis=0)
