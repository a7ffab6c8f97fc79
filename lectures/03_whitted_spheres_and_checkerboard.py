# %% [markdown]
# # Lecture 3: Whitted's spheres and checkerboard (1980)
#
# **What it teaches.** The picture that introduced recursive ray tracing: in "An Improved
# Illumination Model for Shaded Display" (1980) Turner Whitted showed a mirror-like sphere
# and a glass sphere floating over a red and yellow checkerboard. Every effect of lecture 1
# is in it at once: shadows (the glass sphere's is lighter, because its shadow rays pass
# through glass), reflections of the floor and of the other sphere, and the floor seen
# upside down through the glass. Here it is recreated from `scenes/whitted.toml`, and the
# tracer's bookkeeping says how many rays of each kind the picture cost.
#
# **Formulas.** The Whitted model at a hit point (`C` the surface colour, `S_j` the shadow
# ray's transmittance, `R_j` the mirror direction of `L_j`, `V` towards the viewer):
#
# `I = ka Ia C + sum_j S_j I_j (kd C (N.L_j) + ks (R_j.V)^n) + kr I_reflected + kt I_transmitted`.
#
# A ray's *weight* is the product of the `kr` / `kt` factors on its path from the eye; a ray
# whose weight falls below the cutoff (default 1/256, one step of an 8-bit pixel) is not
# traced, as it cannot change the pixel by more than that.
#
# **rtref functions introduced.** `rtref.plan_effects`, `result.stats` (`"rays"`,
# `"seconds"`, `"effects"`), the `weight_cutoff` setting of `rtref.render`.

# %%
FIGURES = [
    "03_whitted.png",
    "03_ray_counts.png",
    "03_local_and_global.png",
]
MAIN_FIGURES = ["03_whitted.png", "03_ray_counts.png"]

# %%
import numpy as np

import rtref
from _common import SCENES, Lecture, montage, rays_text, show

lec = Lecture(FIGURES)
import matplotlib.pyplot as plt  # noqa: E402

KINDS = ["eye", "shadow", "reflection", "transmission"]
COLORS = {"eye": "black", "shadow": "orange", "reflection": "tab:blue", "transmission": "tab:green"}

# %% [markdown]
# ## The recreation
#
# The scene asks for the effects below (`plan_effects` reads them off the materials and
# lights before anything is traced, so that no stage runs that cannot change the image).

# %%
scene = rtref.load_scene(SCENES / "whitted.toml")
size = dict(width=lec.pick(640, 160), height=lec.pick(480, 120))
print(f"planned effects: {sorted(rtref.plan_effects(scene))}")
result = rtref.render(scene, **size)
stats = result.stats
rays = stats["rays"]
pixels = size["width"] * size["height"]
print(f"{size['width']}x{size['height']}, max_depth {stats['max_depth']}, {stats['seconds']:.2f} s, "
      f"{stats['rays_total'] / stats['seconds'] / 1e6:.2f} M rays/s")
for kind in KINDS:
    print(f"  {kind:12s} {rays.get(kind, 0):>10,}  ({rays.get(kind, 0) / pixels:.2f} per pixel)")
print(f"  {'total':12s} {stats['rays_total']:>10,}  ({stats['rays_total'] / pixels:.2f} per pixel)")
print(f"effects that ran: {stats['effects']}")

fig, ax = plt.subplots(figsize=(8, 6.4), layout="constrained")
show(ax, result.image, "Spheres and checkerboard after Whitted (1980), scenes/whitted.toml\n"
     f"{rays_text(rays)}")
lec.save(fig, "03_whitted.png")

# %% [markdown]
# ## Where the rays go
#
# Each pixel costs one eye ray; every hit casts one shadow ray per light (here one light),
# unless it faces away from it; the mirror sphere spawns a reflection ray per hit, the glass
# one a reflection and a transmission ray. So the counts follow the areas of the image the
# spheres cover, and how often their rays bounce between them. Raising `max_depth` shows
# where the tree stops growing: most paths leave the scene (the sky) or fall below the
# weight cutoff after a few bounces.

# %%
depths = range(0, lec.pick(9, 6))
by_depth = {d: rtref.render(scene, max_depth=d, **size).stats["rays"] for d in depths}
fig, axes = plt.subplots(1, 2, figsize=(12, 4.2), layout="constrained")
ax = axes[0]
counts = [rays.get(k, 0) for k in KINDS]
bars = ax.bar(KINDS, counts, color=[COLORS[k] for k in KINDS])
ax.bar_label(bars, [f"{c:,}" for c in counts], fontsize=8)
ax.set_ylabel("rays traced")
ax.set_title(f"rays by kind, max_depth {stats['max_depth']} ({stats['rays_total'] / pixels:.2f} rays per pixel)",
             fontsize=9)
ax = axes[1]
bottom = np.zeros(len(depths))
for kind in KINDS:
    values = np.array([by_depth[d].get(kind, 0) for d in depths]) / pixels
    ax.bar(list(depths), values, bottom=bottom, color=COLORS[kind], label=kind)
    bottom += values
ax.set_xlabel("max_depth")
ax.set_ylabel("rays per pixel")
ax.set_title("rays per pixel as the recursion deepens", fontsize=9)
ax.legend(fontsize=8)
lec.save(fig, "03_ray_counts.png")
print("max_depth  rays per pixel")
for d in depths:
    print(f"{d:9d}  {sum(by_depth[d].values()) / pixels:.3f}   {rays_text(by_depth[d])}")

# %% [markdown]
# ## Local and global illumination
#
# With `max_depth = 0` only the local model is evaluated at the first hit (ambient, diffuse
# and specular, with shadow rays). Everything else, the images in the mirror, the view
# through the glass, is what the recursion adds. The weight cutoff makes this cheaper
# without visible change: the numbers below compare it with tracing every ray to
# `max_depth`.

# %%
local = rtref.render(scene, max_depth=0, **size)
difference = np.clip(result.image - local.image, 0, None)
fig, _ = montage([local.image, result.image, difference],
                 ["local illumination only (max_depth 0)", f"recursive (max_depth {stats['max_depth']})",
                  "what the reflection and transmission rays add"], width=4.2)
lec.save(fig, "03_local_and_global.png")

exhaustive = rtref.render(scene, weight_cutoff=0.0, **size)
saved = exhaustive.stats["rays_total"] - stats["rays_total"]
change = np.abs(exhaustive.image - result.image).max()
print(f"weight cutoff {stats['weight_cutoff']:.6f}: {stats['rays_total']:,} rays; without it "
      f"{exhaustive.stats['rays_total']:,} ({saved:,} more), largest pixel change {change:.5f} "
      f"(one 8-bit step is {1 / 255:.5f})")

# %%
lec.finish()
