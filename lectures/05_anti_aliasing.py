# %% [markdown]
# # Lecture 5: Anti-aliasing
#
# **What it teaches.** The remedies for the aliasing of lecture 4, and what each one costs.
# *Supersampling* shoots several rays through each pixel on a regular grid (3 x 3, 4 x 4) and
# averages them (a box filter): it raises the Nyquist limit, but patterns finer than the new
# limit still alias. *Adaptive supersampling* starts with the corners and the centre of each
# pixel and subdivides only where those samples disagree: most pixels stay cheap, but a
# detail that falls between the first samples is never seen. *Jittering* moves each sample
# to a random place within its cell: the sampling rate stays the same, but the regularity
# that lets a fine pattern masquerade as a coarse one is gone, and aliasing turns into noise,
# which the eye forgives far more readily. Cook's comb shows that trade-off in five pictures.
#
# **Formulas.**
#
# - Box filter: pixel value `I_p = (1/n) sum_k L(x_k)` over the `n` samples of the pixel.
# - Regular `m x m` grid: samples at `(j + (b + 1/2)/m, i + (a + 1/2)/m)`, Nyquist limit
#   `m / 2` cycles per pixel.
# - Jittered: `(j + (b + u)/m, i + (a + v)/m)`, `u, v` uniform in `[0, 1)`: one sample in
#   each cell.
# - Adaptive: a square with corner and centre samples `L_1 .. L_5` is split in four when
#   `max |L_k - mean| > threshold`, down to `max_level` (squares of side `2^-max_level`).
# - A comb of teeth `w` pixels wide, sampled once per pixel: its `m`-th harmonic `m / w`
#   aliases to `|m/w - round(m/w)|`, a pattern of period `1 / |m/w - round(m/w)|` pixels
#   (101 pixels for `w = 1.01`).
#
# **rtref functions introduced.** `rtref.render(..., sampler="regular" | "jittered" |
# "adaptive", spp=...)`, `result.samples_per_pixel`, `rtref.scene.with_overrides` (for
# the adaptive threshold), `rtref.samplers.pixel_samples`,
# `rtref.samplers.adaptive_sample`, `rtref.signals.demos.comb_demo`,
# `rtref.signals.demos.zone_plate_demo`, `rtref.signals.metrics.error_measures`.

# %%
FIGURES = [
    "05_sample_patterns.png",
    "05_supersampling.png",
    "05_horizon_supersampled.png",
    "05_adaptive.png",
    "05_cost_and_error.png",
    "05_jitter_zone_plate.png",
    "05_comb.png",
    "05_aliasing_vs_noise.png",
]
MAIN_FIGURES = ["05_supersampling.png", "05_adaptive.png", "05_comb.png"]

# %%
import functools
import math

import numpy as np
from scipy.optimize import brentq

import rtref
from rtref import samplers
from rtref.signals import demos, metrics, patterns, predictions
from rtref.camera import camera_frame
from rtref.scene import with_overrides
from _common import LECTURE_SCENES, SCENES, Lecture, show

lec = Lecture(FIGURES)
import matplotlib.pyplot as plt  # noqa: E402

SAMPLERS = {  # name -> render settings
    "1 ray": dict(sampler="center", spp=1),
    "3x3 regular": dict(sampler="regular", spp=9),
    "4x4 regular": dict(sampler="regular", spp=16),
    "4x4 jittered": dict(sampler="jittered", spp=16),
    "adaptive": dict(sampler="adaptive"),
}

# %% [markdown]
# ## Where the samples go
#
# Four pixels of an image crossed by the edge of a disk. The regular grids put their samples
# at the same places in every pixel; the jittered one puts one sample at random in each cell
# of the grid; the adaptive sampler traces the pixel corners (shared between neighbours) and
# centres, and adds samples only in the pixels the edge crosses.

# %%
BW, BH = 4, 3
disk = functools.partial(patterns.disk, center=(-1.2, 5.2), radius=5.0)
recorded = []


def record(xy):
    recorded.append(np.array(xy))
    return disk(xy)


_, adaptive_counts = samplers.adaptive_sample(record, BW, BH, threshold=0.1, max_level=2)
point_sets = {name: samplers.pixel_samples(cfg["sampler"], BW, BH, cfg["spp"], rng=1)[0]
            for name, cfg in SAMPLERS.items() if cfg["sampler"] != "adaptive"}
