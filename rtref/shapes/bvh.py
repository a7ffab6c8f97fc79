"""A bounding volume hierarchy over the triangles of a mesh, built and traversed in NumPy.

Testing every ray against every triangle costs ``N F`` tests. A BVH puts the triangles in a
tree of axis-aligned boxes: a ray that misses a node's box misses every triangle below it,
so a ray tests ``O(log F)`` boxes and a few triangles.

Build: the object median, level by level. A node of more than ``leaf_size`` triangles is
cut in two halves at the median of its triangles' centroids along the axis on which they
spread the most, and each half cut again the same way: its ``width = 4`` children are the
four quarters (``width = 2``: the two halves). Every node of a level is cut at once (one
sort of all their triangles, keyed by node and position along the node's axis, then
``reduceat`` over the segments for the boxes), never a Python loop over nodes or triangles.
The tree is balanced, with about ``log_4 (F / leaf_size)`` levels. (The binned
surface-area heuristic, which weighs many planes by ``A(L) n_L + A(R) n_R``, built binary
trees 5-7 times slower on a 100k-triangle torus, which traversed at about the same speed.)

Traversal: a wavefront of ``(ray, node)`` pairs. Each step replaces the pairs of inner nodes
by the pairs with those of the nodes' children that the ray enters (the slab test, on the
row of a node's ``width`` children at once), and tests the pairs of leaves against their
triangles (the watertight test of :mod:`rtref.shapes.triangle`); a box farther than the
nearest hit found so far is dropped, and a shadow ray (``any_hit``) leaves the wavefront at
its first hit.

The tree is flat arrays (node ``k``'s children are ``first[k] .. first[k] + width - 1``; a
leaf has ``first = -1`` and the triangles ``order[start[k] : start[k] + size[k]]``). Every
split makes ``width`` nodes, laid out together, so the nodes after the root come in rows of
``width`` siblings.
"""

from __future__ import annotations

import time

import numpy as np

from rtref.shapes.triangle import Shear, edge_functions_t

__all__ = ["BVH", "segment_ranges"]

LEAF_SIZE = 4
WIDTH = 4


