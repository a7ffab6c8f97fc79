"""The ray tree on a plotter: one actor per layer, updated in place.

Each layer of :mod:`rtref.viewer.ray_layers` (a ray kind, the normals, the markers,
the highlight of the current step) is one :class:`pyvista.PolyData` with one
actor, created once. A new tree replaces the points of those meshes; a new step
only replaces their cell arrays with a prefix (or, for the highlight, a slice) of
precomputed connectivity, so stepping costs one small array copy per layer and
one render, whatever the size of the tree.
"""

from __future__ import annotations

import numpy as np
import pyvista as pv

from rtref.viewer.ray_layers import HIGHLIGHT, NORMALS, POINT_LAYERS, Layer, style_of

__all__ = ["RayMeshes"]


def _connectivity(primitive: str, n: int) -> np.ndarray:
    """Cell array of ``n`` lines ``[2, 2i, 2i+1]`` or ``n`` vertices ``[1, i]``."""
    i = np.arange(n, dtype=np.int64)
    if primitive == "lines":
        return np.column_stack([np.full(n, 2), 2 * i, 2 * i + 1]).ravel()
    return np.column_stack([np.ones(n, dtype=np.int64), i]).ravel()


class RayMeshes:
    """The ray layers of a plotter.

    Parameters
    ----------
    plotter : pyvista.Plotter
    layer_names : iterable of str
        Layers to create up front; others are created when a tree first needs them.
    """

    def __init__(self, plotter, layer_names=()):
        self.plotter = plotter
        self.meshes: dict[str, pv.PolyData] = {}
        self.actors: dict[str, object] = {}
        self.layers: dict[str, Layer] = {}
        self._conn: dict[str, np.ndarray] = {}
        self._shown: dict[str, int] = {}
        self._range: dict[str, tuple[int, int]] = {}
        for name in layer_names:
            self._ensure(name)

    @staticmethod
    def primitive(name: str) -> str:
        return "points" if name in POINT_LAYERS else "lines"

    def _ensure(self, name: str):
        if name in self.actors:
            return
        style = style_of(name)
        mesh = pv.PolyData(np.zeros((1, 3)))     # a placeholder point, no cells
        mesh.verts = np.empty(0, dtype=np.int64)
        kwargs = dict(lighting=False, pickable=False, reset_camera=False, name=f"rays:{name}")
        if name == HIGHLIGHT:        # each ray in its own layer's colour
            mesh.point_data["rgb"] = np.full((1, 3), 255, dtype=np.uint8)
            kwargs.update(scalars="rgb", rgb=True)
        else:
            kwargs.update(color=style.color)
        if self.primitive(name) == "points":
            kwargs.update(point_size=style.size, render_points_as_spheres=True)
        else:
            kwargs.update(line_width=style.size)
        actor = self.plotter.add_mesh(mesh, **kwargs)
        actor.SetVisibility(False)
        self.meshes[name] = mesh
        self.actors[name] = actor
        self._shown[name] = 0

    def set_layers(self, layers: dict[str, Layer]) -> None:
        """Replace the tree drawn: new points for every mesh, nothing shown yet."""
        self.layers = layers
        self._range.clear()
        for name in layers:
            self._ensure(name)
        for name, mesh in self.meshes.items():
            layer = layers.get(name)
            if layer is None or len(layer) == 0:
                self._conn[name] = np.empty(0, dtype=np.int64)
                self._set_cells(name, self._conn[name])
                continue
            mesh.points = layer.points
            if layer.colors is not None:
                rgb = np.round(np.repeat(layer.colors, 2, axis=0) * 255).astype(np.uint8)
                mesh.point_data["rgb"] = rgb
            self._conn[name] = _connectivity(layer.primitive, len(layer))
            self._set_cells(name, np.empty(0, dtype=np.int64))

    def _set_cells(self, name: str, cells: np.ndarray) -> None:
        mesh = self.meshes[name]
        if self.primitive(name) == "points":
            mesh.verts = cells
        else:
            mesh.lines = cells
        n = len(cells) // (3 if self.primitive(name) == "lines" else 2)
        self._shown[name] = n
        self.actors[name].SetVisibility(n > 0)

    def show_step(self, step: int) -> None:
        """Show the items of steps ``<= step`` and highlight those of ``step``."""
        for name, layer in self.layers.items():
            per = 3 if layer.primitive == "lines" else 2
            if name == HIGHLIGHT:
                lo, hi = layer.span(step)
            else:
                lo, hi = 0, layer.count(step)
            if self._range.get(name) == (lo, hi):
                continue            # unchanged: leave the mesh alone
            self._set_cells(name, self._conn[name][per * lo:per * hi])
            self._range[name] = (lo, hi)

    def shown(self) -> dict[str, int]:
        """Items shown per layer (segments or markers), only layers showing some."""
        return {name: n for name, n in self._shown.items() if n > 0}

    def rays_shown(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The ray segments drawn now: their starts and ends, shape (M, 3), and their nodes (M,)."""
        starts, ends, nodes = [np.zeros((0, 3))], [np.zeros((0, 3))], [np.zeros(0, dtype=np.int64)]
        for name, layer in self.layers.items():
            if layer.primitive != "lines" or name in (HIGHLIGHT, NORMALS):
                continue
            n = self._shown.get(name, 0)
            starts.append(layer.points[0:2 * n:2])
            ends.append(layer.points[1:2 * n:2])
            nodes.append(layer.nodes[:n])
        return np.concatenate(starts), np.concatenate(ends), np.concatenate(nodes)
