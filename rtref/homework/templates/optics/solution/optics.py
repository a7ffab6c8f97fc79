"""Assignment 1, a solution: reflection, refraction with total internal reflection, Fresnel.

The instructor's answer key (``rtref homework new optics DIR --solution``). Each function is
written out here, on whole arrays, without calling rtref's own.

The comments in capitals (``# TIR``, ...) mark the lines where the grader's tests seed the
classic mistakes into this solution (``tests/test_homework.py``).
"""

import numpy as np


def _dot(a, b):
    """Row-wise dot products of two arrays of 3-vectors."""
    return np.sum(a * b, axis=-1)


def reflect(d, n):
    """The mirror direction ``R = d - 2 (d.n) n`` (for n facing either side)."""
    return d - 2 * _dot(d, n)[..., None] * n


def refract(d, n, n1, n2):
    """Snell's law in vector form: ``T = eta d + (eta c1 - c2) n'``, and the TIR mask.

    ``n'`` is the normal turned to the side ``d`` comes from, ``c1 = -d.n'``, ``eta = n1/n2``,
    ``c2 = sqrt(1 - eta^2 (1 - c1^2))``; total internal reflection where the root is imaginary.
    """
    dn = _dot(d, n)
    n_in = np.where((dn > 0)[..., None], -n, n)
    c1 = -_dot(d, n_in)
    eta = np.asarray(n1, float) / np.asarray(n2, float)  # ETA
    k = 1 - eta ** 2 * (1 - c1 ** 2)
    tir = k < 0  # TIR
    c2 = np.sqrt(np.where(tir, 0, k))  # SQRT
    eta_v = eta[..., None] if np.ndim(eta) else eta
    t = eta_v * d + (eta * c1 - c2)[..., None] * n_in  # NORMAL TERM
    return np.where(tir[..., None], np.nan, t), tir


def fresnel_dielectric(cos_i, n1, n2):
    """The exact unpolarized reflectance ``(rs^2 + rp^2) / 2``, 1 under TIR."""
    c1, n1, n2 = (np.asarray(x, float) for x in (cos_i, n1, n2))
    k = 1 - (n1 / n2) ** 2 * (1 - c1 ** 2)
    tir = k < 0
    c2 = np.sqrt(np.where(tir, 0, k))
    with np.errstate(invalid="ignore", divide="ignore"):
        rs = (n1 * c1 - n2 * c2) / (n1 * c1 + n2 * c2)
        rp = (n2 * c1 - n1 * c2) / (n2 * c1 + n1 * c2)
    r = np.where(n1 * c1 + n2 * c2 == 0, 0, (rs ** 2 + rp ** 2) / 2)
    return np.where(tir, 1.0, r)


def schlick(cos_i, n1, n2):
    """Schlick's ``R0 + (1 - R0)(1 - cos)^5`` with the cosine on the thinner side, 1 under TIR."""
    c1, n1, n2 = (np.asarray(x, float) for x in (cos_i, n1, n2))
    r0 = ((n1 - n2) / (n1 + n2)) ** 2
    k = 1 - (n1 / n2) ** 2 * (1 - c1 ** 2)
    tir = k < 0
    c = np.where(n1 > n2, np.sqrt(np.where(tir, 0, k)), c1)  # COSINE
    return np.where(tir, 1.0, r0 + (1 - r0) * (1 - c) ** 5)
