"""Camera geometry shared by the tracer's conventions and the viewer.

Pure NumPy, no display: the camera basis, the image plane placed in the scene,
and the two maps between a pixel and a point on that plane.

The basis and the plane's half sizes are the tracer's own (``rtref.camera.camera_frame``
and ``image_plane_half_size``), so that the two cannot drift apart: the basis is

    w = normalize(position - look_at),  u = normalize(up x w),  v = w x u,

a perspective camera has its image plane at distance 1 in front of the eye with
half height ``tan(fov / 2)`` and half width ``aspect`` times that; an orthographic
camera is ``view_height`` world units tall, its rays parallel to ``-w``. Pixel
(column ``x``, row ``y``), row 0 at the top, has its centre at the image-plane
coordinates

    a = ((x + 0.5) / W * 2 - 1) * half_w,   b = (1 - (y + 0.5) / H * 2) * half_h.

The viewer draws the rendered image on a plane at ``distance`` in front of the
eye, scaled so that, looking through the pinhole, every pixel covers exactly the
part of the scene its eye ray passes through.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtref.camera import CAMERAS, camera_frame, image_plane_half_size

__all__ = ["camera_basis", "ImagePlane", "image_plane"]


def camera_basis(camera) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The eye and the orthonormal camera basis, the tracer's own (:func:`rtref.camera.camera_frame`).

    Parameters
    ----------
    camera : rtref.scene.Camera

    Returns
    -------
    eye, u, v, w : ndarray, shape (3,)
        ``w`` points from ``look_at`` back to the eye, ``u`` to the right of the
        image, ``v`` up in the image.

    Examples
    --------
    >>> from rtref.scene import Camera
    >>> eye, u, v, w = camera_basis(Camera(position=(0, 0, 5), look_at=(0, 0, 0)))
    >>> u.tolist(), v.tolist(), w.tolist()
    ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0])
    """
    u, v, w = camera_frame(camera)
    return np.asarray(camera.position, dtype=np.float64), u, v, w


@dataclass(frozen=True)
class ImagePlane:
    """The image rectangle placed in the scene in front of the camera.

    Attributes
    ----------
    eye : ndarray, shape (3,)
        The pinhole (perspective) or the centre of the image's back plane (orthographic).
    center : ndarray, shape (3,)
        Centre of the drawn rectangle, ``eye - distance * w``.
    u, v, w : ndarray, shape (3,)
        The camera basis.
    half_width, half_height : float
        Half extents of the drawn rectangle, in world units.
    width, height : int
        The image size in pixels.
    orthographic : bool
    """

    eye: np.ndarray
    center: np.ndarray
    u: np.ndarray
    v: np.ndarray
    w: np.ndarray
    half_width: float
    half_height: float
    width: int
    height: int
    orthographic: bool

    @property
    def corners(self) -> np.ndarray:
        """The corners, shape (4, 3): top-left, top-right, bottom-right, bottom-left."""
        du = self.half_width * self.u
        dv = self.half_height * self.v
        c = self.center
        return np.array([c - du + dv, c + du + dv, c + du - dv, c - du - dv])

    def pixel_center(self, x, y) -> np.ndarray:
        """The point of the plane at the centre of pixel column ``x``, row ``y``.

        Parameters
        ----------
        x, y : float or array_like
            Pixel column and row (row 0 at the top); fractional values are allowed.

        Returns
        -------
        ndarray, shape (..., 3)

        Examples
        --------
        >>> from rtref.scene import Camera
        >>> plane = image_plane(Camera(position=(0, 0, 5), look_at=(0, 0, 0), fov=90), 2, 2)
        >>> plane.pixel_center(0, 0).round(6).tolist()    # upper left quadrant's centre
        [-0.5, 0.5, 4.0]
        """
        x = np.asarray(x, dtype=np.float64)[..., None]
        y = np.asarray(y, dtype=np.float64)[..., None]
        a = ((x + 0.5) / self.width * 2.0 - 1.0) * self.half_width
        b = (1.0 - (y + 0.5) / self.height * 2.0) * self.half_height
        return self.center + a * self.u + b * self.v

    def pixel_at(self, point) -> tuple[int, int]:
        """The pixel (column, row) whose square on the plane contains ``point``.

        The inverse of :meth:`pixel_center`; the point is first projected onto the
        plane, and points beyond an edge map to the nearest edge pixel.

        Parameters
        ----------
        point : array_like, shape (3,)

        Returns
        -------
        x, y : int

        Examples
        --------
        >>> from rtref.scene import Camera
        >>> plane = image_plane(Camera(position=(0, 0, 5), look_at=(0, 0, 0)), 160, 120)
        >>> plane.pixel_at(plane.pixel_center(17, 99))
        (17, 99)
        """
        d = np.asarray(point, dtype=np.float64) - self.center
        a = float(d @ self.u) / self.half_width
        b = float(d @ self.v) / self.half_height
        x = int(np.floor((a + 1.0) / 2.0 * self.width))
        y = int(np.floor((1.0 - b) / 2.0 * self.height))
        return min(max(x, 0), self.width - 1), min(max(y, 0), self.height - 1)


def image_plane(camera, width: int, height: int, distance: float = 1.0) -> ImagePlane:
    """Place the image of a ``width`` x ``height`` render in the scene.

    Parameters
    ----------
    camera : rtref.scene.Camera
    width, height : int
        Image size in pixels; the aspect ratio is ``width / height``.
    distance : float
        How far in front of the eye the rectangle is drawn. A perspective image is
        scaled with it (half height ``distance * tan(fov / 2)``), so it lines up with
        the scene through the pinhole at any distance; an orthographic image keeps
        its size, ``view_height`` tall.

    Returns
    -------
    ImagePlane

    Examples
    --------
    >>> from rtref.scene import Camera
    >>> plane = image_plane(Camera(fov=90.0), 4, 2)
    >>> round(plane.half_height, 12), round(plane.half_width, 12)
    (1.0, 2.0)
    """
    eye, u, v, w = camera_basis(camera)
    half_w, half_h = image_plane_half_size(camera, width, height)    # the plane at distance 1
    orthographic = CAMERAS[camera.type].parallel
    scale = 1.0 if orthographic else float(distance)
    return ImagePlane(eye=eye, center=eye - distance * w, u=u, v=v, w=w,
                      half_width=scale * half_w, half_height=scale * half_h,
                      width=int(width), height=int(height), orthographic=orthographic)