point_sets["adaptive (max_level 2)"] = np.concatenate(recorded)
fig, axes = plt.subplots(1, len(point_sets), figsize=(15, 2.9), layout="constrained")
theta = np.linspace(0, np.pi / 2, 100)
for ax, (name, xy) in zip(axes, point_sets.items()):
    inside = disk(xy) > 0
    ax.plot(-1.2 + 5 * np.cos(theta), 5.2 - 5 * np.sin(theta), color="0.5", lw=1)
    ax.scatter(xy[inside, 0], xy[inside, 1], s=9, color="tab:red", zorder=3)
    ax.scatter(xy[~inside, 0], xy[~inside, 1], s=9, facecolor="white", edgecolor="k", lw=0.6, zorder=3)
    for k in range(BW + 1):
        ax.axvline(k, color="k", lw=0.8)
    for k in range(BH + 1):
        ax.axhline(k, color="k", lw=0.8)
    ax.set_xlim(-0.05, BW + 0.05)
    ax.set_ylim(BH + 0.05, -0.05)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(f"{name}: {len(xy) / (BW * BH):.1f} per pixel", fontsize=9)
lec.save(fig, "05_sample_patterns.png")
print(f"adaptive samples per pixel in the {BW}x{BH} block (edge of a disk):\n{adaptive_counts}")

# %% [markdown]
# ## Supersampling the Whitted scene
#
# The same detail of the Whitted scene with each sampler (box filter throughout). With a
# grid of 3 x 3 or 4 x 4 rays, each pixel on an outline takes a value between the two sides
# in proportion to the samples that fell on each, and the staircase turns into a gradient.
# The adaptive sampler gets close to the 4 x 4 grid at a fraction of the rays.

# %%
whitted = rtref.load_scene(SCENES / "whitted.toml")
size = dict(width=lec.pick(240, 80), height=lec.pick(180, 60))
renders = {name: rtref.render(whitted, **size, **cfg) for name, cfg in SAMPLERS.items()}
H, W = renders["1 ray"].image.shape[:2]
rows, cols = slice(int(0.22 * H), int(0.50 * H)), slice(int(0.12 * W), int(0.45 * W))
fig, axes = plt.subplots(2, len(SAMPLERS), figsize=(16, 5.6), layout="constrained",
                         height_ratios=[H, (rows.stop - rows.start) * W / (cols.stop - cols.start)])
for k, (name, r) in enumerate(renders.items()):
    title = f"{name}: {r.stats['mean_spp']:.2f} rays/pixel\n{r.stats['rays_total'] / (W * H):.1f} rays/pixel in all"
    show(axes[0, k], r.image, title)
    axes[0, k].add_patch(plt.Rectangle((cols.start - 0.5, rows.start - 0.5), cols.stop - cols.start,
                                       rows.stop - rows.start, fill=False, ec="yellow", lw=0.8))
    show(axes[1, k], r.image[rows, cols])
lec.save(fig, "05_supersampling.png")
for name, r in renders.items():
    print(f"whitted {W}x{H}, {name:12s}: {r.stats['mean_spp']:6.2f} eye rays/pixel, "
          f"{r.stats['rays_total']:>9,} rays, {r.stats['seconds']:.2f} s")

# %% [markdown]
# ## Supersampling raises the Nyquist limit, and no further
#
# On the checkerboard of lecture 4, an `m x m` grid samples `m` times per pixel along each
# axis, so the checks alias only where their frequency passes `m / 2` cycles per pixel. With
# the frequency `f(row)` derived there, that predicts the rows drawn on each image: the band
# of moire shrinks towards the horizon but never disappears, however many rays a regular
# grid uses.

# %%
horizon = rtref.load_scene(LECTURE_SCENES / "checkerboard_horizon.toml")
HW, HH = lec.pick(320, 160), lec.pick(240, 120)
cam = horizon.camera
h, s = cam.position[1], horizon.materials["checks"].checker.size
alpha = math.asin(camera_frame(cam)[2][1])
p = 2 * math.tan(math.radians(cam.fov) / 2) / HH
horizon_row = HH / 2 - math.tan(alpha) / p - 0.5


