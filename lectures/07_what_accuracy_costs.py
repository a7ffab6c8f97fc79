# %% [markdown]
# # Lecture 7: What accuracy costs in time
#
# **What it teaches.** Every setting of a ray tracer trades accuracy for time: more samples
# per pixel, another sampler, another bounce, a lower weight cutoff, double precision. This
# lecture measures the trade instead of arguing about it. The accuracy study of rtref sweeps
# the settings, times each one and measures its error against a reference; here it runs on
# two 2D patterns whose exact pixel values are known (an edge and a zone plate), where the
# error is the sampling error alone, and on Whitted's scene, against a high-sample render
# made once and cached. From its rows we read the rate at which each sampler converges and
# why, what an extra bounce and each effect cost in rays and seconds, what float32 saves,
# what the weight cutoff trades, and which setting to choose for a given time budget.
#
# **Formulas.**
#
# - Error of an image `I` against the reference `R` (linear values, white = 1):
#   `RMSE = sqrt(mean((I - R)^2))`, `PSNR = 20 log10(1 / RMSE)` dB.
# - Convergence: `RMSE ~ c N^a` for `N` samples per pixel (or `c t^a` for a time `t`); the
#   slope `a` is fitted by least squares on `log RMSE = log c + a log N`.
# - Random samples: a pixel covered to a fraction `p` is estimated with variance
#   `p (1 - p) / N`, so `RMSE ~ N^-1/2`.
# - Jittered samples on an edge: of the `N` cells of side `N^-1/2`, about `sqrt(N)` are
#   crossed by the edge, each contributing a variance of at most `(1/4) (1/N)^2`, so
#   `Var <= N^-3/2 / 4` and `RMSE ~ N^-3/4`.
# - A smooth integrand, regular grid (the midpoint rule) or jittered: the error of each cell
#   is of the order of its size squared, `RMSE ~ N^-1`.
# - Cost: `time ~ rays x (time per ray)`; the rays of a render add up by kind
#   (eye + shadow + reflection + transmission).
# - Pareto front: the settings that no other setting beats in both time and error. The best
#   setting within a budget `B` is `argmin {RMSE(s) : t(s) <= B}`, which is always on the
#   front.
#
# **rtref functions introduced.** `rtref.study.pattern_study`, `rtref.study.scene_study`
# (its `cache_dir`, `clock="cpu"` and `budget` options), `rtref.study.run_study` with
# `rtref.study.PatternTarget` and `rtref.study.pattern_settings` (a sweep edited by hand),
# `rtref.study.SceneTarget` (`hash`, `reference_hash`), `rtref.study.fit_slopes`,
# `rtref.study.pareto_front`, `rtref.study.best_within_budget`,
# `rtref.study.plot_error_vs_time`, `rtref.study.plot_costs`, `rtref.study.markdown_table`.
# The same study runs from the command line: `rtref study scenes/whitted.toml`,
# `rtref study --pattern edge --clock cpu`, `rtref study scenes/whitted.toml --budget 1`.

# %%
FIGURES = [
    "07_edge_study.png",
    "07_zone_plate_study.png",
    "07_rates.png",
    "07_whitted_study.png",
    "07_whitted_costs.png",
    "07_bounces_cutoff_precision.png",
    "07_wall_and_cpu.png",
    "07_budget.png",
]
MAIN_FIGURES = ["07_edge_study.png", "07_whitted_study.png", "07_whitted_costs.png"]

# %%
import json
import math
import statistics
import time

import numpy as np

import rtref
from rtref.signals import demos, metrics
from rtref.bench.timing import repeat_timed
from rtref.camera import camera_frame
from rtref.study import (PatternTarget, SceneTarget, best_within_budget, fit_slopes, markdown_table,
                         pareto_front, pattern_settings, pattern_study, plot_costs, plot_error_vs_time,
                         run_study, scene_study)
from rtref.study.report import label
from rtref.study.run import budget_text
from _common import SCENES, Lecture, rays_text

lec = Lecture(FIGURES)
import matplotlib.pyplot as plt  # noqa: E402

STUDY = lec.out / "07_study" / ("quick" if lec.quick else "full")  # CSVs, tables, reference cache
TIME = "cpu_seconds"  # the clock="cpu" column: steadier than wall time on a shared machine
RUN = dict(repeat=lec.pick(3, 1), memory=not lec.quick, clock="cpu", plots=False, fresh=True)
SCENE_REPEAT = lec.pick(5, 1)  # the scene's rows differ by less, so their timings get more repeats
COLORS = {"center": "0.3", "regular": "tab:blue", "random": "tab:orange", "jittered": "tab:green",
          "adaptive": "tab:red"}


def line(rows, sampler):
    """The convergence line of one sampler: its rows of the ``sampler`` group, cheapest first."""
    pts = [r for r in rows if r["sampler"] == sampler and "sampler" in r["groups"].split("+")]
    return sorted(pts, key=lambda r: (r["mean_spp"], r[TIME]))


