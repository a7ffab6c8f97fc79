# %% [markdown]
# # Lecture 4: Aliasing
#
# **What it teaches.** So far every pixel, every reflection, every frame has been one
# sample: one ray through one point. An image is a continuous pattern, and sampling it at
# regular points can only capture frequencies up to half the sampling rate, the *Nyquist
# limit*. Anything finer does not simply disappear: it comes back disguised as a coarser
# pattern that is not in the scene. That is aliasing, and it has many faces: staircases
# along edges (*jaggies*), false rings and bands in fine patterns (*moire*), and wheels that
# turn backwards on film (*temporal* aliasing). Each demo here comes with its exact
# reference, so the error can be measured and not just seen. The lecture ends with the
# tracer's own moire on a checkerboard that runs to the horizon, and predicts the image row
# where it begins.
#
# **Formulas.**
#
# - Sampling at integer positions cannot tell `cos(2 pi f x)` from `cos(2 pi (f - m) x)`
#   for any integer `m`; what is seen is the alias `|f - round(f)|`, in `[0, 1/2]` cycles per
#   sample. Frequencies up to the Nyquist limit `1/2` are their own alias.
# - Zone plate `1/2 + 1/2 cos(k r^2)`: local frequency `k r / pi` cycles per pixel; phantom
#   rings centred where it equals a whole number of cycles per sample,
#   `d = (pi / k) (m, n)`.
# - Wagon wheel of `n` spokes turning `omega` rad/s filmed at `F` frames/s: the rotation
#   per frame `omega / F` is seen modulo the spoke spacing `2 pi / n`.
# - Checkerboard floor (checks of side `s`, camera at height `h`, looking down by `alpha`,
#   pixel size `p` on the image plane at distance 1): the ray through a row at `t` below
#   the centre dips `beta = alpha + atan(t)` below the horizontal and lands at distance
#   `z = h / tan(beta)`; down the centre column the checks' frequency is
#   `f(row) = h p / (2 s sin^2(beta) (1 + t^2))` cycles per pixel.
#
# **rtref functions introduced.** `rtref.signals.demos`: `nyquist_demo`, `stripes_demo`,
# `zone_plate_demo`, `jaggies_demo`, `wagon_wheel_demo`; `rtref.signals.patterns.wagon_wheel_frames`,
# `rtref.signals.metrics.error_measures`, `rtref.signals.predictions.alias_frequency`;
# `rtref.camera.eye_rays` for the derivation.

# %%
FIGURES = [
    "04_nyquist.png",
    "04_stripes.png",
    "04_jaggies.png",
    "04_zone_plate.png",
    "04_wagon_wheel.png",
    "04_checkerboard_horizon.png",
]
MAIN_FIGURES = ["04_nyquist.png", "04_zone_plate.png", "04_checkerboard_horizon.png"]

# %%
import math

import numpy as np
from scipy.optimize import brentq

import rtref
from rtref.signals import demos, patterns, predictions
from rtref.camera import camera_frame, eye_rays
from _common import LECTURE_SCENES, SCENES, Lecture, show

lec = Lecture(FIGURES)
import matplotlib.pyplot as plt  # noqa: E402


def measures_text(m):
    return (f"rmse {m['rmse']:.4f}, structured {m['structured']:.4f}, noise {m['noise']:.4f}, "
            f"peak/mean {m['peak_to_mean']:.1f} (white noise: {m['noise_peak_to_mean']:.1f})")


# %% [markdown]
# ## Sampling theory: the Nyquist limit
#
# Four cosines sampled once per unit of time. Below the limit (0.1, 0.4) the samples trace
# the signal. Above it (0.6, 0.9) the same samples fit a slower cosine just as well, of
# frequency `1 - f` (dashed red): after sampling, 0.6 and 0.4 are the same signal, and so
# are 0.9 and 0.1. No reconstruction can tell which one was there.

# %%
demo = demos.nyquist_demo(frequencies=(0.1, 0.4, 0.6, 0.9), n_samples=lec.pick(24, 16))
fig, axes = plt.subplots(4, 1, figsize=(9, 7), sharex=True, layout="constrained")
for k, ax in enumerate(axes):
    f, fa = demo["frequencies"][k], demo["alias_frequencies"][k]
    ax.plot(demo["t"], demo["signal"][k], color="0.3", lw=1, label="signal")
    ax.plot(demo["t_samples"], demo["samples"][k], "o", color="k", ms=4, label="samples")
    if not np.isclose(f, fa):
        ax.plot(demo["t"], demo["alias"][k], "--", color="tab:red", lw=1.5, label=f"alias, f = {fa:.2f}")
    ax.set_ylabel(f"f = {f:.1f}")
    ax.set_yticks([])
    ax.legend(loc="upper right", fontsize=7, ncols=3)
    print(f"f = {f:.2f} cycles/sample is seen as {fa:.2f}" + ("  (above the Nyquist limit)" if f > 0.5 else ""))
