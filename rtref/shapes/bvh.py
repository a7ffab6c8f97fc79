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
The tree is balanced, with about ``log_4 (F / leaf_size)`` levels. (A surface-area heuristic
build, which weighs the cuts by ``A(L) n_L + A(R) n_R``, gave trees that traversed the rays
of the knot scene 5-20 % faster and a torus's no faster, but built 2.5-7 times slower.)

Traversal: a wavefront of ``(ray, node)`` pairs (:class:`Wavefront`). Each ray first goes
down one path, into the child box it enters first at each level, to a leaf: its hit there,
if any, bounds the search. Then each step replaces the pairs of inner nodes by the pairs
with those of the nodes' children that the ray enters (the slab test, on all ``width``
children of a node at once), and tests the pairs of leaves against their triangles (the
watertight test of :mod:`rtref.shapes.triangle`); a box farther than the nearest hit found
so far is dropped, and a shadow ray (``any_hit``) leaves the wavefront at its first hit.
Measured on 100k rays and 100k triangles, the first descent gains 10-15 % in float64 and
little in float32 (for shadow rays, which stop at any hit, it costs more than it saves:
they go without it); the children's boxes tested together, 20 %; one wavefront for rays of
all directions (rather than groups of one octant), 2-6 times on the small batches of
secondary rays in a render.

The tree is flat arrays (node ``k``'s children are ``first[k] .. first[k] + width - 1``; a
leaf has ``first = -1`` and the triangles ``order[start[k] : start[k] + size[k]]``). Every
split makes ``width`` nodes, laid out together, so the nodes after the root come in rows of
``width`` siblings.
"""

from __future__ import annotations

import time

import numpy as np

from rtref.shapes.triangle import Shear, edge_functions_t

__all__ = ["BVH", "Wavefront", "segment_ranges"]

LEAF_SIZE = 4
WIDTH = 4
CHUNK = 16384     # rays per wavefront: its arrays stay in the processor's cache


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
        extra = sum(a.nbytes for cached in self._cache.values() for a in cached[:4])   # ``flat`` views ``w``
        return int(sum(a.nbytes for a in arrays)) + extra

    def _arrays(self, dtype):
        """The boxes and the triangles in ``dtype``, laid out for the traversal (kept per dtype).

        Returns ``(lower, upper, boxes, w, flat)``: ``lower, upper`` (3, K) component-major;
        ``boxes`` the children's boxes, flat, of shape ``(2, 3, width, K // width)`` (side
        ``lower, upper``, axis, child, parent's row: node ``1 + width b + j`` is child ``j`` of
        row ``b``); ``w`` the triangles' vertices in leaf order (3 vertices, 3 axes, F) and
        ``flat`` each vertex's (3 F,). A gather of many nodes' or triangles' coordinates is then
        one ``take`` with an index computed per pair (an axis or side chosen per ray). The boxes
        are widened by a few units in the last place of their coordinates, so that the rounding
        of the slab test never drops a box whose triangles the ray meets.
        """
        dtype = np.dtype(dtype)
        if dtype not in self._cache:
            with np.errstate(invalid="ignore"):        # empty nodes: inf - inf
                pad = 8 * np.finfo(dtype).eps * (np.maximum(np.abs(self.lower), np.abs(self.upper)) + 1e-30)
            pad[~np.isfinite(pad)] = 0
            lower = np.ascontiguousarray((self.lower - pad).T, dtype=dtype)
            upper = np.ascontiguousarray((self.upper + pad).T, dtype=dtype)
            boxes = np.stack([side[:, 1:].reshape(3, -1, self.width).transpose(0, 2, 1) for side in (lower, upper)])
            w = np.ascontiguousarray(np.stack([v[self.order].T for v in (self.v0, self.v1, self.v2)]), dtype=dtype)
            self._cache[dtype] = (lower, upper, np.ascontiguousarray(boxes).ravel(), w, [v.ravel() for v in w])
        return self._cache[dtype]

    # ------------------------------------------------------------------ traversal

    def traverse(self, origin, direction, tmax=None, any_hit=False, intersect=None, record=None):
        """Nearest (or any) hits of rays ``O + t D`` (N, 3) with the triangles, in ``(0, tmax)``.

        A wavefront (:class:`Wavefront`) per chunk of ``CHUNK`` rays, the rays sorted by the
        octant of their direction (rays of similar directions visit similar boxes). Each ray
        first goes down one path of the tree to a leaf, into the box it enters first at each
        level; the hit found there bounds its search (nearest hits only).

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
        t = np.full(len(origin), np.inf, dtype) if tmax is None else np.array(tmax, dtype=dtype, copy=True)
        slot = np.full(len(origin), len(self.order), np.intp)
        lower, upper = self._arrays(dtype)[:2]
        entering = np.flatnonzero(enters_box(origin, direction, t, lower[:, 0], upper[:, 0]))
        negative = np.signbit(direction[entering])
        octant = negative[:, 0] * 1 + negative[:, 1] * 2 + negative[:, 2] * 4
        by_octant = entering[np.argsort(octant, kind="stable")]
        for start in range(0, len(by_octant), CHUNK):        # a loop over chunks of rays, not over rays
            rays = by_octant[start:start + CHUNK]
            front = Wavefront(self, origin[rays], direction[rays], t[rays], any_hit, intersect)
            slot[rays] = front.run(record)
            t[rays] = front.t_best
        found = slot < len(self.order)
        triangle = np.where(found, self.order[np.minimum(slot, len(self.order) - 1)], -1)
        return np.where(found, t, np.inf), triangle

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


