"""Multiple importance sampling: how to weigh two sampling strategies of one integral.

A path tracer estimates the light reflected at a hit in two ways: by sampling a point on a
light (next-event estimation) and by sampling the BSDF. Each way is good where the other is
poor (a small bright light, a sharp glossy lobe), and Veach's multiple importance sampling
adds both, each sample weighted so that the weights of the strategies sum to 1 at every
direction: the sum stays unbiased and keeps the low variance of whichever strategy suits.

This module holds only the weight, a formula of two densities. It sits in ``rtref.util``, the
lowest layer, not with the materials or the integrator, because both sides of the sum need
it: the lights (which give the light-sampling density) and the materials (the BSDF's
density) are packages of one layer and may not import each other, and the integrator that
adds them sits above both. Pure maths of two numbers belongs below all three.
"""

from __future__ import annotations

import numpy as np

__all__ = ["power_heuristic"]


def power_heuristic(pdf_a, pdf_b, beta: float = 2) -> np.ndarray:
    """Veach's power heuristic: the weight of a sample that strategy ``a`` drew.

    Parameters
    ----------
    pdf_a : float or array_like, shape (...)
        The density with which strategy ``a`` (the one that drew the sample) draws it;
        ``inf`` for a delta (a point light, a mirror), 0 where ``a`` cannot draw it.
    pdf_b : float or array_like, shape (...)
        The density of the same sample under the other strategy ``b``, in the same measure
        (both over solid angle at the hit).
    beta : float
        The exponent: 2 is Veach's choice, 1 the balance heuristic ``pdf_a / (pdf_a + pdf_b)``.

    Returns
    -------
    ndarray, shape (...)
        ``w_a`` in ``[0, 1]``; float32 if both densities are float32, else float64.

    Notes
    -----
    With one sample per strategy (Veach 1997, section 9.2.4)::

        w_a = pdf_a^beta / (pdf_a^beta + pdf_b^beta) = 1 / (1 + (pdf_b / pdf_a)^beta)

    so that ``w_a + w_b = 1`` wherever either density is positive. The second form is the
    one computed: it never squares a large density (``1e20^2`` overflows float32), and it
    gives the limit cases at once:

    - ``pdf_b = 0`` (``b`` cannot draw the sample): ``w_a = 1``; ``pdf_a = 0 < pdf_b``: 0;
    - a delta, ``pdf_a = inf`` against a finite ``pdf_b``: 1 (no other strategy can draw a
      sample of a delta, so it keeps all its weight); a finite ``pdf_a`` against a delta
      ``pdf_b = inf``: 0;
    - both 0 (a sample that neither can draw, which carries no light): 0; both ``inf``: 1/2.

    With ``n_a`` and ``n_b`` samples per strategy, pass ``n_a pdf_a`` and ``n_b pdf_b``.

    Examples
    --------
    A light sample with density 3 where the BSDF's is 1: ``9 / (9 + 1)``; the BSDF's own
    sample of it gets the rest:

    >>> round(float(power_heuristic(3.0, 1.0)), 12), round(float(power_heuristic(1.0, 3.0)), 12)
    (0.9, 0.1)
    >>> power_heuristic(np.array([0.0, 2.0, np.inf, 1.0]), np.array([1.0, 0.0, 5.0, np.inf])).tolist()
    [0.0, 1.0, 1.0, 0.0]
    """
    a, b = np.asarray(pdf_a), np.asarray(pdf_b)
    dtype = np.float32 if a.dtype == np.float32 and b.dtype == np.float32 else np.float64
    a, b = a.astype(dtype, copy=False), b.astype(dtype, copy=False)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        ratio = b / a                        # 0/0 and inf/inf are NaN: the limit cases below
        w = 1 / (1 + ratio ** dtype(beta))
    w = np.where((a == 0) & (b == 0), 0, w)
    w = np.where(np.isinf(a) & np.isinf(b), 0.5, w)
    return w.astype(dtype, copy=False)