axes[-1].set_xlabel("time (samples)")
fig.suptitle("Sampling once per unit: frequencies above 1/2 come back as 1 - f", fontsize=10)
lec.save(fig, "04_nyquist.png")

# %% [markdown]
# The same in an image: stripes of 0.45 and 0.55 cycles per pixel, one sample at each pixel
# centre. The two sampled images are identical; their exact box-filtered images (what
# each pixel would show if it averaged the pattern over its area) are not.

# %%
stripes = demos.stripes_demo(width=lec.pick(64, 32), height=12)
fig, axes = plt.subplots(2, 2, figsize=(10, 2.8), layout="constrained")
for k, f in enumerate(stripes["frequencies"]):
    show(axes[0, k], stripes["sampled"][k], f"{f:.2f} cycles/pixel, one sample per pixel centre",
         linear=False, cmap="gray", vmin=0, vmax=1)
    show(axes[1, k], stripes["exact"][k], f"{f:.2f} cycles/pixel, exact pixel averages",
         linear=False, cmap="gray", vmin=0, vmax=1)
lec.save(fig, "04_stripes.png")
print(f"stripes 0.45 and 0.55: max difference of the sampled images "
      f"{np.abs(stripes['sampled'][0] - stripes['sampled'][1]).max():.1e}, "
      f"of the exact images {np.abs(stripes['exact'][0] - stripes['exact'][1]).max():.3f}")

# %% [markdown]
# ## Jaggies
#
# An edge is a step, and a step holds every frequency: no sampling rate is enough for it.
# One sample per pixel decides each pixel all or nothing, so a straight edge becomes a
# staircase. Its reference is the exact area of the half-plane in each pixel. The tracer
# does the same at the outline of every object (right: a corner of the Whitted scene at one
# ray per pixel).

# %%
jag = demos.jaggies_demo(size=lec.pick(48, 32))
centre = jag["results"]["center"]
whitted = rtref.render(SCENES / "whitted.toml", width=lec.pick(160, 80), height=lec.pick(120, 60), max_depth=2)
H, W = whitted.image.shape[:2]
crop = whitted.image[int(0.22 * H):int(0.50 * H), int(0.12 * W):int(0.45 * W)]
fig, axes = plt.subplots(1, 4, figsize=(13, 3.4), layout="constrained")
show(axes[0], jag["exact"], "exact coverage of each pixel", linear=False, cmap="gray", vmin=0, vmax=1)
show(axes[1], centre["image"], "one sample per pixel centre", linear=False, cmap="gray", vmin=0, vmax=1)
show(axes[2], centre["image"] - jag["exact"], "error (sampled - exact)", linear=False, cmap="RdBu",
     vmin=-1, vmax=1)
show(axes[3], crop, "the tracer: Whitted scene, 1 ray per pixel (detail)")
lec.save(fig, "04_jaggies.png")
print(f"edge at one sample per pixel: {measures_text(centre)}")

# %% [markdown]
# ## Moire: the zone plate
#
# The zone plate is a ring pattern whose frequency grows steadily with the distance from its
# centre, so one image holds every frequency from 0 up. Sampled once per pixel it is right
# near the centre and wrong beyond the Nyquist radius, where rings appear that are not
# there: each is a copy of the centre, located where the local frequency is a whole number
# of cycles per pixel (predicted centres marked). The error is structured: its power
# spectrum has a strong peak, far above what noise would give.

# %%
zp = demos.zone_plate_demo(size=lec.pick(256, 96), spp=1)
regular = zp["results"]["regular"]
size = zp["exact"].shape[0]
nyquist_radius = math.pi * 0.5 / zp["k"]  # local frequency k r / pi = 1/2
fig, axes = plt.subplots(1, 2, figsize=(10, 5.2), layout="constrained")
show(axes[0], zp["exact"], "zone plate, exact pixel averages", linear=False, cmap="gray", vmin=0, vmax=1)
show(axes[1], regular["image"], "one sample per pixel: phantom rings (predicted centres +)",
     linear=False, cmap="gray", vmin=0, vmax=1)
