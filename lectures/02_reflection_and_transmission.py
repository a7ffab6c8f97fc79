# %% [markdown]
# # Lecture 2: Reflection and transmission
#
# **What it teaches.** Where the secondary rays of a recursive ray tracer go: the mirror
# direction, and the refracted direction that Snell's law gives, derived step by step and
# checked on thousands of random rays. Then what goes wrong with the refraction formula as it
# is usually printed if the normal points the other way; total internal reflection and the
# critical angle, in a glass sphere (index > 1, no total reflection can happen) and an air
# bubble in water (relative index < 1, a ring of total reflection); and how far the constant
# `kr` / `kt` of the Whitted model are from the Fresnel reflectance of real glass.
#
# **Formulas.** With `I` the unit direction of travel, `N` the unit normal on the side `I`
# comes from, `c1 = -I.N = cos(theta1)`, and `eta = n1 / n2`:
#
# - reflection: `R = I - 2 (I.N) N`;
# - Snell's law: `n1 sin(theta1) = n2 sin(theta2)`;
# - the tangent unit vector `M = (I + c1 N) / sin(theta1)`; the refracted ray
#   `T = sin(theta2) M - cos(theta2) N = eta I + (eta c1 - c2) N`,
#   with `c2 = sqrt(1 - eta^2 (1 - c1^2))`;
# - total internal reflection where `eta sin(theta1) > 1`, from the critical angle
#   `theta_c = asin(n2 / n1)` on;
# - Fresnel reflectance `R = (r_s^2 + r_p^2) / 2`,
#   `r_s = (n1 c1 - n2 c2) / (n1 c1 + n2 c2)`, `r_p = (n2 c1 - n1 c2) / (n2 c1 + n1 c2)`;
#   Schlick's approximation `R0 + (1 - R0) (1 - cos theta)^5`, `R0 = ((n1 - n2) / (n1 + n2))^2`,
#   with `theta` the angle on the optically thinner side.
#
# **rtref functions introduced.** `rtref.optics.reflect`, `rtref.optics.refract`,
# `rtref.optics.critical_angle`, `rtref.optics.fresnel_dielectric`,
# `rtref.optics.fresnel_dielectric_sp`, `rtref.optics.schlick`; the `n1`, `n2` and `tir`
# fields of the nodes of `rtref.trace_pixel`.

# %%
FIGURES = [
    "02_formulas.png",
    "02_snell.png",
    "02_sections.png",
    "02_refraction.png",
    "02_fresnel.png",
    "02_fresnel_vs_constant.png",
]
MAIN_FIGURES = ["02_formulas.png", "02_refraction.png", "02_fresnel.png"]

# %%
import tomllib

import numpy as np

import rtref
from rtref import optics
from rtref.camera import eye_rays
from rtref.util.vecmath import cross, dot
from _common import SCENES, Lecture, montage, show

lec = Lecture(FIGURES)
import matplotlib.pyplot as plt  # noqa: E402

rng = np.random.default_rng(2)
N_RAYS = lec.pick(100_000, 10_000)


def random_unit(n):
    v = rng.normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def degrees_between(a, b):
    return np.degrees(np.arctan2(np.linalg.norm(cross(a, b), axis=-1), dot(a, b)))


# %% [markdown]
# ## Reflection
#
# Split the incident direction into its part along the normal, `(I.N) N`, and the rest,
# `I - (I.N) N`, which lies in the surface. A mirror keeps the part in the surface and turns
# the normal part around:
#
# `R = [I - (I.N) N] - (I.N) N = I - 2 (I.N) N`.
#
# Nothing in it depends on which way `N` points (replacing `N` by `-N` changes no sign), the
# length is kept, and the angle to the normal is the same on the way in and out. The
# checks below run on random rays and random normals.