def slopes_text(result):
    return ", ".join(f"{s} {a:+.2f}" for s, a in result.slopes["mean_spp"].items() if not math.isnan(a))


def row_text(r):
    return f"{label(r):32s} {r['mean_spp']:7.2f} spp  {r[TIME]:8.4f} s CPU  {r['seconds']:8.4f} s wall  RMSE {r['rmse']:.3g}"


# %% [markdown]
# ## An exact reference: the edge
#
# The first study renders a straight edge, 20 degrees off the vertical, with each pixel
# sampler at 1, 4, 16, 64, ... samples per pixel, and compares every image with the exact
# area of the half-plane inside each pixel. Nothing but the sampling is measured: there are
# no rays to shade, every sample is one "eye ray". `pattern_study` writes the rows to a
# CSV as they finish (a study that is interrupted resumes from them); `fresh=True` measures
# them again. Times are the median CPU time of the process over the repeated renders
# (`clock="cpu"`): unlike the wall time, it does not count the moments another program had
# the processor.
#
# The study's plot has the error against time on the left and against samples per pixel on
# the right, one line per sampler with its fitted slope in the legend, and the Pareto front
# as a dashed staircase: the settings that no other one beats in both time and error.
# Against time the lines are bent by fixed costs that do not grow with the samples (setting
# up the sampler, the image), most visibly at the cheap end; the slopes against samples per
# pixel are the rates of convergence.

# %%
PSIZE = lec.pick(128, 48)
edge = pattern_study("edge", STUDY / "pattern-edge", width=PSIZE, height=PSIZE, max_spp=lec.pick(256, 64), **RUN)
lec.save_with("07_edge_study.png", lambda path: plot_error_vs_time(
    edge.rows, path, f"edge {PSIZE}x{PSIZE} against its exact coverage (CPU time)", TIME))
print(f"edge {PSIZE}x{PSIZE}: {len(edge.rows)} settings measured; slopes of log RMSE against log spp: "
      f"{slopes_text(edge)}")
print(f"  against CPU time: " + ", ".join(f"{s} {a:+.2f}" for s, a in edge.slopes["time"].items()
                                          if not math.isnan(a)))
print("  Pareto front by CPU time:")
for r in (edge.rows[i] for i in pareto_front(edge.rows, x=TIME)):
    print("   ", row_text(r))

# %% [markdown]
# Random sampling converges as `N^-1/2`, the rate of every Monte Carlo estimate: the `N`
# samples of a pixel are independent, the variance of their mean is the variance of one
# sample over `N`, and the RMSE is its square root. The rate does not depend on the
# pattern, which is its strength (it cannot alias) and its weakness (it is the slowest).
#
# Jittering keeps one sample in each of `N` cells. A cell that the edge does not cross
# gives the same value wherever its sample falls, so it adds no error at all; only the cells
# on the edge do, and an edge crosses about `sqrt(N)` of the `N` cells. Each contributes a
# variance of at most `1/4` (a sample that is 0 or 1), weighted by `(1/N)^2`, so the
# pixel's variance is at most `sqrt(N) / (4 N^2)` and its RMSE falls as `N^-3/4`.
#
# The regular grid does even better on this edge, close to `N^-1`, but only because the edge
# is slanted: each column of the grid is cut by the edge at a different height, and the
# rounding errors of the columns, spread evenly, largely cancel. Turn the edge parallel to
# the grid and every row of samples makes the same mistake: the grid then behaves like
# `sqrt(N)` samples across the edge and converges as `N^-1/2`. Below, vertical edges at a
# different sub-pixel offset in each row (offsets spread by the golden ratio, so that their
# exact pixel values are known): the error of an edge pixel is spread evenly over
# `+-1/(2 sqrt(N))`, an RMS of `1/sqrt(12 N)`, exactly as measured.
#
# The adaptive sampler starts from the corners and the centre of each pixel and subdivides
# where they differ. On an edge that is ideal: only the squares on the edge are split, so
# each level halves the side of the squares that carry the error and its cost per edge pixel
# grows like `2^L`, not `4^L`. Its error falls by a factor of several per level while the
# mean samples per pixel barely move, hence the absurdly steep slope against samples per
# pixel, and its place on the Pareto front.

# %%
GOLDEN = (math.sqrt(5) - 1) / 2
offsets = (np.arange(PSIZE) * GOLDEN) % 1.0  # a vertical edge at another sub-pixel offset in each row


