"""What the rows say: convergence slopes, the Pareto front, the best setting for a time budget."""

from __future__ import annotations

import math
from collections.abc import Sequence

from rtref.samplers import SAMPLERS
from rtref.study.model import Setting

__all__ = ["CLOCKS", "fit_slopes", "pareto_front", "best_within_budget", "costs_at_least", "eligible",
           "finite", "samplers_of"]

CLOCKS = {"wall": "seconds", "cpu": "cpu_seconds"}
"""The time columns a study can rank by: the median wall time (what a user waits), or the
median CPU time of the process (steadier on a machine shared with other work)."""


def finite(*values) -> bool:
    """True if every value is a number other than NaN and infinity (None is not)."""
    return all(v is not None and math.isfinite(v) for v in values)


def samplers_of(rows: Sequence[dict]) -> list[str]:
    """The samplers of the ``sampler`` group's rows, in the registry's order (any it no longer holds last)."""
    names, order = dict.fromkeys(r["sampler"] for r in rows if "sampler" in r["groups"].split("+")), list(SAMPLERS)
    return sorted(names, key=lambda s: order.index(s) if s in order else len(order))


def fit_slopes(rows: Sequence[dict], x: str = "seconds", y: str = "rmse") -> dict[str, float]:
    """The slope of ``log(y)`` against ``log(x)`` along each sampler's line (least squares).

    Parameters
    ----------
    rows : sequence of dict
        Study rows; those of the ``sampler`` group are used.
    x : {"seconds", "cpu_seconds", "mean_spp"}
    y : str

    Returns
    -------
    dict
        ``sampler -> slope``; NaN where the line has fewer than two distinct ``x``.

    Notes
    -----
    ``y = c x^a`` is the line ``log y = log c + a log x``; the slope ``a`` is the rate of
    convergence: -1/2 for random sampling, -3/4 for jittered sampling of edges.
    """
    import numpy as np

    out = {}
    for sampler in samplers_of(rows):
        pts = [(r[x], r[y]) for r in rows if r["sampler"] == sampler and "sampler" in r["groups"].split("+")
               and finite(r[x], r[y]) and r[x] > 0 and r[y] > 0]
        if not pts:
            continue
        xs, ys = np.log([p[0] for p in pts]), np.log([p[1] for p in pts])
        out[sampler] = float(np.polyfit(xs, ys, 1)[0]) if len(set(xs.tolist())) > 1 else math.nan
    return out


def eligible(row: dict) -> bool:
    """A row that renders the study's scene (not one with an effect switched off)."""
    return not row["off"]


def pareto_front(rows: Sequence[dict], x: str = "seconds", y: str = "rmse") -> list[int]:
    """The rows no other row beats in both cost and error, cheapest first.

    Parameters
    ----------
    rows : sequence of dict
    x : str
        The cost column (``"seconds"``, ``"cpu_seconds"`` or ``"mean_spp"``).
    y : str
        The error column.

    Returns
    -------
    list of int
        Indices into ``rows``: sorted by ``x``, each with a strictly lower ``y`` than every
        cheaper one. Rows with an effect switched off are left out.
    """
    order = sorted((i for i, r in enumerate(rows) if eligible(r) and finite(r[x], r[y])),
                   key=lambda i: (rows[i][x], rows[i][y]))
    front, best = [], math.inf
    for i in order:
        if rows[i][y] < best:
            front.append(i)
            best = rows[i][y]
    return front


def best_within_budget(rows: Sequence[dict], budget: float, y: str = "rmse", time: str = "seconds") -> dict | None:
    """The row of least error among those that took at most ``budget`` seconds, or None.

    ``time`` is the column compared with the budget (:data:`CLOCKS`); ties in error go to
    the faster row.
    """
    fits = [r for r in rows if eligible(r) and finite(r[time], r[y]) and r[time] <= budget]
    return min(fits, key=lambda r: (r[y], r[time])) if fits else None


def costs_at_least(a: Setting, b: Setting) -> bool:
    """True if ``b`` costs at least as much as ``a`` by construction.

    That is, ``b`` lies further along the same convergence line: the same sampler and
    settings with more samples per pixel, or for the adaptive sampler a level at least as
    deep and a threshold at most as high. A budget stops a line at its first setting
    slower than the budget; the other sweeps (depth, cutoff, dtype, samples, off) are
    single settings at the base and always run.
    """
    if "sampler" not in a.groups or "sampler" not in b.groups or a.sampler != b.sampler:
        return False
    if a.refines:
        return b.adaptive_max_level >= a.adaptive_max_level and b.adaptive_threshold <= a.adaptive_threshold
    return b.spp >= a.spp