# %%
I = random_unit(N_RAYS)
N = random_unit(N_RAYS)
N = np.where((dot(I, N) < 0)[:, None], N, -N)  # the normal on the side I comes from
R = optics.reflect(I, N)
print(f"reflection, {N_RAYS:,} random rays:")
print(f"  max | |R| - 1 |                    {np.abs(np.linalg.norm(R, axis=-1) - 1).max():.2e}")
print(f"  max | R.N + I.N | (equal angles)   {np.abs(dot(R, N) + dot(I, N)).max():.2e}")
print(f"  max | (R - I) x N | (R - I along N) {np.linalg.norm(cross(R - I, N), axis=-1).max():.2e}")
print(f"  max | reflect(I, -N) - R |         {np.abs(optics.reflect(I, -N) - R).max():.2e}")

# %% [markdown]
# ## Transmission, step by step
#
# The refracted ray `T` lies in the plane of `I` and `N`. Let `M` be the unit vector of that
# plane that lies in the surface, on the side `I` is heading to. Then:
#
# 1. The part of `I` in the surface is `I - (I.N) N = I + c1 N`; its length is `sin(theta1)`, so
#    `M = (I + c1 N) / sin(theta1)`.
# 2. `T` leaves on the far side, at `theta2` from `-N`: `T = sin(theta2) M - cos(theta2) N`.
# 3. Snell's law gives `sin(theta2) / sin(theta1) = n1 / n2 = eta`, so
#    `T = eta (I + c1 N) - cos(theta2) N = eta I + (eta c1 - cos(theta2)) N`.
# 4. `cos(theta2) = sqrt(1 - sin^2(theta2)) = sqrt(1 - eta^2 (1 - c1^2))`. When the square root's
#    argument is negative there is no refracted ray: total internal reflection.
#
# Step 4 needs no trigonometric function at all, which is why a tracer uses it. The code
# below follows steps 1 to 3 literally (with sines and the vector `M`) and compares them with
# `optics.refract`, which uses the final form.

# %%
def refract_step_by_step(I, N, n1, n2):
    """T from M and the angles (steps 1 to 3); N on the side I comes from. NaN under TIR."""
    c1 = -dot(I, N)
    sin1 = np.sqrt(np.maximum(1 - c1 * c1, 0))
    M = (I + c1[:, None] * N) / sin1[:, None]
    sin2 = n1 / n2 * sin1
    with np.errstate(invalid="ignore"):
        cos2 = np.sqrt(1 - sin2 * sin2)  # NaN where sin2 > 1: no refracted ray
    return sin2[:, None] * M - cos2[:, None] * N


print(f"refraction, {N_RAYS:,} random rays:")
for n1, n2 in [(1.0, 1.5), (1.5, 1.0), (1.0, 0.75)]:
    T_steps = refract_step_by_step(I, N, n1, n2)
    T, tir = optics.refract(I, N, n1, n2)
    ok = ~tir
    sin1 = np.linalg.norm(cross(I, N), axis=-1)
    sin2 = np.linalg.norm(cross(T[ok], N[ok]), axis=-1)
    print(f"  n1 = {n1}, n2 = {n2}: TIR on {tir.mean():6.1%} of the rays "
          f"(NaN rows of the step-by-step T: {np.isnan(T_steps).any(axis=1).mean():6.1%})")
    print(f"    max |T(steps) - refract|            {np.abs(T_steps[ok] - T[ok]).max():.2e}")
    print(f"    max |n1 sin(theta1) - n2 sin(theta2)| {np.abs(n1 * sin1[ok] - n2 * sin2).max():.2e}")
    print(f"    max |T.(I x N)| (T in the plane)     {np.abs(dot(T[ok], cross(I[ok], N[ok]))).max():.2e}")
    print(f"    max | |T| - 1 |                      {np.abs(np.linalg.norm(T[ok], axis=-1) - 1).max():.2e}")
    print(f"    T on the far side (T.N < 0):         {bool((dot(T[ok], N[ok]) < 0).all())}")