def segment_ranges(start: np.ndarray, size: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The positions ``start[j] + 0 .. size[j] - 1`` of all segments, concatenated, and each one's segment ``j``."""
    owner = np.repeat(np.arange(len(size)), size)
    first = np.cumsum(size) - size
    return np.repeat(start, size) + (np.arange(len(owner)) - first[owner]), owner


def halve(order, centroid, start, size):
    """Split each segment ``order[start : start + size]`` at the median of its longest axis, in place.

    The triangles of a segment are sorted by their centroids' coordinate along the axis on
    which those centroids spread the most, and the segment is cut in two halves (the first
    ``size // 2``). Every segment at once: one sort of all their triangles by the key
    ``segment + position along the axis in [0, 1)``. Returns the halves' ``start, size``, in
    the order (segment, half).
    """
    pos, owner = segment_ranges(start, size)
    tri = order[pos]
    c = centroid.take(tri, axis=0)
    bounds = np.cumsum(size) - size
    cmin = np.minimum.reduceat(c, bounds, axis=0)
    extent = np.maximum.reduceat(c, bounds, axis=0) - cmin
    axis = np.argmax(extent, axis=1)
    rows = np.arange(len(tri))
    along = c[rows, axis[owner]] - cmin[owner, axis[owner]]
    spread = extent[np.arange(len(size)), axis]
    with np.errstate(divide="ignore", invalid="ignore"):
        key = owner + np.where(spread[owner] > 0, 0.5 * along / spread[owner], 0)
    order[pos] = tri[np.argsort(key)]
    left = size // 2
    return np.stack([start, start + left], axis=1).ravel(), np.stack([left, size - left], axis=1).ravel()


def _boxes(lo, hi, order, start, size):
    """The boxes (S, 3) of the segments ``order[start : start + size]`` of triangle boxes ``lo, hi``; empty: ``inf, -inf``."""
    lower = np.full((len(start), 3), np.inf)
    upper = np.full((len(start), 3), -np.inf)
    full = size > 0
    pos, _ = segment_ranges(start[full], size[full])
    tri = order[pos]
    bounds = np.cumsum(size[full]) - size[full]
    if len(tri):
        lower[full] = np.minimum.reduceat(lo.take(tri, axis=0), bounds, axis=0)
        upper[full] = np.maximum.reduceat(hi.take(tri, axis=0), bounds, axis=0)
    return lower, upper


class BVH:
    """A BVH of triangles ``v0, v1, v2`` (F, 3), float64, of ``width`` children per inner node.

    Attributes
    ----------
    lower, upper : ndarray, shape (K, 3)
        Each node's box; node 0 is the root. An empty node (of a node of fewer triangles
        than children) has ``lower = inf``, ``upper = -inf``: no ray enters it.
    depth : ndarray of int, shape (K,)
        The root is at depth 0.
    first : ndarray of int, shape (K,)
        The first of a node's children, -1 for a leaf (see :meth:`children`).
    start, size : ndarray of int, shape (K,)
        A leaf's triangles: ``order[start : start + size]`` (see :meth:`triangles`).
    order : ndarray of int, shape (F,)
        The triangles in leaf order.
    width : int
        Children per inner node (2 or 4): a split halves a node once, or twice.
    build_seconds : float
    """

    def __init__(self, v0, v1, v2, leaf_size: int = LEAF_SIZE, width: int = WIDTH):
        start_time = time.perf_counter()
        self.v0, self.v1, self.v2 = (np.ascontiguousarray(v, dtype=np.float64) for v in (v0, v1, v2))
        if len(self.v0) == 0:
            raise ValueError("a BVH needs at least one triangle")
        if width not in (2, 4):
            raise ValueError(f"width: expected 2 or 4 children per node, got {width!r}")
        self.leaf_size, self.width = leaf_size, width
        self._build()
        self._cache = {}
        self.build_seconds = time.perf_counter() - start_time

    # ------------------------------------------------------------------ build

    def _build(self):
        """The tree level by level: every node of a level split at once by :func:`halve` (object median).

        A node of more than ``leaf_size`` triangles is halved, and for ``width = 4`` its halves
        halved again: its children are the (two or four) pieces, laid out together after the
        nodes made so far.
        """
        lo = np.minimum(np.minimum(self.v0, self.v1), self.v2)
        hi = np.maximum(np.maximum(self.v0, self.v1), self.v2)
        centroid = (lo + hi) / 2
        n = len(lo)
        order = np.arange(n)
        levels = []      # per level: (lower, upper, first, start, size)
        start, size = np.zeros(1, np.intp), np.full(1, n, np.intp)
        count = 1        # nodes made so far
        while len(start):
            lower, upper = _boxes(lo, hi, order, start, size)
            split = size > self.leaf_size
            first = np.full(len(start), -1, np.intp)
            first[split] = count + self.width * np.arange(split.sum())
            count += self.width * int(split.sum())
            levels.append((lower, upper, first, start, np.where(split, 0, size)))
            start, size = start[split], size[split]
            for _ in range(self.width // 2):
                start, size = halve(order, centroid, start, size)
        self.order = order
        self.lower, self.upper, self.first, self.start, self.size = (
            np.concatenate([level[i] for level in levels]) for i in range(5))
        self.depth = np.concatenate([np.full(len(level[0]), d, np.intp) for d, level in enumerate(levels)])

    # ------------------------------------------------------------------ the tree

    def __len__(self):
        """The number of nodes ``K``."""
        return len(self.first)

    @property
    def triangle_count(self) -> int:
        return len(self.order)

    def children(self, node: int) -> np.ndarray:
        """The children of ``node`` (empty for a leaf)."""
        f = self.first[node]
        return np.arange(f, f + self.width) if f >= 0 else np.zeros(0, np.intp)

    def triangles(self, node: int) -> np.ndarray:
        """The triangles of leaf ``node`` (empty for an inner node)."""
        return self.order[self.start[node]:self.start[node] + self.size[node]]

    def nbytes(self) -> int:
        """Memory held by the tree's arrays (the triangles included), in bytes."""
        arrays = (self.v0, self.v1, self.v2, self.order, self.lower, self.upper, self.first,
                  self.start, self.size, self.depth)
        extra = sum(a.nbytes for cached in self._cache.values() for a in cached)
        return int(sum(a.nbytes for a in arrays)) + extra

    def _arrays(self, dtype):
        """The boxes (3, K) and the triangles' vertices in leaf order (3 vertices, 3 axes, F), in ``dtype``.

        Component-major (one contiguous array per coordinate), so that gathering one
        coordinate of many nodes is one ``take``. The boxes are widened by a few units in the
        last place of their coordinates, so that the rounding of the slab test never drops a
        box whose triangles the ray meets. Kept per dtype.
        """
        dtype = np.dtype(dtype)
        if dtype not in self._cache:
            with np.errstate(invalid="ignore"):        # empty nodes: inf - inf
                pad = 8 * np.finfo(dtype).eps * (np.maximum(np.abs(self.lower), np.abs(self.upper)) + 1e-30)
            pad[~np.isfinite(pad)] = 0
            lower = np.ascontiguousarray((self.lower - pad).T, dtype=dtype)
            upper = np.ascontiguousarray((self.upper + pad).T, dtype=dtype)
            w = np.ascontiguousarray(np.stack([v[self.order].T for v in (self.v0, self.v1, self.v2)]), dtype=dtype)
            self._cache[dtype] = (lower, upper, w)
        return self._cache[dtype]

    # ------------------------------------------------------------------ traversal

    def traverse(self, origin, direction, tmax=None, any_hit=False, intersect=None, record=None):
        """Nearest (or any) hits of rays ``O + t D`` (N, 3) with the triangles, in ``(0, tmax)``.

        The rays are traversed in groups of one direction octant: in a group, the near and
        far planes of every box are the same ones (``lower`` along an axis the rays travel up,
        ``upper`` along one they travel down). Each ray first goes down one path of the tree
        to a leaf, the boxes it enters first, whose hit bounds the search (see ``descend``).

        Parameters
        ----------
        origin, direction : ndarray, shape (N, 3)
            In the coordinates of the triangles; their dtype is the traversal's.
        tmax : ndarray, shape (N,), optional
            Hits at or beyond are not counted (default: inf).
        any_hit : bool
            Stop at a ray's first hit found (shadow rays): ``t`` is then a hit, not the nearest.
        intersect : callable, optional
            ``intersect(origin, direction, v0, v1, v2) -> (t, u, v)`` on pairs (a kernel);
            default: the watertight test.
        record : list, optional
            Receives the array of nodes visited at each step (for one ray: its levels).

        Returns
        -------
        t : ndarray, shape (N,)
            ``inf`` where no hit.
        triangle : ndarray of int, shape (N,)
            The triangle hit (its index in the mesh), -1 on a miss (of triangles hit at the same
            ``t``, as on a shared edge, the first found).
        """
        origin = np.asarray(origin)
        dtype = origin.dtype
        direction = np.asarray(direction, dtype=dtype)
        n = len(origin)
        t = np.full(n, np.inf, dtype) if tmax is None else np.array(tmax, dtype=dtype, copy=True)
        slot = np.full(n, len(self.order), np.intp)
        negative = np.signbit(direction)        # -0.0 counts as negative: its 1 / D is -inf
        octant = negative[:, 0] * 1 + negative[:, 1] * 2 + negative[:, 2] * 4
        for g in np.unique(octant):            # at most 8 groups: a loop over groups, not rays
            rays = np.flatnonzero(octant == g)
            tg, sg = self._traverse_group(origin[rays], direction[rays], t[rays], any_hit, intersect, record)
            t[rays], slot[rays] = tg, sg
        found = slot < len(self.order)
        triangle = np.where(found, self.order[np.minimum(slot, len(self.order) - 1)], -1)
        return np.where(found, t, np.inf), triangle

    def _traverse_group(self, origin, direction, t_best, any_hit, intersect, record):
        """:meth:`traverse` for rays of one octant; ``t_best`` (N,) updated in place.

        Returns ``t_best`` and each ray's hit as a position in leaf order (``F``: none).
        """
        dtype = origin.dtype
        lower, upper, w = self._arrays(dtype)
        none = len(self.order)
        slot = np.full(len(origin), none, np.intp)
        down = np.signbit(direction[0])
        near = [upper[k] if down[k] else lower[k] for k in range(3)]
        far = [lower[k] if down[k] else upper[k] for k in range(3)]
        o = [np.ascontiguousarray(origin[:, k]) for k in range(3)]
        with np.errstate(divide="ignore"):
            inv = [1.0 / direction[:, k] for k in range(3)]
        shear = Shear(direction)
        # the axis permutation of the watertight test, by dominant axis ``kz`` (swapped where D_kz < 0)
        axes = [((z + 1) % 3, (z + 2) % 3, z) if not down[z] else ((z + 2) % 3, (z + 1) % 3, z) for z in range(3)]

        def enters(ray, node):
            """The slab test: ``max_k (near_k - O_k) / D_k <= min_k (far_k - O_k) / D_k`` and ``< t_best``.

            Every coordinate is gathered with one ``take`` into a flat array of the pairs, and the
            arithmetic runs in place (a gather of rows of a 2-d array, or an operand broadcast
            along a short axis, costs several times more).
            """
            tb = t_best.take(ray)
            with np.errstate(invalid="ignore"):
                t0 = near[0].take(node)
                t0 -= o[0].take(ray)
                t0 *= inv[0].take(ray)
                np.fmax(t0, 0, out=t0)
                t1 = far[0].take(node)
                t1 -= o[0].take(ray)
                t1 *= inv[0].take(ray)
                np.fmin(t1, tb, out=t1)
                for k in (1, 2):
                    ok, ik = o[k].take(ray), inv[k].take(ray)
                    s = near[k].take(node)
                    s -= ok
                    s *= ik
                    np.fmax(t0, s, out=t0)
                    s = far[k].take(node)
                    s -= ok
                    s *= ik
                    np.fmin(t1, s, out=t1)
            alive = t0 <= t1
            alive &= t0 < tb
            return alive

        width = self.width
        # a node's children are a column: (width, K // width), the siblings of child j in row j
        near_children = [np.ascontiguousarray(a[1:].reshape(-1, width).T) for a in near]
        far_children = [np.ascontiguousarray(a[1:].reshape(-1, width).T) for a in far]

        def enters_children(ray, first):
            """:func:`enters` for every child of the nodes ``first`` of ray ``ray[j]`` at once, and the entry ``t``: (width, P).

            A node's children are consecutive (nodes ``1 + width b`` to ``width (b + 1)``), so their
            boxes are one column ``b`` of the arrays ``(width, K // width)``; each ray's
            coordinates are gathered once and broadcast along the columns (the long, contiguous
            axis: broadcast along a short one, the arithmetic costs twice as much).
            """
            column = (first - 1) // width
            tb = t_best.take(ray)
            with np.errstate(invalid="ignore"):
                ok, ik = o[0].take(ray), inv[0].take(ray)
                t0 = near_children[0].take(column, axis=1)
                t0 -= ok
                t0 *= ik
                np.fmax(t0, 0, out=t0)
                t1 = far_children[0].take(column, axis=1)
                t1 -= ok
                t1 *= ik
                np.fmin(t1, tb, out=t1)
                for k in (1, 2):
                    ok, ik = o[k].take(ray), inv[k].take(ray)
                    s = near_children[k].take(column, axis=1)
                    s -= ok
                    s *= ik
                    np.fmax(t0, s, out=t0)
                    s = far_children[k].take(column, axis=1)
                    s -= ok
                    s *= ik
                    np.fmin(t1, s, out=t1)
            alive = t0 <= t1
            alive &= t0 < tb
            return alive, t0

        def triangles(ray, pos):
            """``t`` of ray ``ray[j]`` with the triangle at leaf position ``pos[j]``."""
            if intersect is not None:
                tt, _, _ = intersect(origin[ray], direction[ray], w[0][:, pos].T, w[1][:, pos].T, w[2][:, pos].T)
                return np.asarray(tt, dtype=dtype)
            kz = shear.kz.take(ray)
            t = np.empty(len(ray), dtype)
            for z in range(3):             # the pairs of each dominant axis: one permutation each
                at = np.flatnonzero(kz == z)
                if len(at):
                    t[at] = sheared_test(o, shear, axes[z], ray.take(at), w, pos.take(at))
            return t

        def leaves(ray, node):
            """Test the pairs ``(ray, leaf)`` against the leaves' triangles; a closer hit updates ``t_best`` and ``slot``."""
            pos, owner = segment_ranges(self.start.take(node), self.size.take(node))
            r = ray.take(owner)
            t = triangles(r, pos)
            hit = t < t_best.take(r)
            r, t, pos = r[hit], t[hit], pos[hit]
            if any_hit:
                t_best[r], slot[r] = t, pos
            else:
                np.minimum.at(t_best, r, t)
                win = t == t_best.take(r)
                slot[r[win]] = pos[win]

        def descend(ray, node):
            """Each ray down one path of the tree: at each level into the child it enters first.

            The leaf it reaches gives most rays a hit, a bound beyond which the wavefront drops
            every box. Returns the pairs with the other children it entered on the way
            ``(ray, node, t)``, ``t`` where it enters the box.
            """
            later = []
            while len(ray):
                first = self.first.take(node)
                leaf = first < 0
                if leaf.any():
                    leaves(ray[leaf], node[leaf])
                    ray, first = ray[~leaf], first[~leaf]
                alive, t0 = enters_children(ray, first)
                t0[~alive] = np.inf
                nearest = np.zeros_like(alive)
                nearest[np.argmin(t0, axis=0), np.arange(len(ray))] = True
                nearest &= alive
                other = np.flatnonzero(alive & ~nearest)
                child, parent = np.divmod(other, len(ray))
                later.append((ray.take(parent), first.take(parent) + child, t0.ravel().take(other)))
                child, parent = np.divmod(np.flatnonzero(nearest), len(ray))
                ray, node = ray.take(parent), first.take(parent) + child
            return (np.concatenate(a) for a in zip(*later)) if later else (np.zeros(0, np.intp),) * 3

        ray = np.arange(len(origin))
        ray = ray[enters(ray, np.zeros(len(ray), np.intp))]
        node = np.zeros(len(ray), np.intp)
        if record is None:          # the visits recorded are those of the plain wavefront, level by level
            ray, node, t0 = descend(ray, node)
            closer = np.flatnonzero(t0 < t_best.take(ray))
            ray, node = ray.take(closer), node.take(closer)
        while len(ray):
            if record is not None:
                record.append(node)
            first = self.first.take(node)
            leaf = first < 0
            if leaf.any():
                leaves(ray[leaf], node[leaf])
                inner = ~leaf
                ray, first = ray[inner], first[inner]
            if any_hit:
                undecided = slot.take(ray) == none
                ray, first = ray[undecided], first[undecided]
            # the pairs with every child of each node that the ray enters, in the order (child, pair)
            child, parent = np.divmod(np.flatnonzero(enters_children(ray, first)[0]), len(ray))
            ray = ray.take(parent)
            node = first.take(parent) + child
        return t_best, slot

    def locate(self, point: np.ndarray) -> np.ndarray:
        """The triangle each point (N, 3) lies on: of the triangles whose boxes hold it, the nearest (N,).

        For points on the mesh whose triangle is not known (a hit point handed to
        ``Shape.surface`` without it); the distance is that to the triangle's plane for points
        whose projection falls inside the triangle (or on its edges, up to the rounding of the
        points' dtype). A point that no box holds, within that rounding, is looked for again
        with a slack a thousand times larger (at most four times), then given triangle 0.
        """
        point = np.asarray(point)
        tol = 64 * np.finfo(point.dtype).eps if point.dtype.kind == "f" else 1e-12
        triangle = np.full(len(point), -1, np.intp)
        todo = np.arange(len(point))
        for _ in range(4):
            triangle[todo] = self._locate(point[todo].astype(np.float64), tol)
            todo = todo[triangle[todo] < 0]
            if not len(todo):
                break
            tol *= 1000
        return np.maximum(triangle, 0)

    def _locate(self, point, tol):
        lower, upper = self.lower, self.upper
        slack = tol * (1 + np.abs(point).max(axis=1))
        best = np.full(len(point), np.inf)
        slot = np.full(len(point), len(self.order), np.intp)
        rows, node = np.arange(len(point)), np.zeros(len(point), np.intp)
        while len(rows):
            inside = np.all((point[rows] >= lower[node] - slack[rows, None])
                            & (point[rows] <= upper[node] + slack[rows, None]), axis=1)
            rows, node = rows[inside], node[inside]
            leaf = self.first[node] < 0
            pos, owner = segment_ranges(self.start[node[leaf]], self.size[node[leaf]])
            r = rows[leaf][owner]
            tri = self.order[pos]
            v0, e1, e2 = self.v0[tri], self.v1[tri] - self.v0[tri], self.v2[tri] - self.v0[tri]
            n = np.cross(e1, e2)
            nn = np.einsum("ij,ij->i", n, n)
            w = point[r] - v0
            u = np.einsum("ij,ij->i", np.cross(w, e2), n) / nn
            v = np.einsum("ij,ij->i", np.cross(e1, w), n) / nn
            distance = np.abs(np.einsum("ij,ij->i", w, n)) / np.sqrt(nn)
            distance = np.where((u >= -tol) & (v >= -tol) & (u + v <= 1 + tol), distance, np.inf)
            np.minimum.at(best, r, distance)
            win = (distance == best[r]) & np.isfinite(distance)
            slot[r[win]] = pos[win]
            inner = ~leaf
            rows = np.repeat(rows[inner], self.width)
            node = (self.first[node[inner]][:, None] + np.arange(self.width)).ravel()
        found = slot < len(self.order)
        return np.where(found, self.order[np.minimum(slot, len(self.order) - 1)], -1)

    def visits(self, origin, direction) -> list[np.ndarray]:
        """The nodes that the traversal of one ray ``O + t D`` (each (3,)) visited, one array per depth.

        The boxes a nearest-hit traversal entered, level by level from the root (empty if the
        ray misses the root's box); the viewer and the lecture draw them.
        """
        record = []
        o = np.asarray(origin, dtype=np.float64).reshape(1, 3)
        d = np.asarray(direction, dtype=np.float64).reshape(1, 3)
        self.traverse(o, d, record=record)
        return [np.sort(nodes) for nodes in record]


def sheared_test(o, shear: Shear, axes, ray, w, pos):
    """The watertight test (:func:`rtref.shapes.triangle.watertight_pairs`) for rays of one permutation.

    ``o`` the three coordinate arrays of the origins, ``axes = (kx, ky, kz)`` the rays' common
    permutation, ``w`` (3, 3, F) the vertices, ``pos`` the triangle of each pair.
    """
    kx, ky, kz = axes
    sx, sy, sz = shear.sx.take(ray), shear.sy.take(ray), shear.sz.take(ray)
    ox, oy, oz = o[kx].take(ray), o[ky].take(ray), o[kz].take(ray)

    def sheared(v):
        """``(A_x - S_x A_z, A_y - S_y A_z, A_z)`` for ``A = v - O``, in place on the gathered coordinates."""
        az = v[kz].take(pos)
        az -= oz
        ax, ay = v[kx].take(pos), v[ky].take(pos)
        ax -= ox
        ax -= sx * az
        ay -= oy
        ay -= sy * az
        return ax, ay, az

    (ax, ay, az), (bx, by, bz), (cx, cy, cz) = sheared(w[0]), sheared(w[1]), sheared(w[2])
    return edge_functions_t(ax, ay, az, bx, by, bz, cx, cy, cz, sz)[0]
