"""Fuzzy (glossy) reflection and transmission: directions spread in a lobe around the ideal ray.

Cook's fuzzy reflection perturbs the mirror direction ``R`` (and the refracted direction ``T``)
"with a distribution based on the angle from the ideal ray". Here that distribution is the
Phong lobe about the ideal direction ``A``::

    p(w) = (n + 1) / (2 pi) * cos^n(alpha),    cos(alpha) = w . A > 0,

a density over solid angle, normalized: ``integral of cos^n(alpha) dw = 2 pi / (n + 1)`` over the
hemisphere around ``A``. A material's ``roughness`` ``r`` sets the exponent
``n = 2 / r^2 - 2`` (and 0 from ``r = 1`` up, the uniform hemisphere): for small ``r``,
``cos^n(alpha) ~ exp(-alpha^2 / r^2)``, a lobe whose root-mean-square angle from ``A`` is
``r`` radians. As ``r -> 0`` the lobe shrinks to the ideal ray (the mirror render).

Sampling (the lecture's importance sampling): the unit square is divided into the pixel's
blocks of equal area (its stratified samples), and the inverse of the lobe's cumulative
distribution, ``cos(alpha) = (1 - u1)^(1 / (n + 1))``, ``phi = 2 pi u2``, maps them to blocks of
equal weight under ``p``; each pixel sample gets a different random block and a random
point inside it. The ray then carries its parent's weight unchanged (``p / pdf = 1``). For
comparison, uniform sampling of the hemisphere around ``A`` (``cos(alpha) = 1 - u1``,
``pdf = 1 / (2 pi)``) weights each ray by ``p / pdf = (n + 1) cos^n(alpha)``.

Directions on the wrong side of the surface (below a reflecting surface, back on the
incident side for a transmitted ray) are *reflected about the surface*: ``w' = w - 2 (w.N) N``.
The lobe is folded at the surface plane, so no weight is lost and no ray is drawn again;
the ray's weight is the folded lobe over the folded sampling density,
``(p(w') + p(w'')) / (pdf(w') + pdf(w''))`` with ``w''`` the mirror image of ``w'``, which is 1
for importance sampling.
"""

from __future__ import annotations

import numpy as np

from rtref.materials.phong import phong_power
from rtref.util.vecmath import dot, orthonormal_basis

__all__ = ["lobe_exponent", "lobe_density", "sample_lobe", "fold_to_side", "glossy_directions"]


def lobe_exponent(roughness: np.ndarray) -> np.ndarray:
    """The Phong exponent ``n = max(0, 2 / r^2 - 2)`` of roughness ``r > 0``.

    Examples
    --------
    >>> lobe_exponent(np.array([0.1, 0.5, 1.0, 2.0])).round(9).tolist()
    [198.0, 6.0, 0.0, 0.0]
    """
    r = np.asarray(roughness)
    return np.maximum(2 / (r * r) - 2, 0).astype(r.dtype)


def lobe_density(cos_alpha: np.ndarray, n: np.ndarray) -> np.ndarray:
    """``p = (n + 1) / (2 pi) cos^n(alpha)`` where ``cos(alpha) > 0``, else 0: a density over solid angle.

    Examples
    --------
    A uniform hemisphere (``n = 0``) has density ``1 / (2 pi)``:

    >>> round(float(lobe_density(np.array(0.5), np.array(0.0))), 6)
    0.159155

    and none behind it: ``lobe_density(np.array(-0.5), np.array(0.0))`` is 0.
    """
    c = np.asarray(cos_alpha)
    # phong_power's x^0 = 1 holds for every x; the lobe's density is 0 outside its hemisphere for n = 0 too
    return np.where(c > 0, (n + 1) * (1 / (2 * np.pi)) * phong_power(c, n), 0).astype(c.dtype)


