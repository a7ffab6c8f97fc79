"""The optics of a smooth surface: reflection, refraction and the critical angle.

How much light each direction takes (Fresnel, Schlick) is in :mod:`rtref.util.fresnel`.

These are the lecture formulas, vectorized: every function broadcasts over
batches of directions ``(..., 3)`` and per-ray scalars ``(...)``.

Conventions (the same in every function):

- ``d`` is the unit direction of travel, pointing *towards* the surface.
- ``n`` is the unit surface normal. It may face either side: the functions
  turn it to the side ``d`` comes from, ``n' = -sign(d.n) n``, so that
  ``c1 = -d.n' = |d.n| >= 0`` is the cosine of the angle of incidence.
- ``n1`` is the refractive index on the side ``d`` comes from, ``n2`` the
  index on the other side, and ``eta = n1 / n2``.
- ``cos_i`` is the cosine of the angle of incidence, in ``[0, 1]``, measured
  on the ``n1`` side.
- Results are float64, or float32 when the direction (or cosine) arguments
  are float32; refractive indices are converted to that dtype.

The public functions check their arguments and raise :class:`ValueError`
with a message that names the argument, then call the unchecked cores
(``_reflect``, ``_refract``, ``_cos_transmitted``, and in :mod:`rtref.util.fresnel`
``_fresnel``, ``_fresnel_sp``, ``_schlick``), which take ``eta`` and the cosines directly.
The tracer calls the public functions, through its kernels
(:class:`rtref.base.kernels.Kernels`), exactly as it would call a student's
replacement. So :func:`fresnel_dielectric` computes ``cos(theta_t)`` again from
``cos(theta_i)`` after :func:`refract` found it: the price of one signature
for rtref's formula and the student's (a few operations per transparent hit).

Examples
--------
A ray at 45 degrees from air into glass (n = 1.5) bends to 28.1255 degrees
(``sin 45 / 1.5 = sin 28.1255``):

>>> import numpy as np
>>> d = np.array([np.sin(np.pi / 4), 0.0, -np.cos(np.pi / 4)])
>>> t, tir = refract(d, [0.0, 0.0, 1.0], 1.0, 1.5)
>>> round(float(np.degrees(np.arctan2(np.hypot(t[0], t[1]), -t[2]))), 4)
28.1255
"""

from __future__ import annotations

import numpy as np

from rtref.util.vecmath import as_vectors, dot

__all__ = [
    "reflect",
    "refract",
    "critical_angle",
]


# --------------------------------------------------------------------------
# Argument checks (public edges only)
# --------------------------------------------------------------------------


def _float_dtype(*arrays: np.ndarray) -> np.dtype:
    """float32 if every array is float32, else float64."""
    if all(a.dtype == np.float32 for a in arrays):
        return np.dtype(np.float32)
    return np.dtype(np.float64)


def _first_bad(a: np.ndarray, bad: np.ndarray) -> str:
    """Describe the offending values of ``a`` (where ``bad``) for an error message."""
    if a.ndim == 0:
        return repr(a.item())
    idx = np.argwhere(bad)
    first = tuple(int(i) for i in idx[0])
    return f"{a[first].item()!r} at index {first} ({len(idx)} of {a.size} values are invalid)"


def _as_index(value, name: str, dtype) -> np.ndarray:
    """A refractive index (or array of them) as a positive, finite array of ``dtype``."""
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a positive finite refractive index, got {value!r}") from None
    bad = ~(np.isfinite(a) & (a > 0))
    if bad.any():
        raise ValueError(f"{name}: expected a positive finite refractive index, got {_first_bad(a, bad)}")
    return a.astype(dtype, copy=False)


def _as_cosine(value, name: str = "cos_i") -> np.ndarray:
    """Cosines of incidence as a float array with every value in ``[0, 1]``."""
    a = np.asarray(value)
    if not np.issubdtype(a.dtype, np.number) or np.issubdtype(a.dtype, np.complexfloating):
        raise ValueError(f"{name}: expected real cosines in [0, 1], got {value!r}")
    a = a.astype(np.float32 if a.dtype == np.float32 else np.float64, copy=False)
    bad = ~((a >= 0) & (a <= 1))  # also catches NaN
    if bad.any():
        raise ValueError(f"{name}: expected cosines in [0, 1], got {_first_bad(a, bad)}")
    return a


def _check_broadcast(func: str, vectors: dict, scalars: dict) -> None:
    """Raise ValueError, naming every argument's shape, if the shapes do not broadcast.

    ``vectors`` maps names to shapes ``(..., 3)`` (their last axis is left out),
    ``scalars`` maps names to shapes ``(...)``.
    """
    try:
        np.broadcast_shapes(*(s[:-1] for s in vectors.values()), *scalars.values())
    except ValueError:
        listed = ", ".join(f"{k} {v}" for k, v in {**vectors, **scalars}.items())
        what = "vectors (..., 3) and scalars (...) whose leading shapes" if vectors else "arrays whose shapes"
        raise ValueError(f"{func}: expected {what} broadcast together, got {listed}") from None


# --------------------------------------------------------------------------
# Reflection
# --------------------------------------------------------------------------


