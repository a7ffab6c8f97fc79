"""Cameras: eye rays through positions on the image plane.

Conventions: pixel ``(col x, row y)`` covers ``[x, x+1) x [y, y+1)`` of the image in pixel
units, row 0 at the top. The camera frame is ``w = normalize(position - look_at)`` (pointing
backwards), ``u = normalize(up x w)`` (image right, ``+x``), ``v = w x u`` (image up, ``+y``).
"""

from __future__ import annotations

import math

import numpy as np

from rtref.scene import Camera
from rtref.vecmath import cross, normalize

__all__ = ["camera_frame", "image_plane_half_size", "screen_coordinates", "eye_rays"]


def camera_frame(camera: Camera, dtype=np.float64) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The camera's orthonormal frame ``(u, v, w)``: right, up, backwards."""
    position = np.asarray(camera.position, dtype=np.float64)
    w = normalize(position - np.asarray(camera.look_at, dtype=np.float64))
    u = normalize(cross(np.asarray(camera.up, dtype=np.float64), w))
    v = cross(w, u)
    return u.astype(dtype), v.astype(dtype), w.astype(dtype)


def image_plane_half_size(camera: Camera, width: int, height: int) -> tuple[float, float]:
    """Half width and half height of the image plane.

    Perspective: the plane at distance 1 in front of the eye, ``half_h = tan(fov / 2)``.
    Orthographic: ``half_h = view_height / 2``. In both, ``half_w = half_h * width / height``.
    """
    if camera.type == "orthographic":
        half_h = camera.view_height / 2
    else:
        half_h = math.tan(math.radians(camera.fov) / 2)
    return half_h * width / height, half_h


def screen_coordinates(xy: np.ndarray, width: int, height: int, half_w: float, half_h: float):
    """Image-plane coordinates ``(s, t)`` of pixel-unit positions ``xy`` (N, 2).

    ``s = (2 x / W - 1) half_w`` to the right, ``t = (1 - 2 y / H) half_h`` upwards.
    """
    s = (xy[:, 0] * (2 / width) - 1) * half_w
    t = (1 - xy[:, 1] * (2 / height)) * half_h
    return s, t


def eye_rays(camera: Camera, xy: np.ndarray, width: int, height: int):
    """Eye rays through the image-plane positions ``xy``.

    Perspective: from the eye ``E`` through the point ``E + s u + t v - w`` of the image plane,
    ``D = normalize(s u + t v - w)``. Orthographic: parallel rays in the direction of
    projection ``-w``, starting on the image plane at ``E + s u + t v``.

    Parameters
    ----------
    camera : Camera
    xy : ndarray, shape (N, 2)
        Positions in pixel units (see the module's conventions); its dtype is the rays' dtype.
    width, height : int

    Returns
    -------
    origin, direction : ndarray, shape (N, 3)
    """
    dtype = xy.dtype
    u, v, w = camera_frame(camera, dtype)
    s, t = screen_coordinates(xy, width, height, *image_plane_half_size(camera, width, height))
    eye = np.asarray(camera.position, dtype=dtype)
    offset = s[:, None] * u + t[:, None] * v
    if camera.type == "orthographic":
        origin = eye + offset
        direction = np.broadcast_to(-w, origin.shape).copy()
    else:
        origin = np.broadcast_to(eye, offset.shape).copy()
        direction = normalize(offset - w)
    return origin, direction
