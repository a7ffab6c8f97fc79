"""Assignment 4: jittered and adaptive pixel sampling.

Write the two functions below (replace each ``raise NotImplementedError``). One ray through
each pixel centre samples the image below its highest frequencies: edges alias into
jaggies. Jittering turns the aliasing into noise; adaptive supersampling spends rays only
where the image changes.

Conventions (rtref's own, see ``rtref.samplers``):

- Image-plane positions ``xy`` are in pixel units: ``x`` to the right from the left edge
  of the image, ``y`` *down* from the top edge. Pixel ``(row i, col j)`` covers ``x`` in
  ``[j, j + 1)`` and ``y`` in ``[i, i + 1)``; its centre is ``(j + 1/2, i + 1/2)``.
- A sample's ``pixel`` is the flat index ``row * width + col``; samples come pixel by pixel
  in row-major order, the ``spp`` samples of a pixel next to each other.
- ``rows=(r0, r1)``: only the rows ``r0 <= row < r1`` (the renderer works in bands of rows).
- Randomness comes from ``rng``: a ``numpy.random.Generator``, or an integer seed. With a
  seed, draw the numbers of row ``i`` from ``rtref.samplers.chunk_rng(seed, i)``, so that the
  samples of a pixel do not depend on the bands the image is cut into.

You may use ``rtref.samplers.grid_shape`` and ``chunk_rng`` (imported below).

Try it:

    python -m pytest                                                  # the visible tests
    rtref render scenes/jaggies.toml --use . --sampler jittered --spp 4
    rtref render scenes/jaggies.toml --use . --sampler adaptive
    rtref homework grade .                                            # the grader

Functions that still raise NotImplementedError are replaced by rtref's own when rendering.
"""

import numpy as np

from rtref.samplers import chunk_rng, grid_shape  # noqa: F401  (helpers you may use)


def jittered(width, height, spp, rng, rows=None, dtype=np.float64):
    """Jittered (stratified) sample positions: one uniform random sample per stratum.

    Parameters
    ----------
    width, height : int
        The image size in pixels.
    spp : int
        Samples per pixel, any positive count.
    rng : numpy.random.Generator or int
        The random numbers (see the module's conventions).
    rows : (int, int), optional
        Only the rows ``r0 <= row < r1``. Default: the whole image.
    dtype : float32 or float64
        The dtype of ``xy``.

    Returns
    -------
    xy : ndarray, shape (N, 2)
        Positions ``(x, y)`` in pixel units; ``N = (r1 - r0) * width * spp``.
    pixel : ndarray of int64, shape (N,)
        The flat index ``row * width + col`` of the pixel each sample lies in.

    Notes
    -----
    Cut each pixel into a grid of ``ny x nx`` strata, ``(ny, nx) = grid_shape(spp)`` (the
    most nearly square grid with ``ny * nx = spp``, ``ny <= nx``). Sample ``s`` of pixel
    ``(i, j)`` lies in stratum ``(a, b) = divmod(s, nx)``, at::

        (j + (b + u) / nx,  i + (a + v) / ny),    u, v uniform in [0, 1)

    so that each stratum holds exactly one sample. Keep every sample inside its pixel,
    also in float32 (``np.minimum(x, np.nextafter(j + 1, j))``).

    Examples
    --------
    >>> xy, pixel = jittered(2, 1, 4, np.random.default_rng(0))
    >>> xy.shape, pixel.tolist()
    ((8, 2), [0, 0, 0, 0, 1, 1, 1, 1])
    """
    raise NotImplementedError("jittered")


def adaptive_sample(trace, width, height, threshold, max_level, rng=None, min_level=0,
                    jitter=False, rows=None, dtype=np.float64):
    """Whitted's adaptive supersampling: corners and centre, subdivided where they differ.

    Parameters
    ----------
    trace : callable
        ``trace(xy) -> radiance``: ``xy`` is an ``(M, 2)`` array of image-plane positions,
        the result ``(M, C)`` (usually ``C = 3``) or ``(M,)``. Call it once per level with all
        the positions that level needs and that were not traced before (a call per
        position also works, but is slow).
    width, height : int
        The image size.
    threshold : float
        Subdivide a square where its contrast (see Notes) exceeds this.
    max_level : int
        The deepest subdivision: squares of side ``2^-max_level`` pixels.
    rng : numpy.random.Generator or int, optional
        Only needed with ``jitter=True``.
    min_level : int
        Subdivide every square down to this level, whatever its contrast.
    jitter : bool
        An optional extension (see ``rtref.samplers.adaptive_sample``); raise
        ``NotImplementedError`` for ``jitter=True`` if you do not do it. Not graded.
    rows : (int, int), optional
        Only the rows ``r0 <= row < r1``.
    dtype : float32 or float64
        The dtype of the positions passed to ``trace``.

    Returns
    -------
    image : ndarray, shape (r1 - r0, width, C), or (r1 - r0, width) for scalar radiance
    samples_per_pixel : ndarray of int64, shape (r1 - r0, width)
        How many traced positions each pixel owns (see Notes).

    Notes
    -----
    *Sampling.* Start with each pixel as a square (level 0). A square of side ``s`` is
    sampled at its four corners and its centre. Corners shared by neighbouring pixels and
    sub-squares are traced only once: remember what you traced (for instance in a dict
    keyed by integer lattice coordinates, in units of ``2^-(max_level+1)`` pixels).

    *Contrast.* With ``L_1 .. L_5`` the five samples and ``m`` their mean, the square is
    cut into four squares of half the side when ``max_k max_c |L_kc - m_c| > threshold``
    (or its level is below ``min_level``), and its level is below ``max_level``.

    *Reconstruction.* A square that is not cut (a leaf) has the value::

        (L_corner1 + L_corner2 + L_corner3 + L_corner4) / 12 + (2/3) L_centre

    the weights that average every cubic polynomial over the square exactly (the plain
    mean of the five overweights the corners). A pixel is the sum of its leaves' values
    weighted by their areas ``4^-level``: a box filter over the pixel.

    *Counting.* A traced position belongs to the pixel it lies in (``[j, j+1) x [i, i+1)``),
    clamped into the image (or band), so the right and bottom edge corners belong to the
    last column and row. A flat image costs ``(W + 1)(H + 1)`` corners plus ``W H`` centres.

    Examples
    --------
    >>> image, spp = adaptive_sample(lambda xy: np.ones((len(xy), 3)), 2, 2, 0.1, 2)
    >>> image[..., 0].tolist(), spp.tolist()
    ([[1.0, 1.0], [1.0, 1.0]], [[2, 3], [3, 5]])
    """
    raise NotImplementedError("adaptive_sample")