def frequency(row):
    """The checks' frequency down the centre column, cycles per pixel (lecture 4)."""
    t = (row + 0.5 - HH / 2) * p
    beta = alpha + np.arctan(t)
    return h * p / (2 * s * np.sin(beta) ** 2 * (1 + t * t))


grids = [1, 3, 4]
nyquist_1 = brentq(lambda r: frequency(r) - 0.5, horizon_row + 1e-9, HH)
top = max(int(horizon_row) - 3, 0)
bottom = min(int(nyquist_1 + 1.5 * (nyquist_1 - horizon_row)), HH)
left, right = 3 * HW // 8, 5 * HW // 8
aspect = (bottom - top) / (right - left)
fig, axes = plt.subplots(1, len(grids), figsize=(15, 5 * aspect + 0.6), layout="constrained")
for ax, m in zip(axes, grids):
    r = rtref.render(horizon, width=HW, height=HH, sampler="regular" if m > 1 else "center", spp=m * m)
    limit_row = brentq(lambda row: frequency(row) - m / 2, horizon_row + 1e-9, HH)
    name = "1 ray per pixel" if m == 1 else f"{m}x{m} regular grid"
    show(ax, r.image[top:bottom, left:right], f"{name}: Nyquist limit f = {m}/2 at row {limit_row:.1f}")
    ax.axhline(limit_row - top, color="red", lw=1.2)
    ax.axhline(horizon_row - top, color="tab:blue", lw=0.8, ls=":")
    print(f"horizon {HW}x{HH}: {name}, Nyquist limit {m / 2} cycles/pixel reached at row {limit_row:.1f} "
          f"({limit_row - horizon_row:.1f} rows below the horizon at {horizon_row:.1f})")
lec.save(fig, "05_horizon_supersampled.png")

# %% [markdown]
# ## Adaptive supersampling and its sample-count image
#
# `result.samples_per_pixel` counts the rays each pixel cost. The adaptive sampler spends
# them on the outlines, the highlights, the reflections of the checkerboard and the
# checkerboard near the horizon, and leaves the sky and the interior of the checks at the
# minimum: 3 here, the pixel's centre and its corners (a corner is shared with the neighbours
# in the same band of rows, and the renderer works in bands). The price of its thrift:
# it only refines where its first samples already differ, so a detail smaller than the
# space between them can be missed in every pixel alike (the thin-teeth comb below).

# %%
adaptive = renders["adaptive"]
counts = adaptive.samples_per_pixel
fig, axes = plt.subplots(1, 2, figsize=(12, 4.4), layout="constrained")
show(axes[0], adaptive.image, f"adaptive supersampling (threshold {whitted.render.adaptive_threshold}, "
     f"max_level {whitted.render.adaptive_max_level})")
im = axes[1].imshow(counts, cmap="magma", interpolation="nearest")
axes[1].set_xticks([])
axes[1].set_yticks([])
axes[1].set_title(f"samples per pixel (mean {counts.mean():.2f}, max {counts.max():.0f})", fontsize=9)
fig.colorbar(im, ax=axes[1], shrink=0.85)
lec.save(fig, "05_adaptive.png")
values, number = np.unique(counts, return_counts=True)
common = ", ".join(f"{int(v)}: {n / counts.size:.1%}" for v, n in zip(values, number) if n / counts.size > 0.02)
print(f"adaptive on whitted: mean {counts.mean():.2f} samples/pixel (4x4 grid: 16); share of pixels by count: {common}")

# %% [markdown]
# ## Cost against error
#
# How close does each sampler get, for the rays it spends? The checkerboard to the horizon
# is a hard case (every frequency up to infinity) and a cheap one (one ray per sample). The
# reference is a jittered render with many rays per pixel. Beyond a few rays per pixel
# jittering reaches a lower error than the regular grid of the same cost, and its error stays
# noise-like (peak-to-mean near that of white noise) while the grid's stays structured. The
# adaptive sampler (one level of subdivision more at each point) is the cheapest way to a
# moderate error, and then stops improving: it refines only where its first samples differ,
# so checks that slip between those samples near the horizon are never found, however deep
# it may subdivide. That is the "may still not sample adequately" of adaptive sampling.

# %%
SW, SH = lec.pick(160, 64), lec.pick(120, 48)
reference = rtref.render(horizon, width=SW, height=SH, sampler="jittered", spp=lec.pick(256, 64),
                         seed=7).image.mean(-1)