theta = np.radians(45.0)
I45 = np.array([np.sin(theta), -np.cos(theta), 0.0])
T45, _ = optics.refract(I45, [0.0, 1.0, 0.0], 1.0, 1.5)
print(f"45 degrees from air into n = 1.5 refracts to {np.degrees(np.arcsin(T45[0])):.4f} degrees "
      f"(asin(sin 45 / 1.5) = {np.degrees(np.arcsin(np.sin(theta) / 1.5)):.4f})")

# %% [markdown]
# ## The sign-convention trap
#
# Textbooks usually print the result as
#
# `T = eta I - [eta (I.N) - sqrt(1 - eta^2 (1 - (I.N)^2))] N`.
#
# Compare it with step 3: it is the same expression with `N` replaced by `-N`, that is with
# the normal pointing *into the second medium*, so that `I.N = +cos(theta1)`. A tracer usually
# has the outward normal of the surface, which on the entering side points back into the
# first medium. Used with that normal, the printed formula keeps the part of `T` in the
# surface but flips its normal part: it returns the mirror image of the refracted ray, a
# direction back into the first medium. With `n1 = n2` it even returns the reflected ray
# instead of the unchanged one. Nothing fails loudly; the glass just looks wrong.
# `optics.refract` does not depend on the orientation of `N` (it turns `N` towards the side
# `I` comes from), and the numbers below show the trap.

# %%
def textbook_T(I, N, eta):
    """The formula as usually printed; correct only when N points into the second medium."""
    IN = dot(I, N)
    return eta * I - (eta * IN - np.sqrt(1 - eta**2 * (1 - IN**2)))[:, None] * N


eta = 1.0 / 1.5
T, tir = optics.refract(I, N, 1.0, 1.5)  # entering glass: no TIR
into_second = textbook_T(I, -N, eta)  # N turned into the glass
outward = textbook_T(I, N, eta)  # N pointing back into the air
mirror_of_T = T - 2 * dot(T, N)[:, None] * N
print("the printed formula, air into glass:")
print(f"  N into the second medium: max |T_book - refract| = {np.abs(into_second - T).max():.2e}")
print(f"  outward N:                max |T_book - refract| = {np.abs(outward - T).max():.3f}, "
      f"angle between them up to {degrees_between(outward, T).max():.1f} deg")
print(f"                            max |T_book - mirror image of T| = {np.abs(outward - mirror_of_T).max():.2e}; "
      f"T_book.N > 0 (back into the air) on {(dot(outward, N) > 0).mean():.0%} of the rays")
same = textbook_T(I, N, 1.0)
print(f"  outward N with n1 = n2:   max |T_book - reflect(I, N)| = {np.abs(same - R).max():.2e} "
      f"(it should have been I; max |T_book - I| = {np.abs(same - I).max():.2f})")

# %% [markdown]
# The three constructions side by side, drawn from the vectors the functions return (for one
# ray at 50 degrees from air into glass).

# %%
def arrow(ax, start, vec, color, label, offset=(0.0, 0.08), at=1.0, **kw):
    """An arrow from ``start`` along ``vec`` (2D), labelled near the point ``start + at vec``."""
    ax.annotate("", xy=start + vec, xytext=start,
                arrowprops=dict(arrowstyle="-|>", color=color, lw=1.8, shrinkA=0, shrinkB=0, **kw))
    where = start + at * vec
    ax.text(where[0] + offset[0], where[1] + offset[1], label, color=color, fontsize=10, ha="center", va="center")


def angle_arc(ax, around, start_deg, end_deg, radius, label, color="0.3"):
    a = np.radians(np.linspace(start_deg, end_deg, 30))
    ax.plot(radius * np.cos(a), radius * np.sin(a), color=color, lw=0.8)
    mid = np.radians((start_deg + end_deg) / 2)
    ax.text(1.35 * radius * np.cos(mid), 1.35 * radius * np.sin(mid), label, fontsize=9, ha="center",
            va="center", color=color)


