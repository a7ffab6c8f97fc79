# %% [markdown]
# # Lecture 6: Distributed ray tracing
#
# **What it teaches.** Cook, Porter and Carpenter (1984) noticed that the supersampling of
# lecture 5 can do far more than anti-alias. A Whitted tracer fires exactly one reflection
# ray, one transmission ray and one shadow ray per light, as if mirrors were perfect, lights
# were points, the lens a pinhole and the shutter infinitely fast. Give each of the pixel's
# samples its *own* value of every one of those choices, drawn from a distribution, and
# the average over the pixel becomes an integral over all of them at once:
#
# - **fuzzy reflection and transmission**: perturb the reflected and refracted directions
#   about the ideal ray (a lobe that shrinks to the mirror as the roughness goes to 0);
# - **motion blur**: give each eye sample a time in the shutter interval; every ray of the
#   sample sees the scene at that time;
# - **depth of field**: start each eye ray at a point of a lens and aim it through the point
#   in focus;
# - **penumbrae**: send each shadow ray to a point of an area light; the part of the light
#   that a point sees decides between full light, penumbra and umbra;
# - **importance sampling**: cut each of these sample spaces into blocks of equal weight,
#   give each pixel sample a different block, and jitter it inside.
#
# The samples of one pixel are stratified in every dimension (one per stratum) and the
# strata are shuffled independently per dimension, so one pass of `spp` samples covers the
# image plane, the lens, the shutter, the lights and the lobes together: the cost is `spp`
# eye rays per pixel, not `spp` to the power of the number of dimensions.
#
# **Formulas.**
#
# - Glossy lobe about the ideal direction `A` (mirror `R` or refracted `T`):
#   `p(w) = (n + 1) / (2 pi) cos^n(alpha)`, `cos(alpha) = w.A`, a density over solid angle
#   (`integral of p dw = 1` over the hemisphere); `n = 2 / r^2 - 2` for roughness `r`
#   (`r >= 1`: `n = 0`, the uniform hemisphere); for small `r` the RMS angle is about `r`.
#   Importance sampling inverts its distribution: `cos(alpha) = (1 - u1)^(1 / (n + 1))`,
#   `phi = 2 pi u2`, and the ray keeps its weight (`p / pdf = 1`); uniform sampling
#   (`cos(alpha) = 1 - u1`) weights it by `(n + 1) cos^n(alpha)`.
# - Motion: an object is at `c + v t` at time `t = t_open + (t_close - t_open) x`, `x` the
#   sample's stratified fraction of the shutter interval.
# - Thin lens of radius `A` focused at `z_f`: the eye ray through lens point `(a, b)` of the
#   unit disk is `O' = O + A (a u + b v)`, `D' = normalize(F - O')` with `F` the pinhole ray's
#   point on the plane in focus. A point at depth `z` blurs to a disk of diameter
#   `2 A |z - z_f| / z` on that plane (the circle of confusion).
# - Area light of radiance `L_e`: `E(P) = integral over the light of V L_e cos(theta_r)
#   cos(theta_l) / r^2 dA`, estimated per shading point from `m` stratified points
#   `Q_k` of density `p_k`: `E ~ (1/m) sum_k V_k L_e A cos(theta_r) cos(theta_l) / (p_k r_k^2)`.
# - Lambert's polygon formula (the exact reference): a polygon of radiance `L_e` gives
#   `E = (L_e / 2) sum_i theta_i (N.g_i)`, `theta_i` the angle that edge `i` subtends at `P`
#   and `g_i` the unit normal of the plane through `P` and that edge.
# - Importance by blocks: with the weight `W` tabulated on `K x K` cells, the samples have
#   the density `pdf = K^2 W_ij / sum W` in cell `(i, j)`; `f / pdf` stays unbiased. At equal
#   cost the gain is the variance ratio `Var_uniform / Var_importance`.
#
# **rtref functions introduced.** The material key `roughness`, the light types `rect`,
# `disk`, `sphere` (`size`, `radius`, `samples`), the object key `velocity`, the camera keys
# `aperture`, `focus_distance`, `shutter`, the render setting `importance`
# (`rtref.render(..., importance=False)`); `result.stats["lens_samples"]`,
# `result.stats["time_samples"]` and the ray kinds `area_shadow`, `glossy_reflection`,
# `glossy_transmission`; `rtref.samplers.dimensions.PixelDimensions` (the per-pixel strata),
# `rtref.materials.glossy.lobe_exponent`, `rtref.materials.glossy.lobe_density`, `rtref.materials.glossy.sample_lobe`,
# `rtref.camera.thin_lens`, `rtref.lights.area.RectSource`, `rtref.lights.area.LightSampler`,
# `rtref.lights.importance.BlockTable`, `rtref.scene.replace`; the exact references of
# `rtref.signals.references`: `penumbra_irradiance` (Lambert's polygon formula,
# `lambert_polygon`), `moving_disk_coverage`, `circle_of_confusion`, `measured_blur_radius`.

# %%
FIGURES = [
    "06_dimensions.png",
    "06_fuzzy.png",
    "06_fuzzy_convergence.png",
    "06_motion_blur.png",
    "06_motion_blur_exact.png",
    "06_depth_of_field.png",
    "06_circle_of_confusion.png",
    "06_penumbra.png",
    "06_penumbra_exact.png",
    "06_importance_blocks.png",
    "06_importance.png",
    "06_all_at_once.png",
]
MAIN_FIGURES = ["06_fuzzy.png", "06_motion_blur.png", "06_depth_of_field.png", "06_penumbra_exact.png"]

# %%
import math

import numpy as np

import rtref
from rtref import samplers
from rtref.lights.area import LightSampler, RectLight, RectSource
from rtref.camera import camera_frame
from rtref.samplers.dimensions import PixelDimensions
from rtref.materials.glossy import lobe_density, lobe_exponent, sample_lobe
from rtref.scene import PointLight, replace
from rtref.scene import with_overrides
from rtref.signals.references import (circle_of_confusion, measured_blur_radius, moving_disk_coverage,
                                      penumbra_irradiance)
from _common import SCENES, Lecture, rays_text, show

lec = Lecture(FIGURES)
import matplotlib.pyplot as plt  # noqa: E402

SPP = lec.pick(16, 4)          # samples per pixel of the scene renders
SIZE = dict(width=lec.pick(240, 64), height=lec.pick(180, 48))
EMISSIVE = {"color": [1.0, 1.0, 1.0], "ambient": 1.0, "diffuse": 0.0, "specular": 0.0}
WHITE = {"color": [1.0, 1.0, 1.0], "ambient": 0.0, "diffuse": 1.0, "specular": 0.0}
BLACK = {"color": [0.0, 0.0, 0.0], "ambient": 0.0, "diffuse": 0.0, "specular": 0.0}


def scene_dict(objects, lights, materials, camera, **render):
    """A scene as a dict: black background and no ambient light unless given."""
    settings = {"background": [0.0, 0.0, 0.0], "ambient": [0.0, 0.0, 0.0], **render}
    return {"render": settings, "camera": camera, "materials": materials, "lights": lights,
            "objects": objects}


def sample_counts(stats) -> str:
    return f"lens_samples {stats['lens_samples']:,}, time_samples {stats['time_samples']:,}"


