"""Importance sampling by blocks of equal area under a weighting function (the lecture's scheme).

"Divide the sample space into blocks of equal area under the weighting function; assign each
pixel sample a different (random) block; perturb randomly within the block." The sample
space is the unit square, the weighting function ``w(x, y) >= 0`` is tabulated on a
``K x K`` grid of cells (one table per shading point), and the blocks come from the
inverse of its cumulative distribution: the marginal over the rows ``x``, then the
conditional over ``y`` within the chosen row. Stratified points ``u`` of the unit square
(equal-area strata, one per pixel sample, in random order) are mapped to points whose
strata hold equal weight.

Inside a cell the density is constant, so the sampled points have the density

    pdf(x, y) = K^2 W_ij / sum_kl W_kl      for (x, y) in cell (i, j),

known exactly: an estimator ``f / pdf`` is unbiased whatever the table, as long as no cell
where ``f`` is not zero has ``W_ij = 0`` (the caller keeps every cell's weight positive).
"""

from __future__ import annotations

import numpy as np

__all__ = ["BlockTable"]


def _invert(cdf: np.ndarray, weight: np.ndarray, u: np.ndarray):
    """Where ``u`` (N,) falls in the piecewise-constant distributions of ``weight`` (N, K).

    Returns the cell ``i`` (N,) and the position ``(i + frac) / K`` in ``[0, 1)`` (N,), with
    ``frac`` the fraction of cell ``i``'s weight below ``u * total``.
    """
    k = weight.shape[1]
    target = u * cdf[:, -1]
    i = np.minimum((cdf <= target[:, None]).sum(axis=1), k - 1)
    w = np.take_along_axis(weight, i[:, None], axis=1)[:, 0]
    below = np.take_along_axis(cdf, i[:, None], axis=1)[:, 0] - w
    frac = np.clip((target - below) / w, 0, 1)
    return i, ((i + frac) * (1 / k)).astype(u.dtype)


class BlockTable:
    """A tabulated weighting function per item, sampled in blocks of equal weight.

    Parameters
    ----------
    weight : ndarray, shape (N, K, K)
        Positive cell weights ``W_ij``: cell ``(i, j)`` covers ``[i/K, (i+1)/K) x [j/K, (j+1)/K)``.

    Examples
    --------
    All the weight in the left half: every sample lands there, with density 2.

    >>> table = BlockTable(np.array([[[1.0, 1.0], [1e-12, 1e-12]]]))
    >>> xy, pdf = table.sample(np.array([[0.75, 0.5]]))
    >>> xy.round(6).tolist(), pdf.round(6).tolist()
    ([[0.375, 0.5]], [2.0])
    """

    def __init__(self, weight: np.ndarray):
        self.weight = weight
        self.k = weight.shape[1]
        self.row_weight = weight.sum(axis=2)
        self.row_cdf = np.cumsum(self.row_weight, axis=1)
        self.total = self.row_cdf[:, -1]

    def sample(self, u: np.ndarray):
        """Points ``(x, y)`` (N, 2) from stratified points ``u`` (N, 2), and their density ``pdf`` (N,)."""
        i, x = _invert(self.row_cdf, self.row_weight, u[:, 0])
        row = np.take_along_axis(self.weight, i[:, None, None], axis=1)[:, 0, :]
        j, y = _invert(np.cumsum(row, axis=1), row, u[:, 1])
        cell = np.take_along_axis(row, j[:, None], axis=1)[:, 0]
        pdf = (cell / self.total) * (self.k * self.k)
        return np.stack([x, y], axis=1), pdf.astype(u.dtype)