def surface(ax, n1, n2, title):
    ax.axhline(0, color="k", lw=1)
    ax.fill_between([-1.3, 1.3], -1.3, 0, color="#dcefff")
    ax.text(-1.2, 0.1, f"n1 = {n1}", fontsize=8)
    ax.text(-1.2, -0.18, f"n2 = {n2}", fontsize=8)
    ax.set_xlim(-1.3, 1.3)
    ax.set_ylim(-1.2, 1.2)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(title, fontsize=9)


t1 = np.radians(50.0)
I2 = np.array([np.sin(t1), -np.cos(t1), 0.0])  # in the xy plane, towards the surface y = 0
N2 = np.array([0.0, 1.0, 0.0])
O = np.zeros(3)
R2 = optics.reflect(I2, N2)
T2, _ = optics.refract(I2, N2, 1.0, 1.5)
c1 = -I2 @ N2
M2 = (I2 + c1 * N2) / np.sqrt(1 - c1**2)
t2 = np.arcsin(np.hypot(T2[0], T2[2]))
book2 = textbook_T(I2[None], N2[None], 1 / 1.5)[0]

fig, axes = plt.subplots(1, 3, figsize=(12, 4.3), layout="constrained")
ax = axes[0]
surface(ax, 1.0, 1.5, "(a) reflection: R = I - 2 (I.N) N")
arrow(ax, -I2[:2], I2[:2], "k", "I", at=0.0, offset=(-0.08, 0.05))
arrow(ax, O[:2], N2[:2] * 0.9, "0.4", "N")
arrow(ax, O[:2], R2[:2], "tab:blue", "R")
ax.plot([-I2[0], -I2[0]], [-I2[1], 0], ":", color="0.5")  # the normal part of I, and of R
ax.plot([R2[0], R2[0]], [R2[1], 0], ":", color="0.5")
ax.plot([-I2[0], R2[0]], [0, 0], color="0.5", lw=3, alpha=0.5)
ax.text(0.1, -0.35, "the parts in the surface, I - (I.N) N, are equal", fontsize=8, ha="center", color="0.3")
ax.text(R2[0] + 0.05, R2[1] / 2, "-(I.N) N", fontsize=8, color="0.3")
angle_arc(ax, O, 90, 90 + 50, 0.3, "θ1")
angle_arc(ax, O, 90 - 50, 90, 0.3, "θ1")
ax = axes[1]
surface(ax, 1.0, 1.5, "(b) transmission: T = sin θ2 M - cos θ2 N")
arrow(ax, -I2[:2], I2[:2], "k", "I", at=0.0, offset=(-0.08, 0.05))
arrow(ax, O[:2], N2[:2] * 0.9, "0.4", "N")
arrow(ax, O[:2], M2[:2] * 0.9, "purple", "M")
arrow(ax, O[:2], T2[:2], "tab:green", "T", offset=(0.1, -0.1))
ax.plot([0, 0], [0, -1.1], ":", color="0.5")
angle_arc(ax, O, 90, 140, 0.3, "θ1")
angle_arc(ax, O, -90, -90 + np.degrees(t2), 0.4, "θ2")
ax.text(0.1, -1.05, f"θ1 = 50°, θ2 = {np.degrees(t2):.2f}°", fontsize=8)
ax = axes[2]
surface(ax, 1.0, 1.5, "(c) the printed formula with the outward N")
arrow(ax, -I2[:2], I2[:2], "k", "I", at=0.0, offset=(-0.08, 0.05))
arrow(ax, O[:2], N2[:2] * 0.9, "0.4", "N (outward)", offset=(-0.3, 0.08))
arrow(ax, O[:2], T2[:2], "tab:green", "T = refract(I, N)", offset=(0.1, -0.1))
arrow(ax, O[:2], book2[:2], "tab:red", "T_book", offset=(0.25, 0.0), ls="--")
ax.text(0.38, 0.3, "the printed formula gives\nthe mirror image of T:\nback into the air", fontsize=8,
        color="tab:red", va="center")
lec.save(fig, "02_formulas.png")

