"""Assignment 2: ray-sphere and ray-plane intersection.

Write the two functions below (replace each ``raise NotImplementedError``). A ray is
``P(t) = O + t D`` with ``D`` of unit length; both functions take a batch of N rays and
one shape, and return for each ray the ray parameter ``t`` of its *first* hit in front of
the origin (``t > 0``), or ``inf`` where there is none. Never return NaN: the tracer picks
the nearest hit over all shapes with ``t < t_best``, and a NaN must not win that choice.

Conventions (rtref's own):

- ``origin``, ``direction``: arrays of shape ``(N, 3)``; ``direction`` rows are unit vectors.
- ``t``: an array of shape ``(N,)``; ``inf`` on a miss.
- A hit counts when ``t > 0``: the tracer starts secondary rays slightly off their
  surface, so you need no ``t > epsilon`` of your own.
- Work on whole arrays with NumPy, no Python loop over rays (a version for one ray at a
  time still renders, slowly, and loses the "vectorized" points).

Try it:

    python -m pytest                            # the visible tests
    rtref render scenes/spheres.toml --use .    # the tracer with your functions
    rtref homework grade .                      # the grader

Functions that still raise NotImplementedError are replaced by rtref's own when rendering.
"""

import numpy as np


def intersect_sphere(origin, direction, center, radius):
    """The first hit ``t > 0`` of each ray with a sphere.

    Parameters
    ----------
    origin : ndarray, shape (N, 3)
        Ray origins ``O``.
    direction : ndarray, shape (N, 3)
        Unit ray directions ``D``.
    center : ndarray, shape (3,)
        The sphere's centre ``C``.
    radius : float
        Its radius ``r > 0``.

    Returns
    -------
    t : ndarray, shape (N,)
        The smallest root ``t > 0`` of ``|O + t D - C| = r``, ``inf`` where the ray misses
        the sphere or the sphere is behind the origin. A ray starting inside the sphere
        hits it from the inside, at the far root.

    Notes
    -----
    With ``f = O - C`` and unit ``D``, ``|f + t D|^2 = r^2`` is the quadratic
    ``t^2 + 2 b t + c = 0`` with ``b = f.D`` and ``c = |f|^2 - r^2``, whose roots are::

        t = -b +- sqrt(Delta),   Delta = b^2 - c

    ``Delta < 0`` is a miss. The textbook ``b^2 - c`` loses all accuracy for a small or
    far sphere (two large, nearly equal numbers are subtracted); compute instead the
    geometric discriminant, the squared half chord::

        Delta = r^2 - |f - b D|^2

    and the stable pair of roots ``q = -b - sign(b) sqrt(Delta)``, ``c / q`` (their product
    is ``c``), then order them.

    Examples
    --------
    A ray from ``z = 5`` towards a unit sphere at the origin hits it at ``z = 1``, ``t = 4``:

    >>> intersect_sphere(np.array([[0.0, 0.0, 5.0]]), np.array([[0.0, 0.0, -1.0]]), np.zeros(3), 1.0)
    array([4.])
    """
    raise NotImplementedError("intersect_sphere")


def intersect_plane(origin, direction, point, normal):
    """The hit ``t > 0`` of each ray with an infinite plane.

    Parameters
    ----------
    origin : ndarray, shape (N, 3)
        Ray origins ``O``.
    direction : ndarray, shape (N, 3)
        Unit ray directions ``D``.
    point : ndarray, shape (3,)
        A point ``Q`` of the plane.
    normal : ndarray, shape (3,)
        Its unit normal ``n`` (the plane is hit from either side).

    Returns
    -------
    t : ndarray, shape (N,)
        ``t > 0`` with ``(O + t D - Q).n = 0``; ``inf`` where the plane is behind the origin
        or the ray is parallel to it (``D.n = 0``).

    Notes
    -----
    ::

        t = ((Q - O).n) / (D.n)

    Dividing by ``D.n = 0`` gives ``inf`` or NaN (``0 / 0``, a ray in the plane): map
    everything that is not a positive number to ``inf``, without a floating-point warning
    (``np.errstate(divide="ignore", invalid="ignore")``).

    Examples
    --------
    >>> intersect_plane(np.array([[0.0, 2.0, 0.0]]), np.array([[0.0, -1.0, 0.0]]),
    ...                 np.zeros(3), np.array([0.0, 1.0, 0.0]))
    array([2.])
    """
    raise NotImplementedError("intersect_plane")