def _reflect(d: np.ndarray, n: np.ndarray) -> np.ndarray:
    """Unchecked core of :func:`reflect`: ``d - 2 (d.n) n``."""
    return d - 2 * dot(d, n)[..., None] * n


def reflect(d, n) -> np.ndarray:
    """Mirror direction of ``d`` about the surface with normal ``n``.

    Parameters
    ----------
    d : array_like, shape (..., 3)
        Unit directions of travel, towards the surface.
    n : array_like, shape (..., 3)
        Unit surface normals, facing either side (the result does not depend
        on the side).

    Returns
    -------
    r : ndarray, shape (..., 3)
        Unit reflected directions, away from the surface. float32 if ``d``
        and ``n`` are float32, else float64.

    Raises
    ------
    ValueError
        If the last axis of ``d`` or ``n`` is not 3, or their shapes do not
        broadcast.

    Notes
    -----
    The lecture's reflection ray::

        R = I - 2 (I.N) N

    The component of ``d`` along the normal changes sign, the tangential
    component is kept, so ``R.n = -d.n`` and ``|R| = |d|``. Replacing ``N``
    by ``-N`` leaves ``R`` unchanged.

    Examples
    --------
    A ray falling at 45 degrees onto the floor bounces up at 45 degrees:

    >>> reflect([0.6, 0.0, -0.8], [0.0, 0.0, 1.0]).round(12).tolist()
    [0.6, 0.0, 0.8]
    """
    d = as_vectors(d, "d")
    n = as_vectors(n, "n")
    _check_broadcast("reflect", {"d": d.shape, "n": n.shape}, {})
    dtype = _float_dtype(d, n)
    return _reflect(d.astype(dtype, copy=False), n.astype(dtype, copy=False))


# --------------------------------------------------------------------------
# Refraction (Snell's law)
# --------------------------------------------------------------------------