curves = {}
for name, sampler in [("regular grid", "regular"), ("jittered", "jittered")]:
    points = []
    for m in range(1, lec.pick(7, 4)):
        name_m = "center" if m == 1 and sampler == "regular" else sampler  # a 1x1 grid is the centre sample
        img = rtref.render(horizon, width=SW, height=SH, sampler=name_m, spp=m * m).image.mean(-1)
        points.append((m * m, metrics.error_measures(img, reference)))
    curves[name] = points
points = []
for level in range(1, lec.pick(5, 3)):  # the checks are black or white: any threshold below their contrast
    scene = with_overrides(horizon, adaptive_threshold=0.1, adaptive_max_level=level)  # acts the same
    r = rtref.render(scene, width=SW, height=SH, sampler="adaptive")
    points.append((r.stats["mean_spp"], metrics.error_measures(r.image.mean(-1), reference)))
curves["adaptive (max_level 1, 2, ...)"] = points
fig, axes = plt.subplots(1, 2, figsize=(12, 4.2), layout="constrained")
for name, pts in curves.items():
    spp = [q for q, _ in pts]
    axes[0].loglog(spp, [m["rmse"] for _, m in pts], "o-", label=name)
    axes[1].semilogx(spp, [m["peak_to_mean"] for _, m in pts], "o-", label=name)
    for q, m in pts:
        print(f"checkerboard {SW}x{SH}, {name:22s} {q:7.2f} rays/pixel: "
              f"rmse {m['rmse']:.4f}, structured {m['structured']:.4f}, noise {m['noise']:.4f}, "
              f"peak/mean {m['peak_to_mean']:.1f}")
axes[1].axhline(curves["jittered"][0][1]["noise_peak_to_mean"], color="0.5", ls="--", lw=0.8,
                label="white noise")
axes[0].set_xlabel("eye rays per pixel")
axes[0].set_ylabel("RMSE against the reference")
axes[0].set_title("error for the rays spent", fontsize=9)
axes[1].set_xlabel("eye rays per pixel")
axes[1].set_ylabel("peak / mean of the error's power spectrum")
axes[1].set_title("how structured the error is (high: aliasing, low: noise)", fontsize=9)
for ax in axes:
    ax.legend(fontsize=8)
lec.save(fig, "05_cost_and_error.png")

# %% [markdown]
# ## Jittering: aliasing becomes noise
#
# The zone plate of lecture 4, sampled on a regular grid and jittered, at one sample per
# pixel and (with a pattern four times finer, so that it still outruns the finer grid) at
# 4 x 4 samples. The regular grid makes phantom rings: a structured error whose power spectrum
# has tall peaks. Jittering at the same rate has about as much error, but it is spread over
# all frequencies like noise (its peak-to-mean ratio is that of white noise), and the rings
# are gone.

# %%
zsize = lec.pick(256, 96)
cases = [("1 sample per pixel", 1, math.pi / (3 * zsize / 8)), ("4x4 samples, 4x finer plate", 16,
                                                                 4 * math.pi / (3 * zsize / 8))]
fig, axes = plt.subplots(2, 3, figsize=(12, 8.4), layout="constrained")
for row, (label, spp, k) in enumerate(cases):
    zp = demos.zone_plate_demo(size=zsize, spp=spp, k=k)
    show(axes[row, 0], zp["exact"], f"exact ({label})", linear=False, cmap="gray", vmin=0, vmax=1)
    for col, name in enumerate(["regular", "jittered"], start=1):
        res = zp["results"][name]
        show(axes[row, col], res["image"], f"{name}: rmse {res['rmse']:.3f}, peak/mean {res['peak_to_mean']:.1f}",
             linear=False, cmap="gray", vmin=0, vmax=1)
        print(f"zone plate {zsize}x{zsize}, {label}, {name:8s}: rmse {res['rmse']:.4f}, "
              f"structured {res['structured']:.4f}, noise {res['noise']:.4f}, peak/mean {res['peak_to_mean']:.1f} "
              f"(white noise {res['noise_peak_to_mean']:.1f})")
lec.save(fig, "05_jitter_zone_plate.png")

