"""Checks of assignment 1: reflect, refract, fresnel_dielectric, schlick, against rtref.optics.

The rays come from the regions where implementations go wrong: generic angles, grazing
incidence, within 1e-7 rad of the critical angle, normal incidence; the normal facing
either side; indices of air, water, glass and diamond both ways, and equal. A failure
names the ray and, where it recognises a classic mistake (a flipped sign, ``n1/n2``
swapped, TIR not handled, the wrong cosine in Schlick's formula), says so.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import strategies as st

from rtref import optics as ref
from rtref.homework.checks import CheckFailed, CheckList, StudentError, call_text, check_batch, fail, fmt
from rtref.homework.checks.render import compare_render
from rtref.util.vecmath import cross, dot, norm, normalize, orthonormal_basis

CHECKS = CheckList()

NAMED_INDICES = [(1.0, 1.5), (1.5, 1.0), (1.0, 1.333), (1.333, 1.0), (1.0, 2.417), (2.417, 1.0),
                 (1.5, 1.33), (1.0, 1.0), (1.5, 1.5)]
index_pairs = st.one_of(st.sampled_from(NAMED_INDICES), st.tuples(st.floats(1.0, 2.5), st.floats(1.0, 2.5)))
AXES = [(0.0, 0.0, 1.0), (0.0, 0.0, -1.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)]
unit_normals = st.one_of(
    st.sampled_from(AXES).map(np.array),
    st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1)).map(np.array)
    .filter(lambda v: float(norm(v)) > 0.1).map(normalize))

TOL_T = 1e-6       # refracted directions: absolute, per component
BAND = 1e-10       # |k| below this: the critical angle is within rounding, either answer goes


@st.composite
def incidence(draw, n1, n2):
    """(cos theta_i, sin theta_i) from one of the regions of interest."""
    region = draw(st.sampled_from(["generic", "generic", "grazing", "critical", "normal"]))
    if region == "critical" and n1 > n2:
        theta = math.asin(n2 / n1) + draw(st.floats(-1e-7, 1e-7))
    elif region == "grazing":
        c = 10.0 ** draw(st.floats(-12, -1))
        return c, math.sqrt((1 - c) * (1 + c))
    elif region == "normal":
        theta = draw(st.one_of(st.just(0.0), st.floats(0, 1e-6)))
    else:
        theta = draw(st.floats(0, math.pi / 2))
    return math.cos(theta), math.sin(theta)


@st.composite
def one_ray(draw):
    n1, n2 = draw(index_pairs)
    c, s = draw(incidence(n1, n2))
    m = draw(unit_normals)
    u, v = orthonormal_basis(m)
    phi = draw(st.floats(0, 2 * math.pi))
    d = s * (math.cos(phi) * u + math.sin(phi) * v) - c * m
    n = -m if draw(st.booleans()) else m
    return d, n, n1, n2


@st.composite
def ray_batches(draw, max_size=6):
    rays = draw(st.lists(one_ray(), min_size=1, max_size=max_size))
    d, n, n1, n2 = (np.array(x, dtype=np.float64) for x in zip(*rays))
    return normalize(d), normalize(n), n1, n2


@st.composite
def cosine_batches(draw, pairs=index_pairs, max_size=6):
    rows = []
    for _ in range(draw(st.integers(1, max_size))):
        n1, n2 = draw(pairs)
        c = draw(st.one_of(st.sampled_from([0.0, 1.0]), incidence(n1, n2).map(lambda cs: cs[0])))
        rows.append((min(max(c, 0.0), 1.0), n1, n2))
    return tuple(np.array(x, dtype=np.float64) for x in zip(*rows))


def k_of(cos_i, n1, n2):
    """``k = cos^2 theta_t = 1 - eta^2 (1 - c1^2)``, evaluated as rtref does."""
    eta = np.asarray(n1) / np.asarray(n2)
    return (1 - eta) * (1 + eta) + (eta * np.asarray(cos_i)) ** 2


def angle(c) -> str:
    return f"{math.degrees(math.acos(min(1.0, max(0.0, float(c))))):.6g} degrees"


def ray_text(d, n, n1, n2) -> str:
    return (f"d = {fmt(d)}, n = {fmt(n)}, n1 = {fmt(n1)}, n2 = {fmt(n2)} "
            f"(theta_i = {angle(abs(float(d @ n)))})")


def rotation(rng) -> np.ndarray:
    """A random rotation matrix (the Q of a Gaussian matrix's QR, with det = +1)."""
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


def first(mask) -> int | None:
    idx = np.flatnonzero(mask)
    return int(idx[0]) if len(idx) else None


def as_array(x, name, shape=None, dtype=None):
    try:
        a = np.asarray(x, dtype=dtype)
    except (TypeError, ValueError):
        fail(f"{name} is not an array of numbers: {type(x).__name__}")
    if shape is not None and a.shape != shape:
        fail(f"{name} has shape {a.shape}, expected {shape}")
    return a


# --------------------------------------------------------------------------- reflect


def reflect_diagnosis(d, n, r):
    expected = ref.reflect(d, n)
    if np.allclose(r, d + 2 * (d @ n) * n, atol=1e-9):
        return "R goes through the surface: the sign of the normal term is flipped (R = d - 2 (d.n) n)"
    if np.allclose(r, 2 * (d @ n) * n - d, atol=1e-9):
        return ("R = 2 (d.n) n - d is the mirror image of -d: here d travels towards the surface, "
                "and R = d - 2 (d.n) n")
    if np.allclose(r, -expected, atol=1e-9):
        return "R points backwards (-R): R = d - 2 (d.n) n"
    return f"expected R = {fmt(expected)}"


@CHECKS.add("reflect.formula", "reflect: R = d - 2 (d.n) n, with n facing either side", "reflect", 2)
def reflect_formula(hw, ctx):
    @ctx.given(ray_batches())
    def prop(batch):
        d, n, _, _ = batch
        r = as_array(hw.reflect(d, n), "reflect's result", d.shape, np.float64)
        wrong = ~np.all(np.abs(r - ref.reflect(d, n)) <= 1e-9, axis=1)
        i = first(wrong)
        if i is not None:
            fail(f"reflect gave R = {fmt(r[i])} for d = {fmt(d[i])}, n = {fmt(n[i])}: "
                 + reflect_diagnosis(d[i], n[i], r[i]), call_text("reflect", (d[i:i + 1], n[i:i + 1]), None, ["d", "n"]))

    prop()


# --------------------------------------------------------------------------- refract


def call_refract(hw, d, n, n1, n2):
    out = hw.refract(d, n, n1, n2)
    t, tir = out
    return as_array(t, "refract's t", d.shape, np.float64), as_array(tir, "refract's tir", d.shape[:-1], bool)


def refract_diagnosis(hw, d, n, n1, n2, t, tir) -> str | None:
    """What is wrong with one refracted ray (None if nothing), in words a student can act on."""
    c1 = abs(float(d @ n))
    k = float(k_of(c1, n1, n2))
    sin_i = math.sqrt(max(0.0, 1 - c1 * c1))
    where = ray_text(d, n, n1, n2)
    if k < -BAND:
        if not tir:
            if np.isnan(t).any():
                return (f"total internal reflection not handled: for {where}, n1 sin(theta_i) = "
                        f"{n1 * sin_i:.6g} > n2 = {fmt(n2)}, so there is no refracted ray, but tir is False "
                        f"and t is NaN (the square root of k = {k:.3g} < 0). Return tir = (k < 0) and NaN rows there.")
            return (f"total internal reflection not handled: for {where}, n1 sin(theta_i) = {n1 * sin_i:.6g} "
                    f"> n2 = {fmt(n2)}, so there is no refracted ray, but refract returned tir = False and a "
                    f"made-up direction t = {fmt(t)}. Where k = 1 - eta^2 (1 - c1^2) < 0 return tir = True and t = NaN.")
        if not np.isnan(t).all():
            return f"under total internal reflection t must be NaN (so that unmasked use is loud), got t = {fmt(t)} for {where}"
        return None
    if k > BAND:
        swapped_t, swapped_tir = ref.refract(d, n, n2, n1)
        if tir:
            hint = " n1 and n2 look swapped: eta = n1 / n2, n1 on the side d comes from." if bool(swapped_tir) else ""
            return (f"tir is True for {where}, but n1 sin(theta_i) = {n1 * sin_i:.6g} <= n2 = {fmt(n2)}: "
                    f"there is a refracted ray.{hint}")
        if not np.isfinite(t).all():
            return f"t = {fmt(t)} is not finite for {where}, where a refracted ray exists (k = {k:.3g})"
        expected, _ = ref.refract(d, n, n1, n2)
        if np.all(np.abs(t - expected) <= TOL_T):
            return None
        got = f"refract gave t = {fmt(t)} for {where}; rtref's is {fmt(expected)}. "
        mirror = expected - 2 * (expected @ n) * n
        if np.all(np.abs(t - mirror) <= TOL_T):
            return got + ("Your t is the mirror image of the refracted ray in the surface: it goes back into the "
                          "first medium. A sign is flipped in the normal term: with n' the normal turned to the "
                          "side d comes from, c1 = -d.n', T = eta d + (eta c1 - c2) n'.")
        if not bool(swapped_tir) and np.all(np.abs(t - swapped_t) <= TOL_T):
            return got + "Your t is the refraction for eta = n2 / n1: n1 and n2 are swapped (eta = n1 / n2)."
        if abs(float(norm(t)) - 1) > 1e-6:
            return got + f"|t| = {float(norm(t)):.9g}: t must be a unit vector."
        if float(d @ n) > 0:
            try:
                flipped, _ = call_refract(hw, d[None], -n[None], np.array([n1]), np.array([n2]))
                if np.all(np.abs(flipped[0] - expected) <= TOL_T):
                    return got + ("It is right when n faces the incoming ray and wrong here, where n faces away "
                                  "(d.n > 0): turn the normal to the side d comes from first, n' = -sign(d.n) n.")
            except (StudentError, CheckFailed):
                pass
        return got
    return None


def refract_rows(hw, batch):
    d, n, n1, n2 = batch
    t, tir = call_refract(hw, d, n, n1, n2)
    for i in range(len(d)):
        message = refract_diagnosis(hw, d[i], n[i], n1[i], n2[i], t[i], tir[i])
        if message:
            fail(message, call_text("refract", (d[i], n[i], n1[i], n2[i]), None, ["d", "n", "n1", "n2"]))
    return t, tir


@CHECKS.add("refract.direction", "refract: Snell's law, the far side, n facing either side", "refract", 3)
def refract_direction(hw, ctx):
    @ctx.given(ray_batches())
    def prop(batch):
        d, n, n1, n2 = batch
        t, tir = refract_rows(hw, batch)
        ok = ~tir & (np.abs(k_of(np.abs(dot(d, n)), n1, n2)) > BAND)
        sin_i, sin_t = norm(cross(d, n))[ok], norm(cross(t, n))[ok]
        bad = first(np.abs(n1[ok] * sin_i - n2[ok] * sin_t) > 1e-7)
        if bad is not None:
            i = np.flatnonzero(ok)[bad]
            fail(f"Snell's law n1 sin(theta_i) = n2 sin(theta_t) fails for {ray_text(d[i], n[i], n1[i], n2[i])}: "
                 f"{n1[i] * sin_i[bad]:.9g} != {n2[i] * sin_t[bad]:.9g}")

    prop()


@CHECKS.add("refract.tir", "refract: TIR exactly beyond the critical angle, NaN rows",
            "refract", 3)
def refract_tir(hw, ctx):
    s = math.sqrt(0.5)
    d = np.array([[s, 0.0, -s], [0.6, 0.0, -0.8]])
    n = np.array([[0.0, 0.0, -1.0], [0.0, 0.0, 1.0]])
    turn = rotation(ctx.rng())
    refract_rows(hw, (d @ turn.T, n @ turn.T, np.array([1.5, 2.417]), np.array([1.0, 1.0])))  # 45, 36.9 degrees

    @ctx.given(ray_batches(), st.sampled_from([(1.5, 1.0), (1.333, 1.0), (2.417, 1.0), (1.5, 1.33)]))
    def prop(batch, inside):
        d, n, _, _ = batch
        n1, n2 = np.full(len(d), inside[0]), np.full(len(d), inside[1])  # always from the denser side
        refract_rows(hw, (d, n, n1, n2))

    prop()


@CHECKS.add("refract.hard_cases", "refract: grazing, critical and normal incidence, n1 = n2, no NaN",
            "refract", 2)
def refract_hard_cases(hw, ctx):
    theta_c = math.asin(1 / 1.5)
    cases = []
    for theta, n1, n2 in [(0.0, 1.0, 1.5), (0.0, 1.5, 1.0), (math.pi / 2 - 1e-9, 1.0, 1.5),
                          (theta_c * (1 - 1e-9), 1.5, 1.0), (theta_c * (1 + 1e-9), 1.5, 1.0),
                          (0.7, 1.5, 1.5), (math.pi / 2 - 1e-12, 1.333, 1.333)]:
        cases.append(([math.sin(theta), 0.0, -math.cos(theta)], [0.0, 0.0, 1.0], n1, n2))
    d, n, n1, n2 = (np.array(x, dtype=np.float64) for x in zip(*cases))
    turn = rotation(ctx.rng())  # the same angles, turned anew on each run
    d, n = d @ turn.T, n @ turn.T
    t, tir = refract_rows(hw, (d, n, n1, n2))
    same = n1 == n2
    i = first(same & ~np.all(np.abs(t - d) <= 1e-7, axis=1))
    if i is not None:
        fail(f"with n1 = n2 = {fmt(n1[i])} there is no interface and t must equal d = {fmt(d[i])}, got {fmt(t[i])}"
             " (near grazing incidence 1 - (1 - c1^2) loses c1: evaluate k as (1 - eta)(1 + eta) + (eta c1)^2)")


@CHECKS.add("vectorized", "all four functions work on a batch of rays at once",
            ("reflect", "refract", "fresnel_dielectric", "schlick"), 1)
def vectorized(hw, ctx):
    rng = ctx.rng()  # fresh on each run
    d = normalize(rng.normal(size=(8, 3)))
    n = normalize(rng.normal(size=(8, 3)))
    n1, n2 = np.array([1.0, 1.5] * 4), np.array([1.5, 1.0] * 4)
    c = np.abs(dot(d, n))
    calls = [("reflect", (d, n), [(8, 3)]), ("refract", (d, n, n1, n2), [(8, 3), (8,)]),
             ("fresnel_dielectric", (c, n1, n2), [(8,)]), ("schlick", (c, n1, n2), [(8,)])]
    check_batch(hw, ctx, calls, "rays", "x[..., None] turns per-ray numbers into a column.")


# --------------------------------------------------------------------------- Fresnel


def fresnel_diagnosis(c, n1, n2, got):
    expected = float(ref.fresnel_dielectric(c, n1, n2))
    k = float(k_of(c, n1, n2))
    if k < 0:
        return f"under total internal reflection (n1 sin(theta_i) > n2) R = 1; got {fmt(got)}"
    hints = []
    if n1 != n2 and float(k_of(c, n2, n1)) >= 0 and math.isclose(got, float(ref.fresnel_dielectric(c, n2, n1)),
                                                                 abs_tol=1e-9):
        hints.append("n1 and n2 look swapped (n1 is on the side of the incident ray)")
    sp = ref.fresnel_dielectric_sp(c, n1, n2)
    r_s, r_p = math.sqrt(float(sp.R_s)), math.sqrt(float(sp.R_p))
    if math.isclose(got, (r_s + r_p) / 2, abs_tol=1e-9) or math.isclose(got, abs(r_s - r_p) / 2, abs_tol=1e-9):
        hints.append("the amplitudes r_s and r_p must be squared: R = (r_s^2 + r_p^2) / 2")
    if math.isclose(got, 1 - expected, abs_tol=1e-9):
        hints.append("this is the transmittance 1 - R")
    if math.isclose(got, float(sp.R_s), abs_tol=1e-9) or math.isclose(got, float(sp.R_p), abs_tol=1e-9):
        hints.append("average both polarizations: R = (r_s^2 + r_p^2) / 2")
    return f"expected R = {expected:.10g}" + ("; " + "; ".join(hints) if hints else "")


@CHECKS.add("fresnel.formula", "fresnel_dielectric: exact reflectance, 1 under TIR, in [0, 1]",
            "fresnel_dielectric", 3)
def fresnel_formula(hw, ctx):
    @ctx.given(cosine_batches())
    def prop(batch):
        c, n1, n2 = batch
        got = as_array(hw.fresnel_dielectric(c, n1, n2), "fresnel_dielectric's result", c.shape, np.float64)
        expected = ref.fresnel_dielectric(c, n1, n2)
        clear = np.abs(k_of(c, n1, n2)) > 1e-12
        i = first(~np.isfinite(got) | (clear & ~(np.abs(got - expected) <= 1e-9)))
        if i is not None:
            fail(f"fresnel_dielectric(cos_i={fmt(c[i])}, n1={fmt(n1[i])}, n2={fmt(n2[i])}) = {fmt(got[i])} "
                 f"(theta_i = {angle(c[i])}): " + fresnel_diagnosis(c[i], n1[i], n2[i], float(got[i])),
                 call_text("fresnel_dielectric", (c[i], n1[i], n2[i]), None, ["cos_i", "n1", "n2"]))

    prop()


# --------------------------------------------------------------------------- Schlick


def schlick_diagnosis(c, n1, n2, got):
    expected = float(ref.schlick(c, n1, n2))
    k = float(k_of(c, n1, n2))
    if k < 0:
        return f"beyond the critical angle (n1 sin(theta_i) > n2) R = 1; got {fmt(got)}"
    r0 = ((n1 - n2) / (n1 + n2)) ** 2
    with_cos_i = r0 + (1 - r0) * (1 - c) ** 5
    if n1 > n2 and math.isclose(got, with_cos_i, abs_tol=1e-9):
        return (f"expected R = {expected:.10g}. Inside the denser medium (n1 > n2) Schlick's formula takes "
                f"cos(theta_t) = {math.sqrt(k):.10g}, the cosine on the thinner side (from Snell's law), "
                f"not cos(theta_i) = {fmt(c)}: with cos(theta_i) it errs by up to 0.96 just below the critical angle")
    if math.isclose(got, with_cos_i, abs_tol=1e-9) and n1 < n2:
        return f"expected R = {expected:.10g}"
    return f"expected R = {expected:.10g} (R0 = ((n1 - n2) / (n1 + n2))^2 = {r0:.10g})"


@CHECKS.add("schlick.formula", "schlick: R0 + (1 - R0)(1 - cos)^5, thinner side's cos, 1 in TIR",
            "schlick", 3)
def schlick_formula(hw, ctx):
    @ctx.given(cosine_batches(st.sampled_from([(1.0, 1.5), (1.5, 1.0), (1.333, 1.0), (1.0, 2.417), (2.417, 1.0)])))
    def prop(batch):
        c, n1, n2 = batch
        got = as_array(hw.schlick(c, n1, n2), "schlick's result", c.shape, np.float64)
        expected = ref.schlick(c, n1, n2)
        clear = np.abs(k_of(c, n1, n2)) > 1e-12
        i = first(~np.isfinite(got) | (clear & ~(np.abs(got - expected) <= 1e-9)))
        if i is not None:
            fail(f"schlick(cos_i={fmt(c[i])}, n1={fmt(n1[i])}, n2={fmt(n2[i])}) = {fmt(got[i])} "
                 f"(theta_i = {angle(c[i])}): " + schlick_diagnosis(c[i], n1[i], n2[i], float(got[i])),
                 call_text("schlick", (c[i], n1[i], n2[i]), None, ["cos_i", "n1", "n2"]))

    prop()


# --------------------------------------------------------------------------- renders


@CHECKS.add("render.glass_ball", "render: a glass ball (refraction, Fresnel, mirror rays)",
            ("reflect", "refract", "fresnel_dielectric"), 3, kind="render")
def render_glass(hw, ctx):
    return compare_render(hw, ctx, "glass_ball.toml", ("reflect", "refract", "fresnel_dielectric"),
                          max_depth=4, hint="A wrong refraction inverts, shifts or blackens what the ball shows.")


@CHECKS.add("render.bubble", "render: an air bubble in water (total internal reflection)",
            ("reflect", "refract", "fresnel_dielectric"), 2, kind="render")
def render_bubble(hw, ctx):
    return compare_render(hw, ctx, "bubble.toml", ("reflect", "refract", "fresnel_dielectric"),
                          max_depth=4, hint="The bubble's rim is a ring of total internal reflection.")
