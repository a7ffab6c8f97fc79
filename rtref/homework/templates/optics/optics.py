"""Assignment 1: reflection, refraction with total internal reflection, and Fresnel reflectance.

Write the four functions below (replace each ``raise NotImplementedError``).
The conventions are rtref's own, the same in every function:

- ``d`` is the unit direction of travel, pointing *towards* the surface.
- ``n`` is the unit surface normal. It may face either side: turn it to the side ``d``
  comes from, ``n' = -sign(d.n) n``, so that ``c1 = -d.n' = |d.n|`` is the cosine of the
  angle of incidence.
- ``n1`` is the refractive index on the side ``d`` comes from, ``n2`` the index on the
  other side, and ``eta = n1 / n2`` (a local variable, never a parameter).
- ``cos_i`` is the cosine of the angle of incidence, in ``[0, 1]``, on the ``n1`` side.
- Arrays: directions have shape ``(N, 3)`` (N rays; a single ray ``(3,)`` should work
  too), per-ray numbers shape ``(N,)`` or a plain number. Work on whole arrays with NumPy
  (``np.sum(d * n, axis=-1)`` is the row-wise dot product), no Python loop over rays.

Try it:

    python -m pytest                            # the visible tests
    rtref render scenes/glass_ball.toml --use . # the tracer with your functions
    rtref homework grade .                      # the grader (also hidden checks)

Functions that still raise NotImplementedError are replaced by rtref's own when rendering.
"""

import numpy as np


def reflect(d, n):
    """Mirror direction of ``d`` about the surface with normal ``n``.

    Parameters
    ----------
    d : array_like, shape (N, 3)
        Unit directions of travel, towards the surface.
    n : array_like, shape (N, 3)
        Unit surface normals, facing either side (the result must not depend on it).

    Returns
    -------
    r : ndarray, shape (N, 3)
        Unit reflected directions, away from the surface.

    Notes
    -----
    The lecture's reflection ray::

        R = I - 2 (I.N) N

    The component of ``d`` along the normal changes sign, the tangential component is
    kept, so ``R.n = -d.n`` and ``|R| = |d|``. Replacing ``N`` by ``-N`` leaves ``R``
    unchanged.

    Examples
    --------
    A ray falling at 45 degrees onto the floor bounces up at 45 degrees:

    >>> reflect(np.array([[0.6, 0.0, -0.8]]), np.array([[0.0, 0.0, 1.0]]))
    array([[0.6, 0. , 0.8]])
    """
    raise NotImplementedError("reflect")


def refract(d, n, n1, n2):
    """Refracted direction by Snell's law, with total internal reflection.

    Parameters
    ----------
    d : array_like, shape (N, 3)
        Unit directions of travel, towards the surface.
    n : array_like, shape (N, 3)
        Unit surface normals, facing either side: the side ``d`` comes from is found
        from the sign of ``d.n``.
    n1 : float or array_like, shape (N,)
        Refractive index on the side ``d`` comes from.
    n2 : float or array_like, shape (N,)
        Refractive index on the other side.

    Returns
    -------
    t : ndarray, shape (N, 3)
        Unit refracted directions, on the far side of the surface. NaN on the rows where
        ``tir`` is True (so that using them unmasked is loud); no other row may be NaN, at
        any angle, including grazing incidence and the critical angle.
    tir : ndarray of bool, shape (N,)
        True where there is no refracted ray: ``n1 sin(theta_i) > n2``.

    Notes
    -----
    With ``eta = n1 / n2``, ``n'`` the normal turned towards the side ``d`` comes from and
    ``c1 = -d.n' = cos(theta_i)``, Snell's law ``n1 sin(theta_i) = n2 sin(theta_t)`` in
    vector form is::

        T = eta d + (eta c1 - c2) n',   c2 = sqrt(k),   k = 1 - eta^2 (1 - c1^2)

    ``c2 = cos(theta_t)``, and ``k < 0`` is total internal reflection (TIR).

    The lecture writes the same formula as
    ``T = eta I - [eta (I.N) - sqrt(1 - eta^2 (1 - (I.N)^2))] N``, which holds only when
    ``N`` points *into the second medium* (``N = -n'``). With the outward normal on the
    entering side it gives the mirror image of ``T`` in the surface.

    Where ``k < 0`` take the square root of 0 instead (``np.where``), so that no
    floating-point warning is raised, and set those rows of ``t`` to NaN.

    Examples
    --------
    45 degrees from air into glass (n = 1.5): ``sin(theta_t) = sin(45) / 1.5``, so
    ``theta_t = 28.1255`` degrees:

    >>> s = np.sqrt(0.5)
    >>> t, tir = refract(np.array([[s, 0.0, -s]]), np.array([[0.0, 0.0, 1.0]]), 1.0, 1.5)
    >>> round(float(np.degrees(np.arcsin(t[0, 0]))), 4), bool(tir[0])
    (28.1255, False)

    Leaving the glass at 45 degrees is beyond the critical angle (41.81 degrees):

    >>> t, tir = refract(np.array([[s, 0.0, -s]]), np.array([[0.0, 0.0, -1.0]]), 1.5, 1.0)
    >>> t.tolist(), tir.tolist()
    ([[nan, nan, nan]], [True])
    """
    raise NotImplementedError("refract")


