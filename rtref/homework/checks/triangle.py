"""Checks of assignment 6: intersect_triangle (Moller-Trumbore), against the exact hits.

The expected ``(t, u, v)`` of a ray and a triangle is the solution of the 3 x 3 system
``O + t D = V0 + u E1 + v E2``, solved here by NumPy's LU solver in float64 (not by the
Moller-Trumbore formulas the student writes). Rays hit triangles inside, on their edges and
corners (where the arithmetic is exact, so that ``u = 0`` is exactly 0), from the front and
from the back; they miss them beside, behind the origin, parallel to their plane and in it;
the triangles range from a thousandth to ten units across, and some are degenerate.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import strategies as st

from rtref.homework.checks import CheckList, call_text, check_batch, fail, fmt
from rtref.homework.checks.render import compare_render
from rtref.util.vecmath import normalize, orthonormal_basis

CHECKS = CheckList()

ARGS = ["origin", "direction", "v0", "v1", "v2"]
TOL = 1e-7  # relative tolerance of t and absolute tolerance of u, v on hits clear of the edges
EDGE = 1e-6  # barycentric margin: closer than this to an edge, a hit and a miss are both accepted

coords = st.floats(-5, 5)
points = st.tuples(coords, coords, coords).map(lambda v: np.array(v, dtype=np.float64))
units = (st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1)).map(np.array)
         .filter(lambda v: np.linalg.norm(v) > 0.1).map(normalize))


def exact_hit(o, d, a, b, c):
    """``(t, u, v, det)`` of ``o + t d = a + u (b - a) + v (c - a)``, in float64; NaNs if parallel.

    ``det = (b - a) . (d x (c - a))`` is Moller-Trumbore's determinant: its sign says which
    side the ray comes from (negative: the back, the side opposite ``(b - a) x (c - a)``).
    """
    e1, e2 = b - a, c - a
    det = float(e1 @ np.cross(d, e2))
    if abs(det) <= 1e-12 * np.linalg.norm(e1) * np.linalg.norm(e2):
        return math.nan, math.nan, math.nan, det
    u, v, t = np.linalg.solve(np.column_stack([e1, e2, -d]), o - a)
    return float(t), float(u), float(v), det


def where_text(o, d, a, b, c) -> str:
    return f"origin = {fmt(o)}, direction = {fmt(d)}, the triangle {fmt(a)}, {fmt(b)}, {fmt(c)}"


def triangle_message(o, d, a, b, c, t, u, v) -> str | None:
    """What is wrong with the ``(t, u, v)`` a ray got from a triangle (None if nothing)."""
    where = where_text(o, d, a, b, c)
    if math.isnan(t):
        return (f"t is NaN for {where}: return inf on a miss, never NaN (a NaN fails every comparison, so "
                "a test of the failures such as (u < 0) | (v < 0) keeps it; test that all conditions hold)")
    te, ue, ve, det = exact_hit(o, d, a, b, c)
    if math.isnan(te):  # parallel to the plane, or a degenerate triangle
        if det == 0 and t != math.inf:
            return (f"the ray is parallel to the triangle's plane (det = E1 . (D x E2) = 0) or the triangle has "
                    f"no area, so t must be inf; got t = {fmt(t)} for {where}")
        return None
    scale = 1 + np.abs(o - a).max()
    margin = min(ue, ve, 1 - ue - ve)
    if margin < -EDGE or te < -1e-9 * scale:
        if t == math.inf:
            return None
        if te < 0 and margin >= -EDGE:
            return (f"the triangle is behind the ray's origin (t = {fmt(te)} < 0), so t must be inf; got "
                    f"t = {fmt(t)} for {where}: only hits with t > 0 count")
        return (f"the ray misses the triangle (its point in the plane has u = {fmt(ue)}, v = {fmt(ve)}, "
                f"1 - u - v = {fmt(1 - ue - ve)}), so t must be inf; got t = {fmt(t)} for {where}. "
                "A hit needs u >= 0, v >= 0 and u + v <= 1")
    if te <= 1e-9 * scale:
        return None  # the origin is on the triangle
    if t == math.inf:
        if margin < EDGE:
            return None  # on an edge within rounding: a hit or a miss are both fine here
        return miss_message(where, te, ue, ve, det, a, b, c)
    if abs(t - te) > TOL * max(te, 1.0):
        return (f"intersect_triangle returned t = {fmt(t)} for {where}; expected t = (E2 . Q) / det = "
                f"{fmt(te)}")
    if abs(u - ue) > TOL or abs(v - ve) > TOL:
        if abs(u - ve) <= TOL and abs(v - ue) <= TOL:
            return (f"u and v are swapped for {where}: got u = {fmt(u)}, v = {fmt(v)}, expected u = {fmt(ue)}, "
                    f"v = {fmt(ve)}. u goes with V1 (u = (S . P) / det), v with V2 (v = (D . Q) / det)")
        if abs(u - (1 - ue - ve)) <= TOL or abs(v - (1 - ue - ve)) <= TOL:
            return (f"for {where} got u = {fmt(u)}, v = {fmt(v)}, expected u = {fmt(ue)}, v = {fmt(ve)}: "
                    "one of them is the weight of V0, 1 - u - v; the hit point is (1 - u - v) V0 + u V1 + v V2")
        return (f"the barycentric coordinates are wrong for {where}: got u = {fmt(u)}, v = {fmt(v)}, "
                f"expected u = {fmt(ue)}, v = {fmt(ve)} (the hit point is (1 - u - v) V0 + u V1 + v V2)")
    return None


def miss_message(where, te, ue, ve, det, a, b, c) -> str:
    """Why a ray that hits was reported as a miss: the classic mistakes first."""
    size = float(np.linalg.norm(b - a) * np.linalg.norm(c - a))
    text = (f"intersect_triangle missed (t = inf) for {where}, but the ray hits it at t = {fmt(te)}, "
            f"u = {fmt(ue)}, v = {fmt(ve)}")
    if det < 0:
        return (text + f". It meets the back of the triangle (det = {fmt(det)} < 0): keep those hits, do not "
                "cull back faces (a ray inside a glass mesh sees only back faces); test det != 0, not det > 0")
    if abs(det) < 1e-6 or size < 1e-4:
        return (text + f". det = {fmt(det)} is small because the triangle is small, not because the ray is "
                "parallel: compare det with 0, or with a tolerance that scales with |E1| |E2|, never with a "
                "fixed number such as 1e-8")
    return text


def check_rows(hw, o, d, a, b, c):
    """Call the student's function on a batch and fail on the first row that is wrong."""
    t, u, v = (np.asarray(x, dtype=np.float64) for x in hw.intersect_triangle(o, d, a, b, c))
    for i in range(len(o)):
        message = triangle_message(o[i], d[i], a[i], b[i], c[i], float(t[i]), float(u[i]), float(v[i]))
        if message:
            fail(message, call_text("intersect_triangle", tuple(x[i:i + 1] for x in (o, d, a, b, c)), None, ARGS))