def _cos_transmitted(cos_i: np.ndarray, eta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cosine of the angle of refraction, and the TIR mask.

    ``k = 1 - eta^2 (1 - c1^2)`` is the square of ``cos theta_t``; where it is
    negative there is no refracted ray (total internal reflection). Returns
    ``c2 = sqrt(max(k, 0))`` (0, not NaN, on TIR rows) and ``tir = k < 0``.

    ``k`` is evaluated as ``(1 - eta)(1 + eta) + (eta c1)^2``, equal in exact
    arithmetic. This form has no ``1 - c1^2`` in it, which at grazing
    incidence rounds away what matters: for ``c1 = 1e-12`` it is 1, so that
    with ``n1 = n2`` the lecture form gives ``k = 0`` instead of ``1e-24``.
    Here ``n1 = n2`` gives ``k = c1^2`` and ``c2 = c1`` exactly, so the ray
    goes straight on at every angle, and ``(1 - eta)(1 + eta)`` keeps its
    relative accuracy when ``n1`` and ``n2`` are close. Near the critical
    angle ``k`` is the difference of two numbers of size ``eta^2 - 1`` and
    carries an absolute error of a few epsilons whatever the form; ``sqrt``
    turns it into an error of about ``eps / sqrt(k)`` in ``c2``: the problem
    is ill-conditioned there, not the formula.
    """
    k = (1 - eta) * (1 + eta) + (eta * cos_i) ** 2
    tir = k < 0
    # eta = 1: no interface, c2 = c1 exactly (even where (eta c1)^2 underflows to 0)
    return np.where(eta == 1, cos_i, np.sqrt(np.where(tir, 0, k))), tir


def _refract(d: np.ndarray, n: np.ndarray, eta) -> tuple[np.ndarray, np.ndarray]:
    """Unchecked core of :func:`refract`, taking ``eta = n1 / n2`` directly.

    Returns ``(t, tir)`` as :func:`refract` does. ``d`` and ``n`` must have
    the same dtype, and ``eta`` (a Python float, or an array of shape
    ``(...)``) that dtype too, or float32 is lost.
    """
    dn = dot(d, n)
    c1 = np.abs(dn)  # cos(theta_i) = -d.n', with n' = -sign(d.n) n facing the side d comes from
    c2, tir = _cos_transmitted(c1, eta)
    # T = eta d + (eta c1 - c2) n'; the sign of n' goes into the coefficient (cheaper than
    # flipping the vectors), and a NaN coefficient makes the whole row NaN under TIR.
    coef = np.where(dn > 0, c2 - eta * c1, eta * c1 - c2)
    coef = np.where(tir, np.nan, coef)
    eta_v = eta[..., None] if np.ndim(eta) else eta
    return eta_v * d + coef[..., None] * n, tir


def refract(d, n, n1, n2) -> tuple[np.ndarray, np.ndarray]:
    """Refracted direction by Snell's law, with total internal reflection.

    Parameters
    ----------
    d : array_like, shape (..., 3)
        Unit directions of travel, towards the surface.
    n : array_like, shape (..., 3)
        Unit surface normals, facing either side: the side ``d`` comes from
        is found from the sign of ``d.n``.
    n1 : float or array_like, shape (...)
        Refractive index on the side ``d`` comes from; positive, finite.
    n2 : float or array_like, shape (...)
        Refractive index on the other side; positive, finite.

    Returns
    -------
    t : ndarray, shape (..., 3)
        Unit refracted directions, on the far side of the surface. NaN on the
        rows where ``tir`` is True, so that using them unmasked is loud; no
        other row is NaN for finite unit input, at any angle.
    tir : ndarray of bool, shape (...)
        True where there is no refracted ray: ``n1 sin(theta_i) > n2``.

    Raises
    ------
    ValueError
        If the last axis of ``d`` or ``n`` is not 3, an index is not positive
        and finite, or the shapes do not broadcast.

    Notes
    -----
    With ``eta = n1 / n2``, ``n'`` the normal turned towards the side ``d``
    comes from and ``c1 = -d.n' = cos(theta_i)``, Snell's law in vector
    form is::

        T = eta d + (eta c1 - c2) n',   c2 = sqrt(k),   k = 1 - eta^2 (1 - c1^2)

    ``c2 = cos(theta_t)``, and ``k < 0`` is total internal reflection.

    The lecture writes the same formula as::

        T = eta I - [eta (I.N) - sqrt(1 - eta^2 (1 - (I.N)^2))] N

    which holds only when ``N`` points *into the second medium* (``N = -n'``,
    ``I.N = c1``). With the usual outward normal on the entering side
    (``N = n'``) it gives a direction back into the first medium, the mirror
    image of ``T`` in the surface (the reflected ray when ``n1 = n2``), not
    the refracted ray. This function does not depend on the orientation of
    ``n``.

    ``k`` is evaluated as ``(1 - eta)(1 + eta) + (eta c1)^2``: with
    ``n1 = n2`` this is ``c1^2`` exactly and ``T = d`` even at grazing
    incidence, where ``1 - c1^2`` would lose ``c1`` entirely. Near the
    critical angle ``k`` is small and its rounding error of a few epsilons
    becomes about ``eps / sqrt(k)`` in ``T``: the problem is ill-conditioned
    there, whatever the formula.

    Examples
    --------
    45 degrees from air into glass (n = 1.5): ``sin(theta_t) = sin(45) / 1.5``,
    so ``theta_t = 28.1255`` degrees:

    >>> import numpy as np
    >>> s = np.sqrt(0.5)
    >>> t, tir = refract([s, 0.0, -s], [0.0, 0.0, 1.0], 1.0, 1.5)
    >>> round(float(np.degrees(np.arcsin(t[0]))), 4), bool(tir)
    (28.1255, False)

    Leaving the glass at 45 degrees is beyond the critical angle (41.81):

    >>> t, tir = refract([s, 0.0, -s], [0.0, 0.0, -1.0], 1.5, 1.0)
    >>> t.tolist(), bool(tir)
    ([nan, nan, nan], True)
    """
    d = as_vectors(d, "d")
    n = as_vectors(n, "n")
    dtype = _float_dtype(d, n)
    n1 = _as_index(n1, "n1", dtype)
    n2 = _as_index(n2, "n2", dtype)
    _check_broadcast("refract", {"d": d.shape, "n": n.shape}, {"n1": n1.shape, "n2": n2.shape})
    return _refract(d.astype(dtype, copy=False), n.astype(dtype, copy=False), n1 / n2)


# --------------------------------------------------------------------------
# Critical angle
# --------------------------------------------------------------------------


def critical_angle(n1, n2) -> np.ndarray:
    """Angle of incidence, in radians, beyond which total internal reflection begins.

    Parameters
    ----------
    n1, n2 : float or array_like, shape (...)
        Refractive indices of the incident and the other side; positive, finite.

    Returns
    -------
    theta_c : ndarray, shape (...)
        ``arcsin(n2 / n1)`` in radians where ``n1 > n2``; NaN where
        ``n1 <= n2``, since light entering an optically denser (or equal)
        medium is never totally reflected. float32 if both indices are float32.

    Raises
    ------
    ValueError
        If an index is not positive and finite, or the shapes do not broadcast.

    Notes
    -----
    Total internal reflection happens where ``n1 sin(theta_i) > n2``, so it
    begins at::

        theta_c = arcsin(n2 / n1)

    At ``theta_c`` itself the refracted ray grazes the surface
    (``theta_t = 90`` degrees); :func:`refract` still returns it.

    Examples
    --------
    From glass (n = 1.5) into air, ``arcsin(1 / 1.5)`` = 41.81 degrees:

    >>> round(float(np.degrees(critical_angle(1.5, 1.0))), 4)
    41.8103
    >>> float(critical_angle(1.0, 1.5))
    nan
    """
    a1 = np.asarray(n1)
    a2 = np.asarray(n2)
    dtype = _float_dtype(a1, a2)
    n1 = _as_index(n1, "n1", dtype)
    n2 = _as_index(n2, "n2", dtype)
    _check_broadcast("critical_angle", {}, {"n1": n1.shape, "n2": n2.shape})
    ratio = n2 / n1
    has_tir = ratio < 1
    return np.where(has_tir, np.arcsin(np.where(has_tir, ratio, 0)), np.nan)
