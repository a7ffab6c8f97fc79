"""The camera's interface, :class:`Projection`: eye rays through positions on the image plane.

Positions ``xy`` (N, 2) are in pixel units, ``x`` right from the left edge, ``y`` down from
the top edge. A camera may start its rays on a thin lens (depth of field): ``lens`` holds
one point of the unit disk per ray.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import ClassVar

import numpy as np

__all__ = ["Projection"]


class Projection(ABC):
    """One projection of the scene format's ``[camera] type`` (the registry ``rtref.camera.CAMERAS``).

    Parameters
    ----------
    camera : rtref.camera.Camera
        The ``[camera]`` table (its record).
    width, height : int
        The image size in pixels.
    dtype : numpy dtype
    """

    type_name: ClassVar[str]
    parallel: ClassVar[bool]
    """True for a parallel projection (all rays share one direction)."""

    def __init__(self, camera, width: int, height: int, dtype=np.float64):
        self.camera, self.width, self.height = camera, width, height
        self.dtype = np.dtype(dtype)

    @abstractmethod
    def half_height(self) -> float:
        """Half the height of the image plane (at distance 1 for a perspective camera)."""

    @abstractmethod
    def rays(self, xy: np.ndarray, lens: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Eye rays ``(origin, direction)``, each (N, 3), through the positions ``xy`` (N, 2)."""