# %% [markdown]
# ## Cook's comb: aliasing against noise
#
# The figure by Robert Cook in Foley, van Dam et al. (fig. 16.62), recomputed with exact
# pixel coverages as the reference:
#
# - (a) triangles `n + 1/2 = 2.5` pixels wide, one sample per pixel: every other tooth comes
#   out different, a pattern of period 5 pixels that is not in the comb;
# - (b) 200 triangles 1.01 pixels wide and 50 high, one regular sample per pixel: the teeth
#   vanish into a wave 101 pixels long;
# - (c) the same, one jittered sample per pixel: no wave, noise instead;
# - (d) 16 regular samples per pixel: a much weaker pattern, but still a regular one;
# - (e) 16 jittered samples per pixel: a little noise, no pattern.

# %%
comb = demos.comb_demo()
labels = {
    "a": "(a) teeth 2.5 px wide, 1 sample/pixel",
    "b": "(b) teeth 1.01 px wide, 1 regular sample/pixel",
    "c": "(c) teeth 1.01 px wide, 1 jittered sample/pixel",
    "d": "(d) teeth 1.01 px wide, 16 regular samples/pixel",
    "e": "(e) teeth 1.01 px wide, 16 jittered samples/pixel",
}
widths = {"a": 2.5, "b": 1.01, "c": 1.01, "d": 1.01, "e": 1.01}


def harmonic_periods(w, count=5):
    """Alias period (pixels) of the harmonics m = 1..count of teeth w pixels wide, one sample per pixel."""
    f = np.arange(1, count + 1) / w
    a = predictions.alias_frequency(f)
    return np.where(a > 1e-9, 1 / np.where(a > 1e-9, a, 1), np.inf)


fig, axes = plt.subplots(5, 1, figsize=(10, 9.5), layout="constrained")
for ax, (case, res) in zip(axes, comb.items()):
    show(ax, res["image"], f"{labels[case]}: rmse {res['rmse']:.3f}, peak/mean {res['peak_to_mean']:.1f} "
         f"(noise {res['noise_peak_to_mean']:.1f})", linear=False, cmap="gray", vmin=0, vmax=1)
lec.save(fig, "05_comb.png")
a_image = comb["a"]["image"]
print(f"(a) the sampled comb repeats every 5 pixels (two teeth): {np.allclose(a_image[:, 5:], a_image[:, :-5])}; "
      f"white pixels in columns 0-4: {a_image[:, :5].sum(axis=0).astype(int).tolist()}: "
      f"the two teeth of a period come out as mirror images, bars instead of triangles")
for case, res in comb.items():
    periods = harmonic_periods(widths[case])
    if res["predicted_period"] is not None:
        m = int(np.argmin(np.abs(periods - res["period"]))) + 1
        if m / widths[case] <= 0.5:
            match = f"the teeth's own period (below the Nyquist limit), each tooth distorted alike"
        else:
            match = f"harmonic {m} aliases to period {periods[m - 1]:.2f}"
    else:
        match = "jittered: no alias period"
    print(f"({case}) rmse {res['rmse']:.4f}, peak/mean of the profile error {res['peak_to_mean']:6.1f} "
          f"(white noise {res['noise_peak_to_mean']:.1f}), dominant period {res['period']:7.2f} px; {match}")
print(f"alias periods of the harmonics 1-5 of teeth 1.01 px wide: {np.round(harmonic_periods(1.01), 2).tolist()}")

# %% [markdown]
# The comb's profile (each column summed) minus the exact profile. The regular grids leave a
# smooth wave, the alias; jittering at the same cost leaves only a ragged, patternless
# error. At 16 samples per pixel the wave (d) is small but regular, and regularity is what
# the eye picks out.

# %%
fig, axes = plt.subplots(4, 1, figsize=(10, 7.4), sharex=True, layout="constrained")
for ax, case in zip(axes, "bcde"):
    res = comb[case]
    error = res["image"].sum(axis=0) - res["exact"].sum(axis=0)
    ax.plot(error, color="tab:red" if case in "bd" else "tab:blue", lw=1)
    ax.axhline(0, color="0.7", lw=0.6)
    ax.set_ylabel("error")
    ax.set_title(f"{labels[case]}: profile error, peak/mean {res['peak_to_mean']:.1f}", fontsize=9)
axes[-1].set_xlabel("column (pixels)")
lec.save(fig, "05_aliasing_vs_noise.png")

# %%
lec.finish()