def rows(*cases):
    """Stack ``(o, d, a, b, c)`` tuples into five (N, 3) float64 arrays (directions normalized)."""
    o, d, a, b, c = (np.array(x, dtype=np.float64) for x in zip(*cases))
    return o, normalize(d), a, b, c


# --------------------------------------------------------------------------- strategies


@st.composite
def triangles(draw, small=False):
    """A triangle that is no sliver: its corners around a circle, the angles between them 70 to 150 degrees.

    ``small``: from a thousandth to three units across (else 0.3 to 5).
    """
    center, n = draw(points), draw(units)
    size = 10.0 ** draw(st.floats(-3, 0.5)) if small else draw(st.floats(0.3, 5))
    e1, e2 = orthonormal_basis(n)
    phi = draw(st.floats(0, 2 * math.pi))
    gap = math.radians(draw(st.floats(70, 150)))
    angles = [phi, phi + gap, phi + gap + math.radians(draw(st.floats(70, min(150, 290 - math.degrees(gap)))))]
    radii = [draw(st.floats(0.5, 1)) for _ in range(3)]
    return tuple(center + size * r * (math.cos(f) * e1 + math.sin(f) * e2) for r, f in zip(radii, angles))


@st.composite
def aimed_rays(draw, kind="inside", side=None, small=False):
    """A batch of rays aimed at triangles, each at a point of given barycentrics.

    ``kind``: ``"inside"`` (barycentrics at least 0.01), ``"outside"`` (one of them at most
    -0.02), ``"behind"`` (inside, but the triangle behind the origin). ``side``: ``"back"`` to
    come from the side opposite ``E1 x E2``, ``"front"`` for the other, None for either.
    """
    cases = []
    for _ in range(draw(st.integers(1, 5))):
        a, b, c = draw(triangles(small=small))
        if kind == "outside":  # the barycentrics (1 - u - v, u, v), one of them at most -0.02
            k = draw(st.integers(0, 2))
            w = np.zeros(3)
            w[k], w[(k + 1) % 3] = draw(st.floats(-3, -0.02)), draw(st.floats(-1, 3))
            w[(k + 2) % 3] = 1 - w[k] - w[(k + 1) % 3]
            u, v = w[1], w[2]
        else:
            u, v = draw(st.floats(0.01, 0.98)), draw(st.floats(0.01, 0.98))
            if u + v > 0.99:
                u, v = 0.99 - v, 0.99 - u
        p = (1 - u - v) * a + u * b + v * c
        n = normalize(np.cross(b - a, c - a))
        facing = draw(st.sampled_from(["front", "back"])) if side is None else side
        d = normalize(draw(units) + (-1.2 if facing == "front" else 1.2) * n)  # |D.n| > 0.09: never parallel
        distance = draw(st.floats(0.05, 20)) * (np.linalg.norm(b - a) if small else 1.0)
        o = p - distance * d if kind != "behind" else p + distance * d
        cases.append((o, d, a, b, c))
    return rows(*cases)


