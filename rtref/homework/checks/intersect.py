"""Checks of assignment 2: intersect_sphere and intersect_plane, against rtref.shapes.

Rays start outside, inside and on the far side of the shapes, hit them straight on, at
grazing angles and tangentially, miss them by a little and by a lot; the spheres include a
far one and a small one, where the textbook discriminant loses its accuracy.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import strategies as st

from rtref.homework.checks import CheckList, call_text, check_batch, fail, fmt
from rtref.homework.checks.render import compare_render
from rtref.util.vecmath import normalize, orthonormal_basis

CHECKS = CheckList()

SPHERE_ARGS = ["origin", "direction", "center", "radius"]
PLANE_ARGS = ["origin", "direction", "point", "normal"]

coords = st.floats(-5, 5)
points = st.tuples(coords, coords, coords).map(lambda v: np.array(v, dtype=np.float64))
units = (st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1)).map(np.array)
         .filter(lambda v: np.linalg.norm(v) > 0.1).map(normalize))


def sphere_roots(o, d, c, r):
    """The two roots (near, far) of ``|o + t d - c| = r`` and the squared half chord, in float64."""
    f = o - c
    b = float(f @ d)
    h = f - b * d
    delta = r * r - float(h @ h)
    if delta < 0:
        return math.nan, math.nan, delta
    s = math.sqrt(delta)
    return -b - s, -b + s, delta


@st.composite
def sphere_rays(draw):
    """A sphere and a batch of rays at it: from outside, inside, behind it; hits, misses, near-tangents."""
    c = draw(points)
    r = draw(st.floats(0.2, 3))
    rays = []
    for _ in range(draw(st.integers(1, 5))):
        kind = draw(st.sampled_from(["outside", "outside", "inside", "behind", "miss"]))
        d = draw(units)
        u, v = orthonormal_basis(d)
        if kind == "inside":
            o = c + draw(st.floats(0, 0.95)) * r * draw(units)
        else:
            offset = draw(st.floats(0, 0.98 if kind != "miss" else 3)) * r
            if kind == "miss":
                offset = r * draw(st.floats(1.02, 3))
            phi = draw(st.floats(0, 2 * math.pi))
            lateral = offset * (math.cos(phi) * u + math.sin(phi) * v)
            distance = draw(st.floats(1.05, 20)) * r
            o = c + lateral - distance * d if kind != "behind" else c + lateral + distance * d
        rays.append((o, d))
    o, d = (np.array(x) for x in zip(*rays))
    return o, d, c, r


def sphere_message(o, d, c, r, t):
    """What is wrong with the ``t`` a ray got from a sphere (None if nothing)."""
    near, far, delta = sphere_roots(o, d, c, r)
    where = (f"origin = {fmt(o)}, direction = {fmt(d)}, a sphere of radius {fmt(r)} at {fmt(c)}")
    if math.isnan(t):
        return f"t is NaN for {where}: return inf on a miss, never NaN (a NaN can win the nearest-hit choice)"
    if delta < -1e-9 * r * r or (delta >= 0 and far < 0):
        if t != math.inf:
            why = "misses the sphere" if delta < 0 else "has the sphere behind its origin (both roots are negative)"
            return f"the ray {why}, so t must be inf; got t = {fmt(t)} for {where}"
        return None
    if delta <= 1e-9 * r * r:
        return None  # tangent within rounding: a hit or a miss are both fine
    expected = near if near > 0 else far
    if abs(near) < 1e-9 * (1 + r) or abs(far) < 1e-9 * (1 + r):
        return None  # the origin is on the surface
    tol = 1e-7 * (1 + abs(expected))
    if abs(t - expected) <= tol:
        return None
    if near > 0 and abs(t - far) <= tol:
        return (f"intersect_sphere returned the far root t = {fmt(t)} for {where}, but the ray first meets "
                f"the sphere at t = {fmt(expected)}: return the smaller root that is > 0")
    if near < 0 < far and abs(t - near) <= tol:
        return (f"intersect_sphere returned t = {fmt(t)} < 0 for {where}: the origin is inside the sphere, "
                f"so the hit in front of it is the far root t = {fmt(far)} (only t > 0 counts)")
    if t == math.inf:
        return f"intersect_sphere missed (t = inf) for {where}, but the ray hits it at t = {fmt(expected)}"
    return f"intersect_sphere returned t = {fmt(t)} for {where}; expected t = {fmt(expected)}"


def check_sphere_batch(hw, o, d, c, r):
    t = np.asarray(hw.intersect_sphere(o, d, c, r), dtype=np.float64)
    for i in range(len(o)):
        message = sphere_message(o[i], d[i], c, r, float(t[i]))
        if message:
            fail(message, call_text("intersect_sphere", (o[i:i + 1], d[i:i + 1], c, r), None, SPHERE_ARGS))


@CHECKS.add("sphere.first_hit", "intersect_sphere: first hit t > 0 (near root; far root inside)",
            "intersect_sphere", 3)
def sphere_first_hit(hw, ctx):
    check_sphere_batch(hw, np.array([[0.0, 0.0, 5.0], [0.0, 0.0, 0.0]]), np.array([[0.0, 0.0, -1.0]] * 2),
                       np.zeros(3), 1.0)

    @ctx.given(sphere_rays())
    def prop(case):
        check_sphere_batch(hw, *case)

    prop()


@CHECKS.add("sphere.misses", "intersect_sphere: misses, tangents, behind: inf, never NaN",
            "intersect_sphere", 2)
def sphere_misses(hw, ctx):
    o = np.array([[0, 3, 5], [0, 0, 5], [1, 0, 5], [0, 0, -5], [0, 0, 5]], dtype=np.float64)
    d = np.array([[0, 0, -1], [0, 0, 1], [0, 0, -1], [0, 0, -1], [1, 0, 0]], dtype=np.float64)
    t = np.asarray(hw.intersect_sphere(o, d, np.zeros(3), 1.0), dtype=np.float64)
    labels = ["a ray passing beside the sphere", "a ray with the sphere behind it",
              "a tangent ray", "a ray with the sphere behind it", "a ray passing beside the sphere"]
    for i, label in enumerate(labels):
        if np.isnan(t[i]) or (i != 2 and t[i] != np.inf):
            fail(f"{label} (origin {fmt(o[i])}, direction {fmt(d[i])}, unit sphere at the origin) must give "
                 f"t = inf{' or the tangent point' if i == 2 else ''}, never NaN; got {fmt(t[i])}",
                 call_text("intersect_sphere", (o[i:i + 1], d[i:i + 1], np.zeros(3), 1.0), None, SPHERE_ARGS))


@CHECKS.add("sphere.stable", "intersect_sphere: far and small spheres stay accurate",
            "intersect_sphere", 2)
def sphere_stable(hw, ctx):
    cases = [  # (distance, radius, lateral offset in radii)
        (1e8, 1.0, 0.0), (1e8, 1.0, 0.5), (1e8, 1.0, 0.9), (1e8, 1.0, 1.2),
        (1e4, 1e-4, 0.5), (1e4, 1e-4, 0.8), (1e4, 1e-4, 1.3), (3e5, 0.5, 0.7),
    ]
    for distance, r, lateral in cases:
        o = np.array([[lateral * r, 0.0, distance]])
        d = np.array([[0.0, 0.0, -1.0]])
        t = float(np.asarray(hw.intersect_sphere(o, d, np.zeros(3), r), dtype=np.float64)[0])
        hit = lateral < 1
        expected = distance - math.sqrt(max(0.0, r * r - (lateral * r) ** 2)) if hit else math.inf
        ok = (t == math.inf) if not hit else (math.isfinite(t) and abs(t - expected) <= 1e-6 * r + 4e-16 * distance)
        if not ok:
            fail(f"a sphere of radius {fmt(r)} seen from {fmt(distance)} away, the ray passing {fmt(lateral)} radii "
                 f"from its centre: expected t = {fmt(expected, 17)}, got {fmt(t, 17)}. The textbook "
                 "discriminant b^2 - c subtracts two huge, nearly equal numbers here; use the geometric "
                 "Delta = r^2 - |f - (f.D) D|^2 and the stable roots q = -b - sign(b) sqrt(Delta), c / q.",
                 call_text("intersect_sphere", (o, d, np.zeros(3), r), None, SPHERE_ARGS))


# --------------------------------------------------------------------------- planes


@st.composite
def plane_rays(draw):
    q = draw(points)
    n = draw(units)
    rays = []
    for _ in range(draw(st.integers(1, 5))):
        kind = draw(st.sampled_from(["front", "back", "away", "parallel", "grazing"]))
        u, v = orthonormal_basis(n)
        height = draw(st.floats(0.1, 10)) * (1 if draw(st.booleans()) else -1)
        o = q + height * n + draw(st.floats(-5, 5)) * u + draw(st.floats(-5, 5)) * v
        tangent = normalize(draw(st.floats(-1, 1)) * u + draw(st.floats(-1, 1)) * v + 1e-9 * u)
        toward = -np.sign(height) * n
        if kind in ("front", "back"):
            d = normalize(toward + draw(st.floats(0, 3)) * tangent)
        elif kind == "away":
            d = normalize(-toward + draw(st.floats(0, 3)) * tangent)
        elif kind == "parallel":
            d = tangent
        else:
            d = normalize(toward * 10.0 ** draw(st.floats(-8, -2)) + tangent)
        rays.append((o, d))
    o, d = (np.array(x) for x in zip(*rays))
    return o, d, q, n


def plane_message(o, d, q, n, t):
    where = f"origin = {fmt(o)}, direction = {fmt(d)}, the plane through {fmt(q)} with normal {fmt(n)}"
    if math.isnan(t):
        return f"t is NaN for {where}: map everything that is not a positive number to inf"
    denom = float(d @ n)
    numer = float((q - o) @ n)
    if abs(denom) < 1e-12:
        exact = not np.any(d * n)  # axis-aligned: D.n = 0 whatever the order of the sums
        if exact and t != math.inf:
            return f"the ray is parallel to the plane (D.n = 0), so t must be inf; got {fmt(t)} for {where}"
        return None  # parallel within rounding: a very far hit or a miss are both fine
    expected = numer / denom
    if expected <= 1e-9 * (1 + abs(numer)):
        if t != math.inf and expected < -1e-9:
            return f"the plane is behind the ray's origin (t = {fmt(expected)} < 0), so t must be inf; got {fmt(t)} for {where}"
        return None
    if abs(t - expected) <= 1e-7 * (1 + abs(expected)):
        return None
    if t == math.inf and denom > 0:
        return (f"intersect_plane missed (inf) for {where}, but the ray hits it from below at t = {fmt(expected)}: "
                "a plane is hit from either side, do not require D.n < 0")
    return f"intersect_plane returned t = {fmt(t)} for {where}; expected t = ((Q - O).n) / (D.n) = {fmt(expected)}"


@CHECKS.add("plane.hits", "intersect_plane: t = ((Q - O).n) / (D.n), either side, inf",
            "intersect_plane", 3)
def plane_hits(hw, ctx):
    o = np.array([[0, 2, 0], [0, 2, 0], [0, 2, 0], [0, -2, 0], [0, 0, 0]], dtype=np.float64)
    d = np.array([[0, -1, 0], [0, 1, 0], [1, 0, 0], [0, 1, 0], [1, 0, 0]], dtype=np.float64)
    q, n = np.zeros(3), np.array([0.0, 1.0, 0.0])
    t = np.asarray(hw.intersect_plane(o, d, q, n), dtype=np.float64)
    for i in range(len(o)):
        message = plane_message(o[i], d[i], q, n, float(t[i]))
        if message:
            fail(message, call_text("intersect_plane", (o[i:i + 1], d[i:i + 1], q, n), None, PLANE_ARGS))

    @ctx.given(plane_rays())
    def prop(case):
        o, d, q, n = case
        t = np.asarray(hw.intersect_plane(o, d, q, n), dtype=np.float64)
        for i in range(len(o)):
            message = plane_message(o[i], d[i], q, n, float(t[i]))
            if message:
                fail(message, call_text("intersect_plane", (o[i:i + 1], d[i:i + 1], q, n), None, PLANE_ARGS))

    prop()


@CHECKS.add("vectorized", "both functions work on a batch of rays at once",
            ("intersect_sphere", "intersect_plane"), 1)
def vectorized(hw, ctx):
    rng = ctx.rng()  # fresh on each run
    o = rng.normal(size=(8, 3)) * 4
    d = normalize(rng.normal(size=(8, 3)))
    calls = [("intersect_sphere", (o, d, np.array([0.5, 0.0, 0.0]), 2.0), [(8,)]),
             ("intersect_plane", (o, d, np.zeros(3), np.array([0.0, 1.0, 0.0])), [(8,)])]
    check_batch(hw, ctx, calls, "rays", "np.where(condition, a, b) chooses per ray.")


@CHECKS.add("render.spheres", "render: spheres near and far, a mirror and a glass ball",
            ("intersect_sphere", "intersect_plane"), 3, kind="render")
def render_spheres(hw, ctx):
    return compare_render(hw, ctx, "spheres.toml", ("intersect_sphere", "intersect_plane"), max_depth=3,
                          hint="The far root shows the back of a sphere; a NaN or a negative t leaves holes "
                               "or shows what is behind the camera.")
