"""Cameras: eye rays through positions on the image plane.

The ``[camera]`` table is the record :class:`Camera`; its ``type`` chooses the projection
(:data:`CAMERAS`, each a :class:`rtref.base.camera.Projection`), which makes the eye rays.

Conventions: pixel ``(col x, row y)`` covers ``[x, x+1) x [y, y+1)`` of the image in pixel
units, row 0 at the top. The camera frame is ``w = normalize(position - look_at)`` (pointing
backwards), ``u = normalize(up x w)`` (image right, ``+x``), ``v = w x u`` (image up, ``+y``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from rtref.base.camera import Projection
from rtref.base.record import WORLD, Record, Vec3, key
from rtref.base.schema import (
    COORDINATE, DIRECTION, LENGTH, VECTOR, Array, Choice, Invalid, Number, as_given, join, parallel, show,
)
from rtref.util.vecmath import cross, normalize

__all__ = ["Camera", "CAMERAS", "PerspectiveCamera", "OrthographicCamera", "camera_frame", "image_plane_half_size",
           "screen_coordinates", "eye_rays", "thin_lens", "shutter_times"]


def camera_frame(camera: Camera, dtype=np.float64) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The camera's orthonormal frame ``(u, v, w)``: right, up, backwards."""
    position = np.asarray(camera.position, dtype=np.float64)
    w = normalize(position - np.asarray(camera.look_at, dtype=np.float64))
    u = normalize(cross(np.asarray(camera.up, dtype=np.float64), w))
    v = cross(w, u)
    return u.astype(dtype), v.astype(dtype), w.astype(dtype)


def image_plane_half_size(camera: Camera, width: int, height: int) -> tuple[float, float]:
    """Half width and half height of the image plane: ``half_w = half_h * width / height``.

    Perspective: the plane at distance 1 in front of the eye, ``half_h = tan(fov / 2)``.
    Orthographic: ``half_h = view_height / 2``.
    """
    half_h = CAMERAS[camera.type](camera, width, height).half_height()
    return half_h * width / height, half_h


def screen_coordinates(xy: np.ndarray, width: int, height: int, half_w: float, half_h: float):
    """Image-plane coordinates ``(s, t)`` of pixel-unit positions ``xy`` (N, 2).

    ``s = (2 x / W - 1) half_w`` to the right, ``t = (1 - 2 y / H) half_h`` upwards.
    """
    s = (xy[:, 0] * (2 / width) - 1) * half_w
    t = (1 - xy[:, 1] * (2 / height)) * half_h
    return s, t


class _ImagePlane(Projection):
    """What both projections share: the frame, the image plane, the thin lens."""

    def plane_offsets(self, xy):
        """``E``, ``-w`` and the offsets ``s u + t v`` of the positions ``xy`` on the image plane."""
        dtype = xy.dtype
        u, v, w = camera_frame(self.camera, dtype)
        half_h = self.half_height()
        s, t = screen_coordinates(xy, self.width, self.height, half_h * self.width / self.height, half_h)
        eye = np.asarray(self.camera.position, dtype=dtype)
        return eye, w, s[:, None] * u + t[:, None] * v

    def rays(self, xy, lens=None):
        origin, direction = self.pinhole_rays(xy)
        if lens is not None:
            origin, direction = thin_lens(self.camera, origin, direction, lens)
        return origin, direction


class PerspectiveCamera(_ImagePlane):
    """From the eye ``E`` through ``E + s u + t v - w``: ``D = normalize(s u + t v - w)``."""

    type_name = "perspective"
    parallel = False

    def half_height(self):
        return math.tan(math.radians(self.camera.fov) / 2)

    def pinhole_rays(self, xy):
        eye, w, offset = self.plane_offsets(xy)
        return np.broadcast_to(eye, offset.shape).copy(), normalize(offset - w)


class OrthographicCamera(_ImagePlane):
    """Parallel rays along ``-w``, starting on the image plane at ``E + s u + t v``."""

    type_name = "orthographic"
    parallel = True

    def half_height(self):
        return self.camera.view_height / 2

    def pinhole_rays(self, xy):
        eye, w, offset = self.plane_offsets(xy)
        origin = eye + offset
        return origin, np.broadcast_to(-w, origin.shape).copy()


CAMERAS = {"perspective": PerspectiveCamera, "orthographic": OrthographicCamera}
"""The registry of projections: the ``[camera] type`` name -> its class."""