axes[1].plot(zp["phantoms"][:, 0] - 0.5, zp["phantoms"][:, 1] - 0.5, "+", color="red", ms=14, mew=2)
for ax in axes:
    ax.add_patch(plt.Circle((size / 2 - 0.5, size / 2 - 0.5), nyquist_radius, fill=False, ec="tab:orange",
                            ls="--", lw=1.2))
axes[0].text(size / 2, size / 2 + nyquist_radius + 3, "Nyquist radius", color="tab:orange", ha="center",
             va="top", fontsize=8)
lec.save(fig, "04_zone_plate.png")
print(f"zone plate {size}x{size}, k = {zp['k']:.5f}: Nyquist radius {nyquist_radius:.1f} px, "
      f"phantom centres {math.pi / zp['k']:.1f} px apart: {zp['phantoms'][:4].tolist()} ...")
print(f"  one sample per pixel: {measures_text(regular)}")

# %% [markdown]
# ## The wagon wheel
#
# A film samples time 24 times a second. A wheel with 8 spokes looks the same after an eighth
# of a turn, so all the film can show is the rotation per frame modulo an eighth of a turn,
# taken as the smallest such angle (at exactly half a spacing per frame, forwards and
# backwards look the same, hence the odd points at the jumps). Just below 3 turns per second the wheel turns almost a
# full spoke spacing per frame and seems to creep backwards; at exactly 3 it stands still.
# Keeping the shutter open for part of the frame (motion blur, which distributed ray tracing
# will compute) averages the spokes and lowers their contrast, most where the wheel turns a
# whole spacing while the shutter is open (the numbers are printed below the figure).

# %%
wheel = demos.wagon_wheel_demo(n_spokes=8, fps=24.0, shutter=0.5,
                                  revolutions_per_second=np.linspace(0.05, 6.0, lec.pick(120, 40)))
spacing = 2 * np.pi / 8
rps = wheel["omega"] / (2 * np.pi)
fig, axes = plt.subplots(1, 3, figsize=(14, 3.9), layout="constrained")
ax = axes[0]
ax.plot(rps, wheel["omega"] / 24 / spacing, color="0.6", ls="--", label="true rotation per frame")
ax.plot(rps, wheel["predicted"] / spacing, color="tab:blue", label="predicted apparent rotation")
ax.plot(rps, wheel["measured"] / spacing, ".", color="k", ms=4, label="measured on the filmed frames")
ax.axhline(0, color="0.8", lw=0.8)
ax.set_xlabel("wheel speed (revolutions per second)")
ax.set_ylabel("rotation per frame (spoke spacings)")
ax.set_title("8 spokes at 24 frames per second", fontsize=9)
ax.set_ylim(-0.7, 2.1)
ax.legend(fontsize=7)
omega = 2 * np.pi * 2.9
n_frames, n_close = 24, 6
film = patterns.wagon_wheel_frames(omega, 24.0, 8, n_frames)
fast = patterns.wagon_wheel_frames(omega, 24.0 * 16, 8, n_close * 16)
ax = axes[1]
ax.imshow(fast, aspect="auto", cmap="gray", extent=[0, 360, n_close / 24, 0], interpolation="nearest")
for k in range(n_close):
    ax.axhline(k / 24, color="tab:red", lw=0.8, ls="--")
ax.set_title(f"2.9 rev/s, sampled 16 x faster: it turns forwards\n(dashed: the instants the film samples)",
             fontsize=9)
ax = axes[2]
ax.imshow(film, aspect="auto", cmap="gray", extent=[0, 360, n_frames / 24, 0], interpolation="nearest")
ax.set_title("2.9 rev/s, filmed at 24 frames/s: it creeps backwards", fontsize=9)
for ax in axes[1:]:
    ax.set_xlabel("angle around the wheel (degrees)")
    ax.set_ylabel("time (s)")
lec.save(fig, "04_wagon_wheel.png")
still = [k * 24 / 8 for k in (1, 2)]
print(f"the wheel looks still at {still} rev/s; at 2.9 rev/s it seems to turn "
      f"{predictions.wheel_apparent_rotation(omega, 24.0, 8) / spacing:+.4f} spoke spacings per frame "
      f"(truly {omega / 24 / spacing:.4f})")
clear = np.abs(wheel["predicted"]) < 0.45 * spacing  # at half a spacing per frame the direction is ambiguous
print(f"max |measured - predicted| apparent rotation, away from half a spacing per frame: "
      f"{np.abs(wheel['measured'] - wheel['predicted'])[clear].max():.2e} rad")