# %% [markdown]
# ## One pass of samples covers every dimension
#
# Each pixel sample carries, besides its position in the pixel, a point of the lens, a time
# in the shutter interval, a point of each area light and a point of the unit square for
# each glossy lobe it meets (one per bounce). `rtref.samplers.dimensions.PixelDimensions` draws them
# for a band of rows, pixel by pixel. Below are the 16 samples of one pixel, each drawn in
# the same colour in every dimension. In every panel each stratum (the grid lines; on the
# lens, the images of the grid lines under the area-preserving concentric map) holds
# exactly one sample, and the colours are scrambled from panel to panel: the strata are
# assigned by an independent random permutation per dimension. Without that shuffle the
# sample at the pixel's top left would always look through the same part of the lens at the
# same moment, and the blur would be tied to the position in the pixel.

# %%
N_DIM, SEED = 16, 7
xy, _ = samplers.pixel_samples("jittered", 1, 1, N_DIM, SEED)
dims = PixelDimensions(SEED, 1, N_DIM, (0, 1), np.float64)
lens_square = samplers.stratified_unit_square(N_DIM, 1, samplers.chunk_rng(SEED, 0, "lens"))
assert np.allclose(samplers.concentric_disk(lens_square), dims.lens())     # the lens's own strata
samples = {"image plane (pixel)": xy, "lens (unit disk)": dims.lens(), "shutter (time)": dims.time(),
           "area light (unit square)": dims.light(0, 1)[:, 0], "reflection lobe (unit square)":
           dims.lobe("reflection", 1)}


def stratum_of(points):
    """The 4 x 4 stratum index (row * 4 + column) of points of the unit square."""
    cell = np.minimum((points * 4).astype(int), 3)
    return cell[:, 1] * 4 + cell[:, 0]


strata = {"image": stratum_of(xy), "lens": stratum_of(lens_square),
          "time": np.minimum((dims.time() * N_DIM).astype(int), N_DIM - 1),
          "light": stratum_of(dims.light(0, 1)[:, 0]), "lobe": stratum_of(dims.lobe("reflection", 1))}
colors = plt.get_cmap("tab20")(np.arange(N_DIM) % 20)
fig, axes = plt.subplots(1, 5, figsize=(16, 3.6), layout="constrained",
                         width_ratios=[1, 1, 1.6, 1, 1])
grid = np.linspace(0, 1, 5)
for ax, (name, pts) in zip(axes, samples.items()):
    if name.startswith("shutter"):
        for k in range(N_DIM + 1):
            ax.axvline(k / N_DIM, color="0.8", lw=0.6)
        ax.scatter(pts, np.arange(N_DIM), c=colors, s=40, edgecolor="k", lw=0.4, zorder=3)
        ax.set_xlim(0, 1)
        ax.set_yticks([])
        ax.set_xlabel("fraction of the shutter interval")
        ax.set_ylabel("sample (by image stratum)")
    elif name.startswith("lens"):
        t = np.linspace(0, 1, 200)
        for g in grid:
            for line in (np.stack([np.full_like(t, g), t], 1), np.stack([t, np.full_like(t, g)], 1)):
                d = samplers.concentric_disk(line)
                ax.plot(d[:, 0], d[:, 1], color="0.75", lw=0.6)
        ax.scatter(pts[:, 0], pts[:, 1], c=colors, s=40, edgecolor="k", lw=0.4, zorder=3)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
    else:
        for g in grid:
            ax.axvline(g, color="0.75", lw=0.6)
            ax.axhline(g, color="0.75", lw=0.6)
        ax.scatter(pts[:, 0], pts[:, 1], c=colors, s=40, edgecolor="k", lw=0.4, zorder=3)
        ax.set_xlim(-0.04, 1.04)
        ax.set_ylim(1.04, -0.04)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
    ax.set_title(name, fontsize=9)
fig.suptitle(f"the {N_DIM} samples of one pixel in five dimensions (colour = the sample)", fontsize=10)
lec.save(fig, "06_dimensions.png")
print(f"one pixel, {N_DIM} samples: stratum of each sample in each dimension")
for name, s in strata.items():
    print(f"  {name:6s} {s.tolist()}   all strata once: {sorted(s.tolist()) == list(range(N_DIM))}")
wide = PixelDimensions(SEED, 200, N_DIM, (0, 1), np.float64)          # 200 pixels of one row
image_stratum = np.tile(np.arange(N_DIM), 200)
others = [np.corrcoef(image_stratum, s)[0, 1] for s in (
    stratum_of(samplers.stratified_unit_square(N_DIM, 200, samplers.chunk_rng(SEED, 0, "lens"))),
    np.minimum((wide.time() * N_DIM).astype(int), N_DIM - 1), stratum_of(wide.light(0, 1)[:, 0]),
    stratum_of(wide.lobe("reflection", 1)))]
print(f"over 200 pixels, correlation of the image stratum with the lens, time, light, lobe strata: "
      f"{np.round(others, 3).tolist()}")
four = PixelDimensions(SEED, 200, N_DIM, (0, 1), np.float64).light(0, 4)     # 16 samples x 4 light points
fine = (four * 8).astype(int)
cells = (fine[..., 1] * 8 + fine[..., 0]).reshape(200, -1)
print(f"with 4 light samples per shading point, the 16 x 4 = 64 points of each of 200 pixels fall one in "
      f"each cell of an 8 x 8 grid of the light: {all(len(np.unique(c)) == 64 for c in cells)}")

# %% [markdown]
# ## Fuzzy reflection and transmission
#
# A rough surface does not send light back along the mirror direction `R` alone but in a
# lobe around it. rtref uses the Phong lobe `p(w) = (n + 1) / (2 pi) cos^n(alpha)` about the
# ideal direction (the mirror `R`, or the refracted `T` for transmission), a density over
# the hemisphere that integrates to 1, so a glossy ray carries exactly the weight the mirror
# ray would. The material's `roughness` `r` sets `n = 2 / r^2 - 2`: for small `r`,
# `cos^n(alpha) ~ exp(-alpha^2 / r^2)`, a lobe whose root-mean-square angle is `r` radians.
# A direction that the lobe would put below a reflecting surface (or back on the incident
# side of a refracting one) is reflected about the surface plane, so no ray is lost.
#
# Two scenes: a dark polished floor reflecting a checkered board and two balls, and a glass
# pane (two rough faces, index 1.5) in front of a checkered wall with a ball just behind it
# and another far behind. The roughness rises from 0 (the Whitted mirror and the clear pane)
# to 0.3. A reflection blurs more the farther the reflected thing is from the surface: the
# foot of the board stays sharper than its top, and the ball close behind the pane
# stays recognisable long after the far one has become a smudge, because the same spread of
# angles covers a larger patch at a larger distance.

# %%
CHECKS = {"color": [0.9, 0.85, 0.7], "ambient": 0.5, "diffuse": 0.7, "specular": 0.0,
          "checker": {"color": [0.1, 0.15, 0.45], "size": 0.25}}
RED = {"color": [0.85, 0.1, 0.08], "ambient": 0.3, "diffuse": 0.7, "specular": 0.4, "shininess": 60.0}
LAMP = [{"type": "point", "position": [2.0, 4.0, 5.0], "intensity": 0.9}]