# --------------------------------------------------------------------------- checks


@CHECKS.add("triangle.hits", "intersect_triangle: t, u, v of rays that hit the triangle",
            "intersect_triangle", 3)
def triangle_hits(hw, ctx):
    check_rows(hw, *rows(([0.25, 0.5, 2.0], [0, 0, -1], [0, 0, 0], [1, 0, 0], [0, 1, 0]),
                         ([1.0, 2.0, 3.0], [-1, -1, -1], [0, 0, 2], [2, 0, 0], [0, 2, 0])))

    @ctx.given(aimed_rays("inside", side="front"))
    def prop(case):
        check_rows(hw, *case)

    prop()


@CHECKS.add("triangle.misses", "intersect_triangle: misses and hits behind: inf, never NaN",
            "intersect_triangle", 2)
def triangle_misses(hw, ctx):
    check_rows(hw, *rows(([2.0, 2.0, 1.0], [0, 0, -1], [0, 0, 0], [1, 0, 0], [0, 1, 0]),
                         ([0.25, 0.25, 1.0], [0, 0, 1], [0, 0, 0], [1, 0, 0], [0, 1, 0]),
                         ([0.6, 0.6, 1.0], [0, 0, -1], [0, 0, 0], [1, 0, 0], [0, 1, 0])))

    @ctx.given(st.one_of(aimed_rays("outside"), aimed_rays("behind")))
    def prop(case):
        check_rows(hw, *case)

    prop()