@dataclass(frozen=True)
class Camera(Record):
    """The ``[camera]`` table; its ``type`` is a name of :data:`CAMERAS` (read when a scene is checked)."""

    type: str = key("perspective", check=Choice(CAMERAS), doc=(
        "the projection, a name of `rtref.camera.CAMERAS` (perspective: rays from `position`; "
        "orthographic: parallel rays)"))
    position: Vec3 = key((0.0, 1.0, 5.0), check=VECTOR, unit=WORLD,
                         doc="eye point (perspective), centre of the view (orthographic)")
    look_at: Vec3 = key((0.0, 1.0, 0.0), check=VECTOR, unit=WORLD,
                        doc="the point the camera looks at; must differ from `position`")
    up: Vec3 = key((0.0, 1.0, 0.0), check=DIRECTION,
                   doc="the image's up direction; must not be parallel to `look_at - position`")
    fov: float = key(45.0, check=Number(lo=0, hi=180, lo_open=True, hi_open=True,
                                        finite=(1e-3, 179.999)),
                     doc="perspective: vertical field of view", unit="degrees")
    view_height: float = key(4.0, check=LENGTH, unit=WORLD,
                             doc="orthographic: height of the view")
    aperture: float = key(0.0, check=Number(lo=0, finite=(0, COORDINATE)), unit=WORLD,
                          doc="lens radius; > 0 gives depth of field")
    focus_distance: float = key(5.0, check=LENGTH, unit=WORLD,
                                doc="distance from `position` to the plane in focus")
    shutter: tuple[float, float] = key(
        (0.0, 0.0), check=Array(("open", "close"), Number(finite=(-1e3, 1e3)), ordered=True),
        doc="open and close times; motion blur when close > open and an object moves",
        unit="units of time")

    def checked(self, path: str, table: Mapping) -> Camera:
        """The view direction must be defined and not along ``up``."""
        view = tuple(a - p for a, p in zip(self.look_at, self.position))
        if not any(view):
            raise Invalid(join(path, "look_at"),
                          f"must differ from position, got {show(self.look_at)} for both")
        if parallel(self.up, view):
            raise Invalid(join(path, "up"),
                          f"must not be parallel to the view direction look_at - position = "
                          f"{show(view)}, got {as_given('up', self.up, table)}")
        return self


def eye_rays(camera: Camera, xy: np.ndarray, width: int, height: int, lens=None):
    """Eye rays through the image-plane positions ``xy``, by the camera's projection.

    Perspective: from the eye ``E`` through the point ``E + s u + t v - w`` of the image plane,
    ``D = normalize(s u + t v - w)``. Orthographic: parallel rays in the direction of
    projection ``-w``, starting on the image plane at ``E + s u + t v``. With ``lens``
    samples the rays start on the lens instead (:func:`thin_lens`).

    Parameters
    ----------
    camera : Camera
    xy : ndarray, shape (N, 2)
        Positions in pixel units (see the module's conventions); its dtype is the rays' dtype.
    width, height : int
    lens : ndarray, shape (N, 2), optional
        Points of the unit disk, one per ray (depth of field); None: the pinhole camera.

    Returns
    -------
    origin, direction : ndarray, shape (N, 3)
    """
    return CAMERAS[camera.type](camera, width, height, xy.dtype).rays(xy, lens)


def thin_lens(camera: Camera, origin: np.ndarray, direction: np.ndarray, lens: np.ndarray):
    """Eye rays of a thin lens: from points on the lens through the point in focus.

    Notes
    -----
    The pinhole ray ``O + s D`` meets the plane in focus, at distance ``z_f`` (``focus_distance``)
    in front of the camera, at ``F = O + (z_f / (D.(-w))) D``. All rays through the lens that
    leave towards the image of that pixel meet there (a thin lens focuses the plane at
    ``z_f`` onto the image plane), so the ray of lens point ``(a, b)`` of the unit disk is

        O' = O + A (a u + b v),     D' = normalize(F - O'),

    with ``A`` the lens radius (``aperture``). A point at depth ``z`` is then imaged to a disk
    (the circle of confusion) whose diameter, measured on the plane in focus, is
    ``2 A |z - z_f| / z``.

    Parameters
    ----------
    camera : Camera
    origin, direction : ndarray, shape (N, 3)
        The pinhole camera's rays.
    lens : ndarray, shape (N, 2)
        Points of the unit disk.

    Returns
    -------
    origin, direction : ndarray, shape (N, 3)

    Examples
    --------
    A camera at the origin looking down ``-z``, in focus at 5: the axial ray from the lens's
    right rim (``A = 0.5``) starts at ``x = 0.5`` and aims at ``(0, 0, -5)``, 5.71 degrees inwards.

    >>> cam = Camera(position=(0, 0, 0), look_at=(0, 0, -1), aperture=0.5, focus_distance=5.0)
    >>> o, d = thin_lens(cam, np.zeros((1, 3)), np.array([[0.0, 0.0, -1.0]]), np.array([[1.0, 0.0]]))
    >>> o.round(4).tolist(), round(float(np.degrees(np.arctan2(-d[0, 0], -d[0, 2]))), 2)
    ([[0.5, 0.0, 0.0]], 5.71)
    """
    u, v, w = camera_frame(camera, origin.dtype)
    depth = direction @ -w                           # D.(-w) > 0 for every eye ray
    focus = origin + (camera.focus_distance / depth)[:, None] * direction
    a = camera.aperture * lens
    lens_origin = origin + a[:, :1] * u + a[:, 1:] * v
    return lens_origin, normalize(focus - lens_origin)


def shutter_times(camera: Camera, fraction: np.ndarray) -> np.ndarray:
    """Times in the shutter interval, ``t = t_open + (t_close - t_open) x`` for fractions ``x`` in [0, 1)."""
    t_open, t_close = camera.shutter
    return (t_open + (t_close - t_open) * fraction).astype(fraction.dtype, copy=False)