def vertical_edges(xy):
    return (xy[:, 0] <= PSIZE // 2 + (np.floor(xy[:, 1]) * GOLDEN) % 1.0).astype(np.float64)


exact_vertical = np.zeros((PSIZE, PSIZE))
exact_vertical[:, :PSIZE // 2] = 1.0
exact_vertical[:, PSIZE // 2] = offsets
vertical = []
for spp in [4, 16, 64, 256][:lec.pick(4, 3)]:
    image, _ = demos.render_pattern(vertical_edges, PSIZE, PSIZE, "regular", spp)
    vertical.append((spp, metrics.rmse(image, exact_vertical)))
vertical_slope = np.polyfit(np.log([n for n, _ in vertical]), np.log([e for _, e in vertical]), 1)[0]
print(f"regular grid on edges parallel to it: RMSE " + ", ".join(f"{e:.2g} at {n}" for n, e in vertical)
      + f" spp; slope {vertical_slope:+.2f} (slanted edge: {edge.slopes['mean_spp']['regular']:+.2f}); "
      f"predicted 1/sqrt(12 N) per edge pixel x sqrt(1/{PSIZE}) of the pixels: "
      + ", ".join(f"{1 / math.sqrt(12 * n * PSIZE):.2g}" for n, _ in vertical))
adaptive_edge = line(edge.rows, "adaptive")
adaptive_edge = [r for r in adaptive_edge if r["adaptive_threshold"] == max(a["adaptive_threshold"] for a in adaptive_edge)]
print("adaptive on the edge, level by level: " + "; ".join(
    f"L={r['adaptive_max_level']}: {r['mean_spp']:.2f} spp, RMSE {r['rmse']:.2g}" for r in adaptive_edge))

# %% [markdown]
# ## An exact reference: the zone plate
#
# The zone plate `1/2 + 1/2 cos(k r^2)` is smooth everywhere, but its frequency grows with
# the distance from the centre and passes the Nyquist limit of one sample per pixel at 3/8 of
# the image's size. Here the sweep is built by hand, to show that it is just a list:
# `pattern_settings` gives it, and the adaptive sampler is kept to its first two levels,
# which are enough to see where it goes (its deeper levels are slow on this pattern, and no
# better).

# %%
ZSIZE = lec.pick(96, 48)
zone_target = PatternTarget("zone_plate", ZSIZE, ZSIZE)
zone_sweep = [s for s in pattern_settings(lec.pick(256, 64)) if s.sampler != "adaptive" or s.adaptive_max_level <= 2]
zone = run_study(zone_target, zone_sweep, STUDY / "pattern-zone_plate", **RUN)
lec.save_with("07_zone_plate_study.png", lambda path: plot_error_vs_time(
    zone.rows, path, f"zone plate {ZSIZE}x{ZSIZE} against its exact pixel averages (CPU time)", TIME))
print(f"zone plate {ZSIZE}x{ZSIZE}: {len(zone.rows)} settings; slopes against log spp: {slopes_text(zone)}")
for sampler in ("center", "regular", "random", "jittered", "adaptive"):
    print(f"  {sampler:8s}: " + "; ".join(f"{r['mean_spp']:.3g} spp: RMSE {r['rmse']:.2g}, aliasing {r['aliasing']:.1f}"
                                          for r in line(zone.rows, sampler)))
print(f"  (the aliasing measure of white noise is about {zone.rows[0]['aliasing_noise']:.1f})")

# %% [markdown]
# On a smooth integrand the regular grid is the midpoint rule: its error in each cell is of
# the order of the cell's size squared, `1/N`, and it converges as `N^-1`, much faster than
# random sampling. Jittering, too, tends to `N^-1` on a smooth pattern (each cell's sample
# varies only as much as the pattern does across the cell), but it gets there only once the
# cells are small against the pattern's finest rings, so over this range it converges more
# slowly than the grid. The grid's catch is its regularity: where the rings are finer than
# the grid, its error is *structured*, the phantom rings of lecture 4. The aliasing measure
# (the peak-to-mean ratio of the error's power spectrum; white noise gives the value printed
# above) is far above the noise level for one sample at each pixel's centre, and it stays
# above it for the regular grids, whose error repeats with the grid, while random and
# jittered samples stay near it. A lower RMSE does not make a better picture if its error
# is a pattern.
#
# The adaptive sampler does not converge here at all: its error stays where its first
# level left it, whatever the level. It decides where to look from the samples it has;
# where the corners and the centre of a square happen to agree (rings that fall between
# them), it stops, and the detail it did not see is never found. Its estimate is *biased*:
# its error is not a variance that more samples average away, but a systematic miss that
# only a lower threshold (another line of the plot) makes smaller, and since what it misses
# are rings, its error is structured too. That is why the edge flatters it, and why its
# slopes mean nothing outside the case measured.

# %%
fig, axes = plt.subplots(1, 3, figsize=(16, 4.8), layout="constrained")
guides = {"random": (-0.5, r"$N^{-1/2}$"), "jittered": (-0.75, r"$N^{-3/4}$"), "regular": (-1.0, r"$N^{-1}$")}
for ax, (name, result) in zip(axes[:2], [(f"edge {PSIZE}x{PSIZE}", edge), (f"zone plate {ZSIZE}x{ZSIZE}", zone)]):
    for sampler, color in COLORS.items():
        pts = line(result.rows, sampler)
        if sampler == "adaptive":
            pts = [r for r in pts if r["adaptive_threshold"] == min(a["adaptive_threshold"] for a in pts)]
        if not pts:
            continue
        slope = result.slopes["mean_spp"].get(sampler, math.nan)
        legend = sampler if math.isnan(slope) else f"{sampler} (slope {slope:+.2f})"
        ax.loglog([r["mean_spp"] for r in pts], [r["rmse"] for r in pts], "o-", color=color, label=legend, ms=4)
    for sampler, (a, text) in guides.items():  # a guide of slope a through the sampler's 4-spp point
        anchor = next(r for r in line(result.rows, sampler) if r["spp"] == 4)
        n = np.array([1.0, max(r["mean_spp"] for r in result.rows)])
        ax.loglog(n, anchor["rmse"] * (n / 4) ** a, ls=":", color=COLORS[sampler], lw=1)
        ax.annotate(text, (n[1], anchor["rmse"] * (n[1] / 4) ** a), fontsize=8, color=COLORS[sampler],
                    ha="right", va="bottom")
    ax.set_xlabel("samples per pixel (mean)")
    ax.set_ylabel("RMSE against the exact pixel values")
    ax.set_title(f"{name}: measured lines, dotted guides", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
axes[0].loglog([n for n, _ in vertical], [e for _, e in vertical], "s--", color="tab:purple", ms=4,
               label=f"regular, edges parallel to the grid (slope {vertical_slope:+.2f})")
axes[0].legend(fontsize=7, loc="upper right")
axes[1].legend(fontsize=7, loc="lower left")
ax = axes[2]
for sampler in ("center", "regular", "random", "jittered", "adaptive"):
    pts = line(zone.rows, sampler)
    if sampler == "adaptive":
        pts = [r for r in pts if r["adaptive_threshold"] == min(a["adaptive_threshold"] for a in pts)]
    ax.semilogx([r["mean_spp"] for r in pts], [r["aliasing"] for r in pts], "o-", color=COLORS[sampler],
                label=sampler, ms=4)
ax.axhline(zone.rows[0]["aliasing_noise"], color="0.5", ls="--", lw=0.8, label="white noise")
ax.set_xlabel("samples per pixel (mean)")
ax.set_ylabel("peak / mean of the error's power spectrum")
ax.set_title("zone plate: how structured the error is (high: aliasing)", fontsize=9)
ax.grid(True, which="both", alpha=0.3)
ax.legend(fontsize=7)
lec.save(fig, "07_rates.png")

# %% [markdown]
# ## Whitted's scene against a cached reference
#
# A scene has no exact reference. The study renders one instead, with many jittered samples
# per pixel (sixteen times the most it sweeps), no weight cutoff and float64, once: it is
# stored under a hash of the whole scene and of the reference's settings, so that the next
# study of the same scene at the same size reads it back, and any change to the scene, its
# size or the reference's samples looks for another file. The reference is itself a
# Monte Carlo estimate, but with sixteen times the samples of the best row its own error is
# small against theirs.
#
# Besides the samplers, the study of a scene sweeps the recursion depth, the weight cutoff
# and float32 against float64, each varied alone at a *base* setting (a regular grid, so that
# rows differ by the setting and not by noise), and it switches each effect of the scene off
# in turn to see what it costs. The grey points on the left are those other sweeps.

# %%
WW, WH = lec.pick((96, 72), (48, 36))
WMAX = lec.pick(64, 16)
WREF = 16 * WMAX
cache = STUDY / "reference-cache"
target = SceneTarget(SCENES / "whitted.toml", WW, WH, reference_spp=WREF, cache_dir=cache)
cached = (cache / f"{target.reference_hash}.npy").exists()
other = SceneTarget(SCENES / "whitted.toml", WW, WH, reference_spp=2 * WREF, cache_dir=cache)
print(f"whitted {WW}x{WH}: scene hash {target.hash}, reference hash {target.reference_hash} "
      f"({target.reference_kind}; with {2 * WREF} spp it would be {other.reference_hash}); "
      f"reference {'read from the cache' if cached else 'rendered now and cached'}")
start = time.perf_counter()
whitted = scene_study(SCENES / "whitted.toml", STUDY / "whitted", width=WW, height=WH, max_spp=WMAX,
                      reference_spp=WREF, cache_dir=cache, **(RUN | dict(repeat=SCENE_REPEAT)))
about = json.loads((cache / f"{target.reference_hash}.json").read_text())
print(f"study of {len(whitted.rows)} settings in {time.perf_counter() - start:.1f} s "
      f"(the reference took {about['seconds']:.1f} s when it was made)")
lec.save_with("07_whitted_study.png", lambda path: plot_error_vs_time(
    whitted.rows, path, f"whitted {WW}x{WH} against a jittered {WREF}-spp reference (CPU time)", TIME))
print(f"slopes against log spp: {slopes_text(whitted)}")
print(markdown_table(whitted.rows, time=TIME))

# %% [markdown]
# On the scene the lines are closer together than on the patterns. Random sampling keeps its
# `N^-1/2`; jittering is the steepest line and ends on the Pareto front; the regular grid
# starts best (at 4 samples it beats jittering) but then converges only a little faster than
# random sampling, because the checkerboard runs to the horizon: whatever the grid, there
# are checks finer than it, which it aliases. The adaptive sampler is the cheapest way to a
# moderate error and then flattens, for the reason seen on the zone plate: it cannot find
# the checks its first samples missed. Against time it is further handicapped, since its
# bookkeeping makes each of its rays cost more. The reference's own error, estimated below
# by extending the jittered line to the reference's samples, is well under the best row's.

# %%
jittered_line = line(whitted.rows, "jittered")
reference_error = jittered_line[-1]["rmse"] * (WREF / jittered_line[-1]["spp"]) ** whitted.slopes["mean_spp"]["jittered"]
print(f"the reference's own RMSE, by the jittered line extended to {WREF} spp: about {reference_error:.2g} "
      f"(the best row: {min(r['rmse'] for r in whitted.rows):.2g})")

# %% [markdown]
# ## What each bounce and each effect costs
#
# The study's second plot reads its rows differently: the time per sample for each sampler
# (left), the rays by kind at each recursion depth with the time each bounce adds (middle),
# and the time each effect adds to the base render (right): reflection and transmission
# switched off in turn, float64 against float32, the 4 x 4 grid against one sample.

# %%
lec.save_with("07_whitted_costs.png", lambda path: plot_costs(
    whitted.rows, path, f"whitted {WW}x{WH}: what it costs (CPU time)", TIME))
groups = lambda r: r["groups"].split("+")  # noqa: E731
depth = sorted((r for r in whitted.rows if "depth" in groups(r)), key=lambda r: r["max_depth"])
base = next(r for r in whitted.rows if "off" in groups(r) and not r["off"])
base_label = f"regular {base['spp']} spp"
per_ray = {r["key"]: 1e6 * r[TIME] / r["rays_total"] for r in whitted.rows}
fixed = [per_ray[r["key"]] for r in whitted.rows if r["sampler"] != "adaptive"]
adaptive_cost = [per_ray[r["key"]] for r in whitted.rows if r["sampler"] == "adaptive"]
us_per_ray = statistics.median(fixed)
print(f"CPU time per ray: median {us_per_ray:.2f} us over the rows of the fixed samplers "
      f"(from {min(fixed):.2f} to {max(fixed):.2f}); adaptive sampler {statistics.median(adaptive_cost):.2f} us")
shares = json.loads(base["rays"])
print(f"base setting: {base_label}, depth {base['max_depth']}, cutoff {base['weight_cutoff']:g}, "
      f"{base['dtype']}: {base['rays_total']:,} rays ({rays_text(shares)}), {base[TIME]:.3f} s CPU, "
      f"RMSE {base['rmse']:.3g}; shares: " + ", ".join(f"{k} {v / base['rays_total']:.0%}" for k, v in shares.items()))
for prev, r in zip([None] + depth[:-1], depth):
    added = "" if prev is None else (
        f"; the bounce adds {r['rays_total'] - prev['rays_total']:,} rays "
        f"(about {(r['rays_total'] - prev['rays_total']) * us_per_ray / 1e6:.3f} s at {us_per_ray:.2f} us a ray; "
        f"measured {r[TIME] - prev[TIME]:+.3f} s), RMSE x{r['rmse'] / prev['rmse']:.2f}")
    print(f"  depth {r['max_depth']}: {r['rays_total']:>9,} rays, {r[TIME]:.3f} s CPU, RMSE {r['rmse']:.3g}{added}")
for r in (r for r in whitted.rows if r["off"]):
    saved = base["rays_total"] - r["rays_total"]
    print(f"  without {r['off']:12s}: {r['rays_total']:>9,} rays, {r[TIME]:.3f} s CPU: the effect costs "
          f"{saved:,} rays ({base['rays_total'] / r['rays_total'] - 1:+.0%}; about {saved * us_per_ray / 1e6:.3f} s "
          f"at {us_per_ray:.2f} us a ray; measured {base[TIME] - r[TIME]:+.3f} s, {base[TIME] / r[TIME] - 1:+.0%}); "
          f"without it RMSE {r['rmse']:.3g}")
spread_per_ray = max(fixed) / min(fixed)
spread_rays = max(r["rays_total"] for r in whitted.rows) / min(r["rays_total"] for r in whitted.rows)
print(f"over the rows, the rays vary by a factor of {spread_rays:.0f} and the CPU time per ray by {spread_per_ray:.1f}")

# %% [markdown]
# Two rules of thumb come out of these numbers. First, time follows rays: the CPU time per
# ray varies far less from row to row than the rays do, so the ray counts by kind, which do
# not depend on the machine, predict the cost (the adaptive sampler's bookkeeping raises its
# time per ray). Shadow rays are the largest share, one per light at every hit. An effect
# costs its rays: switching reflection or transmission off removes their rays and the shadow
# rays cast from their hit points, and the time saved is about those rays times the time per
# ray, give or take the noise of the timings.
# Second, bounces have diminishing returns. Each one costs rays in proportion to the surfaces
# that reflect or transmit, while the light it adds is weighted by the product of the `kr`
# and `kt` along the path. The first bounces cut the error several times over; after the
# third, the error hardly moves, and the weight cutoff stops most of the rays of the deeper
# bounces before they are traced. The last bounces add so few rays that the time they add is
# lost in the noise of the timings (the section on wall and CPU time shows how much the same
# render varies), and it can even come out negative: for differences that small the rays,
# times the time per ray, are the better measure of cost.
#
# ## The weight cutoff and float32
#
# The weight cutoff skips a ray whose weight is below it, since it cannot change the pixel by
# more than its weight. At the default `1/256` (one step of an 8-bit pixel) it saves rays and
# time without a measurable change in the error; `1/64` and `1/16` save a little more for an
# error that begins to grow, and a coarse cutoff such as `1/4` cuts the reflections of
# reflections away: the error jumps. float32 halves the memory of the ray batches and makes
# NumPy's arithmetic faster, and the error against the reference does not change in the
# digits that matter, since the sampling error is far above float32's rounding. Nearly every
# pixel changes by no more than a rounding error; the few that change by more lie on the
# horizon, seen directly or through the glass sphere, where the hit points are far away and
# float32's seven digits put some of them on the wrong check.

# %%
cutoff = sorted((r for r in whitted.rows if "cutoff" in groups(r)), key=lambda r: r["weight_cutoff"])


def fraction(w):
    return "0" if w == 0 else f"1/{round(1 / w)}"


for r in cutoff:
    print(f"cutoff {fraction(r['weight_cutoff']):>6s}: {r['rays_total']:>9,} rays "
          f"({r['rays_total'] / cutoff[0]['rays_total']:4.0%} of no cutoff), {r[TIME]:.3f} s CPU, RMSE {r['rmse']:.4g}")
dtype = {r["dtype"]: r for r in whitted.rows if "dtype" in groups(r)}
f32, f64 = dtype["float32"], dtype["float64"]
precision = {name: rtref.render(SCENES / "whitted.toml", width=WW, height=WH, sampler="regular", spp=base["spp"],
                                dtype=name).image.astype(np.float64) for name in ("float32", "float64")}
rounding = np.abs(precision["float32"] - precision["float64"]).max(axis=-1)
cam = rtref.load_scene(SCENES / "whitted.toml").camera
pitch = 2 * math.tan(math.radians(cam.fov) / 2) / WH
horizon_row = WH / 2 - math.tan(math.asin(camera_frame(cam)[2][1])) / pitch - 0.5  # as in lecture 5
big = np.argwhere(rounding > 1 / 512)
on_horizon = int(np.sum(np.abs(big[:, 0] - horizon_row) <= 2))
memory = (f"peak memory {f32['peak_mib']:.1f} against {f64['peak_mib']:.1f} MiB; " if not math.isnan(f32["peak_mib"])
          else "")
print(f"float32 against float64: CPU time x{f32[TIME] / f64[TIME]:.2f}, wall time x{f32['seconds'] / f64['seconds']:.2f}, "
      f"{memory}RMSE {f32['rmse']:.6f} against {f64['rmse']:.6f}")
print(f"  pixels: median change {np.median(rounding):.1g}, largest {rounding.max():.2g}; {len(big)} of {rounding.size} "
      f"change by more than half an 8-bit step, {on_horizon} of them within two rows of the horizon "
      f"(row {horizon_row:.1f}; the map shows the others)")

fig, axes = plt.subplots(2, 2, figsize=(13, 8.6), layout="constrained")
ax = axes[0, 0]
ax.semilogy([r["max_depth"] for r in depth], [r["rmse"] for r in depth], "o-", color="tab:red")
ax.set_xlabel("max recursion depth")
ax.set_ylabel("RMSE against the reference", color="tab:red")
twin = ax.twinx()
twin.plot([r["max_depth"] for r in depth], [r["rays_total"] / 1e3 for r in depth], "s--", color="tab:blue")
twin.set_ylabel("rays traced, thousands", color="tab:blue")
twin.set_ylim(0, max(r["rays_total"] for r in depth) / 1e3 * 1.1)
ax.set_title(f"each bounce: more rays, less and less error ({base_label})", fontsize=9)
ax.grid(True, alpha=0.3)
ax = axes[0, 1]
ax.plot([r["rays_total"] / 1e3 for r in cutoff], [r["rmse"] for r in cutoff], "o-", color="tab:purple")
same = {}
for r in cutoff:  # cutoffs that trace the same rays share a label
    same.setdefault(r["rays_total"], []).append(r)
for k, rs in enumerate(same.values()):
    ax.annotate(", ".join(fraction(r["weight_cutoff"]) for r in rs), (rs[0]["rays_total"] / 1e3, rs[0]["rmse"]),
                textcoords="offset points", xytext=(5, 6 if k % 2 else -12), fontsize=8)
ax.set_yscale("log")
ax.set_xlabel("rays traced, thousands")
ax.set_ylabel("RMSE against the reference")
ax.set_title(f"the weight cutoff: rays saved against error ({base_label})", fontsize=9)
ax.grid(True, which="both", alpha=0.3)
ax = axes[1, 0]
measures = [("CPU time", TIME), ("wall time", "seconds"), ("peak memory", "peak_mib"), ("RMSE", "rmse")]
measures = [(n, c) for n, c in measures if not math.isnan(f32[c]) and f64[c] > 0]
ratios = [f32[c] / f64[c] for _, c in measures]
ax.bar(range(len(measures)), ratios, color=["tab:green" if q < 0.98 else "0.6" for q in ratios])
for k, q in enumerate(ratios):
    ax.text(k, q, f"x{q:.2f}", ha="center", va="bottom", fontsize=8)
ax.axhline(1, color="k", lw=0.8)
ax.set_xticks(range(len(measures)), [n for n, _ in measures])
ax.set_ylim(0, max(1.15, max(ratios) * 1.15))
ax.set_ylabel("float32 / float64")
ax.set_title(f"float32 against float64 ({base_label})", fontsize=9)
ax = axes[1, 1]
im = ax.imshow(np.log10(np.maximum(rounding, 1e-10)), cmap="magma", vmin=-10, vmax=-1, interpolation="nearest")
ax.axhline(horizon_row, color="cyan", lw=0.6, ls=":")
ax.set_xticks([])
ax.set_yticks([])
ax.set_title(f"|float32 - float64| per pixel (log10; horizon dotted): median {np.median(rounding):.0e}, "
             f"max {rounding.max():.2f}", fontsize=9)
fig.colorbar(im, ax=ax, shrink=0.8)
lec.save(fig, "07_bounces_cutoff_precision.png")

# %% [markdown]
# ## Wall time and CPU time
#
# The wall time is what a user waits; the CPU time is what the process itself used (all its
# threads together). When other programs take turns on the processor, the wall time counts
# their turns and the CPU time does not, which is why the slopes, the fronts and the budgets
# of this lecture use the CPU time (the study's `clock="cpu"`). It is steadier, not free of
# noise: a program that shares the core, its caches or the memory bandwidth slows every
# instruction, and both clocks see that. Hence the other two defences of the study: the median
# of repeated renders, and the ray counts, which do not vary at all. Below, every row of the
# three studies (left; a point above the diagonal waited for the processor) and one setting
# rendered again and again (right).

# %%
fig, axes = plt.subplots(1, 2, figsize=(12, 4.6), layout="constrained")
ax = axes[0]
for name, result, marker in [("edge", edge, "o"), ("zone plate", zone, "s"), ("whitted", whitted, "^")]:
    ax.loglog([r[TIME] for r in result.rows], [r["seconds"] for r in result.rows], marker, ms=4, ls="none",
              label=name, alpha=0.8)
lo = min(r[TIME] for res in (edge, zone, whitted) for r in res.rows if r[TIME] > 0)
hi = max(r["seconds"] for res in (edge, zone, whitted) for r in res.rows)
ax.loglog([lo, hi], [lo, hi], color="k", lw=0.8, label="wall = CPU")
ax.set_xlabel("CPU time, s (median)")
ax.set_ylabel("wall time, s (median)")
ax.set_title("every row of the three studies", fontsize=9)
ax.grid(True, which="both", alpha=0.3)
ax.legend(fontsize=8)
scene = rtref.load_scene(SCENES / "whitted.toml")
runs = repeat_timed(lambda: rtref.render(scene, width=WW, height=WH, sampler="regular", spp=base["spp"]),
                    lec.pick(12, 4))
wall, cpu = runs.wall, runs.cpu
ax = axes[1]
ax.plot(range(1, len(wall) + 1), wall, "o-", label="wall time")
ax.plot(range(1, len(cpu) + 1), cpu, "s-", label="CPU time")
ax.set_ylim(0, max(wall) * 1.2)
ax.set_xlabel("render")
ax.set_ylabel("seconds")
ax.set_title(f"the same render {len(wall)} times (whitted {WW}x{WH}, {base_label})", fontsize=9)
ax.grid(True, alpha=0.3)
ax.legend(fontsize=8)
lec.save(fig, "07_wall_and_cpu.png")
ratio = [r["seconds"] / r[TIME] for res in (edge, zone, whitted) for r in res.rows if r[TIME] > 0]
print(f"wall / CPU over all rows: median {statistics.median(ratio):.2f}, from {min(ratio):.2f} to {max(ratio):.2f}")
spread = lambda v: (max(v) - min(v)) / statistics.median(v)  # noqa: E731
print(f"the same render {len(wall)} times: wall {statistics.median(wall):.3f} s (spread {spread(wall):.0%}), "
      f"CPU {statistics.median(cpu):.3f} s (spread {spread(cpu):.0%})")
by_wall, by_cpu = fit_slopes(whitted.rows, "seconds"), fit_slopes(whitted.rows, TIME)
print("whitted, slopes of log RMSE against log wall time / log CPU time: " + ", ".join(
    f"{s} {by_wall[s]:+.2f} / {by_cpu[s]:+.2f}" for s in by_cpu if not math.isnan(by_cpu[s])))

# %% [markdown]
# ## The budget question
#
# "I have this much time: which setting gives the least error?" Among the rows that fit in
# the budget, `best_within_budget` takes the one of least RMSE. As the budget grows the
# answer steps from one setting to the next, and every answer is a point of the Pareto
# front: a setting off the front is beaten by a front setting that is no slower, so it can
# never be the best within any budget. Where two settings cost about the same (random and
# jittered samples, say) the order of their times is up to the timing noise, and so is which
# of them the front keeps. The budgets printed are multiples of the time of the cheapest
# render (one sample per pixel), which makes them mean the same on a faster machine. With
# `budget=` the study itself answers: it resumes from its CSV, measures only what it has not
# measured (nothing, here) and would stop a sampler's line at its first setting slower than
# the budget.

# %%
fig, axes = plt.subplots(1, 2, figsize=(13, 4.8), layout="constrained")
for ax, (name, result) in zip(axes, [(f"edge {PSIZE}x{PSIZE}", edge), (f"whitted {WW}x{WH}", whitted)]):
    rows = [r for r in result.rows if not r["off"] and r[TIME] > 0]
    fastest = min(r[TIME] for r in rows)
    budgets = np.geomspace(fastest, max(r[TIME] for r in rows) * 1.3, 300)
    best = [best_within_budget(rows, b, time=TIME) for b in budgets]
    front = {rows[i]["key"] for i in pareto_front(rows, x=TIME)}
    assert all(b["key"] in front for b in best), "a best setting off the Pareto front"
    for sampler, color in COLORS.items():
        pts = [r for r in rows if r["sampler"] == sampler and "sampler" in groups(r)]
        ax.scatter([r[TIME] for r in pts], [r["rmse"] for r in pts], s=14, color=color, alpha=0.6, label=sampler)
    others = [r for r in rows if "sampler" not in groups(r)]
    if others:
        ax.scatter([r[TIME] for r in others], [r["rmse"] for r in others], s=14, marker="s", color="0.6",
                   alpha=0.6, label="depth, cutoff, dtype sweeps")
    ax.step(budgets, [b["rmse"] for b in best], where="post", color="k", lw=1.2, label="least error within the budget")
    winners = []
    for b in best:
        if not winners or winners[-1]["key"] != b["key"]:
            winners.append(b)
    for k, w in enumerate(winners, start=1):  # numbered on the plot, named in the box
        ax.annotate(str(k), (w[TIME], w["rmse"]), textcoords="offset points", xytext=(3, 3), fontsize=8,
                    fontweight="bold")
    ax.text(0.99, 0.99, "\n".join(f"{k}: {label(w)} ({w[TIME]:.2g} s)" for k, w in enumerate(winners, start=1)),
            transform=ax.transAxes, ha="right", va="top", fontsize=7, family="monospace",
            bbox=dict(facecolor="white", edgecolor="0.7", alpha=0.9))
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("budget: CPU seconds per render")
    ax.set_ylabel("RMSE")
    ax.set_title(f"{name}: the best setting for each budget", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="lower left")
    print(f"{name}: the answer changes {len(winners) - 1} times over budgets from {fastest:.3g} s; "
          f"all {len(winners)} answers are on the Pareto front of {len(front)} settings")
    for k in (2, 8, 32, 128):
        b = best_within_budget(rows, k * fastest, time=TIME)
        print(f"  budget {k:3d} x the cheapest render ({k * fastest:.3g} s): " + row_text(b))
lec.save(fig, "07_budget.png")

whitted_fastest = min(r[TIME] for r in whitted.rows if not r["off"])
budget = 16 * whitted_fastest
asked = scene_study(SCENES / "whitted.toml", STUDY / "whitted", width=WW, height=WH, max_spp=WMAX,
                    reference_spp=WREF, cache_dir=cache, repeat=SCENE_REPEAT, memory=RUN["memory"],
                    clock="cpu", plots=False, budget=budget)
print(f"scene_study(..., budget={budget:.3g}) measured {asked.computed} new settings: "
      + budget_text(asked.rows, budget, asked.best, asked.skipped, TIME))

# %%
lec.finish()