def edge_cases():
    """Rays along an axis through the edges and corners of squares split along a diagonal.

    The corners are multiples of a power of two and the rays run along an axis, so that the
    arithmetic of Moller-Trumbore is exact: on the shared diagonal ``u + v`` is exactly 1
    in one triangle and ``u`` or ``v`` exactly 0 in the other, and a ray there must hit both
    (inclusive tests); a ray through any corner must hit every triangle that has it. Each
    ray starts 3 units from the square, so ``t = 3`` exactly.
    """
    cases = []
    targets = [(0.5, 0.5), (0.25, 0.75), (0.75, 0.25), (0.5, 0), (0, 0.5), (1, 0.5), (0, 0), (1, 0), (0, 1), (1, 1)]
    for size in (1.0, 0.25, 4.0):
        for axis in range(3):
            i, j = (axis + 1) % 3, (axis + 2) % 3

            def at(x, y, h=0.0):
                p = np.zeros(3)
                p[i], p[j], p[axis] = x * size, y * size, h
                return p

            lower = (at(0, 0), at(1, 0), at(0, 1))  # x + y <= 1
            upper = (at(1, 0), at(1, 1), at(0, 1))  # x + y >= 1
            for x, y in targets:
                for height in (3.0, -3.0):  # from the front and from the back
                    d = -np.sign(height) * np.eye(3)[axis]
                    for corners, inside in ((lower, x + y <= 1), (upper, x + y >= 1)):
                        if inside:
                            cases.append((at(x, y, height), d, *corners))
    return rows(*cases)


@CHECKS.add("triangle.edges", "intersect_triangle: edges and corners hit (watertight meshes)",
            "intersect_triangle", 2)
def triangle_edges(hw, ctx):
    o, d, a, b, c = edge_cases()
    t, u, v = (np.asarray(x, dtype=np.float64) for x in hw.intersect_triangle(o, d, a, b, c))
    for i in range(len(o)):
        if not t[i] == 3.0:
            te, ue, ve, _ = exact_hit(o[i], d[i], a[i], b[i], c[i])
            fail(f"a ray through the edge or corner of a triangle (u = {fmt(ue)}, v = {fmt(ve)}, 1 - u - v = "
                 f"{fmt(1 - ue - ve)}, exactly) got t = {fmt(t[i])}, expected t = {fmt(te)}, for "
                 f"{where_text(o[i], d[i], a[i], b[i], c[i])}. Edges and corners belong to the triangle: test "
                 "u >= 0, v >= 0, u + v <= 1, not u > 0 (a ray through the edge two triangles of a mesh share "
                 "would slip through both)",
                 call_text("intersect_triangle", tuple(x[i:i + 1] for x in (o, d, a, b, c)), None, ARGS))

    @ctx.given(aimed_rays("inside"))
    def near_edges(case):  # aimed just inside the edge V0 V1 instead: v = 1e-5, well clear of rounding
        _, d, a, b, c = case
        target = (1 - 0.3 - 1e-5) * a + 0.3 * b + 1e-5 * c
        check_rows(hw, target - 5 * d, d, a, b, c)

    near_edges()


@CHECKS.add("triangle.back_faces", "intersect_triangle: back faces (det < 0) are hit, not culled",
            "intersect_triangle", 2)
def triangle_back_faces(hw, ctx):
    check_rows(hw, *rows(([0.25, 0.5, -3.0], [0, 0, 1], [0, 0, 0], [1, 0, 0], [0, 1, 0])))

    @ctx.given(aimed_rays("inside", side="back"))
    def prop(case):
        check_rows(hw, *case)

    prop()


def parallel_cases():
    """Rays parallel to the plane (above it, and in it across the triangle), degenerate triangles."""
    tri = ([0, 0, 0], [1, 0, 0], [0, 1, 0])
    return rows(([0.2, 0.2, 1.0], [1, 0, 0], *tri), ([-1.0, 0.2, 0.0], [1, 0, 0], *tri),
                ([0.2, -1.0, 0.0], [0, 1, 0], *tri), ([-1.0, -1.0, 0.0], [1, 1, 0], *tri),
                ([0.3, 0.3, 2.0], [0, 0, -1], [0, 0, 0], [1, 1, 0], [2, 2, 0]),   # corners on a line
                ([0.0, 0.0, 2.0], [0, 0, -1], [0, 0, 0], [0, 0, 0], [1, 0, 0]),   # two corners the same
                ([0.0, 0.0, 2.0], [0, 0, -1], [0, 0, 0], [0, 0, 0], [0, 0, 0]))   # a point