print(f"open shutter (half the frame): spoke contrast at 3 rev/s "
      f"{np.interp(3.0, rps, wheel['predicted_attenuation']):.3f} predicted, "
      f"max |measured - predicted| {np.abs(wheel['attenuation'] - wheel['predicted_attenuation']).max():.2e}")

# %% [markdown]
# ## The tracer's own moire: a checkerboard to the horizon
#
# `lectures/scenes/checkerboard_horizon.toml` is an unshaded checkerboard (checks of side
# `s = 1`) seen from height `h = 1`, looking `alpha = 8` degrees down. Where do its checks
# become too small for the pixels?
#
# 1. Pixel rows are `p = 2 tan(fov / 2) / H` apart on the image plane at distance 1. The row
#    whose centre is `t` below the image centre (`t = (row + 1/2 - H/2) p`) sees along a ray
#    that dips `beta = alpha + atan(t)` below the horizontal.
# 2. That ray meets the floor at the horizontal distance `z = h / tan(beta)`.
# 3. One row further down, `z` changes by
#    `|dz/drow| = (h / sin^2 beta) (d beta / dt) p = h p / (sin^2(beta) (1 + t^2))`.
# 4. Along `z` the checks repeat every `2 s` (a light one and a dark one), so down the
#    image they have `f(row) = h p / (2 s sin^2(beta) (1 + t^2))` cycles per pixel.
# 5. `f` grows without bound towards the horizon (`beta -> 0`). It reaches the Nyquist
#    limit `1/2` where `sin^2(beta) (1 + t^2) = h p / s`; above that row the checks alias.
#    (Across the image the frequency is lower by about `sin(beta)`, so the rows going into
#    the distance alias first. The checks' sharp edges have harmonics at 3 f, 5 f, ...,
#    which alias earlier still: a little staircase on each edge.)
#
# For `alpha = 0` step 5 is explicit: `f = 1/2` at `sqrt(h / (s p))` rows below the horizon.
#
# Above the Nyquist row one ray per row shows the alias `|f - round(f)|` instead of `f`; it
# drops back to 0 wherever `f` is a whole number, and there the checks merge into wide
# blotches (the last panel marks those rows).

# %%
horizon = rtref.load_scene(LECTURE_SCENES / "checkerboard_horizon.toml")
W, H = lec.pick(640, 160), lec.pick(480, 120)
cam = horizon.camera
h = cam.position[1]
s = horizon.materials["checks"].checker.size
_, _, w = camera_frame(cam)
alpha = math.asin(w[1])  # w points backwards: its y component is sin(alpha) for a camera looking down
p = 2 * math.tan(math.radians(cam.fov) / 2) / H


def frequency(row):
    """Cycles per pixel of the checks down the centre column at (fractional) pixel ``row``."""
    t = (row + 0.5 - H / 2) * p
    beta = alpha + np.arctan(t)
    return h * p / (2 * s * np.sin(beta) ** 2 * (1 + t * t))


horizon_row = H / 2 - math.tan(alpha) / p - 0.5  # beta = 0
nyquist_row = brentq(lambda r: frequency(r) - 0.5, horizon_row + 1e-6, H)
one_cycle_row = brentq(lambda r: frequency(r) - 1.0, horizon_row + 1e-6, H)

# check steps 1 to 4 on the tracer's own eye rays: where do the rays of the centre column land?
def landing(y):
    """Distance z along the floor where the eye rays through image heights ``y`` (pixel units) land."""
    xy = np.stack([np.full(len(y), W / 2), y], axis=-1)
    origin, direction = eye_rays(cam, xy, W, H)
    t = np.where(direction[:, 1] < 0, -origin[:, 1] / np.minimum(direction[:, 1], -1e-300), np.nan)
    return -(origin[:, 2] + t * direction[:, 2])


rows = np.arange(H)
measured = np.abs(landing(rows + 1.0) - landing(rows + 0.0)) / (2 * s)  # cycles per pixel, row by row
below = rows > horizon_row + 10
rel = np.abs(measured[below] - frequency(rows[below])) / frequency(rows[below])

print(f"camera height h = {h}, checks s = {s}, looking {math.degrees(alpha):.2f} deg down, "
      f"{W}x{H}, pixel size p = {p:.6f}")
print(f"horizon at row {horizon_row:.1f}; f = 1/2 cycle per pixel (Nyquist) at row {nyquist_row:.1f}, "
      f"{nyquist_row - horizon_row:.1f} rows below the horizon; f = 1 at row {one_cycle_row:.1f}")
