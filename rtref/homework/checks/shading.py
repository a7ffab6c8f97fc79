"""Checks of assignment 3: phong and shadow_origin, against the Phong terms and ray offsets of rtref.

``phong`` is compared with the tracer's Phong terms on normals, lights and viewers in
every direction, exponents from 0 to 1000 and lights behind the surface. ``shadow_origin``
is checked the way shadow acne happens: hit points are computed by intersecting rays with
spheres and planes (small, unit and large, near and far from the origin, in float64 and
float32) exactly as the tracer does, and the shadow rays from the moved origins must not
find the surface they start on.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import strategies as st

from rtref.homework.checks import CheckList, call_text, check_batch, fail, fmt
from rtref.homework.checks.render import compare_render
from rtref.homework.reference_functions import reference_phong
from rtref.scene import Plane, Sphere
from rtref.shapes import Planes, Spheres
from rtref.util.vecmath import dot, normalize, orthonormal_basis

CHECKS = CheckList()

PHONG_ARGS = ["normal", "to_light", "to_eye", "diffuse_color", "specular", "shininess"]
units = (st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1)).map(np.array)
         .filter(lambda v: np.linalg.norm(v) > 0.1).map(normalize))
exponents = st.one_of(st.sampled_from([0.0, 1.0, 2.0, 10.0, 50.0, 300.0, 1000.0]), st.floats(0, 200))


@st.composite
def phong_batches(draw, lit=None, specular=True):
    """Rows (N, L, V, kd C, ks, n); ``lit``: force N.L > 0 (True) or <= 0 (False)."""
    rows = []
    for _ in range(draw(st.integers(1, 5))):
        N = draw(units)
        if lit is None:
            L = draw(units)
        else:
            u, v = orthonormal_basis(N)
            cos = draw(st.floats(0.05, 1)) if lit else -draw(st.floats(1e-3, 1))
            phi = draw(st.floats(0, 2 * math.pi))
            sin = math.sqrt(max(0.0, 1 - cos * cos))
            L = cos * N + sin * (math.cos(phi) * u + math.sin(phi) * v)
        if draw(st.booleans()):  # a viewer near the mirror direction, where the highlight is
            R = 2 * float(N @ L) * N - L
            V = normalize(R + 0.2 * draw(units))
        else:
            V = draw(units)
        kd = np.array([draw(st.floats(0, 1)) for _ in range(3)])
        ks = draw(st.floats(0, 1)) if specular else 0.0
        rows.append((N, L, V, kd, ks, draw(exponents)))
    return tuple(np.array(x, dtype=np.float64) for x in zip(*rows))


def phong_hint(N, L, V, kdC, ks, n, got) -> str:
    """Which classic mistake ``got`` looks like, if any."""
    nl = float(N @ L)
    if nl <= 0:
        return (f"the light is behind the surface (N.L = {fmt(nl)} <= 0): both terms must be 0, "
                "the specular one too")

    def power(x):
        return 1.0 if n == 0 else max(0.0, x) ** n

    R = 2 * nl * N - L
    diffuse = kdC * nl
    variants = {
        "this is Blinn-Phong's half vector (N.H)^n with H = normalize(L + V); the assignment asks for "
        "Phong's (R.V)^n with R = 2 (N.L) N - L": diffuse + ks * power(float(N @ normalize(L + V))),
        "R points the wrong way: R = 2 (N.L) N - L is the mirror of L about N, away from the surface":
            diffuse + ks * power(float(-R @ V)),
        "the highlight is white: add ks (R.V)^n to each channel, do not multiply it by the colour":
            diffuse + ks * power(float(R @ V)) * kdC,
        "the specular term is missing": diffuse,
        "the diffuse term is kd C max(0, N.L)": ks * power(float(R @ V)) + kdC,
    }
    for text, value in variants.items():
        if np.allclose(got, value, atol=1e-9):
            return text
    if not np.all(np.isfinite(got)):
        return "clamp R.V at 0 before raising it to the power n (a negative number to a fractional power is NaN)"
    return ""


def check_phong_batch(hw, batch):
    N, L, V, kdC, ks, n = batch
    got = np.asarray(hw.phong(N, L, V, kdC, ks, n), dtype=np.float64)
    if got.shape != N.shape:
        fail(f"phong returned shape {got.shape} for {len(N)} points, expected {N.shape}")
    expected = reference_phong(N, L, V, kdC, ks, n)
    bad = ~np.all(np.abs(got - expected) <= 1e-9 * (1 + np.abs(expected)), axis=1)
    idx = np.flatnonzero(bad)
    if len(idx):
        i = int(idx[0])
        R = 2 * float(N[i] @ L[i]) * N[i] - L[i]
        hint = phong_hint(N[i], L[i], V[i], kdC[i], ks[i], n[i], got[i])
        fail(f"phong gave {fmt(got[i])} for N = {fmt(N[i])}, L = {fmt(L[i])}, V = {fmt(V[i])}, kd C = {fmt(kdC[i])}, "
             f"ks = {fmt(ks[i])}, n = {fmt(n[i])} (N.L = {fmt(float(N[i] @ L[i]), 6)}, R.V = {fmt(float(R @ V[i]), 6)}); "
             f"expected {fmt(expected[i])}" + (f": {hint}" if hint else ""),
             call_text("phong", tuple(a[i:i + 1] for a in batch), None, PHONG_ARGS))


@CHECKS.add("phong.diffuse", "phong: the diffuse term kd C max(0, N.L)", "phong", 2)
def phong_diffuse(hw, ctx):
    @ctx.given(phong_batches(lit=True, specular=False))
    def prop(batch):
        check_phong_batch(hw, batch)

    prop()


@CHECKS.add("phong.specular", "phong: the highlight ks max(0, R.V)^n with R = 2 (N.L) N - L", "phong", 3)
def phong_specular(hw, ctx):
    check_phong_batch(hw, (np.array([[0.0, 0.0, 1.0]]), np.array([[0.0, 0.0, 1.0]]),
                           np.array([[math.sqrt(0.5), 0.0, math.sqrt(0.5)]]), np.array([[0.5, 0.25, 0.0]]),
                           np.array([0.5]), np.array([2.0])))

    @ctx.given(phong_batches(lit=True))
    def prop(batch):
        check_phong_batch(hw, batch)

    prop()


@CHECKS.add("phong.behind", "phong: nothing from a light behind the surface, no NaN", "phong", 1)
def phong_behind(hw, ctx):
    z, x = np.array([[0.0, 0.0, 1.0]]), np.array([[1.0, 0.0, 0.0]])
    check_phong_batch(hw, (z, x, z, np.ones((1, 3)), np.ones(1), np.array([3.5])))  # N.L = 0 exactly

    @ctx.given(phong_batches(lit=False))
    def prop(batch):
        check_phong_batch(hw, batch)

    prop()


# --------------------------------------------------------------------------- shadow rays


@st.composite
def surface_points(draw):
    """Hit points on one sphere or plane, computed as the tracer computes them, and light directions.

    Returns (kind, shape, points P, normals N, directions L, dtype, size).
    """
    dtype = draw(st.sampled_from([np.float64, np.float32]))
    kind = draw(st.sampled_from(["sphere", "plane"]))
    size = draw(st.sampled_from([0.01, 1.0, 100.0]))
    away = draw(st.sampled_from([0.0, 10.0, 100.0])) * size
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    center = normalize(rng.normal(size=3)) * away
    m = 64
    if kind == "sphere":
        shape = Spheres([Sphere(tuple(center), size, "m")], dtype)
        eye = center + normalize(rng.normal(size=3)) * 5 * size
        aim = center + rng.uniform(-0.7, 0.7, size=(m, 3)) * size
    else:
        n = normalize(rng.normal(size=3))
        shape = Planes([Plane(tuple(center), tuple(n), "m")], dtype)
        u, v = orthonormal_basis(n)
        eye = center + 3 * size * n + size * rng.uniform(-1, 1) * u
        aim = center + size * (rng.uniform(-3, 3, size=(m, 1)) * u + rng.uniform(-3, 3, size=(m, 1)) * v)
    o = np.broadcast_to(eye, aim.shape).astype(dtype)
    d = normalize(aim - eye).astype(dtype)
    t = next(shape.distances(o, d))
    hit = np.isfinite(t)
    point, ng, _ = shape.surface((o + t[:, None] * d)[hit], np.zeros(int(hit.sum()), dtype=np.intp))
    normal = np.where((dot(d[hit], ng) > 0)[:, None], -ng, ng).astype(dtype)
    light = normalize(normal + 0.9 * normalize(rng.normal(size=normal.shape))).astype(dtype)
    keep = dot(normal, light) > 0.05
    return kind, shape, point[keep], normal[keep], light[keep], np.dtype(dtype), size


def shadow_origins(hw, point, normal):
    out = np.asarray(hw.shadow_origin(point, normal))
    if out.shape != point.shape:
        fail(f"shadow_origin returned shape {out.shape} for {len(point)} points, expected {point.shape}")
    return out


@CHECKS.add("shadow.acne", "shadow_origin: no shadow acne (rays miss their own surface)",
            "shadow_origin", 3)
def shadow_acne(hw, ctx):
    @ctx.given(surface_points())
    def prop(case):
        kind, shape, point, normal, light, dtype, size = case
        if not len(point):
            return
        origin = shadow_origins(hw, point, normal).astype(dtype)
        again = next(shape.crossings(origin, light, np.full(len(point), np.inf, dtype)))
        if again.any():
            i = int(np.flatnonzero(again)[0])
            t = float(next(shape.distances(origin[i:i + 1], light[i:i + 1]))[0])
            what = f"a sphere of radius {fmt(size)}" if kind == "sphere" else "a plane"
            fail(f"{int(again.sum())} of {len(point)} shadow rays from points on {what} ({dtype} coordinates up to "
                 f"{fmt(float(np.abs(point).max()), 3)}) hit the surface they start on, at t = {fmt(t, 3)}: shadow acne, "
                 f"dark speckles on the lit side. For P = {fmt(point[i])}, N = {fmt(normal[i])} your origin is "
                 f"{fmt(origin[i])}. A computed hit point lies off its surface by its rounding error: move the origin "
                 f"along N by eps_rel (1 + max_i |P_i|), eps_rel = 64 machine epsilons of the dtype.",
                 call_text("shadow_origin", (point[i:i + 1], normal[i:i + 1]), None, ["point", "normal"])
                 + f" ({dtype})")

    prop()


@CHECKS.add("shadow.offset", "shadow_origin: towards N, by far less than the object's size",
            "shadow_origin", 2)
def shadow_offset(hw, ctx):
    @ctx.given(surface_points())
    def prop(case):
        kind, shape, point, normal, light, dtype, size = case
        if not len(point):
            return
        origin = shadow_origins(hw, point, normal)
        if origin.dtype != dtype:
            fail(f"shadow_origin returned {origin.dtype} for {dtype} points: keep the dtype of the point "
                 "(np.finfo(point.dtype).eps gives its machine epsilon)",
                 call_text("shadow_origin", (point[:1], normal[:1]), None, ["point", "normal"]) + f" ({dtype})")
        moved = origin.astype(np.float64) - point.astype(np.float64)
        along = dot(moved, normal.astype(np.float64))
        length = np.linalg.norm(moved, axis=1)
        i = next((int(j) for j in np.flatnonzero(~(along > 0))), None)
        if i is not None:
            fail(f"shadow_origin moved P = {fmt(point[i])} by {fmt(moved[i], 3)}, not towards N = {fmt(normal[i])}: "
                 "the shadow ray leaves on the side of N, so move the origin to that side "
                 + ("(it was not moved at all)" if length[i] == 0 else ""),
                 call_text("shadow_origin", (point[i:i + 1], normal[i:i + 1]), None, ["point", "normal"]) + f" ({dtype})")
        j = next((int(j) for j in np.flatnonzero(length > 0.01 * size)), None)
        if j is not None:
            fail(f"shadow_origin moved P = {fmt(point[j])} by {fmt(float(length[j]), 3)}, more than 1% of the size "
                 f"of the object it lies on ({fmt(size)}): shadows of small objects and contact shadows get lost. "
                 "A fixed offset such as 1e-3 does not scale; use eps_rel (1 + max_i |P_i|).",
                 call_text("shadow_origin", (point[j:j + 1], normal[j:j + 1]), None, ["point", "normal"]) + f" ({dtype})")

    prop()


@CHECKS.add("vectorized", "both functions work on a batch of points at once", ("phong", "shadow_origin"), 1)
def vectorized(hw, ctx):
    rng = ctx.rng()  # fresh on each run
    N = normalize(rng.normal(size=(8, 3)))
    calls = [("phong", (N, normalize(rng.normal(size=(8, 3))), normalize(rng.normal(size=(8, 3))),
                        rng.random((8, 3)), rng.random(8), np.full(8, 20.0)), [(8, 3)]),
             ("shadow_origin", (rng.normal(size=(8, 3)), N), [(8, 3)])]
    check_batch(hw, ctx, calls, "points", "x[:, None] turns per-point numbers into a column.")


@CHECKS.add("render.shadows", "render: matte and shiny balls on a floor, shadows, highlights",
            ("phong", "shadow_origin"), 3, kind="render")
def render_shadows(hw, ctx):
    return compare_render(hw, ctx, "shadows.toml", ("phong", "shadow_origin"), size=(48, 36),
                          hint="Dark speckles on lit surfaces are shadow acne; a misplaced highlight is a wrong R.")