def enters_box(origin, direction, tmax, lower, upper):
    """Whether rays ``O + t D`` (N, 3) enter the box ``lower .. upper`` (each (3,)) at some ``0 <= t < tmax`` (N,).

    The slab test, ``max_k (near_k - O_k) / D_k <= min_k (far_k - O_k) / D_k``, ``near_k`` the
    box's ``lower`` along an axis the ray travels up and ``upper`` along one it travels down.
    """
    t0, t1 = np.zeros(len(origin), tmax.dtype), tmax.copy()
    with np.errstate(divide="ignore", invalid="ignore"):
        for k in range(3):
            down = np.signbit(direction[:, k])
            near = np.where(down, upper[k], lower[k])
            far = np.where(down, lower[k], upper[k])
            inv = 1.0 / direction[:, k]
            np.fmax(t0, (near - origin[:, k]) * inv, out=t0)
            np.fmin(t1, (far - origin[:, k]) * inv, out=t1)
    return (t0 <= t1) & (t0 < tmax)


class Wavefront:
    """One traversal of a :class:`BVH` by rays ``O + t D`` that enter its root: the pairs ``(ray, node)`` level by level.

    Per ray, the slab test's near plane along axis ``k`` is the box's ``lower`` where
    ``D_k >= 0`` and its ``upper`` where ``D_k < 0`` (``-0.0`` counts as negative: its
    ``1 / D`` is ``-inf``), the far plane the other one; the watertight test permutes the
    axes by the ray's dominant axis. Both choices are offsets into the flat arrays of
    :meth:`BVH._arrays`, computed once per ray, so rays of every direction share one wavefront.

    Attributes
    ----------
    t_best : ndarray, shape (N,)
        The nearest hit so far (at first ``tmax``); updated in place.
    slot : ndarray of int, shape (N,)
        Each ray's hit as a position in leaf order (``F``: none).
    """

    def __init__(self, bvh: BVH, origin, direction, t_best, any_hit=False, intersect=None):
        self.bvh, self.origin, self.direction = bvh, origin, direction
        self.t_best, self.any_hit, self.intersect = t_best, any_hit, intersect
        self.lower, self.upper, self.boxes, self.w, self.flat = bvh._arrays(origin.dtype)
        self.none = len(bvh.order)
        self.slot = np.full(len(origin), self.none, np.intp)
        self.width = bvh.width
        self.row = max(len(bvh) - 1, 1) // bvh.width        # parents' rows: the length of one (side, axis, child)
        self.o = [np.ascontiguousarray(origin[:, k]) for k in range(3)]
        with np.errstate(divide="ignore"):
            self.inv = [1.0 / direction[:, k] for k in range(3)]
        down = np.signbit(direction).astype(np.intp)
        size = 3 * self.width * self.row                      # one side
        self.near = [(down[:, k] * size + k * self.width * self.row) for k in range(3)]
        self.far = [((1 - down[:, k]) * size + k * self.width * self.row) for k in range(3)]
        self.shear = Shear(direction)
        rows = np.arange(len(origin))
        F = len(bvh.order)
        self.axes = [k * F for k in (self.shear.kx, self.shear.ky, self.shear.kz)]   # offsets into ``flat``
        self.o_sheared = [origin[rows, k] for k in (self.shear.kx, self.shear.ky, self.shear.kz)]

    def enters_children(self, ray, first):
        """The slab test of every child of the nodes ``first`` (P,) for rays ``ray`` (P,): ``(alive, t0)``, (width, P).

        ``t0`` is where the ray enters the box. The pairs' coordinates are gathered with one
        ``take`` each from the flat boxes, at ``side + axis + child + row``; each ray's
        origin and ``1 / D`` are gathered once and broadcast along the children (the long,
        contiguous axis: broadcast along a short one costs twice as much).
        """
        width, row = self.width, self.row
        base = (first - 1) // width + (np.arange(width) * row)[:, None]      # (width, P)
        tb = self.t_best.take(ray)
        t0, t1 = None, None
        with np.errstate(invalid="ignore"):
            for k in range(3):
                ok, ik = self.o[k].take(ray), self.inv[k].take(ray)
                s = self.boxes.take(base + self.near[k].take(ray))
                s -= ok
                s *= ik
                t0 = np.fmax(s, 0, out=s) if t0 is None else np.fmax(t0, s, out=t0)
                s = self.boxes.take(base + self.far[k].take(ray))
                s -= ok
                s *= ik
                t1 = np.fmin(s, tb, out=s) if t1 is None else np.fmin(t1, s, out=t1)
        alive = t0 <= t1
        alive &= t0 < tb
        return alive, t0

    def triangles(self, ray, pos):
        """``t`` of ray ``ray[j]`` with the triangle at leaf position ``pos[j]``."""
        if self.intersect is not None:
            w = self.w
            tt, _, _ = self.intersect(self.origin[ray], self.direction[ray], w[0][:, pos].T, w[1][:, pos].T,
                                      w[2][:, pos].T)
            return np.asarray(tt, dtype=self.origin.dtype)
        at = [pos + axis.take(ray) for axis in self.axes]
        return sheared_test([o.take(ray) for o in self.o_sheared], self.shear, ray, self.flat, at)

    def leaves(self, ray, node):
        """Test the pairs ``(ray, leaf)`` against the leaves' triangles; a closer hit updates ``t_best`` and ``slot``."""
        bvh, t_best, slot = self.bvh, self.t_best, self.slot
        pos, owner = segment_ranges(bvh.start.take(node), bvh.size.take(node))
        r = ray.take(owner)
        t = self.triangles(r, pos)
        hit = t < t_best.take(r)
        r, t, pos = r[hit], t[hit], pos[hit]
        if self.any_hit:
            t_best[r], slot[r] = t, pos
        else:
            np.minimum.at(t_best, r, t)
            win = t == t_best.take(r)
            slot[r[win]] = pos[win]

    def descend(self, ray, node):
        """Each ray down one path of the tree: at each level into the child it enters first.

        The leaf it reaches gives most rays a hit, a bound beyond which the wavefront drops
        every box. Returns the pairs with the other children it entered on the way
        ``(ray, node, t)``, ``t`` where it enters the box.
        """
        later = []
        while len(ray):
            first = self.bvh.first.take(node)
            leaf = first < 0
            if leaf.any():
                self.leaves(ray[leaf], node[leaf])
                ray, first = ray[~leaf], first[~leaf]
            alive, t0 = self.enters_children(ray, first)
            t0[~alive] = np.inf
            nearest = np.zeros_like(alive)
            nearest[np.argmin(t0, axis=0), np.arange(len(ray))] = True
            nearest &= alive
            other = np.flatnonzero((alive & ~nearest).T)        # in the order (pair, child): rays stay sorted
            parent, child = np.divmod(other, self.width)
            later.append((ray.take(parent), first.take(parent) + child, t0.T.ravel().take(other)))
            parent, child = np.divmod(np.flatnonzero(nearest.T), self.width)
            ray, node = ray.take(parent), first.take(parent) + child
        return (np.concatenate(a) for a in zip(*later)) if later else (np.zeros(0, np.intp),) * 3

    def run(self, record=None):
        """The traversal: :meth:`descend`, then the wavefront of the pairs it left; returns ``slot``.

        ``record`` receives the nodes of each step; then there is no descent, and the steps
        are the tree's levels from the root. Shadow rays (``any_hit``) go without the descent:
        they leave at their first hit anyway, and for them it cost more than it saved.
        """
        ray = np.arange(len(self.origin))           # every ray enters the root (see :meth:`BVH.traverse`)
        node = np.zeros(len(ray), np.intp)
        if record is None and not self.any_hit:
            ray, node, t0 = self.descend(ray, node)
            closer = np.flatnonzero(t0 < self.t_best.take(ray))
            ray, node = ray.take(closer), node.take(closer)
        while len(ray):
            if record is not None:
                record.append(node)
            first = self.bvh.first.take(node)
            leaf = first < 0
            if leaf.any():
                self.leaves(ray[leaf], node[leaf])
                ray, first = ray[~leaf], first[~leaf]
            if self.any_hit:
                undecided = self.slot.take(ray) == self.none
                ray, first = ray[undecided], first[undecided]
            # the pairs with every child of each node that the ray enters, in the order (pair, child):
            # the rays stay in order, and so gathers of their numbers stay local in memory
            parent, child = np.divmod(np.flatnonzero(self.enters_children(ray, first)[0].T), self.width)
            ray, node = ray.take(parent), first.take(parent) + child
        return self.slot