print(f"formula against the tracer's eye rays (z at the top and bottom edge of each row): "
      f"max relative difference {rel.max():.2e} (rows more than 10 below the horizon)")
if math.isclose(alpha, 0.0, abs_tol=1e-12):
    print(f"alpha = 0: sqrt(h / (s p)) = {math.sqrt(h / (s * p)):.1f} rows")

one = rtref.render(horizon, width=W, height=H)
fine = rtref.render(horizon, width=W, height=H, sampler="jittered", spp=lec.pick(36, 16))
top, bottom = max(int(horizon_row) - 6, 0), min(int(nyquist_row + 3 * (nyquist_row - horizon_row)), H)
left, right = W // 4, 3 * W // 4
fig, axes = plt.subplots(2, 3, figsize=(14, 7.6), layout="constrained", width_ratios=[1, 1, 0.6])
show(axes[0, 0], one.image, "one ray per pixel")
show(axes[0, 1], fine.image, f"{fine.stats['spp']} jittered rays per pixel (for comparison)")
show(axes[1, 0], one.image[top:bottom, left:right], "one ray per pixel, near the horizon (enlarged)")
show(axes[1, 1], fine.image[top:bottom, left:right], f"{fine.stats['spp']} rays per pixel, near the horizon")
for ax, offset, x0 in [(axes[0, 0], 0, 0), (axes[0, 1], 0, 0), (axes[1, 0], top, left), (axes[1, 1], top, left)]:
    ax.axhline(nyquist_row - offset, color="red", lw=1.2)
    ax.axhline(horizon_row - offset, color="tab:blue", lw=0.8, ls=":")
axes[1, 0].text(right - left - 3, nyquist_row - top + 1.5, "predicted Nyquist row: f = 1/2", color="red",
               ha="right", va="top", fontsize=8, bbox=dict(fc="white", ec="none", pad=1))
axes[0, 0].add_patch(plt.Rectangle((left - 0.5, top - 0.5), right - left, bottom - top, fill=False, ec="yellow"))
ax = axes[0, 2]
rr = np.linspace(horizon_row + 0.5, H - 1, 400)
ax.semilogx(frequency(rr), rr, color="k", label="formula")
ax.semilogx(measured[below], rows[below], ".", color="tab:orange", ms=2, label="from the eye rays")
ax.axvline(0.5, color="red", lw=0.8)
ax.axhline(nyquist_row, color="red", lw=1.2)
ax.axhline(horizon_row, color="tab:blue", lw=0.8, ls=":", label="horizon")
ax.set_ylim(H, horizon_row - 0.1 * H)
ax.set_xlabel("cycles per pixel")
ax.set_ylabel("image row")
ax.legend(fontsize=7, loc="lower left")
ax.set_title("f(row), the checks' frequency\ndown the image", fontsize=9)
ax = axes[1, 2]
row_f4 = brentq(lambda r: frequency(r) - 4.0, horizon_row + 1e-9, H)  # nearer the horizon it only gets denser
rr = np.linspace(row_f4, bottom, 4000)
ax.plot(predictions.alias_frequency(frequency(rr)), rr, color="k", lw=1)
for m in range(1, 4):  # where the checks alias to frequency 0: wide blotches instead of checks
    r_m = brentq(lambda r: frequency(r) - m, horizon_row + 1e-9, H)
    ax.axhline(r_m, color="0.5", lw=0.6, ls="--")
    ax.text(0.49, r_m, f"f = {m}", fontsize=7, ha="right", va="top", color="0.4",
            bbox=dict(fc="white", ec="none", pad=0.5))
ax.axhline(nyquist_row, color="red", lw=1.2)
ax.axhline(horizon_row, color="tab:blue", lw=0.8, ls=":")
ax.set_ylim(bottom, row_f4)
ax.set_xlim(0, 0.5)
ax.set_xlabel("alias frequency |f - round(f)|")
ax.set_ylabel("image row")
ax.set_title("what one ray per pixel shows instead", fontsize=9)
lec.save(fig, "04_checkerboard_horizon.png")

per_row = np.abs(one.image - fine.image).mean(axis=(1, 2))
band = slice(int(horizon_row) + 2, int(nyquist_row) - 1)
safe = slice(int(nyquist_row) + 2, H)
print(f"mean |1 ray - {fine.stats['spp']} rays| per pixel: between the horizon and the Nyquist row "
      f"{per_row[band].mean():.3f}, below the Nyquist row {per_row[safe].mean():.3f}")

# %%
lec.finish()