# %% [markdown]
# ## Snell's law and the critical angle
#
# Going into a denser medium (`n2 > n1`) the ray bends towards the normal and every angle of
# incidence has a refracted ray. Going into a less dense one, it bends away, and the
# refracted ray reaches 90 degrees at the critical angle `theta_c = asin(n2 / n1)`; beyond it
# all the light is reflected. The curves are measured on rays refracted by `optics.refract`.

# %%
angles = np.radians(np.linspace(0, 89.99, 2000))
fan = np.stack([np.sin(angles), -np.cos(angles), np.zeros_like(angles)], axis=-1)
pairs = [(1.0, 1.5, "air into glass"), (1.5, 1.0, "glass into air"), (1.0, 1.33, "air into water"),
         (1.33, 1.0, "water into air")]
fig, ax = plt.subplots(figsize=(6.5, 4.6), layout="constrained")
for n1, n2, name in pairs:
    T, tir = optics.refract(fan, N2, n1, n2)
    theta2 = np.degrees(np.arctan2(np.abs(T[:, 0]), -T[:, 1]))
    theta2[tir] = np.nan
    line, = ax.plot(np.degrees(angles), theta2, label=f"{name} (n1 = {n1}, n2 = {n2})")
    critical = optics.critical_angle(n1, n2)
    if np.isfinite(critical):
        c = np.degrees(critical)
        ax.axvline(c, color=line.get_color(), ls=":", lw=1)
        ax.text(c + 0.8, 8, f"θc = {c:.2f}°", rotation=90, color=line.get_color(), fontsize=8)
        print(f"critical angle {name:15s}: asin({n2} / {n1}) = {c:.4f} deg; "
              f"rays beyond it in the fan are all TIR: {bool(tir[np.degrees(angles) > c + 1e-9].all())}")
ax.plot([0, 90], [0, 90], color="0.7", lw=0.8, ls="--", label="no bending (n1 = n2)")
ax.set_xlabel("angle of incidence θ1 (degrees)")
ax.set_ylabel("angle of refraction θ2 (degrees)")
ax.set_xlim(0, 90)
ax.set_ylim(0, 92)
ax.legend(fontsize=8, loc="lower right")
ax.set_title("Snell's law: beyond θc there is no refracted ray (total internal reflection)", fontsize=9)
lec.save(fig, "02_snell.png")
print(f"the bubble of scenes/refraction_rare.toml (relative index 0.75): critical angle "
      f"{np.degrees(optics.critical_angle(1.0, 0.75)):.4f} deg")

# %% [markdown]
# ## A glass sphere and an air bubble, in cross-section
#
# In the two refraction scenes the camera looks straight at a sphere of radius 1. The glass
# sphere (`n = 1.5` in air) bends the rays towards its axis, like a thick lens. The bubble
# (`n = 0.75` relative to the water around it) bends them outwards, and rays that meet it
# further than `sin(theta_c) = 0.75` of its radius from the axis are totally reflected: the
# tracer turns their transmission weight into reflection (red). Inside the glass sphere this
# never happens: every chord of a sphere meets the surface at the same angle at both ends, so
# a ray that got in at `theta2` meets the inside at `theta2 < theta_c` and gets out again.

# %%
def load_toml(name):
    with open(SCENES / f"{name}.toml", "rb") as f:
        return tomllib.load(f)


dense, rare = load_toml("refraction_dense"), load_toml("refraction_rare")
SECTION_ROWS = 61


def totally_reflected(tree, node):
    """A reflection ray that carries the weight of a totally reflected transmission ray.

    The tree marks TIR with ``tir`` on the ray that met the interface (and possibly on
    the reflection ray it spawned); either marks this reflection ray.
    """
    return node.kind == "reflection" and (node.tir or tree.nodes[node.parent].tir)


