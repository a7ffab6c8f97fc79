"""Assignment 6: ray-triangle intersection (Moller-Trumbore).

Write the function below (replace the ``raise NotImplementedError``). Every triangle mesh
of the tracer is hit through it: the bounding volume hierarchy (BVH) finds, for each ray,
the few triangles its boxes lead to, and your function is called on all those (ray,
triangle) pairs at once. So it takes N rays and N triangles, ray ``i`` against triangle
``i``, and returns for each pair the ray parameter ``t`` of the hit and the barycentric
coordinates ``(u, v)`` of the hit point.

Conventions (rtref's own):

- ``origin``, ``direction``: arrays of shape ``(N, 3)``; ``direction`` rows are unit vectors.
- ``v0``, ``v1``, ``v2``: arrays of shape ``(N, 3)``, the corners of triangle ``i`` in row ``i``.
- ``t``: shape ``(N,)``, ``inf`` where the ray misses (never NaN: the tracer picks the
  nearest hit with ``t < t_best``, and a NaN must not win that choice).
- ``u``, ``v``: shape ``(N,)``; the hit point is ``(1 - u - v) V0 + u V1 + v V2``. Where
  ``t`` is ``inf`` their values are not used.
- A hit counts when ``t > 0`` (the tracer starts secondary rays slightly off their
  surface), on either side of the triangle (a ray inside a glass mesh meets its back
  faces), and on its edges and corners (``u >= 0``, ``v >= 0``, ``u + v <= 1``): a ray
  through the edge two triangles share must not slip through the mesh.
- Work on whole arrays with NumPy, no Python loop over rays (a version for one ray at a
  time still renders, slowly, and loses the "vectorized" point).

Try it:

    python -m pytest                            # the visible tests
    rtref render scenes/triangles.toml --use .  # the tracer with your function
    rtref homework grade .                      # the grader

A function that still raises NotImplementedError is replaced by rtref's own when rendering.
"""

import numpy as np


def intersect_triangle(origin, direction, v0, v1, v2):
    """The hit of each ray with its triangle: ``t`` and the barycentric coordinates ``(u, v)``.

    Parameters
    ----------
    origin : ndarray, shape (N, 3)
        Ray origins ``O``.
    direction : ndarray, shape (N, 3)
        Unit ray directions ``D``.
    v0, v1, v2 : ndarray, shape (N, 3)
        The corners ``V0``, ``V1``, ``V2`` of the triangle each ray is tested against.

    Returns
    -------
    t : ndarray, shape (N,)
        ``t > 0`` with ``O + t D`` in the triangle (edges and corners included, either
        side); ``inf`` on a miss, for a ray parallel to the triangle's plane and for a
        degenerate (zero-area) triangle.
    u, v : ndarray, shape (N,)
        The barycentric coordinates of the hit point,
        ``O + t D = (1 - u - v) V0 + u V1 + v V2``.

    Notes
    -----
    Moller and Trumbore (1997) solve ``O + t D = V0 + u E1 + v E2``, with the edges
    ``E1 = V1 - V0`` and ``E2 = V2 - V0``, for ``(t, u, v)`` by Cramer's rule, with the
    scalar triple products written as cross and dot products::

        P = D x E2          det = E1 . P       (det = 0: D is parallel to the plane)
        S = O - V0          u = (S . P) / det
        Q = S x E1          v = (D . Q) / det
                            t = (E2 . Q) / det

    The ray hits when ``det != 0``, ``u >= 0``, ``v >= 0``, ``u + v <= 1`` and ``t > 0``.
    ``det`` is negative when the ray meets the back of the triangle (the side opposite
    ``E1 x E2``): keep those hits, do not cull them. Compare ``det`` with zero, or with a
    tolerance that scales with the triangle (``|E1| |E2|``), never with a fixed number such
    as ``1e-8``: the triangles of a fine mesh are small. Divide only where ``det != 0``
    (``np.where(det != 0, det, 1)``), or inside ``np.errstate(divide="ignore",
    invalid="ignore")``, and return ``inf`` wherever the tests fail: a NaN fails every
    comparison, so write the hit test as "all of the conditions hold", not "none of the
    failures happened".

    Examples
    --------
    A ray down the z axis through the triangle (0, 0, 0), (1, 0, 0), (0, 1, 0), from
    ``z = 2`` at the point (0.25, 0.5): ``t = 2``, ``u = 0.25``, ``v = 0.5``.

    >>> o, d = np.array([[0.25, 0.5, 2.0]]), np.array([[0.0, 0.0, -1.0]])
    >>> v0, v1, v2 = np.zeros((1, 3)), np.array([[1.0, 0.0, 0.0]]), np.array([[0.0, 1.0, 0.0]])
    >>> t, u, v = intersect_triangle(o, d, v0, v1, v2)
    >>> t, u, v
    (array([2.]), array([0.25]), array([0.5]))
    """
    raise NotImplementedError("intersect_triangle")