@CHECKS.add("triangle.parallel", "intersect_triangle: parallel rays, degenerate, tiny triangles",
            "intersect_triangle", 2)
def triangle_parallel(hw, ctx):
    o, d, a, b, c = parallel_cases()
    t = np.asarray(hw.intersect_triangle(o, d, a, b, c)[0], dtype=np.float64)
    labels = ["a ray parallel to the triangle, above it", "a ray in the triangle's plane, across it",
              "a ray in the triangle's plane, across it", "a ray in the triangle's plane, across it",
              "a degenerate triangle (its corners on a line)", "a degenerate triangle (two corners the same)",
              "a degenerate triangle (a point)"]
    for i, label in enumerate(labels):
        if not t[i] == math.inf:
            fail(f"{label} must give t = inf (det = 0: no single hit point), never NaN; got {fmt(t[i])} for "
                 f"{where_text(o[i], d[i], a[i], b[i], c[i])}. Divide only where det != 0 "
                 "(np.where(det != 0, det, 1)) and return inf wherever the hit tests fail",
                 call_text("intersect_triangle", tuple(x[i:i + 1] for x in (o, d, a, b, c)), None, ARGS))
    # small triangles (a fine mesh: det ~ |E1| |E2| is tiny) and rays at a grazing angle are hits
    grazing = normalize(np.array([1.0, 0.0, -1e-3]))
    check_rows(hw, *rows(([0.25e-4, 0.5e-4, 1.0], [0, 0, -1], [0, 0, 0], [1e-4, 0, 0], [0, 1e-4, 0]),
                         ([2.5e-7, 5e-7, 1.0], [0, 0, -1], [0, 0, 0], [1e-6, 0, 0], [0, 1e-6, 0]),
                         ([0.3 - 100 * grazing[0], 0.3, -100 * grazing[2]], grazing, [0, 0, 0], [1, 0, 0], [0, 1, 0])))

    @ctx.given(aimed_rays("inside", small=True))
    def prop(case):
        check_rows(hw, *case)

    prop()


@CHECKS.add("triangle.batch", "intersect_triangle: 500 rays, each with its own triangle",
            "intersect_triangle", 2)
def triangle_batch(hw, ctx):
    rng = np.random.default_rng(6)
    n = 500
    a = rng.uniform(-3, 3, (n, 3))
    b, c = a + rng.normal(size=(n, 3)), a + rng.normal(size=(n, 3))
    w = rng.uniform(-0.3, 1.0, (n, 2))  # about half the rays aimed inside their triangle
    target = (1 - w[:, :1] - w[:, 1:]) * a + w[:, :1] * b + w[:, 1:] * c
    d = normalize(rng.normal(size=(n, 3)))
    o = target - rng.uniform(-1, 8, (n, 1)) * d  # some triangles behind the origin
    check_rows(hw, o, d, a, b, c)


@CHECKS.add("vectorized", "intersect_triangle works on a batch of rays at once", "intersect_triangle", 1)
def vectorized(hw, ctx):
    rng = np.random.default_rng(3)
    o = rng.normal(size=(8, 3)) * 4
    d = normalize(rng.normal(size=(8, 3)))
    corners = [rng.normal(size=(8, 3)) for _ in range(3)]
    check_batch(hw, ctx, [("intersect_triangle", (o, d, *corners), [(8,), (8,), (8,)])], "rays",
                "np.cross(a, b) crosses row by row, and np.where(condition, a, b) chooses per ray.")


@CHECKS.add("render.triangles", "render: a glass mesh and a matte one over a floor",
            "intersect_triangle", 3, kind="render")
def render_triangles(hw, ctx):
    return compare_render(hw, ctx, "triangles.toml", ("intersect_triangle",), max_depth=4,
                          hint="A glass mesh that looks wrong inside has lost its back faces (the rays inside "
                               "meet only those); hits behind the origin or at the wrong t show surfaces that "
                               "are not there.")
