"""Where the viewer's 3D camera goes: the framing of a ray tree, as plain numbers (no pyvista)."""

from __future__ import annotations

import numpy as np

from rtref.viewer.ray_layers import is_shadow_kind
from rtref.viewer.scene_kinds import shape_frame

__all__ = ["first_hit_frame", "sphere_view"]


def first_hit_frame(tree, scene, extent, image_plane):
    """The sphere to frame and the direction to look from, for the eye ray's first hit.

    The view frames the surface the eye ray hits (a curved shape whole, other shapes
    around the rays' hits on them) and looks along the normal of the plane that holds the
    eye ray and the surface normal at its hit: the plane of the lecture's reflection and
    refraction drawings (through a sphere, the refracted path stays in it).

    Returns
    -------
    (center, radius, direction, up) or None
        None when the eye ray hits nothing; ``direction`` and ``up`` are None where the
        plane of incidence is not defined (the ray along the normal).
    """
    eye_ray = tree.nodes[0]
    if not eye_ray.hit or eye_ray.object_index < 0:
        return None
    frame = shape_frame(scene.objects[eye_ray.object_index])
    if frame is not None:
        center, radius = frame
    else:
        pts = np.array([n.point for n in tree.nodes
                        if n.object_index == eye_ray.object_index and n.point is not None
                        and not is_shadow_kind(n.kind)])
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        center = 0.5 * (lo + hi)
        radius = max(0.8 * float(np.linalg.norm(hi - lo)), 0.15 * extent.radius)
    ip = image_plane
    direction = up = None
    if eye_ray.normal is not None:
        side = np.cross(eye_ray.direction, eye_ray.normal)
        if np.linalg.norm(side) > 1e-3:
            side = side / np.linalg.norm(side)
            # Of the two sides, the one nearer the camera's up (and its back).
            direction = side if side @ (ip.v + 0.3 * ip.w) >= 0 else -side
            up = ip.v - (ip.v @ direction) * direction
            if np.linalg.norm(up) < 1e-3:
                up = np.asarray(eye_ray.normal, float)
    return center, radius, direction, up


def sphere_view(image_plane, center, radius, view_angle, direction=None, up=None):
    """The camera ``(position, focal_point, up)`` that frames a sphere, seen along ``-direction``.

    Default direction: from behind, right of and above the scene's camera. The distance is
    such that the sphere, a tenth larger, fills the view angle (degrees).
    """
    ip = image_plane
    d = ip.w + 0.9 * ip.u + 0.6 * ip.v if direction is None else np.asarray(direction, float)
    d = d / np.linalg.norm(d)
    up = ip.v if up is None else np.asarray(up, float)
    dist = 1.1 * radius / np.sin(np.radians(view_angle) / 2)
    return tuple(np.asarray(center) + dist * d), tuple(center), tuple(up)
