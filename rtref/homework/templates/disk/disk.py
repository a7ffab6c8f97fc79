"""Assignment 5: distributed ray tracing, sampling a disk (a lens, a disk light).

Write the two functions below (replace each ``raise NotImplementedError``). Distributed ray
tracing (Cook 1984) gives every pixel sample its own point on the lens (depth of field)
and on the area light (soft shadows). Those points must cover the disk *uniformly* (equal
areas get equal numbers of samples), and a stratified set of points in the unit square
should stay stratified on the disk: nearby inputs give nearby points, and each stratum
maps to a compact, equal-area piece of the disk.

Conventions (rtref's own, see ``rtref.samplers``): points of the unit square are arrays
``u`` of shape ``(N, 2)`` in ``[0, 1]^2``; points of the unit disk ``(N, 2)``; points in
space ``(N, 3)``. Work on whole arrays with NumPy, no Python loop over samples.

Try it:

    python -m pytest          # the visible tests
    python show_samples.py    # draws your samples next to rtref's, to samples.png
    rtref homework grade .    # the grader

While rendering with ``--use .``, rtref's lens and disk-light samples come from your
``concentric_disk`` (where a scene has depth of field or disk lights).
"""

import numpy as np


def concentric_disk(u):
    """Map points of the unit square to the unit disk by Shirley and Chiu's concentric map.

    Parameters
    ----------
    u : ndarray, shape (N, 2)
        Points in ``[0, 1]^2``.

    Returns
    -------
    ndarray, shape (N, 2)
        Points in the unit disk. The map preserves area ratios (uniform in, uniform out)
        and is continuous, so strata stay compact.

    Notes
    -----
    With ``(a, b) = 2u - 1`` (the square ``[-1, 1]^2``): where ``|a| > |b|``, ``r = a`` and
    ``phi = (pi/4) b/a``; otherwise ``r = b`` and ``phi = pi/2 - (pi/4) a/b``. The point is
    ``r (cos phi, sin phi)``. Concentric squares map to concentric circles. Guard the
    divisions: at the centre ``a = b = 0`` the point is ``(0, 0)``, without a warning.

    Examples
    --------
    >>> concentric_disk(np.array([[1.0, 0.5], [0.5, 0.5], [0.5, 1.0]])).round(12).tolist()
    [[1.0, 0.0], [0.0, 0.0], [0.0, 1.0]]
    """
    raise NotImplementedError("concentric_disk")


def disk_points(center, normal, radius, u):
    """Points on a disk in space: a disk light, or the lens of a camera.

    Parameters
    ----------
    center : ndarray, shape (3,)
        The disk's centre ``C``.
    normal : ndarray, shape (3,)
        Its unit normal ``n``.
    radius : float
        Its radius ``R > 0``.
    u : ndarray, shape (N, 2)
        Points of the unit square, e.g. stratified samples.

    Returns
    -------
    ndarray, shape (N, 3)
        ``C + R (x e1 + y e2)``, with ``(x, y) = concentric_disk(u)`` and ``(e1, e2, n)`` an
        orthonormal frame.

    Notes
    -----
    Any orthonormal ``e1, e2`` perpendicular to ``n`` will do, but build them so that every
    unit ``n`` works, including ``(0, 0, 1)`` and ``(0, 0, -1)``: for instance pick the
    coordinate axis least aligned with ``n``, ``e1 = normalize(axis x n)``, ``e2 = n x e1``.
    The points are uniform over the disk: the distance from the centre satisfies
    ``P(|P - C| <= s) = s^2 / R^2``.

    Examples
    --------
    >>> p = disk_points(np.zeros(3), np.array([0.0, 0.0, 1.0]), 2.0, np.array([[0.5, 0.5], [1.0, 0.5]]))
    >>> np.linalg.norm(p, axis=1).round(12).tolist(), p[:, 2].round(12).tolist()
    ([0.0, 2.0], [0.0, 0.0])
    """
    raise NotImplementedError("disk_points")
