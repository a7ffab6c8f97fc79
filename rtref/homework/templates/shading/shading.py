"""Assignment 3: Phong shading with shadow rays.

Write the two functions below (replace each ``raise NotImplementedError``). The tracer's
local illumination at a hit point is::

    I_local = ka Ia C + sum over lights j of  S_j I_j f(r_j) phong(N, L_j, V, kd C, ks, n)

with ``C`` the surface colour, ``Ia`` the ambient light, ``I_j`` the light's colour times
its intensity, ``f(r_j)`` its falloff, and ``S_j`` the transmittance of the shadow ray
from the hit point towards light ``j``: 1 where nothing blocks it, 0 behind an opaque
object. The tracer computes the ambient term, the lights and ``S_j``; you write

- ``phong``: the diffuse and specular terms for one light, and
- ``shadow_origin``: where the shadow rays start.

Conventions (rtref's own): vectors have shape ``(N, 3)`` (N hit points), per-point numbers
shape ``(N,)``; every direction is a unit vector. ``N`` faces the side the viewer is on
(the tracer turns it so); ``L`` points from the surface towards the light, ``V`` from the
surface towards the viewer. Work on whole arrays with NumPy, no Python loop over points.

Try it:

    python -m pytest                           # the visible tests
    rtref render scenes/shadows.toml --use .   # the tracer with your functions
    rtref homework grade .                     # the grader

Functions that still raise NotImplementedError are replaced by rtref's own when rendering.
"""

import numpy as np


def phong(normal, to_light, to_eye, diffuse_color, specular, shininess):
    """The Phong diffuse and specular terms of one light, per unit of light received.

    Parameters
    ----------
    normal : ndarray, shape (N, 3)
        Unit surface normals ``N``, on the viewer's side.
    to_light : ndarray, shape (N, 3)
        Unit vectors ``L`` from the surface towards the light.
    to_eye : ndarray, shape (N, 3)
        Unit vectors ``V`` from the surface towards the viewer.
    diffuse_color : ndarray, shape (N, 3)
        ``kd C``: the diffuse coefficient times the surface colour.
    specular : ndarray, shape (N,)
        ``ks``, the specular coefficient (the highlight is white).
    shininess : ndarray, shape (N,)
        The Phong exponent ``n >= 0``.

    Returns
    -------
    ndarray, shape (N, 3)
        ``kd C max(0, N.L) + ks max(0, R.V)^n`` (the specular number added to each of the
        three channels), and 0 where ``N.L <= 0`` (the light is behind the surface).

    Notes
    -----
    ``R`` is the mirror direction of the light about the normal::

        R = 2 (N.L) N - L

    Clamp ``R.V`` at 0 *before* raising it to the power ``n``: a negative number to a
    fractional power is NaN. ``x^0 = 1``, so ``n = 0`` gives a constant ``ks``.

    Examples
    --------
    Light straight above, the viewer at 45 degrees: ``N.L = 1`` and ``R = N``, so
    ``R.V = cos 45`` and the highlight is ``0.5 * 0.7071^2 = 0.25``:

    >>> N = np.array([[0.0, 0.0, 1.0]])
    >>> V = np.array([[np.sqrt(0.5), 0.0, np.sqrt(0.5)]])
    >>> phong(N, N, V, np.array([[0.5, 0.25, 0.0]]), np.array([0.5]), np.array([2.0])).round(12)
    array([[0.75, 0.5 , 0.25]])
    """
    raise NotImplementedError("phong")


def shadow_origin(point, normal):
    """Where the shadow ray of a hit point starts: moved off the surface along the normal.

    Parameters
    ----------
    point : ndarray, shape (N, 3)
        Hit points ``P`` on a surface (float64 or float32).
    normal : ndarray, shape (N, 3)
        Unit normals ``N`` on the side the shadow ray leaves by (towards the light).

    Returns
    -------
    ndarray, shape (N, 3)
        The origins ``P'``, of the dtype of ``point``.

    Notes
    -----
    A computed hit point is off its surface by its rounding error, on either side. A
    shadow ray that starts exactly at ``P`` therefore finds its own surface again at a tiny
    ``t`` about half of the time, and the point is wrongly in shadow: a speckle of dark
    dots called *shadow acne*. Move the origin along ``N``, by an amount that scales with
    the size of the coordinates (the rounding error of ``P`` does)::

        P' = P + eps_rel (1 + max_i |P_i|) N,    eps_rel = 64 machine epsilons of the dtype

    (``np.finfo(point.dtype).eps``). A fixed offset such as ``1e-3``, or a step along the
    ray instead of the normal, fails for large coordinates, for small objects and for
    grazing light; an offset too large lets light leak under objects that touch.

    Examples
    --------
    >>> p = shadow_origin(np.array([[1.0, 0.0, 0.0]]), np.array([[1.0, 0.0, 0.0]]))
    >>> bool(p[0, 0] > 1.0), bool(p[0, 0] - 1.0 < 1e-12)
    (True, True)
    """
    raise NotImplementedError("shadow_origin")