def section(ax, table, title):
    """Side view (plane x = 0) of the centre column's rays; the strongest paths only."""
    scene = rtref.load_scene({**table, "render": {**table["render"], "width": 1, "height": SECTION_ROWS}})
    sphere = next(o for o in scene.objects if o.type == "sphere")
    ax.add_patch(plt.Circle((sphere.center[2], sphere.center[1]), sphere.radius, fc="#dcefff", ec="0.3"))
    for obj in scene.objects:
        if obj.type == "plane" and abs(obj.normal[2]) > 0.5:
            ax.axvline(obj.point[2], color="0.3", lw=2)
        elif obj.type == "plane":
            ax.axhline(obj.point[1], color="0.3", lw=2)
    n_tir = 0
    for row in range(SECTION_ROWS):
        tree = rtref.trace_pixel(scene, 0, row)
        if not (tree.nodes[0].hit and tree.nodes[0].object_index == scene.objects.index(sphere)):
            continue
        for node in tree.nodes:
            if node.kind == "shadow" or node.weight[0] < 0.2:
                continue
            color = {"eye": "k", "transmission": "tab:green", "reflection": "tab:blue"}[node.kind]
            if totally_reflected(tree, node):
                color, n_tir = "tab:red", n_tir + 1
            end = node.origin + (node.t if np.isfinite(node.t) else 8) * node.direction
            ax.plot([node.origin[2], end[2]], [node.origin[1], end[1]], color=color, lw=0.9)
    ax.set_xlim(5.2, min(o.point[2] for o in scene.objects if o.type == "plane") - 0.3)
    ax.set_ylim(-0.3, 2.6)
    ax.set_aspect("equal")
    ax.set_xlabel("z")
    ax.set_ylabel("y")
    ax.set_title(title, fontsize=9)
    return n_tir


fig, axes = plt.subplots(1, 2, figsize=(12, 3.3), layout="constrained")
tir_dense = section(axes[0], dense, "glass sphere, n = 1.5: the rays converge behind it")
tir_rare = section(axes[1], rare, "air bubble, n = 0.75: the rays diverge; red: totally reflected")
handles = [plt.Line2D([], [], color=c, label=k) for k, c in
           [("eye", "k"), ("transmission", "tab:green"), ("reflection", "tab:blue"),
            ("total internal reflection", "tab:red")]]
fig.legend(handles=handles, loc="outside lower center", ncols=4, fontsize=8)
lec.save(fig, "02_sections.png")
print(f"rays of weight >= 0.2 totally reflected in the cross-sections: glass {tir_dense}, bubble {tir_rare}")

# %% [markdown]
# ## One ray tree through the glass sphere, in 3D
#
# Run as a notebook, the next cell shows the tree of one pixel of the glass sphere's
# cross-section in 3D. In `node` mode each *next step* adds one ray; stop at the first
# transmission ray, and the table beside the view gives the angle of incidence at its
# parent's hit, the angle Snell's law predicts, and the angle the ray actually leaves at:
# the last two agree. The cell checks the same numbers from the tree. (Run as a script it
# only checks them; `rtref view` opens the viewer in a window.)

# %%
from rtref.display import in_notebook  # noqa: E402

glass_scene = rtref.load_scene({**dense, "render": {**dense["render"], "width": SECTION_ROWS,
                                                    "height": SECTION_ROWS}})
