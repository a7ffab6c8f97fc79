"""The boxes of a bounding volume hierarchy that one ray visits, level by level.

Pure NumPy, no display. A mesh's BVH (:class:`rtref.shapes.bvh.BVH`) is a tree of
axis-aligned boxes; a ray's traversal tests the root box, then the children of every box
it enters, one depth level at a time (the wavefront of the tracer). :func:`visited_boxes`
asks each mesh of a scene for the nodes one ray visits (``BVH.visits``) and keeps their
boxes with the level they were visited at, so that the viewer can reveal them one level per
step: step ``k`` shows the boxes of levels ``0 .. k``, those of level ``k`` in bold.

The meshes are found through the engine's interface (:class:`rtref.base.shape.Shape`):
every scene object whose shape has boxes to show (``boxes``, in scene coordinates, with
``leaf_triangles`` and ``visits``: those of :class:`rtref.shapes.mesh.Mesh`), whatever its
type name; the other shapes have none.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtref.viewer.ray_layers import is_shadow_kind
from rtref.viewer.scene_kinds import shape_of

__all__ = ["BoxLevels", "visited_boxes", "mesh_bvhs", "first_mesh_ray"]


@dataclass(frozen=True)
class BoxLevels:
    """The boxes one ray visited, over every mesh of a scene.

    Attributes
    ----------
    lower, upper : ndarray, shape (M, 3)
        The corners of each visited box.
    level : ndarray of int, shape (M,)
        The depth level it was visited at (0: a root).
    object_index : ndarray of int, shape (M,)
        The scene object (``scene.objects``) whose BVH holds it.
    node : ndarray of int, shape (M,)
        Its index in that BVH's flat arrays.
    triangles : ndarray of int, shape (M,)
        How many triangles the box holds as a leaf (0 for an inner node): the triangles the
        ray tests there.
    """

    lower: np.ndarray
    upper: np.ndarray
    level: np.ndarray
    object_index: np.ndarray
    node: np.ndarray
    triangles: np.ndarray

    def __len__(self) -> int:
        return len(self.level)

    @property
    def n_levels(self) -> int:
        """The number of levels visited (0 when the ray met no mesh's root box)."""
        return int(self.level.max()) + 1 if len(self.level) else 0

    def shown(self, step: int) -> np.ndarray:
        """Boolean mask (M,): the boxes of levels ``<= step``."""
        return self.level <= step

    def at(self, step: int) -> np.ndarray:
        """Boolean mask (M,): the boxes of level ``step`` (drawn in bold)."""
        return self.level == step

    def counts(self, step: int) -> tuple[int, int]:
        """Boxes visited at level ``step``, and the triangles tested in its leaves."""
        at = self.at(step)
        return int(at.sum()), int(self.triangles[at].sum())


def mesh_bvhs(scene) -> dict[int, object]:
    """The shape of every scene object that has boxes to show (``Shape.boxes``), by object index."""
    out = {}
    for i, record in enumerate(scene.objects):
        shape = shape_of(record)
        if len(shape.boxes(0)[0]):
            out[i] = shape
    return out


def visited_boxes(scene, origin, direction, bvhs: dict | None = None) -> BoxLevels:
    """The boxes of every mesh's BVH that the ray ``origin + t direction`` visits, with their levels.

    Parameters
    ----------
    scene : rtref.scene.Scene
    origin, direction : array_like, shape (3,)
        The ray (``direction`` of unit length), as a ray tree's node holds it.
    bvhs : dict, optional
        :func:`mesh_bvhs` of ``scene``, if already built.

    Returns
    -------
    BoxLevels
    """
    bvhs = mesh_bvhs(scene) if bvhs is None else bvhs
    o, d = np.asarray(origin, np.float64), np.asarray(direction, np.float64)
    parts = []
    for index, shape in bvhs.items():
        lower, upper = shape.boxes(0)
        for level, nodes in enumerate(shape.visits(o, d)):
            nodes = np.asarray(nodes, dtype=np.int64)
            parts.append((lower[nodes], upper[nodes], np.full(len(nodes), level),
                          np.full(len(nodes), index), nodes, shape.leaf_triangles(0)[nodes]))
    if not parts:
        empty = np.zeros((0, 3))
        none = np.zeros(0, dtype=np.int64)
        return BoxLevels(empty, empty, none, none, none, none)
    columns = [np.concatenate(c) for c in zip(*parts)]
    return BoxLevels(*columns)


def first_mesh_ray(tree, bvhs) -> int | None:
    """The first ray of ``tree`` (in its order) whose hit is on one of the objects of ``bvhs``; None if none.

    Eye, reflection and transmission rays come before shadow rays (whose "hit" is a blocker:
    their traversal looks for any hit, not the nearest, so its boxes are not those drawn).
    """
    hits = [node for node in tree.nodes if node.hit and node.object_index in bvhs]
    for node in sorted(hits, key=lambda n: (is_shadow_kind(n.kind), n.index)):
        return node.index
    return None
