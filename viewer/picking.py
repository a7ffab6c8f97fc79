"""Which ray is under the mouse: the drawn segment nearest to a click, measured on the screen.

Pure NumPy, no display. A ray is a line a few pixels wide, too thin to hit with a 3D pick;
so each drawn segment is projected to the screen with the view's 4 x 4 world-to-clip matrix,
and the click selects the segment whose projection passes nearest to it, within a few
pixels. Display coordinates are VTK's: pixels, origin at the lower left.
"""

from __future__ import annotations

import numpy as np

__all__ = ["project", "nearest_segment"]


def project(points, world_to_clip, size) -> tuple[np.ndarray, np.ndarray]:
    """Display coordinates of ``points`` (M, 3), and whether each is in front of the camera.

    Parameters
    ----------
    points : array_like, shape (M, 3)
    world_to_clip : array_like, shape (4, 4)
        The camera's composite projection (VTK's ``GetCompositeProjectionTransformMatrix``).
    size : (int, int)
        The view's width and height in pixels.

    Returns
    -------
    xy : ndarray, shape (M, 2)
    in_front : ndarray of bool, shape (M,)

    Examples
    --------
    >>> xy, ok = project([[0.0, 0.0, 0.0]], np.eye(4), (640, 480))
    >>> xy.tolist(), ok.tolist()
    ([[320.0, 240.0]], [True])
    """
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    clip = np.column_stack([p, np.ones(len(p))]) @ np.asarray(world_to_clip, dtype=np.float64).T
    w = clip[:, 3]
    in_front = w > 1e-12
    ndc = clip[:, :2] / np.where(in_front, w, 1.0)[:, None]
    return (ndc + 1.0) / 2.0 * np.asarray(size, dtype=np.float64), in_front


def nearest_segment(starts, ends, click, world_to_clip, size, tolerance: float = 6.0) -> int | None:
    """The index of the segment drawn nearest to ``click``, or None if none is within ``tolerance`` pixels.

    Parameters
    ----------
    starts, ends : array_like, shape (M, 3)
        The segments' ends in world coordinates.
    click : (float, float)
        Display coordinates of the click.
    world_to_clip, size
        As for :func:`project`.
    tolerance : float
        Pixels.

    Examples
    --------
    >>> a, b = [[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]], [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
    >>> nearest_segment(a, b, (330.0, 242.0), np.eye(4), (640, 480))     # near the horizontal
    0
    >>> nearest_segment(a, b, (330.0, 300.0), np.eye(4), (640, 480)) is None
    True
    """
    a, front_a = project(starts, world_to_clip, size)
    b, front_b = project(ends, world_to_clip, size)
    if len(a) == 0:
        return None
    q = np.asarray(click, dtype=np.float64)
    ab = b - a
    length2 = np.maximum((ab * ab).sum(axis=1), 1e-12)
    t = np.clip(((q - a) * ab).sum(axis=1) / length2, 0.0, 1.0)
    distance = np.linalg.norm(a + t[:, None] * ab - q, axis=1)
    distance[~(front_a & front_b)] = np.inf         # a segment reaching behind the camera is not picked
    best = int(np.argmin(distance))
    return best if distance[best] <= tolerance else None