row = SECTION_ROWS // 2 - 8
glass_tree = rtref.trace_pixel(glass_scene, SECTION_ROWS // 2, row)
t_ray = next(n for n in glass_tree.nodes if n.kind == "transmission")
hit = glass_tree.nodes[t_ray.parent]
sin_i = np.sqrt(1 - np.dot(hit.direction, hit.normal) ** 2)
sin_t = np.sqrt(1 - np.dot(t_ray.direction, hit.normal) ** 2)
print(f"pixel ({SECTION_ROWS // 2}, {row}): n1 sin(theta_i) = {hit.n1 * sin_i:.6f}, "
      f"n2 sin(theta_t) = {hit.n2 * sin_t:.6f}")
assert abs(hit.n1 * sin_i - hit.n2 * sin_t) < 1e-9
if in_notebook():
    glass_view = rtref.view(glass_scene, pixel=(SECTION_ROWS // 2, row), mode="node",
                            size=(SECTION_ROWS, SECTION_ROWS))
    glass_view.set_step(int(glass_view.state.plan.step_of_node[t_ray.index]))

# %% [markdown]
# ## The rendered spheres, and where total internal reflection is predicted
#
# For an eye ray with direction `D` from `E`, the distance of its line from the sphere centre
# `C` is `b = |f - (f.D) D|`, `f = C - E`, and it meets the sphere at `sin(theta1) = b / r`.
# So the ring of total reflection is predicted, pixel by pixel, by `0.75 r < b < r`: the
# outline drawn on the right. The dots are the pixels of the middle row where
# `trace_pixel` found a totally reflected ray in the tree.

# %%
size = dict(width=lec.pick(480, 120), height=lec.pick(360, 90))
renders = {name: rtref.render(table, **size) for name, table in [("dense", dense), ("rare", rare)]}
for name, r in renders.items():
    print(f"refraction_{name}: effects {r.stats['effects']}")

scene = rtref.load_scene(rare)
sphere = next(o for o in scene.objects if o.type == "sphere")
W, H = size["width"], size["height"]
px, py = np.meshgrid(np.arange(W) + 0.5, np.arange(H) + 0.5)
origin, direction = eye_rays(scene.camera, np.stack([px.ravel(), py.ravel()], -1), W, H)
f = np.asarray(sphere.center) - origin
b = np.linalg.norm(f - dot(f, direction)[:, None] * direction, axis=-1).reshape(H, W) / sphere.radius
sin_c = 0.75 / 1.0
predicted = (b > sin_c) & (b < 1)

row = H // 2
found = []
for col in range(W):
    if b[row, col] < 1:
        tree = rtref.trace_pixel(scene, col, row, **size)
        if any(totally_reflected(tree, n) for n in tree.nodes if n.depth == 1):
            found.append(col)
pred_cols = np.flatnonzero(predicted[row])
print(f"row {row}: TIR predicted in {len(pred_cols)} pixels, found by trace_pixel in {len(found)}; "
      f"they agree: {set(found) == set(pred_cols.tolist())}")

fig, axes = plt.subplots(1, 3, figsize=(13, 4.2), layout="constrained")
show(axes[0], renders["dense"].image, "glass sphere, n = 1.5 (refraction_dense)")
show(axes[1], renders["rare"].image, "air bubble in water, n = 0.75 (refraction_rare)")
show(axes[2], renders["rare"].image, f"predicted TIR ring {sin_c:.2f} r < b < r (red to yellow);\n"
     "dots: TIR found by trace_pixel in the middle row")
axes[2].contour(np.arange(W), np.arange(H), b, levels=[sin_c, 1.0], colors=["red", "yellow"], linewidths=1)
axes[2].plot(found, [row] * len(found), ".", color="red", ms=3)
lec.save(fig, "02_refraction.png")

# %% [markdown]
# ## Fresnel reflectance against the constant kr, kt of the Whitted model
#
# The Whitted model reflects a fixed fraction `kr` and transmits a fixed `kt` whatever the
# angle. Real glass reflects about 4 % head on, more and more towards grazing incidence, and,
# from the inside, everything beyond the critical angle. The plot shows the exact
# reflectance (and its two polarizations; `R_p` vanishes at Brewster's angle
# `tan(theta_B) = n2 / n1`), Schlick's approximation, and the constants of the glass of
# `scenes/whitted.toml`.

# %%
whitted_glass = load_toml("whitted")["materials"]["glass"]
kr, kt = whitted_glass["reflection"], whitted_glass["transmission"]
cos_i = np.cos(np.radians(np.linspace(0, 90, 901)))
deg = np.linspace(0, 90, 901)
fig, axes = plt.subplots(1, 2, figsize=(12, 4.3), layout="constrained", sharey=True)
for ax, (n1, n2) in zip(axes, [(1.0, 1.5), (1.5, 1.0)]):
    exact = optics.fresnel_dielectric(cos_i, n1, n2)
    sp = optics.fresnel_dielectric_sp(cos_i, n1, n2)
    approx = optics.schlick(cos_i, n1, n2)
    ax.plot(deg, exact, "k", lw=2, label="exact R (unpolarized)")
    ax.plot(deg, sp.R_s, "tab:purple", lw=0.8, ls="--", label="R_s")
    ax.plot(deg, sp.R_p, "tab:purple", lw=0.8, ls=":", label="R_p")
    ax.plot(deg, approx, "tab:orange", lw=1.5, label="Schlick")
    ax.axhline(kr, color="tab:blue", lw=1.2, label=f"Whitted kr = {kr}")
    ax.axhline(kt, color="tab:green", lw=1.2, label=f"Whitted kt = {kt}")
    ax.plot(deg, 1 - exact, color="tab:green", lw=1, ls="-.", label="exact 1 - R (transmitted)")
    brewster = np.degrees(np.arctan(n2 / n1))
    ax.axvline(brewster, color="tab:purple", lw=0.6)
    ax.text(brewster + 0.5, 0.5, f"Brewster {brewster:.2f}°", rotation=90, fontsize=8, color="tab:purple")
    critical = optics.critical_angle(n1, n2)
    if np.isfinite(critical):
        ax.axvline(np.degrees(critical), color="tab:red", lw=0.8)
        ax.text(np.degrees(critical) + 0.5, 0.3, f"critical {np.degrees(critical):.2f}°", rotation=90,
                fontsize=8, color="tab:red")
    ax.set_xlim(0, 90)
    ax.set_ylim(0, 1.02)
    ax.set_xlabel("angle of incidence (degrees)")
    ax.set_title(f"n1 = {n1} into n2 = {n2} (relative index {n2 / n1:.3g})", fontsize=9)
    err = np.abs(approx - exact)
    where = deg[np.argmax(err)]
    weight = 2 * cos_i * np.sqrt(1 - cos_i**2)  # cos(theta) sin(theta), for the hemisphere average
    mean_r = np.trapezoid(exact * weight, np.radians(deg))
    above = deg[np.argmax(exact > kr)]
    print(f"n1 = {n1}, n2 = {n2}: R(0) = {exact[0]:.4f}, Brewster {brewster:.2f} deg, "
          f"R exceeds kr = {kr} from {above:.1f} deg, cosine-weighted mean R = {mean_r:.4f}, "
          f"max |Schlick - exact| = {err.max():.4f} at {where:.1f} deg")
axes[0].set_ylabel("fraction of the light")
axes[0].legend(fontsize=7, loc="center left")
lec.save(fig, "02_fresnel.png")

# %% [markdown]
# The same glass sphere rendered both ways: with Fresnel weights (the scene as it is) and
# with the constants. With Fresnel the sphere is clear in the middle and turns into a mirror
# towards its rim; with constants it reflects the same faint amount everywhere and lets the
# same 85 % through even at grazing angles. The shadow changes too: a shadow ray through the
# sphere is dimmed by its `kt`, 1 in the Fresnel version of the scene and 0.85 with constants.

# %%
constant = {**dense, "materials": {**dense["materials"], "glass": {
    **dense["materials"]["glass"], "fresnel": False, "reflection": kr, "transmission": kt}}}
with_fresnel = renders["dense"].image
with_constants = rtref.render(constant, **size).image
difference = np.abs(with_fresnel - with_constants)
fig, _ = montage([with_fresnel, with_constants, np.clip(4 * difference, 0, 1)],
                 ["Fresnel weights (fresnel = true)", f"constant kr = {kr}, kt = {kt} (Whitted)",
                  "|difference| x 4"], width=4.2)
lec.save(fig, "02_fresnel_vs_constant.png")
print(f"Fresnel against constants: mean |difference| {difference.mean():.4f}, "
      f"max {difference.max():.3f} (linear RGB)")

# %%
lec.finish()
