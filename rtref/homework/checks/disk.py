"""Checks of assignment 5: concentric_disk and disk_points, against rtref and exact statistics.

The concentric map is compared with rtref's on the unit square, its edges, corners and
centre; its output is tested for uniformity over the disk (the distribution of ``r^2`` and
of the angle, Kolmogorov-Smirnov). ``disk_points`` must put its points on the disk in
space, uniformly, for every orientation of the normal, and keep the distances of the
concentric map (an orthonormal frame). A render of a disk light seen through a lens uses
the student's map for both.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import strategies as st

from rtref import samplers as ref
from rtref.homework.checks import CheckList, call_text, fail, fmt
from rtref.homework.checks.render import compare_render
from rtref.util.vecmath import normalize

CHECKS = CheckList()

square = st.floats(0, 1)
special = st.sampled_from([0.0, 0.25, 0.5, 0.75, 1.0])
coords = st.one_of(special, square)
AXES = [np.array(v, dtype=float) for v in [(0, 0, 1), (0, 0, -1), (1, 0, 0), (0, 1, 0), (0, -1, 0)]]
units = st.one_of(st.sampled_from(AXES),
                  st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1)).map(np.array)
                  .filter(lambda v: np.linalg.norm(v) > 0.1).map(normalize))


def call_disk(hw, u):
    out = np.asarray(hw.concentric_disk(u), dtype=np.float64)
    if out.shape != u.shape:
        fail(f"concentric_disk returned shape {out.shape} for points of shape {u.shape}",
             call_text("concentric_disk", (u,), None, ["u"]))
    return out


@CHECKS.add("concentric.map", "concentric_disk: Shirley and Chiu's map (edges, centre too)",
            "concentric_disk", 3)
def concentric_map(hw, ctx):
    @ctx.given(st.lists(st.tuples(coords, coords), min_size=1, max_size=8))
    def prop(points):
        u = np.array(points, dtype=np.float64)
        got = call_disk(hw, u)
        expected = ref.concentric_disk(u)
        wrong = ~np.all(np.abs(got - expected) <= 1e-12, axis=1)
        if wrong.any():
            i = int(np.flatnonzero(wrong)[0])
            r_got, r_ref = float(np.hypot(*got[i])), float(np.hypot(*expected[i]))
            hint = ""
            if not np.all(np.isfinite(got[i])):
                hint = ": guard the divisions b / a and a / b (at the centre a = b = 0 the point is (0, 0))"
            elif abs(r_got - r_ref) > 1e-9 and abs(r_got - math.sqrt(u[i, 0])) < 1e-9:
                hint = (": this looks like the polar map (sqrt(u1), 2 pi u2), which is uniform too but squeezes "
                        "strata into thin slivers; the concentric map takes r and phi from the square's rings")
            elif abs(r_got - r_ref) <= 1e-9:
                hint = ": the radius is right, the angle is not (phi = (pi/4) b/a where |a| > |b|, else pi/2 - (pi/4) a/b)"
            fail(f"concentric_disk maps u = {fmt(u[i])} to {fmt(got[i])}; the concentric map gives "
                 f"{fmt(expected[i])}{hint}", call_text("concentric_disk", (u[i:i + 1],), None, ["u"]))

    prop()


@CHECKS.add("concentric.uniform", "concentric_disk: uniform over the disk (r^2 and angle)",
            "concentric_disk", 2)
def concentric_uniform(hw, ctx):
    from scipy import stats

    u = np.random.default_rng(11).random((20000, 2))
    p = call_disk(hw, u)
    r2 = p[:, 0] ** 2 + p[:, 1] ** 2
    if (r2 > 1 + 1e-12).any():
        i = int(np.argmax(r2))
        fail(f"concentric_disk maps u = {fmt(u[i])} to {fmt(p[i])}, outside the unit disk",
             call_text("concentric_disk", (u[i:i + 1],), None, ["u"]))
    for name, values, law in (("r^2", r2, "uniform on [0, 1]"),
                              ("the angle", (np.arctan2(p[:, 1], p[:, 0]) / (2 * math.pi)) % 1, "uniform")):
        result = stats.kstest(values, "uniform")
        if result.pvalue < 1e-4:
            fail(f"for points uniform over the disk, {name} is {law}; over 20000 uniform u yours is not "
                 f"(Kolmogorov-Smirnov D = {result.statistic:.3f}, p = {result.pvalue:.2g})"
                 + (": the radius must grow like sqrt, not linearly, for equal areas" if name == "r^2" else ""),
                 "concentric_disk(u) for 20000 points u from np.random.default_rng(11)")


def own_map(hw, u):
    """The student's concentric map of ``u`` where it works, else rtref's: disk_points is graded on its own."""
    try:
        xy = np.asarray(hw.raw("concentric_disk")(u.copy()), dtype=np.float64)
        if xy.shape == u.shape and np.all(np.isfinite(xy)):
            return xy
    except Exception:
        pass
    return ref.concentric_disk(u)


def call_points(hw, c, n, radius, u):
    out = np.asarray(hw.disk_points(c, n, radius, u), dtype=np.float64)
    if out.shape != (len(u), 3):
        fail(f"disk_points returned shape {out.shape} for {len(u)} points, expected {(len(u), 3)}",
             call_text("disk_points", (c, n, radius, u[:2]), None, ["center", "normal", "radius", "u"]))
    return out


@CHECKS.add("disk_points.on_disk", "disk_points: on the disk, in its plane, for every normal",
            "disk_points", 2)
def disk_on_disk(hw, ctx):
    @ctx.given(units, st.floats(0.05, 5), st.sampled_from([np.zeros(3), np.array([1.0, -2.0, 0.5])]),
               max_examples=max(10, ctx.max_examples // 2))
    def prop(n, radius, c):
        u = np.random.default_rng(2).random((200, 2))
        p = call_points(hw, c, n, radius, u)
        example = call_text("disk_points", (c, n, radius), None, ["center", "normal", "radius"]) + " for 200 random u"
        if not np.all(np.isfinite(p)):
            fail(f"disk_points gave non-finite points for the normal {fmt(n)}: build e1, e2 so that every unit "
                 "normal works (pick the axis least aligned with n)", example)
        height = (p - c) @ n
        if np.abs(height).max() > 1e-9 * (1 + radius):
            fail(f"the points are off the plane of the disk (P - C).n = 0 by up to {np.abs(height).max():.3g} for "
                 f"the normal {fmt(n)}: e1 and e2 must be perpendicular to n", example)
        dist = np.linalg.norm(p - c, axis=1)
        expected = radius * np.linalg.norm(own_map(hw, u), axis=1)
        if np.abs(dist - expected).max() > 1e-9 * (1 + radius):
            i = int(np.argmax(np.abs(dist - expected)))
            fail(f"the point for u = {fmt(u[i])} is {fmt(dist[i])} from the centre, expected R |concentric_disk(u)| = "
                 f"{fmt(expected[i])}: e1 and e2 must be unit vectors, and the disk of radius R", example)

    prop()


@CHECKS.add("disk_points.frame", "disk_points: an orthonormal frame, uniform over the disk",
            "disk_points", 1)
def disk_frame(hw, ctx):
    from scipy import stats

    rng = np.random.default_rng(4)
    for n in [np.array([0.0, 0.0, 1.0]), np.array([0.0, 0.0, -1.0]), normalize(np.array([1.0, 2.0, -0.5]))]:
        u = rng.random((4000, 2))
        p = call_points(hw, np.zeros(3), n, 1.0, u)
        xy = own_map(hw, u)
        i, j = rng.integers(0, 4000, 300), rng.integers(0, 4000, 300)
        example = call_text("disk_points", (np.zeros(3), n, 1.0), None, ["center", "normal", "radius"])
        if not np.allclose(np.linalg.norm(p[i] - p[j], axis=1), np.linalg.norm(xy[i] - xy[j], axis=1), atol=1e-9):
            fail(f"for the normal {fmt(n)} the distances between points differ from those of the concentric map: "
                 "e1 and e2 must be orthogonal unit vectors", example)
        r2 = np.sum(p * p, axis=1)
        result = stats.kstest(r2, "uniform")
        if result.pvalue < 1e-4:
            fail(f"for the normal {fmt(n)} the points are not uniform over the disk (r^2 is not uniform: "
                 f"Kolmogorov-Smirnov p = {result.pvalue:.2g})", example)


@CHECKS.add("render.soft_focus", "render: soft shadows of a disk light, through a lens",
            "concentric_disk", 2, kind="render")
def render_soft_focus(hw, ctx):
    return compare_render(hw, ctx, "soft_focus.toml", ("concentric_disk",), spp=16, psnr_min=27.0,
                          ssim_min=0.95, max_error=None,
                          hint="The lens and the light are sampled with your map: holes or clumps in the map "
                               "show as noise, blur of the wrong size or shadows of the wrong shape.")
