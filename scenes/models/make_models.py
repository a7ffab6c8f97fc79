"""Write the bundled mesh models from their procedural constructions (run: ``python scenes/models/make_models.py``).

- ``knot.ply``: a (3, 2) torus knot, a tube of radius 0.18 around the curve
  ``r(s) = ((2 + cos 3s) cos 2s, (2 + cos 3s) sin 2s, sin 3s)``, 1200 rings of 32 vertices:
  76,800 triangles, with the tube's exact normals.
- ``blob.ply``: an icosahedron subdivided 6 times (81,920 triangles) onto the unit sphere, its
  radius modulated by three low spherical waves, ``r = 1 + 0.12 (sin 3x sin 2y + ...)``, with
  area-weighted vertex normals: a closed glass blob whose thin and thick parts bend light
  differently.

Both are binary PLY with float32 coordinates, written with trimesh. The same construction
always gives the same files.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh

HERE = Path(__file__).parent


def torus_knot(p=3, q=2, rings=1200, sides=32, tube=0.18):
    """Vertices, faces and normals of a tube around the ``(p, q)`` torus knot."""
    s = np.linspace(0, 2 * np.pi, rings, endpoint=False)
    rad = 2 + np.cos(p * s)
    curve = np.stack([rad * np.cos(q * s), rad * np.sin(q * s), np.sin(p * s)], axis=1)
    # the tangent by the derivative; a frame by the normal towards the torus' core circle
    dr = -p * np.sin(p * s)
    tangent = np.stack([dr * np.cos(q * s) - q * rad * np.sin(q * s),
                        dr * np.sin(q * s) + q * rad * np.cos(q * s), p * np.cos(p * s)], axis=1)
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    core = np.stack([2 * np.cos(q * s), 2 * np.sin(q * s), np.zeros_like(s)], axis=1)
    n1 = curve - core
    n1 -= (n1 * tangent).sum(1, keepdims=True) * tangent
    n1 /= np.linalg.norm(n1, axis=1, keepdims=True)
    n2 = np.cross(tangent, n1)
    a = np.linspace(0, 2 * np.pi, sides, endpoint=False)
    normal = np.cos(a)[None, :, None] * n1[:, None] + np.sin(a)[None, :, None] * n2[:, None]
    vertices = (curve[:, None] + tube * normal).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(rings), np.arange(sides), indexing="ij")
    v00, v10 = i * sides + j, ((i + 1) % rings) * sides + j
    v01, v11 = i * sides + (j + 1) % sides, ((i + 1) % rings) * sides + (j + 1) % sides
    faces = np.concatenate([np.stack([v00, v11, v10], -1).reshape(-1, 3),
                            np.stack([v00, v01, v11], -1).reshape(-1, 3)])
    return vertices, faces, normal.reshape(-1, 3)


def blob(level=6):
    """Vertices and faces of a wavy sphere: an icosphere of ``20 4^level`` triangles."""
    m = trimesh.creation.icosphere(subdivisions=level)
    x, y, z = m.vertices.T
    r = 1 + 0.12 * (np.sin(3 * x) * np.sin(2 * y) + 0.6 * np.cos(4 * z + x) + 0.4 * np.sin(5 * y * z))
    return m.vertices * r[:, None], m.faces


def write(path: Path, vertices, faces, normals=None):
    mesh = trimesh.Trimesh(vertices.astype(np.float32), faces, process=False,
                           vertex_normals=None if normals is None else normals.astype(np.float32))
    if not mesh.is_winding_consistent or mesh.volume <= 0:
        raise SystemExit(f"{path.name}: the faces are not wound outward")
    data = trimesh.exchange.ply.export_ply(mesh, encoding="binary", vertex_normal=normals is not None)
    path.write_bytes(data)
    print(f"{path.name}: {len(faces)} triangles, {len(data) / 1e6:.2f} MB")


if __name__ == "__main__":
    write(HERE / "knot.ply", *torus_knot())
    v, f = blob()
    write(HERE / "blob.ply", v, f, trimesh.Trimesh(v, f, process=False).vertex_normals)
