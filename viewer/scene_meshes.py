"""pyvista meshes of a scene: shapes, lights, the camera and its textured image plane.

Every function returns plain :class:`pyvista.PolyData` (and the keyword arguments
for ``Plotter.add_mesh``), so a plotter of any backend can show them. An infinite
plane is drawn as a large square around the scene; glass (``transmission > 0``)
is semi-transparent; lights are drawn emissive (unlit) in their colour.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pyvista as pv

from rtref.film import encode_srgb
from rtref.viewer.geometry import ImagePlane
from rtref.viewer.scene_kinds import (emitter_of, is_curved, is_smooth, light_anchor, shape_bounds, shape_of,
                                      surface_polygons)

__all__ = ["Extent", "scene_extent", "to_srgb8", "shape_mesh", "material_style",
           "box_wireframes", "light_meshes", "camera_meshes", "image_plane_mesh", "image_texture"]

_DEFAULT_COLOR = (0.8, 0.8, 0.8)


@dataclass(frozen=True)
class Extent:
    """Where the bounded part of a scene is: a centre and a radius, in world units."""

    center: np.ndarray
    radius: float


def scene_extent(scene) -> Extent:
    """A sphere around the camera, its target, the bounded shapes and the placed lights.

    Infinite planes are left out (they are drawn as squares sized from this).
    """
    pts = [np.asarray(scene.camera.position, float), np.asarray(scene.camera.look_at, float)]
    for obj in scene.objects:
        bounds = shape_bounds(obj)
        if bounds is not None:
            pts += list(bounds)
    for light in scene.lights:
        anchor = light_anchor(light)
        if anchor is not None:
            pts.append(anchor)
    pts = np.array(pts)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    return Extent(center=0.5 * (lo + hi), radius=max(0.5 * float(np.linalg.norm(hi - lo)), 1e-3))


def to_srgb8(image) -> np.ndarray:
    """A linear RGB image as 8-bit sRGB, shape (H, W, 3) uint8 (uint8 input is kept).

    The encoding is rtref's own, :func:`rtref.film.encode_srgb` (values clipped to
    ``[0, 1]``); NaN, which a render never has, is drawn black.
    """
    image = np.asarray(image)
    if image.dtype == np.uint8:
        return image[..., :3]
    return encode_srgb(np.nan_to_num(image[..., :3].astype(np.float64)))


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64)
    return v / np.linalg.norm(v)


def surface_mesh(surface, resolution: tuple[int, int], around=None) -> pv.PolyData:
    """The mesh of an engine shape's instance 0, from its ``mesh`` (:func:`surface_polygons`).

    Points that are the same (the poles and the seam of a sphere's grid) become one vertex
    (``clean``), so that smooth shading averages the normals of the faces around it.
    """
    points, faces = surface_polygons(surface, resolution, around)
    return pv.PolyData(points, faces=faces).clean()


#: The 12 edges of a box, as pairs of its 8 corners numbered by the bits (x, y, z) of ``i``.
_BOX_EDGES = np.array([(i, i | bit) for i in range(8) for bit in (1, 2, 4) if not i & bit])


def box_wireframes(lower, upper, values=None) -> pv.PolyData:
    """The edges of axis-aligned boxes (each (M, 3) corners) as lines; ``values`` (M,) per box as cell data.

    Corner ``i`` of a box takes ``upper`` on the axes whose bit is set in ``i`` (1: x, 2: y,
    4: z) and ``lower`` on the others; an edge joins two corners that differ in one bit.
    """
    lower, upper = np.asarray(lower, np.float64), np.asarray(upper, np.float64)
    m = len(lower)
    bits = (np.arange(8)[:, None] >> np.arange(3)) & 1                    # (8, 3)
    corners = np.where(bits[None] == 1, upper[:, None], lower[:, None])    # (M, 8, 3)
    ends = (8 * np.arange(m)[:, None, None] + _BOX_EDGES[None]).reshape(-1, 2)  # (12 M, 2)
    mesh = pv.PolyData(corners.reshape(-1, 3), lines=np.column_stack([np.full(len(ends), 2), ends]).ravel())
    if values is not None:
        mesh.cell_data["level"] = np.repeat(np.asarray(values), len(_BOX_EDGES))
    return mesh


def _unbounded_square(surface, extent: Extent, checker_size: float | None) -> pv.PolyData:
    """An unbounded surface (an infinite plane), drawn as a square 5 scene radii wide around the scene's centre.

    Under a checkerboard the square is centred on a corner of the checker's cubes and cut into
    its cells, so that cell edges fall on cube faces (exact for axis-aligned planes, whose
    tangents are world axes).
    """
    side, res, center = 5.0 * extent.radius, 1, extent.center
    if checker_size:
        center = center + (-center) % checker_size       # the cube corner at or above, on each axis
        res = 2 * int(min(100, max(1, np.ceil(side / checker_size / 2))))
        side = res * checker_size
    return surface_mesh(surface, (res, res), around=(center, side))


def shape_mesh(shape, extent: Extent, checker_size: float | None = None) -> pv.PolyData:
    """The surface of one scene object, from its shape's ``mesh`` (:meth:`rtref.base.shape.Shape.mesh`).

    A bounded shape is meshed at a resolution for its kind (curved shapes finer, and
    everything finer under a checkerboard; a triangle mesh or a prism draws its own faces);
    an unbounded one (the plane) is drawn as a square around the scene.

    Parameters
    ----------
    shape : a scene object record (sphere, plane, rect, disk, ...)
    extent : Extent
        Sizes the square that stands for an infinite plane (5 scene radii wide).
    checker_size : float, optional
        If the material has a checkerboard, its cube edge: the mesh is made fine
        enough to show it.

    Returns
    -------
    pyvista.PolyData
    """
    surface = shape_of(shape)
    if shape_bounds(shape) is None:
        return _unbounded_square(surface, extent, checker_size)
    fine = 96 if checker_size else 48
    return surface_mesh(surface, (fine, fine * 2 // 3) if is_curved(shape) else ((64, 64) if checker_size else (8, 8)))


def _checker_colors(mesh: pv.PolyData, base, checker) -> np.ndarray:
    """Per-cell uint8 RGB of a 3D checkerboard of cubes of edge ``checker.size``."""
    c = mesh.cell_centers().points
    parity = np.floor(c / float(checker.size)).astype(np.int64).sum(axis=1) % 2
    colors = np.where(parity[:, None] == 0, np.asarray(base, float), np.asarray(checker.color, float))
    return to_srgb8(colors)


def material_style(material) -> dict:
    """``add_mesh`` keyword arguments for a material: its colour; glass semi-transparent."""
    if material is None:
        return {"color": _DEFAULT_COLOR}
    kt = float(material.transmission)
    style = {"color": to_srgb8(np.asarray(material.color, float)).tolist(),
             "specular": float(min(1.0, material.specular + material.reflection)),
             "specular_power": float(max(1.0, min(128.0, material.shininess)))}
    if kt > 0.0:
        style["opacity"] = float(np.clip(1.0 - 0.75 * kt, 0.2, 0.85))
    return style


def shape_item(shape, material, extent: Extent) -> tuple[pv.PolyData, dict]:
    """The mesh of a shape with the ``add_mesh`` arguments of its material."""
    checker = material.checker if material is not None else None
    mesh = shape_mesh(shape, extent, checker.size if checker else None)
    style = material_style(material)
    if checker:
        mesh.cell_data["rgb"] = _checker_colors(mesh, material.color, checker)
        style.pop("color")
        style.update(scalars="rgb", rgb=True)
    style["smooth_shading"] = is_smooth(shape)
    return mesh, style


def light_meshes(light, extent: Extent) -> list[tuple[pv.PolyData, dict]]:
    """How a light is drawn: a point as a small sphere, a light at infinity as an arrow towards
    the scene, an area light as its shape (one-sided ones with their normal); all in its colour."""
    color = to_srgb8(np.clip(np.asarray(light.color, float), 0, 1)).tolist()
    emissive = {"color": color, "lighting": False}
    r = extent.radius
    anchor = light_anchor(light)
    if anchor is None:
        d = _unit(light.direction)
        start = extent.center - 1.1 * r * d
        arrow = pv.Arrow(start=start, direction=d, scale=0.5 * r, tip_length=0.3,
                         tip_radius=0.12, shaft_radius=0.04)
        return [(arrow, {"color": color})]
    surface = emitter_of(light)
    if surface is None:
        return [(pv.Sphere(radius=0.03 * r, center=anchor), emissive)]
    curved = type(surface).curved
    items = [(surface_mesh(surface, (48, 32) if curved else (8, 8)), emissive)]
    if not curved:   # a flat light emits from one side, that of its shape's normal: show which
        _, normal = surface.sample(np.full(2, 0.5), 0)
        items.append((pv.Line(anchor, anchor + 0.1 * r * _unit(normal)), emissive))
    return items


def _lines(points) -> pv.PolyData:
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    n = len(pts) // 2
    cells = np.column_stack([np.full(n, 2), 2 * np.arange(n), 2 * np.arange(n) + 1]).ravel()
    return pv.PolyData(pts, lines=cells)


def camera_meshes(plane: ImagePlane, far: float) -> tuple[pv.PolyData, pv.PolyData]:
    """The camera's eye (a small sphere) and its view frustum (lines) out to ``far``.

    The frustum's edges pass through the image plane's corners; for an orthographic
    camera they are parallel to ``-w``.
    """
    corners = plane.corners
    segs = []
    for c in corners:
        if plane.orthographic:
            start, d = c + plane.w * np.linalg.norm(plane.center - plane.eye), -plane.w
        else:
            start, d = plane.eye, _unit(c - plane.eye)
        segs += [start, start + far * d]
    for i in range(4):
        segs += [corners[i], corners[(i + 1) % 4]]
    scale = max(plane.half_width, plane.half_height)
    eye = pv.Sphere(radius=0.04 * scale, center=plane.eye)
    return eye, _lines(segs)


def image_plane_mesh(plane: ImagePlane) -> pv.PolyData:
    """The image rectangle, one quad with texture coordinates: row 0 of the image at the top."""
    mesh = pv.PolyData(plane.corners, faces=[4, 0, 1, 2, 3])
    mesh.active_texture_coordinates = np.array([[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]])
    return mesh


def image_texture(image) -> pv.Texture:
    """The rendered image as a texture (nearest-pixel, so pixels show as squares).

    ``pyvista.Texture`` takes row 0 of the array as the top of the image, the
    image's own convention.
    """
    tex = pv.Texture(np.ascontiguousarray(to_srgb8(image)))
    tex.interpolate = False
    tex.mipmap = False
    return tex