def sheared_test(o, shear: Shear, ray, flat, at):
    """The watertight test (:func:`rtref.shapes.triangle.watertight_pairs`) on pairs ``(ray, triangle)``.

    ``o`` the origins' coordinates along the pairs' rays' permuted axes ``(kx, ky, kz)``
    (each (M,)), ``flat`` each vertex's coordinates (3 F,), ``at`` the positions in them of
    the pairs' triangles' coordinates along ``kx``, ``ky`` and ``kz`` (each (M,)).
    """
    sx, sy, sz = shear.sx.take(ray), shear.sy.take(ray), shear.sz.take(ray)
    ox, oy, oz = o

    def sheared(v):
        """``(A_x - S_x A_z, A_y - S_y A_z, A_z)`` for ``A = v - O``, in place on the gathered coordinates."""
        az = v.take(at[2])
        az -= oz
        ax, ay = v.take(at[0]), v.take(at[1])
        ax -= ox
        ax -= sx * az
        ay -= oy
        ay -= sy * az
        return ax, ay, az

    (ax, ay, az), (bx, by, bz), (cx, cy, cz) = sheared(flat[0]), sheared(flat[1]), sheared(flat[2])
    return edge_functions_t(ax, ay, az, bx, by, bz, cx, cy, cz, sz)[0]