def sample_lobe(axis: np.ndarray, n: np.ndarray, u: np.ndarray, importance: bool = True):
    """Directions around ``axis`` from points ``u`` of the unit square, and their ``p / pdf``.

    Parameters
    ----------
    axis : ndarray, shape (N, 3)
        The ideal directions ``A`` (unit).
    n : ndarray, shape (N,)
        Lobe exponents.
    u : ndarray, shape (N, 2)
        Stratified points of the unit square.
    importance : bool
        True: the inverse-CDF map, equal-weight blocks (``p / pdf = 1``). False: uniform
        over the hemisphere around ``A`` (``p / pdf = (n + 1) cos^n alpha``).

    Returns
    -------
    direction : ndarray, shape (N, 3)
    cos_alpha : ndarray, shape (N,)
        The cosine of the angle to ``A``.

    Notes
    -----
    ``w = sin(alpha) cos(phi) e1 + sin(alpha) sin(phi) e2 + cos(alpha) A`` with ``(e1, e2, A)``
    an orthonormal frame and ``phi = 2 pi u2``; ``cos(alpha) = (1 - u1)^(1 / (n + 1))``
    (importance) or ``1 - u1`` (uniform). The CDF of ``cos(alpha)`` under ``p`` is
    ``1 - cos^(n+1)(alpha)``, whose inverse gives the first.

    Examples
    --------
    Half the weight of the ``n = 1`` lobe lies within ``cos(alpha) >= sqrt(1/2)``, 45 degrees:

    >>> d, c = sample_lobe(np.array([[0.0, 0.0, 1.0]]), np.array([1.0]), np.array([[0.5, 0.0]]))
    >>> round(float(np.degrees(np.arccos(c[0]))), 6), d.round(6).tolist()
    (45.0, [[0.707107, 0.0, 0.707107]])
    """
    one_minus = 1 - u[:, 0]
    if importance:
        with np.errstate(divide="ignore"):
            cos_alpha = np.exp(np.log(one_minus) / (n + 1))
    else:
        cos_alpha = one_minus
    sin_alpha = np.sqrt(np.maximum(1 - cos_alpha * cos_alpha, 0))
    phi = (2 * np.pi) * u[:, 1]
    e1, e2 = orthonormal_basis(axis)
    direction = ((sin_alpha * np.cos(phi))[:, None] * e1 + (sin_alpha * np.sin(phi))[:, None] * e2
                 + cos_alpha[:, None] * axis)
    return direction.astype(axis.dtype, copy=False), cos_alpha.astype(axis.dtype, copy=False)


def fold_to_side(direction: np.ndarray, normal: np.ndarray, side: float):
    """Reflect the directions that point to the wrong side of the surface about its plane.

    ``side = +1``: directions must leave on the side of ``N`` (reflection); ``-1``: on the
    other side (transmission). Where ``side (w.N) < 0``, ``w' = w - 2 (w.N) N``.

    Returns
    -------
    direction : ndarray, shape (N, 3)
    mirrored : ndarray, shape (N, 3)
        The mirror image of each returned direction (the other direction that folds onto it).
    """
    w_dot_n = dot(direction, normal)
    mirrored = direction - (2 * w_dot_n)[:, None] * normal
    wrong = side * w_dot_n < 0
    folded = np.where(wrong[:, None], mirrored, direction)
    other = np.where(wrong[:, None], direction, mirrored)
    return folded, other


def glossy_directions(axis, normal, side: float, roughness, u, importance: bool = True):
    """Fuzzy reflection or transmission directions, folded to the right side, and their weights.

    Parameters
    ----------
    axis : ndarray, shape (N, 3)
        The ideal directions: mirror ``R`` (``side = +1``) or refracted ``T`` (``side = -1``).
    normal : ndarray, shape (N, 3)
        The shading normal, on the side the incoming ray came from.
    side : {+1, -1}
    roughness : ndarray, shape (N,)
        ``> 0``.
    u : ndarray, shape (N, 2)
    importance : bool

    Returns
    -------
    direction : ndarray, shape (N, 3)
    weight : ndarray, shape (N,)
        The factor ``p_folded / pdf_folded`` the ray's weight is multiplied by (1 with
        importance sampling; see the module notes).
    """
    n = lobe_exponent(roughness)
    direction, _ = sample_lobe(axis, n, u, importance)
    direction, other = fold_to_side(direction, normal, side)
    if importance:
        return direction, np.ones(len(axis), dtype=axis.dtype)
    c, c_other = dot(direction, axis), dot(other, axis)
    lobe = lobe_density(c, n) + lobe_density(c_other, n)
    pdf = ((c > 0).astype(axis.dtype) + (c_other > 0)) * (1 / (2 * np.pi))
    return direction, (lobe / np.where(pdf > 0, pdf, 1)).astype(axis.dtype)