def floor_scene(roughness, **render):
    """A dark polished floor reflecting a checkered board and two balls."""
    mats = {"floor": {"color": [0.05, 0.05, 0.06], "ambient": 0.3, "diffuse": 0.3, "specular": 0.0,
                      "reflection": 0.8, "roughness": roughness}, "checks": CHECKS, "red": RED}
    objects = [{"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "floor"},
               {"type": "rect", "center": [-0.4, 0.75, -1.1], "normal": [0, 0, 1], "up": [0, 1, 0],
                "size": [2.4, 1.5], "material": "checks"},
               {"type": "sphere", "center": [0.9, 0.35, 0.4], "radius": 0.35, "material": "red"},
               {"type": "sphere", "center": [-1.3, 0.9, 0.6], "radius": 0.25, "material": "red"}]
    camera = {"position": [0, 1.0, 4.5], "look_at": [0, 0.5, 0], "fov": 40}
    return rtref.load_scene(scene_dict(objects, LAMP, mats, camera, max_depth=2, ambient=[0.4] * 3,
                                       background=[0.1, 0.1, 0.12], **render))


def pane_scene(roughness, **render):
    """A glass pane 0.1 thick (two faces, both rough) before a checkered wall, a ball near it and one far."""
    glass = {"color": [1, 1, 1], "ambient": 0.0, "diffuse": 0.0, "specular": 0.0, "transmission": 0.95,
             "ior": 1.5, "roughness": roughness}
    floor = {"color": [0.6, 0.6, 0.6], "ambient": 0.5, "diffuse": 0.6, "specular": 0.0,
             "checker": {"color": [0.25, 0.25, 0.25], "size": 0.5}}
    mats = {"glass": glass, "checks": CHECKS, "red": RED, "floor": floor}
    face = {"type": "rect", "up": [0, 1, 0], "size": [2.0, 1.6], "material": "glass"}
    objects = [{"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "floor"},
               {"type": "plane", "point": [0, 0, -2.1], "normal": [0, 0, 1], "material": "checks"},
               {**face, "center": [0, 1.0, 0.55], "normal": [0, 0, 1]},      # front face, facing the camera
               {**face, "center": [0, 1.0, 0.45], "normal": [0, 0, -1]},     # back face, facing away
               {"type": "sphere", "center": [0.5, 0.9, 0.15], "radius": 0.25, "material": "red"},
               {"type": "sphere", "center": [-0.5, 0.9, -1.5], "radius": 0.25, "material": "red"}]
    camera = {"position": [0, 1.0, 4.5], "look_at": [0, 0.8, 0], "fov": 40}
    return rtref.load_scene(scene_dict(objects, LAMP, mats, camera, max_depth=4, ambient=[0.4] * 3,
                                       background=[0.1, 0.1, 0.12], **render))


ROUGHNESS = [0.0, 0.01, 0.03, 0.1, 0.3]
FUZZY = dict(width=lec.pick(200, 64), height=lec.pick(150, 48), spp=SPP, sampler="jittered")
fuzzy = {name: {r: rtref.render(make(r), **FUZZY) for r in ROUGHNESS}
         for name, make in [("reflection", floor_scene), ("transmission", pane_scene)]}
fig, axes = plt.subplots(2, len(ROUGHNESS), figsize=(3.2 * len(ROUGHNESS), 5.6), layout="constrained")
for row, (name, renders) in enumerate(fuzzy.items()):
    for col, (r, res) in enumerate(renders.items()):
        n = float(lobe_exponent(np.array(r))) if r > 0 else math.inf
        label = "mirror" if name == "reflection" else "clear glass"
        show(axes[row, col], res.image, f"{name}: " + (f"roughness {r} (n = {n:,.0f})" if r else
                                                        f"roughness 0 ({label})"))
lec.save(fig, "06_fuzzy.png")
for name, renders in fuzzy.items():
    for r, res in renders.items():
        print(f"fuzzy {name:12s} roughness {r:<5}: {rays_text(res.stats['rays'])}")


def rms_angle(n):
    """The RMS angle (radians) of the lobe cos^n about its axis: sqrt(integral of alpha^2 p dw)."""
    alpha = np.linspace(0, np.pi / 2, 200001)
    p = lobe_density(np.cos(alpha), np.full_like(alpha, n)) * 2 * np.pi * np.sin(alpha)
    return math.sqrt(np.trapezoid(alpha**2 * p, alpha) / np.trapezoid(p, alpha))


for r in (0.01, 0.03, 0.1, 0.3):
    n = float(lobe_exponent(np.array(r)))
    alpha = np.linspace(0, np.pi / 2, 200001)
    total = np.trapezoid(lobe_density(np.cos(alpha), np.full_like(alpha, n)) * 2 * np.pi * np.sin(alpha), alpha)
    print(f"lobe roughness {r}: n = {n:,.0f}, integral of p over the hemisphere {total:.5f}, "
          f"RMS angle {rms_angle(n):.4f} rad")

# %% [markdown]
# **Converging to the mirror.** With the same samples (same seed) the fuzzy render differs
# from the mirror render only through the spread of the rays. As the roughness goes to 0 the
# difference falls about in proportion to it (a slope near 1 on the log-log plot): the lobe's
# width is `r`, and so is the size of the patch that each reflected point is averaged over.
# For large `r` the difference saturates: the reflection is then a blur of the whole scene.

# %%
SERIES = [0.3, 0.1, 0.03, 0.01, 0.003, 0.001]
CONV = dict(width=lec.pick(96, 48), height=lec.pick(72, 36), spp=lec.pick(4, 1),
            sampler="jittered" if not lec.quick else "center")
fig, axes = plt.subplots(1, 2, figsize=(12, 4.2), layout="constrained")
alpha = np.linspace(0, 40, 800)
for r in (0.03, 0.1, 0.3):
    n = float(lobe_exponent(np.array(r)))
    axes[0].plot(alpha, lobe_density(np.cos(np.radians(alpha)), np.full_like(alpha, n)), label=f"roughness {r}")
axes[0].set_yscale("log")
axes[0].set_ylim(1e-2, 2e3)
axes[0].set_xlabel("angle from the ideal ray (degrees)")
axes[0].set_ylabel("p = (n + 1) / (2 pi) cos^n (per steradian)")
axes[0].set_title("the lobe: the rougher, the wider and lower", fontsize=9)
axes[0].legend(fontsize=8)
for name, make in [("reflection (polished floor)", floor_scene), ("transmission (glass pane)", pane_scene)]:
    mirror = rtref.render(make(0.0), **CONV).image
    errors = [np.abs(rtref.render(make(r), **CONV).image - mirror).mean() for r in SERIES]
    slope = np.polyfit(np.log(SERIES[2:]), np.log(errors[2:]), 1)[0]
    axes[1].loglog(SERIES, errors, "o-", label=f"{name}: slope {slope:.2f}")
    print(f"fuzzy {name}: mean |I_r - I_mirror| for r = {SERIES}: {[f'{e:.2e}' for e in errors]}; "
          f"log-log slope {slope:.2f} for r <= 0.03")
axes[1].loglog(SERIES, np.array(SERIES) * errors[2] / SERIES[2], "k:", lw=0.8, label="proportional to r")
axes[1].set_xlabel("roughness r")
axes[1].set_ylabel("mean |fuzzy - mirror| (linear RGB)")
axes[1].set_title("as roughness -> 0 the render converges to the mirror render", fontsize=9)
axes[1].legend(fontsize=8)
lec.save(fig, "06_fuzzy_convergence.png")

# %% [markdown]
# ## Motion blur
#
# Objects move with their `velocity` while the camera's `shutter` is open; each eye sample
# takes a time, stratified over the pixel's samples, and its shadow and reflection rays see
# the scene at that same time. `scenes/motion_blur.toml` is in the spirit of Thomas
# Porter's "1984": the cue ball shoots towards the pack while two struck balls roll away.
# With the shutter closed (`open = close`) the picture is taken at one instant: sharp, and
# no time samples are drawn. With the shutter open from 0 to 1 the moving balls smear
# along their paths, and so do their shadows and their reflections in the other balls and in
# the table, while the balls at rest stay sharp.

# %%
pool = rtref.load_scene(SCENES / "motion_blur.toml")
shutters = [((0.0, 0.0), "shutter closed at t = 0"), ((1.0, 1.0), "shutter closed at t = 1"),
            ((0.0, 1.0), "shutter open from t = 0 to 1")]
blurred = []
for shutter, label in shutters:
    res = rtref.render(replace(pool, camera=replace(pool.camera, shutter=shutter)), **SIZE, spp=SPP)
    blurred.append((label, res))
    print(f"motion blur, {label}: {sample_counts(res.stats)}; {rays_text(res.stats['rays'])}; "
          f"{res.stats['seconds']:.2f} s")
fig, axes = plt.subplots(1, 3, figsize=(15, 4.3), layout="constrained")
for ax, (label, res) in zip(axes, blurred):
    show(ax, res.image, f"{label}: {res.stats['time_samples']:,} time samples")
lec.save(fig, "06_motion_blur.png")

# %% [markdown]
# **Against the exact time average.** A glowing disk of radius 0.3 moves along `+x` at
# speed 1 in front of an orthographic camera. A point `(X, Y)` is covered for the times
# `|X - c_x - v t| <= h(Y)`, `h = sqrt(R^2 - (Y - c_y)^2)`: one interval, clipped to the
# shutter. Its length, integrated over `X` across a pixel, has a closed form; the integral
# over `Y` is done by the midpoint rule on 64 rows per pixel. Along a row where the disk's
# chord is `2h` long, the streak is `2h + v T` long (`T = t_close - t_open`), with ramps at
# its ends; the blur moves coverage around but keeps its total: the image summed times the
# pixel area is the disk's area `pi R^2` for every shutter interval.

# %%
MB_W, MB_H, MB_VH = lec.pick(96, 48), lec.pick(48, 24), 1.0
MB_PX = MB_VH / MB_H
DISK_C, DISK_R, SPEED = (-0.5, 0.1), 0.3, 1.0


def moving_disk_scene(shutter, spp):
    disk = {"type": "disk", "center": [DISK_C[0], DISK_C[1], 0], "normal": [0, 0, 1], "radius": DISK_R,
            "material": "glow", "velocity": [SPEED, 0, 0]}
    camera = {"type": "orthographic", "position": [0, 0, 5], "look_at": [0, 0, 0], "view_height": MB_VH,
              "shutter": list(shutter)}
    return rtref.load_scene(scene_dict([disk], [], {"glow": EMISSIVE}, camera, width=MB_W, height=MB_H,
                                       spp=spp, sampler="jittered", max_depth=0, ambient=[1, 1, 1]))


def moving_disk_exact(shutter):
    """Each pixel's time-averaged coverage: closed form in x and t, midpoint rule in y."""
    return moving_disk_coverage(-MB_W * MB_PX / 2, MB_VH / 2, MB_PX, MB_W, MB_H, DISK_C, DISK_R, SPEED, shutter)


MB_SPP = lec.pick(64, 16)
fig = plt.figure(figsize=(14, 6.2), layout="constrained")
top, bottom = fig.subfigures(2, 1, height_ratios=[0.8, 1.15])
axes = top.subplots(1, 4)
still = rtref.render(moving_disk_scene((0.0, 0.0), MB_SPP))
open_ = rtref.render(moving_disk_scene((0.0, 1.0), MB_SPP))
exact = moving_disk_exact((0.0, 1.0))
error = open_.image[..., 0] - exact
gray = dict(linear=False, cmap="gray", vmin=0, vmax=1)      # coverage drawn linearly
show(axes[0], still.image[..., 0], "shutter closed at t = 0", **gray)
show(axes[1], open_.image[..., 0], f"shutter open [0, 1], {MB_SPP} samples/pixel", **gray)
show(axes[2], exact, "exact time average", **gray)
im = axes[3].imshow(error, cmap="RdBu_r", vmin=-0.15, vmax=0.15, interpolation="nearest")
axes[3].set_xticks([])
axes[3].set_yticks([])
axes[3].set_title(f"render - exact: mean |error| {np.abs(error).mean():.4f}", fontsize=9)
top.colorbar(im, ax=axes[3], shrink=0.8)
ax = bottom.subplots()
row = MB_H // 2 - int(round(DISK_C[1] / MB_PX))            # the image row through the disk's centre
x = -MB_W * MB_PX / 2 + (np.arange(MB_W) + 0.5) * MB_PX
for k, shutter in enumerate([(0.0, 0.25), (0.0, 0.5), (0.0, 1.0)]):
    res = rtref.render(moving_disk_scene(shutter, MB_SPP))
    ref = moving_disk_exact(shutter)
    line, = ax.plot(x, ref[row], lw=1.2, label=f"exact, shutter {list(shutter)}")
    ax.plot(x, res.image[row, :, 0], "o", ms=3.5, color=line.get_color(), label=f"render, {MB_SPP} spp")
    print(f"moving disk, shutter {list(shutter)}: {res.stats['time_samples']:,} time samples; "
          f"mean |render - exact| {np.abs(res.image[..., 0] - ref).mean():.4f} "
          f"(max {np.abs(res.image[..., 0] - ref).max():.3f}); total coverage x pixel area: render "
          f"{res.image[..., 0].sum() * MB_PX**2:.4f}, exact {ref.sum() * MB_PX**2:.4f}, "
          f"pi R^2 = {math.pi * DISK_R**2:.4f}")
ax.set_xlabel("x (world units)")
ax.set_ylabel("time-averaged coverage")
ax.set_title("the row through the disk's centre: render against the exact average, three shutter "
             "intervals", fontsize=9)
ax.legend(fontsize=7, ncol=3)
lec.save(fig, "06_motion_blur_exact.png")
print(f"moving disk, shutter closed: time_samples {still.stats['time_samples']}; "
      f"shutter open: {open_.stats['time_samples']:,} = {MB_W} x {MB_H} x {MB_SPP}")

# %% [markdown]
# ## Depth of field
#
# A thin lens of radius `aperture` replaces the pinhole: each eye ray starts at its own
# point of the lens (stratified over the disk per pixel) and passes through the point where
# the pinhole ray meets the plane in focus, `focus_distance` in front of the camera. In
# `scenes/depth_of_field.toml` that plane passes through the third (green) ball. Opening the
# aperture blurs everything else, more the farther it is from the plane in focus in the
# ratio `|z - z_f| / z`; `aperture = 0` is exactly the pinhole camera and draws no lens
# samples.

# %%
dof = rtref.load_scene(SCENES / "depth_of_field.toml")
APERTURES = [0.0, 0.05, 0.15, 0.3]
DOF_SIZE = dict(width=lec.pick(200, 64), height=lec.pick(150, 48))
fig, axes = plt.subplots(1, len(APERTURES), figsize=(3.6 * len(APERTURES), 3.2), layout="constrained")
for ax, a in zip(axes, APERTURES):
    res = rtref.render(replace(dof, camera=replace(dof.camera, aperture=a)), **DOF_SIZE, spp=lec.pick(32, 4))
    show(ax, res.image, f"aperture {a}" + (" (pinhole)" if a == 0 else "") + f": {res.stats['lens_samples']:,} "
         "lens samples")
    print(f"depth of field, aperture {a}: {sample_counts(res.stats)}; {rays_text(res.stats['rays'])}")
lec.save(fig, "06_depth_of_field.png")
_, _, w = camera_frame(dof.camera)
z_f = dof.camera.focus_distance
pixel = 2 * z_f * math.tan(math.radians(dof.camera.fov) / 2) / DOF_SIZE["height"]   # on the plane in focus
for o in dof.objects:
    if o.type == "sphere":
        z = float(np.dot(np.subtract(o.center, dof.camera.position), -w))
        d = circle_of_confusion(dof.camera.aperture, z_f, z)
        print(f"  ball {o.material:6s} at depth {z:5.2f}: blur disk 2 A |z - z_f| / z = {d:.4f} on the plane in "
              f"focus, {d / pixel:5.1f} pixels at {DOF_SIZE['height']} rows (aperture {dof.camera.aperture})")

# %% [markdown]
# **The circle of confusion, measured.** A small glowing sphere at depth `z`, camera at the
# origin, lens radius `A = 0.25` focused at `z_f = 5`, a field of view that makes one pixel
# 0.02 wide on the plane in focus. Through lens point `l` the sphere's image is its pinhole
# image shifted in proportion to `l`, so the render is that image convolved with the blur
# disk and the pixel's box, and their second moments add:
# `<r^2> = R_blur^2 / 2 + R_sphere^2 / 2 + 1/6` (a uniform disk of radius `R` has
# `<r^2> = R^2 / 2`; the pixel box adds `1/12` per axis). Solving for `R_blur` gives the
# measured diameter, to compare with `2 A |z - z_f| / z`, which tends to the lens diameter
# `2 A` far away and grows without bound close to the camera.

# %%
COC_A, COC_F, COC_PX, COC_N = 0.25, 5.0, 0.02, 61
DEPTHS = lec.pick([2.0, 2.5, 3.5, 4.5, 5.0, 6.0, 8.0, 12.0, 20.0, 40.0], [2.5, 5.0, 10.0])


def blur_spot(z, spp):
    radius = min(0.05 * max(z / COC_F, 1.0), 0.2)          # small, but still some pixels far away
    fov = math.degrees(2 * math.atan(COC_N / 2 * COC_PX / COC_F))
    d = scene_dict([{"type": "sphere", "center": [0, 0, -z], "radius": radius, "material": "glow"}], [],
                   {"glow": EMISSIVE}, {"position": [0, 0, 0], "look_at": [0, 0, -1], "fov": fov,
                                        "aperture": COC_A, "focus_distance": COC_F},
                   width=COC_N, height=COC_N, spp=spp, sampler="jittered", max_depth=0, ambient=[1, 1, 1])
    image = rtref.render(rtref.load_scene(d)).image[..., 0]
    sphere_px = COC_F * math.tan(math.asin(radius / z)) / COC_PX           # its pinhole image's radius
    return image, 2 * measured_blur_radius(image, sphere_px) * COC_PX


spots = {z: blur_spot(z, lec.pick(256, 32)) for z in DEPTHS}
fig = plt.figure(figsize=(13, 6.6), layout="constrained")
top, bottom = fig.subfigures(2, 1, height_ratios=[1, 1.6])
shown = [z for z in DEPTHS if z in (2.5, 3.5, 5.0, 10.0, 12.0, 40.0)]
for ax, z in zip(top.subplots(1, len(shown)), shown):
    image, measured = spots[z]
    show(ax, image / image.max(), f"z = {z}: measured {measured:.3f}", linear=False, cmap="magma", vmin=0, vmax=1)
    predicted = circle_of_confusion(COC_A, COC_F, z) / COC_PX
    ax.add_patch(plt.Circle((COC_N / 2 - 0.5, COC_N / 2 - 0.5), predicted / 2, fill=False, ec="cyan", lw=0.8))
ax = bottom.subplots()
zz = np.linspace(1.8, 45, 500)
ax.plot(zz, circle_of_confusion(COC_A, COC_F, zz), color="0.3", label="predicted 2 A |z - z_f| / z")
ax.plot(DEPTHS, [spots[z][1] for z in DEPTHS], "o", color="tab:red", label="measured (second moment of the render)")
ax.axhline(2 * COC_A, color="0.6", ls=":", lw=0.8, label="lens diameter 2 A")
ax.axvline(COC_F, color="tab:green", ls="--", lw=0.8, label="plane in focus z_f")
ax.set_xscale("log")
ax.set_xticks([2, 3, 5, 10, 20, 40], ["2", "3", "5", "10", "20", "40"])
ax.set_xticks([], minor=True)
ax.set_xlabel("depth z of the point")
ax.set_ylabel("blur diameter on the plane in focus")
ax.set_title(f"circle of confusion, lens radius A = {COC_A}, focus z_f = {COC_F} (above: each spot scaled "
             "to its peak, the cyan circle of the predicted diameter)", fontsize=9)
ax.legend(fontsize=8)
lec.save(fig, "06_circle_of_confusion.png")
for z in DEPTHS:
    predicted = circle_of_confusion(COC_A, COC_F, z)
    print(f"circle of confusion at z = {z:5.1f}: predicted {predicted:.4f}, measured {spots[z][1]:.4f}")

# %% [markdown]
# ## Penumbrae from area lights
#
# A point light is either seen or hidden, so its shadows have hard edges. An area light
# (`rect`, `disk`, `sphere`) can be partly hidden: where all of it is hidden lies the
# *umbra*, where part of it is the *penumbra*, whose brightness is the part still seen.
# Each shading point sends `samples` shadow rays (kind `area_shadow`) to stratified points
# of the light, and each pixel sample draws its own, so the pixel's samples together cover
# the light in `spp x samples` cells. After Cook's "penumbra and blurry reflection"
# (`scenes/penumbra_glossy.toml`): the same scene with a point light at the lamp's centre
# and a perfectly polished table and ball (Whitted), with the area light, and with the area
# light and the rough table and ball of the scene file. A shadow is sharp where it starts,
# at the foot of the object that casts it, and softens with the distance from it (compare
# the ball's shadow on the table with the card's on the wall); the table's reflections blur
# the same way, and the ball's own reflections of the room blur a little (roughness 0.04).

# %%
cook = rtref.load_scene(SCENES / "penumbra_glossy.toml")
lamp = cook.lights[0]
point_lamp = PointLight(position=lamp.position, intensity=lamp.intensity, color=lamp.color)
mirrors = {**cook.materials, "table": replace(cook.materials["table"], roughness=0.0),
           "chrome": replace(cook.materials["chrome"], roughness=0.0)}
variants = [("point light, mirror table and ball (Whitted)", replace(cook, lights=(point_lamp,), materials=mirrors)),
            (f"{lamp.size[0]} x {lamp.size[1]} area light, mirror table and ball", replace(cook, materials=mirrors)),
            (f"area light, roughness {cook.materials['table'].roughness} (table) and "
             f"{cook.materials['chrome'].roughness} (ball)", cook)]
fig, axes = plt.subplots(1, 3, figsize=(15, 4.3), layout="constrained")
for ax, (label, scene) in zip(axes, variants):
    res = rtref.render(scene, **SIZE, spp=SPP)
    show(ax, res.image, label)
    pixels = SIZE["width"] * SIZE["height"]
    per_pixel = {k: v / pixels for k, v in res.stats["rays"].items()}
    print(f"penumbra scene, {label}: {rays_text(res.stats['rays'])}; per pixel "
          + ", ".join(f"{k} {v:.1f}" for k, v in per_pixel.items()) + f"; {res.stats['seconds']:.2f} s")
lec.save(fig, "06_penumbra.png")

# %% [markdown]
# **Against Lambert's polygon formula.** A square light `[-1, 1]^2` at height 2 facing down,
# a black half-plane `x < 0` at height 1, a white diffuse floor at height 0. A point of the
# light `(q, 2, z)` is seen from the floor point `(x, 0, z')` when the segment between them
# passes height 1 at `(x + q) / 2 >= 0`, so the visible part of the light is the rectangle
# `q >= max(-1, -x)`: all of it for `x >= 1`, none for `x <= -1` (the umbra), a growing
# strip in between (the penumbra). Its irradiance is exact by Lambert's formula
# (`rtref.signals.references.penumbra_irradiance`). The light
# emits unit radiance (`intensity` 4 over its area 4, `falloff = "inverse_square"`), so a
# pixel of the white floor (`kd = 1`) shows the irradiance in units of the radiance: the
# reference numbers 0.1164, 0.3761, 0.5841 at `x = -0.5, 0, 0.5`. The irradiance with the
# whole light seen is not constant either (0.5666 at `x = 1`, less than at 0.5: the light is
# then off to one side), so the second curve divides by it: the fraction of the light's
# irradiance that gets past the edge, which rises from 0 to 1 across the penumbra.


# %%
def penumbra_scene(width, height, view_height, samples, spp=1, sampler="center"):
    light = {"type": "rect", "position": [0, 2, 0], "normal": [0, -1, 0], "up": [0, 0, 1], "size": [2, 2],
             "intensity": 4.0, "falloff": "inverse_square", "samples": samples}
    edge = {"type": "rect", "center": [-50, 1, 0], "normal": [0, 1, 0], "up": [0, 0, 1], "size": [100, 100],
            "material": "black"}
    floor = {"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "white"}
    camera = {"type": "orthographic", "position": [0, 0.5, 0], "look_at": [0, 0, 0], "up": [0, 0, -1],
              "view_height": view_height}             # below the occluder, looking down; image right = +x
    return rtref.load_scene(scene_dict([floor, edge], [light], {"white": WHITE, "black": BLACK}, camera,
                                       width=width, height=height, spp=spp, sampler=sampler, max_depth=0))


print(f"Lambert reference at x = -1, -0.5, 0, 0.5, 1: "
      f"{np.round(penumbra_irradiance([-1, -0.5, 0, 0.5, 1])[0], 4).tolist()} (unit: the light's radiance)")
PW, PH = lec.pick(200, 80), lec.pick(100, 40)
top_view = rtref.render(penumbra_scene(PW, PH, 3.0, lec.pick(16, 4), spp=lec.pick(4, 1),
                                       sampler="jittered" if not lec.quick else "center"))
gx = -3 + 6 * (np.arange(PW) + 0.5) / PW
gz = -(1.5 - 3 * (np.arange(PH) + 0.5) / PH)             # image up is -z
exact_2d = penumbra_irradiance(gx[None, :], gz[:, None])[0]
LINE_W, LINE_M = lec.pick(161, 81), lec.pick(256, 64)
line = rtref.render(penumbra_scene(LINE_W, 1, 4 / LINE_W, LINE_M))
lx = -2 + 4 * (np.arange(LINE_W) + 0.5) / LINE_W
seen, full = penumbra_irradiance(lx)
rendered = line.image[0, :, 0]

fig = plt.figure(figsize=(14, 7.4), layout="constrained")
top, bottom = fig.subfigures(2, 1, height_ratios=[1, 1.25])
axes = top.subplots(1, 3)
vmax = exact_2d.max()
show(axes[0], top_view.image[..., 0], f"render: {top_view.stats['rays']['area_shadow'] / (PW * PH):.0f} "
     "shadow rays per pixel", linear=False, cmap="inferno", vmin=0, vmax=vmax)
show(axes[1], exact_2d, "exact (Lambert's polygon formula)", linear=False, cmap="inferno", vmin=0, vmax=vmax)
diff = top_view.image[..., 0] - exact_2d
im = axes[2].imshow(diff, cmap="RdBu_r", vmin=-0.1, vmax=0.1, interpolation="nearest")
axes[2].set_xticks([])
axes[2].set_yticks([])
axes[2].set_title(f"render - exact: RMS {np.sqrt(np.mean(diff**2)):.4f}", fontsize=9)
top.colorbar(im, ax=axes[2], shrink=0.8)
for ax in axes:
    for xb in (-1, 1):
        ax.axvline((xb + 3) / 6 * PW - 0.5, color="w" if ax is not axes[2] else "k", ls=":", lw=0.7)
top.suptitle("the floor seen from above (x from -3 to 3, z from -1.5 to 1.5); the occluder's edge is over x = 0",
             fontsize=9)
ax = bottom.subplots()
ax.axvspan(-2, -1, color="0.85", label="umbra: none of the light seen")
ax.axvspan(-1, 1, color="0.93", label="penumbra: part of it seen")
ax.plot(lx, seen, color="k", lw=1.2, label="exact irradiance (Lambert)")
ax.plot(lx, rendered, "o", ms=3, color="tab:red", label=f"render, {LINE_M} light samples per point")
ax.plot(lx, seen / full, color="tab:blue", lw=1, ls="--", label="exact fraction of the unoccluded irradiance")
ax.plot(lx, rendered / full, "s", ms=2.5, color="tab:blue", label="render / unoccluded")
ax.set_xlim(-2, 2)
ax.set_xlabel("x on the floor (z = 0)")
ax.set_ylabel("irradiance (unit: the light's radiance) or fraction")
ax.set_title("across the penumbra of a square light behind a half-plane", fontsize=9)
ax.legend(fontsize=7, loc="upper left")
lec.save(fig, "06_penumbra_exact.png")
error = rendered - seen
print(f"penumbra line, {LINE_M} light samples per point: RMS error {np.sqrt(np.mean(error**2)):.4f}, "
      f"max {np.abs(error).max():.4f}; umbra (x <= -1) exactly 0: {bool(np.all(rendered[lx <= -1] == 0))}; "
      f"rays: {rays_text(line.stats['rays'])}")
for xv in (-0.5, 0.0, 0.5):
    k = int(np.argmin(np.abs(lx - xv)))
    print(f"  x = {lx[k]:+.3f}: render {rendered[k]:.4f}, exact {seen[k]:.4f} ({seen[k] / full[k]:.3f} of the "
          f"unoccluded {full[k]:.4f})")
print(f"penumbra top view {PW}x{PH}: RMS error {np.sqrt(np.mean(diff**2)):.4f}; {rays_text(top_view.stats['rays'])}")

# %% [markdown]
# ## Importance sampling
#
# The lecture's scheme: divide the sample space into blocks of equal area under the
# weighting function, give each pixel sample a different (random) block, and perturb it
# randomly within the block. The stratified points of the unit square are the pixel's
# blocks of equal *area*; a map that stretches the square so that each block holds the same
# *weight* turns them into blocks of equal weight. For the glossy lobe that map is the
# inverse of the lobe's distribution (`cos(alpha) = (1 - u1)^(1 / (n + 1))`); for an area
# light the weight `cos(theta_r) cos(theta_l) / r^2` is tabulated on a 6 x 6 grid of the
# light per shading point (`rtref.lights.importance.BlockTable`). Each patch of colour below is the
# image of one of the 16 strata, and the dots are the 16 samples of one pixel.

# %%
N_LOBE = 20.0                                             # roughness 0.3
BLOCK_COLORS = plt.get_cmap("tab20")([0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 1, 3, 5, 7, 9, 11])
RES = lec.pick(400, 160)                                  # pixels of each panel


def lobe_blocks(importance):
    """The stratum (0..15) that each direction of the hemisphere (seen from above) comes from, or -1 outside."""
    c = (np.arange(RES) + 0.5) / RES * 2 - 1
    x, y = np.meshgrid(c, -c)
    s2 = x * x + y * y
    cos_alpha = np.sqrt(np.clip(1 - s2, 0, 1))
    u1 = 1 - (cos_alpha ** (N_LOBE + 1) if importance else cos_alpha)        # the inverse of the map
    u2 = np.mod(np.arctan2(y, x) / (2 * np.pi), 1)
    block = stratum_of(np.stack([u1.ravel(), u2.ravel()], 1)).reshape(RES, RES)
    return np.where(s2 <= 1, block, -1)


def table_blocks(table):
    """The stratum of each point of the light's unit square under a one-point BlockTable (inverse of its map)."""
    k = table.k
    w = table.weight[0]
    row_w = w.sum(axis=1)
    g = (np.arange(RES) + 0.5) / RES
    i = np.minimum((g * k).astype(int), k - 1)
    u1 = (np.cumsum(row_w)[i] - row_w[i] + (g * k - i) * row_w[i]) / row_w.sum()     # marginal CDF of x
    cum = np.cumsum(w, axis=1)
    u2 = (cum[i[:, None], i[None, :]] - w[i[:, None], i[None, :]]
          + (g * k - i)[None, :] * w[i[:, None], i[None, :]]) / row_w[i][:, None]   # conditional CDF of y
    u = np.stack(np.broadcast_arrays(u1[:, None], u2), -1).reshape(-1, 2)
    return stratum_of(u).reshape(RES, RES)                 # [x index, y index]


def draw_blocks(ax, block, extent):
    rgb = np.where(block[..., None] >= 0, BLOCK_COLORS[np.maximum(block, 0), :3], 1.0)
    ax.imshow(rgb, extent=extent, interpolation="nearest")
    ax.set_xticks([])
    ax.set_yticks([])


big = RectSource(RectLight(position=(0, 0.5, 0), normal=(0, -1, 0), up=(0, 0, 1), size=(3.0, 3.0),
                           falloff="inverse_square"), np.float64)
where = np.array([[0.6, 0.0, 0.3]])                       # a floor point 0.5 below the 3 x 3 light
pixel_light_u = dims.light(0, 1)[:, 0]                    # the 16 light samples of the pixel above
light_sampler = LightSampler(big, np.repeat(where, N_DIM, 0), np.tile([0.0, 1.0, 0.0], (N_DIM, 1)), True)
assert len(light_sampler.near) == N_DIM                   # near enough for a table
pixel_light, _ = light_sampler.table.sample(pixel_light_u)


def light_weight(uv):
    """The weight cos(theta_r) cos(theta_l) / r^2 of light points ``uv`` seen from ``where`` (normal +y)."""
    q, n_q = big.points(uv)
    d = q - where
    r2 = (d * d).sum(-1)
    return np.maximum(d[:, 1], 0) * np.maximum(-(n_q * d).sum(-1), 0) / r2**2


fig, axes = plt.subplots(1, 4, figsize=(16, 4.6), layout="constrained")
z_axis = np.tile([0.0, 0.0, 1.0], (N_DIM, 1))
for ax, importance in zip(axes[:2], (False, True)):
    draw_blocks(ax, lobe_blocks(importance), (-1, 1, -1, 1))
    d16, _ = sample_lobe(z_axis, np.full(N_DIM, N_LOBE), dims.lobe("reflection", 1), importance)
    ax.scatter(d16[:, 0], d16[:, 1], c="k", s=14)
    for frac in (0.5, 0.9):                                # the cones that hold half and 90 % of the weight
        ax.add_patch(plt.Circle((0, 0), math.sqrt(1 - (1 - frac) ** (2 / (N_LOBE + 1))), fill=False, ec="k",
                                ls="--", lw=0.8))
    ax.set_title(("uniform: equal solid angle" if importance is False else "importance: equal weight")
                 + f"\nlobe n = {N_LOBE:.0f} from above (dashed: 50 %, 90 % of it)", fontsize=9)
grid_uv = (np.stack(np.meshgrid((np.arange(RES) + 0.5) / RES, (np.arange(RES) + 0.5) / RES, indexing="ij"), -1)
           .reshape(-1, 2))
weight_map = light_weight(grid_uv).reshape(RES, RES)       # [x index, y index]
identity = stratum_of(grid_uv).reshape(RES, RES)
for ax, block, pts, label in [(axes[2], identity, pixel_light_u, "uniform: equal area"),
                              (axes[3], table_blocks(light_sampler.table), pixel_light, "importance: equal weight")]:
    draw_blocks(ax, block.T, (0, 1, 1, 0))
    g = (np.arange(RES) + 0.5) / RES
    ax.contour(g, g, weight_map.T, levels=weight_map.max() * np.array([0.25, 0.5, 0.75]), colors="k",
               linewidths=0.7)
    ax.scatter(pts[:, 0], pts[:, 1], c="k", s=14)
    ax.set_title(f"{label}\n3 x 3 light 0.5 above the point (contours: weight)", fontsize=9)
lec.save(fig, "06_importance_blocks.png")
edges = 1 - np.arange(5) / 4                               # cos(alpha) at the rings of the uniform strata
ring_weight = (edges[:-1] ** (N_LOBE + 1) - edges[1:] ** (N_LOBE + 1)) / 4
print(f"lobe n = {N_LOBE:.0f}: weight held by each uniform block, ring by ring from the axis: "
      f"{np.round(ring_weight, 4).tolist()} (importance: 1/16 = {1 / 16:.4f} each)")
g128 = (np.arange(128) + 0.5) / 128
dense = np.stack(np.meshgrid(g128, g128, indexing="ij"), -1).reshape(-1, 2)   # midpoints of the square
dense_uv, dense_pdf = LightSampler(big, np.repeat(where, len(dense), 0), np.tile([0.0, 1.0, 0.0], (len(dense), 1)),
                                   True).table.sample(dense)
uniform_share = np.bincount(stratum_of(dense), light_weight(dense), minlength=16)
importance_share = np.bincount(stratum_of(dense), light_weight(dense_uv) / dense_pdf, minlength=16)
uniform_share, importance_share = uniform_share / uniform_share.sum(), importance_share / importance_share.sum()
print(f"area light, 3 x 3 at 0.5 above the point: share of its weight in each of the 16 blocks: uniform "
      f"{uniform_share.min():.4f} to {uniform_share.max():.4f}, importance {importance_share.min():.4f} to "
      f"{importance_share.max():.4f} (equal would be {1 / 16:.4f}; the table has 6 x 6 cells and a floor, "
      "so the blocks are only nearly equal)")

# %% [markdown]
# **At equal cost.** Importance sampling changes where the samples go, not how many there
# are: rendered with `importance = True` and `False`, a scene draws the same eye rays and
# the same number of light and lobe samples per shading point. (Uniform sampling even
# traces a few *fewer* rays: a sample that lands where the weight is zero, on the far side
# of a narrow lobe where `cos^n` underflows or on a part of the light facing away, casts
# no ray at all; such samples are simply wasted. The weight cutoff is set to 0 here, so
# that neither estimator drops anything else.) Rendered with several seeds, the variance of
# each pixel over the seeds measures the noise. Three cases: a large light close over a
# white floor (one light sample per pixel sample; the weight `cos cos / r^2` is strongly
# peaked under each point), the glossy floor of roughness 0.15 reflecting a checkered wall,
# and Cook's scene, whose table (roughness 0.12, `n = 137`) and chrome ball (0.04,
# `n = 1248`) have narrow lobes: uniform directions over the hemisphere seldom fall into
# them, and the few that do carry a weight up to `n + 1`, hence the fireflies. Both
# estimators have the same mean; the variance ratio is about the factor of samples that
# uniform sampling would need to match importance sampling, and dividing by the ratio of
# the times (building the light tables costs time) gives the gain at equal time.

# %%
SEEDS = lec.pick(8, 3)


def near_light_scene(size):
    light = {"type": "rect", "position": [0, 0.5, 0], "normal": [0, -1, 0], "up": [0, 0, 1], "size": [3, 3],
             "falloff": "inverse_square", "samples": 1}
    floor = {"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "white"}
    camera = {"type": "orthographic", "position": [0, 0.1, 0], "look_at": [0, 0, 0], "up": [0, 0, -1],
              "view_height": 3}
    return rtref.load_scene(scene_dict([floor], [light], {"white": WHITE}, camera, width=size, height=size,
                                       spp=4, sampler="jittered", max_depth=0))


def glossy_wall_scene(width, height):
    mats = {"floor": {"color": [0, 0, 0], "ambient": 0, "diffuse": 0, "specular": 0, "reflection": 0.9,
                      "roughness": 0.15}, "wall": {**EMISSIVE, "checker": {"color": [0.1, 0.1, 0.1], "size": 0.5}}}
    objects = [{"type": "plane", "point": [0, -1, 0], "normal": [0, 1, 0], "material": "floor"},
               {"type": "plane", "point": [0, 0, -3], "normal": [0, 0, 1], "material": "wall"}]
    return rtref.load_scene(scene_dict(objects, [], mats, {"position": [0, 0, 3], "look_at": [0, -1, 0], "fov": 40},
                                       width=width, height=height, spp=4, sampler="jittered", max_depth=1,
                                       ambient=[1, 1, 1], background=[0.2, 0.2, 0.2]))


cases = [("large light close over a floor", near_light_scene(lec.pick(64, 24))),
         ("glossy floor, roughness 0.15", glossy_wall_scene(lec.pick(96, 32), lec.pick(72, 24))),
         ("Cook's penumbra and blurry reflection",
          with_overrides(cook, width=lec.pick(120, 48), height=lec.pick(90, 36), spp=4))]
fig, axes = plt.subplots(len(cases), 4, figsize=(14, 3.0 * len(cases) + 0.4), layout="constrained")
for row, (label, scene) in enumerate(cases):
    runs = {}
    for importance in (False, True):
        results = [rtref.render(scene, seed=s, importance=importance, weight_cutoff=0.0) for s in range(SEEDS)]
        images = np.array([r.image for r in results])
        runs[importance] = dict(images=images, var=images.var(axis=0, ddof=1).mean(), mean=images.mean(),
                                rays=results[0].stats["rays"], seconds=sum(r.stats["seconds"] for r in results))
    u, i = runs[False], runs[True]
    ratio = u["var"] / i["var"]
    std_max = np.sqrt(u["images"].var(axis=0).mean(-1)).max()
    vmax = max(np.percentile(u["images"][0], 99), np.percentile(i["images"][0], 99.5))
    show(axes[row, 0], np.clip(u["images"][0] / vmax, 0, 1), f"{label}\nuniform, seed 0")
    show(axes[row, 1], np.clip(i["images"][0] / vmax, 0, 1), "importance, seed 0 (same samples)")
    for col, run, name in [(2, u, "uniform"), (3, i, "importance")]:
        std = np.sqrt(run["images"].var(axis=0, ddof=1).mean(-1))
        axes[row, col].imshow(std, cmap="viridis", vmin=0, vmax=np.percentile(np.sqrt(
            u["images"].var(axis=0, ddof=1).mean(-1)), 99), interpolation="nearest")
        axes[row, col].set_xticks([])
        axes[row, col].set_yticks([])
        axes[row, col].set_title(f"{name}: per-pixel std over {SEEDS} seeds\nmean variance {run['var']:.2e}"
                                 + (f" (ratio {ratio:.0f})" if name == "uniform" else ""), fontsize=9)
    print(f"importance, {label}: variance uniform {u['var']:.3e}, importance {i['var']:.3e}, ratio {ratio:.1f}; "
          f"means {u['mean']:.4f} and {i['mean']:.4f}; time {u['seconds']:.2f} s and {i['seconds']:.2f} s over "
          f"{SEEDS} seeds, gain at equal time {ratio * u['seconds'] / i['seconds']:.1f}")
    print(f"  rays, seed 0: uniform {rays_text(u['rays'])}; importance {rays_text(i['rays'])}")
lec.save(fig, "06_importance.png")

# %% [markdown]
# ## All at once
#
# Cook's point, in one render: Cook's scene with the white ball rolling to the right, the
# lens focused on the chrome ball, the area light and the rough table, at 16 samples per
# pixel. There is still exactly one eye ray per sample; each of them carries its own lens
# point and time, and its shading points draw their own light and lobe samples. Drawing
# every dimension independently on its own 4 x 4 grid of strata would need
# `16^4 = 65,536` samples per pixel for the lens, the time, the light and one bounce's lobe;
# stratifying each dimension over the pixel's samples and shuffling them takes 16.

# %%
ball = next(k for k, o in enumerate(cook.objects) if o.type == "sphere" and o.material == "white")
chrome = next(o for o in cook.objects if o.type == "sphere" and o.material == "chrome")
_, _, w = camera_frame(cook.camera)
focus = float(np.dot(np.subtract(chrome.center, cook.camera.position), -w))
objects = list(cook.objects)
objects[ball] = replace(objects[ball], velocity=(0.5, 0.0, 0.0))
everything = replace(cook, objects=tuple(objects),
                     camera=replace(cook.camera, aperture=0.2, focus_distance=focus, shutter=(0.0, 1.0)))
ALL_SPP = 16
together = rtref.render(everything, **SIZE, spp=ALL_SPP, sampler="jittered")
stats = together.stats
pixels = SIZE["width"] * SIZE["height"]
fig, axes = plt.subplots(1, 2, figsize=(13, 4.4), layout="constrained", width_ratios=[1.35, 1])
show(axes[0], together.image, f"depth of field + motion blur + penumbrae + fuzzy reflection, {ALL_SPP} samples/pixel")
kinds = sorted(stats["rays"], key=lambda k: -stats["rays"][k])
values = [stats["rays"][k] / pixels for k in kinds] + [stats["lens_samples"] / pixels, stats["time_samples"] / pixels]
names = kinds + ["lens samples", "time samples"]
bars = axes[1].barh(names[::-1], values[::-1], color=["0.6", "0.6"] + ["tab:blue"] * len(kinds))
axes[1].bar_label(bars, fmt="%.1f", fontsize=8)
axes[1].set_xlim(0, 1.15 * max(values))
axes[1].set_xlabel("per pixel")
axes[1].set_title(f"one pass: {ALL_SPP} eye rays per pixel carry every dimension", fontsize=9)
lec.save(fig, "06_all_at_once.png")
print(f"all at once, {SIZE['width']}x{SIZE['height']}, {ALL_SPP} spp: effects {stats['effects']}")
print(f"  {rays_text(stats['rays'])}; {sample_counts(stats)}; {stats['seconds']:.2f} s")
print(f"  eye rays = lens samples = time samples = {pixels:,} pixels x {ALL_SPP}: "
      f"{stats['rays']['eye'] == stats['lens_samples'] == stats['time_samples'] == pixels * ALL_SPP}; "
      f"focus distance {focus:.3f} (the chrome ball)")

# %%
lec.finish()