def fresnel_dielectric(cos_i, n1, n2):
    """Unpolarized Fresnel reflectance of a dielectric interface.

    Parameters
    ----------
    cos_i : float or array_like, shape (N,)
        Cosine of the angle of incidence, in ``[0, 1]``, on the ``n1`` side.
    n1, n2 : float or array_like, shape (N,)
        Refractive indices of the incident and the other side.

    Returns
    -------
    R : ndarray, shape (N,)
        Fraction of the incident power that is reflected, in ``[0, 1]``; 1 under total
        internal reflection.

    Notes
    -----
    With ``c1 = cos(theta_i)`` and ``c2 = cos(theta_t) = sqrt(1 - (n1/n2)^2 (1 - c1^2))``,
    the average of the two polarizations::

        R = (r_s^2 + r_p^2) / 2,   r_s = (n1 c1 - n2 c2) / (n1 c1 + n2 c2),
                                   r_p = (n2 c1 - n1 c2) / (n2 c1 + n1 c2)

    ``R = 1`` where the square root's argument is negative (total internal reflection).
    At grazing incidence (``c1 = 0``) ``R = 1`` for ``n1 != n2``.

    Examples
    --------
    At normal incidence ``R = ((n1 - n2) / (n1 + n2))^2``, 0.04 for glass:

    >>> round(float(fresnel_dielectric(1.0, 1.0, 1.5)), 12)
    0.04
    >>> float(fresnel_dielectric(0.5, 1.5, 1.0))  # 60 degrees inside glass: TIR
    1.0
    """
    raise NotImplementedError("fresnel_dielectric")


def schlick(cos_i, n1, n2):
    """Schlick's approximation of the Fresnel reflectance, valid on both sides.

    Parameters
    ----------
    cos_i : float or array_like, shape (N,)
        Cosine of the angle of incidence, in ``[0, 1]``, on the ``n1`` side.
    n1, n2 : float or array_like, shape (N,)
        Refractive indices of the incident and the other side.

    Returns
    -------
    R : ndarray, shape (N,)
        Approximate reflectance in ``[0, 1]``; 1 under total internal reflection.

    Notes
    -----
    Schlick (1994)::

        R(theta) = R0 + (1 - R0) (1 - cos theta)^5,   R0 = ((n1 - n2) / (n1 + n2))^2

    ``theta`` is the angle on the optically *thinner* side: ``theta_i`` when ``n1 <= n2``,
    the refraction angle ``theta_t`` when ``n1 > n2`` (inside the glass). Using
    ``cos theta_i`` inside the glass errs by up to 0.96 just below the critical angle.
    Beyond the critical angle ``R = 1``. For glass (n = 1.5) the approximation is within
    0.04 of :func:`fresnel_dielectric` at every angle, on both sides.

    Examples
    --------
    >>> round(float(schlick(1.0, 1.0, 1.5)), 12)  # normal incidence: R0
    0.04
    >>> float(schlick(0.0, 1.0, 1.5))  # grazing incidence
    1.0
    """
    raise NotImplementedError("schlick")
