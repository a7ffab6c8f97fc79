# %% [markdown]
# # Lecture 9: Dispersion: refraction per wavelength, prisms and rainbows
#
# **What it teaches.** The course's transmission rays "may use a single index of refraction
# (rather than per wavelength)". Real glass and water refract short wavelengths more than long
# ones: that is dispersion, which splits white light into its colours in a prism, fringes
# the image seen through a dense glass ball, and puts the rainbow at about 42 degrees from the
# point opposite the sun. This lecture measures the index against wavelength (Cauchy's and
# Sellmeier's formulas, the Abbe number), checks the prism's deviation traced by rtref against
# its closed form, traces Descartes' rainbow through a water droplet with rtref's own
# `refract` and `reflect`, and measures what a spectral render costs against an RGB one.
#
# **Formulas.**
#
# - Cauchy: `n(lambda) = A + B / lambda^2` (lambda in micrometres);
# - Sellmeier: `n(lambda)^2 = 1 + sum_i B_i lambda^2 / (lambda^2 - C_i)`;
# - Abbe number: `V_d = (n_d - 1) / (n_F - n_C)` at 587.56, 486.13 and 656.27 nm;
# - prism of apex angle `A`, a ray entering at `theta_1`: `theta_2 = asin(sin(theta_1) / n)`,
#   `theta_3 = A - theta_2`, `theta_4 = asin(n sin(theta_3))`, deviation
#   `delta = theta_1 + theta_4 - A`; at minimum deviation `n = sin((A + delta_min) / 2) / sin(A / 2)`;
# - primary rainbow (one reflection inside the drop): a ray of impact parameter `b` enters at
#   `i = asin(b)`, refracts to `r = asin(b / n)` and leaves turned by `D = 180 + 2 i - 4 r` degrees;
#   the bow is at `180 - D_min`, reached where `cos(i) = sqrt((n^2 - 1) / 3)` (Descartes, 1637).
#
# **rtref functions introduced.** `rtref.optics.refractive_index`, `rtref.optics.abbe_number`,
# the scene format's `ior` forms (a number, a medium name, a Sellmeier or Cauchy table),
# `rtref optics --media`, `rtref.render(scene, spectral=...)`, the `prism` shape, and the
# `wavelength` of the ray-tree nodes.

# %%
FIGURES = [
    "09_media.png",
    "09_prism_deviation.png",
    "09_prism.png",
    "09_rainbow.png",
    "09_fringes.png",
    "09_cost.png",
]
MAIN_FIGURES = ["09_prism.png", "09_rainbow.png", "09_fringes.png"]

# %%
import math
import time

import numpy as np

import rtref
from rtref import optics
from rtref.integrator.recorder import TreeLog
from rtref.integrator.whitted import Tracer
from rtref.plan import plan_effects
from rtref.spectral.media import MEDIA, Cauchy, LINE_C, LINE_D, LINE_F
from rtref.spectral.transport import trace_wavelengths
from rtref.spectral.wavelengths import HEROES
from _common import SCENES, Lecture, montage

lec = Lecture(FIGURES)
import matplotlib.pyplot as plt  # noqa: E402

LAMBDA = np.linspace(380.0, 780.0, 401)

# %% [markdown]
# ## Cauchy and Sellmeier
#
# Glass catalogues give Sellmeier's three-term formula; Cauchy's two terms are its
# approximation far from the absorption bands. Fitting Cauchy's `A` and `B` to BK7 at the C and
# F lines shows how close the approximation stays over the visible.

# %%
print(f"{'medium':<14}{'n_C':>9}{'n_d':>9}{'n_F':>9}{'V_d':>8}")
for name in MEDIA:
    n_c, n_d, n_f = optics.refractive_index(name, [LINE_C, LINE_D, LINE_F])
    print(f"{name:<14}{n_c:9.5f}{n_d:9.5f}{n_f:9.5f}{optics.abbe_number(name):8.2f}")

n_c, n_f = optics.refractive_index("BK7", [LINE_C, LINE_F])
B = (n_f - n_c) / ((LINE_F / 1000) ** -2 - (LINE_C / 1000) ** -2)
cauchy = Cauchy(float(n_c - B / (LINE_C / 1000) ** 2), float(B))
gap = np.abs(cauchy.index(LAMBDA / 1000) - optics.refractive_index("BK7", LAMBDA)).max()
print(f"Cauchy through BK7's C and F lines: A = {cauchy.A:.5f}, B = {cauchy.B:.5f} um^2; "
      f"largest difference from Sellmeier over 380-780 nm: {gap:.1e}")

fig, axes = plt.subplots(1, 2, figsize=(10, 3.8), layout="constrained")
for name in MEDIA:
    axes[0].plot(LAMBDA, optics.refractive_index(name, LAMBDA), label=f"{name} (V_d = {optics.abbe_number(name):.1f})")
axes[0].set_xlabel("wavelength (nm)")
axes[0].set_ylabel("n")
axes[0].set_title("Sellmeier: the named media of rtref", fontsize=9)
axes[0].legend(fontsize=7)
axes[1].plot(LAMBDA, optics.refractive_index("BK7", LAMBDA), label="BK7, Sellmeier")
axes[1].plot(LAMBDA, cauchy.index(LAMBDA / 1000), "--", label="Cauchy through n_C and n_F")
for line in (LINE_C, LINE_D, LINE_F):
    axes[1].axvline(line, color="0.7", lw=0.8)
axes[1].set_xlabel("wavelength (nm)")
axes[1].set_title("BK7: Cauchy's two terms against Sellmeier", fontsize=9)
axes[1].legend(fontsize=7)
lec.save(fig, "09_media.png")

# %% [markdown]
# ## The prism's deviation, traced and in closed form
#
# The bundled `prism.toml` holds an SF11 prism of apex angle 30 degrees. One eye ray carries
# rtref's wavelengths through it: at the first face the ray splits into one ray per
# wavelength, each refracted by its own `n(lambda)`. The angle between each ray that leaves and
# the eye ray is compared with `delta = theta_1 + theta_4 - A`.

# %%
scene = rtref.load_scene(SCENES / "prism.toml")
prism = scene.objects[0]
A = math.radians(prism.apex_angle)


def traced_deviation(wavelengths):
    """The deviations (radians) of one eye ray's dispersed rays through the prism, by wavelength."""
    log = TreeLog()
    tracer = Tracer(scene, plan_effects(scene), 2, 0.0, np.float64, recorder=log, spectral=True)
    direction = np.array([[0.0, 0.0, -1.0]])
    trace_wavelengths(tracer, np.array([[0.0, 0.0, 2.0]]), direction, np.asarray(wavelengths)[None, :])
    out = [n for n in log.nodes if n.kind == "transmission" and n.depth == 2]
    return {n.wavelength: math.acos(min(1.0, float(n.direction @ direction[0]))) for n in out}


up, axis = np.array(prism.apex_direction), np.array(prism.axis)
side = np.cross(up, axis)
entry = min((s * math.cos(A / 2) * side + math.sin(A / 2) * up for s in (-1, 1)), key=lambda n: n[2] * -1)
theta_1 = math.acos(float(entry[2]))
lams = np.linspace(400.0, 760.0, HEROES * 4)
traced = {}
for k in range(0, len(lams), HEROES):
    traced.update(traced_deviation(lams[k:k + HEROES]))
n = optics.refractive_index("SF11", np.array(sorted(traced)))
closed = theta_1 + np.arcsin(n * np.sin(A - np.arcsin(np.sin(theta_1) / n))) - A
rays_deg = np.degrees([traced[k] for k in sorted(traced)])
print(f"angle of incidence {math.degrees(theta_1):.3f} deg; deviation from "
      f"{rays_deg.min():.3f} deg (red) to {rays_deg.max():.3f} deg (violet); "
      f"largest |traced - closed form| = {np.abs(np.radians(rays_deg) - closed).max():.1e} rad")

fig, ax = plt.subplots(figsize=(5.5, 3.6), layout="constrained")
fine = optics.refractive_index("SF11", LAMBDA)
ax.plot(LAMBDA, np.degrees(theta_1 + np.arcsin(fine * np.sin(A - np.arcsin(np.sin(theta_1) / fine))) - A),
        label="closed form")
ax.plot(sorted(traced), rays_deg, "o", label="rays traced by rtref")
ax.set_xlabel("wavelength (nm)")
ax.set_ylabel("deviation (degrees)")
ax.set_title("SF11 prism, A = 30 deg: red is deviated least", fontsize=9)
ax.legend(fontsize=8)
lec.save(fig, "09_prism_deviation.png")

# %% [markdown]
# ## The prism's spectrum
#
# A white slit seen through the prism (as in a spectroscope: a Whitted tracer follows light
# backwards from the eye, so it cannot cast the spectrum onto a screen). The slit stands to
# the left; red, deviated least, appears nearest to it, violet farthest. The lines curve, as
# the spectral lines of a real prism spectrometer do: rays from the top and bottom of the slit
# cross the prism obliquely and are deviated more.

# %%
size = lec.pick((320, 200), (128, 80))
result = rtref.render(scene, width=size[0], height=size[1], spp=lec.pick(16, 4))
print(f"prism: {result.stats['rays_total']:,} rays, {result.stats['wavelength_samples']:,} wavelength "
      f"samples in {result.stats['seconds']:.1f} s")
fig, _ = montage([result.image], ["SF11 prism, white slit: spectral render"], width=6)
lec.save(fig, "09_prism.png")

# %% [markdown]
# ## Descartes' rainbow, traced through a droplet
#
# Parallel rays of sunlight (travelling along `-z`) meet a spherical drop of water at impact
# parameters `b` from 0 to 1; each is refracted in, reflected once inside and refracted out,
# with rtref's `refract` and `reflect`. The angle between the ray that leaves and the direction
# back towards the sun has a maximum, where many rays pile up: that is the bow.

# %%
def primary_bow(n, b):
    """Angle (degrees) between the leaving ray and the direction back to the sun, for impact parameters b."""
    b = np.asarray(b, dtype=np.float64)
    d = np.tile([0.0, 0.0, -1.0], (len(b), 1))
    p = np.stack([b, np.zeros_like(b), np.sqrt(1 - b * b)], axis=-1)       # the entry point, unit drop
    t, _ = optics.refract(d, p, 1.0, n)                                      # into the water
    p = p - 2 * (p * t).sum(-1, keepdims=True) * t                           # the chord to the back
    t = optics.reflect(t, p)                                                 # one reflection inside
    p = p - 2 * (p * t).sum(-1, keepdims=True) * t
    t, _ = optics.refract(t, p, n, 1.0)                                      # out into the air
    return np.degrees(np.arccos(np.clip(t[:, 2], -1, 1)))


b = np.linspace(0.0, 0.9999, lec.pick(200_001, 20_001))
waves = np.array([400.0, 450.0, 500.0, 550.0, 600.0, 650.0, 700.0])
fig, axes = plt.subplots(1, 2, figsize=(10, 3.8), layout="constrained")
bows = []
for lam in waves:
    n = float(optics.refractive_index("water", lam))
    angle = primary_bow(n, b)
    i = np.arccos(np.sqrt((n * n - 1) / 3))
    descartes = 180 - math.degrees(math.pi + 2 * i - 4 * math.asin(math.sin(i) / n))
    bows.append((lam, n, angle.max(), descartes))
    axes[0].plot(b, angle, label=f"{lam:.0f} nm", color=plt.cm.turbo((lam - 380) / 400))
for lam, n, traced_bow, descartes in bows:
    print(f"{lam:5.0f} nm  n = {n:.5f}  bow traced {traced_bow:.4f} deg, Descartes {descartes:.4f} deg")
axes[0].set_xlabel("impact parameter b")
axes[0].set_ylabel("angle from the antisolar point (deg)")
axes[0].set_ylim(0, 45)
axes[0].set_title("rays through a water drop, one reflection inside", fontsize=9)
axes[0].legend(fontsize=7)
fine = optics.refractive_index("water", LAMBDA)
i = np.arccos(np.sqrt((fine ** 2 - 1) / 3))
axes[1].plot(LAMBDA, 180 - np.degrees(np.pi + 2 * i - 4 * np.arcsin(np.sin(i) / fine)), label="Descartes")
axes[1].plot(waves, [t for _, _, t, _ in bows], "o", label="traced (largest angle)")
axes[1].set_xlabel("wavelength (nm)")
axes[1].set_ylabel("primary bow (deg)")
axes[1].set_title("the bow: about 42 deg for red, 40.6 for violet", fontsize=9)
axes[1].legend(fontsize=8)
lec.save(fig, "09_rainbow.png")

# %% [markdown]
# ## Colour fringes in a dense flint ball
#
# The same ball of SF11 rendered spectrally and with `spectral=False` (every wavelength
# refracted by `n_d`): the fringes sit at the rim, where the rays meet the surface steeply
# and refraction, and its spread over wavelengths, is largest.

# %%
size = lec.pick((240, 180), (96, 72))
spp = lec.pick(16, 4)
fringes = rtref.render(SCENES / "dispersion_sphere.toml", width=size[0], height=size[1], spp=spp)
grey = rtref.render(SCENES / "dispersion_sphere.toml", width=size[0], height=size[1], spp=spp, spectral=False)
fig, _ = montage([fringes.image, grey.image], ["spectral (SF11 per wavelength)", "spectral=False (n_d = 1.7847)"])
lec.save(fig, "09_fringes.png")

# %% [markdown]
# ## What spectral rendering costs
#
# A scene without dispersion renders to the same image spectrally and in RGB (the tests hold
# them within 40 dB); the spectral render pays for the colour pipeline at every hit (the
# spectra at eight wavelengths per ray instead of three channels) but traces the same rays.
# Against a reference (the RGB render at many samples), both reach the same error at the
# same samples per pixel; the spectral one takes longer for it.

# %%
W, H = lec.pick((160, 120), (64, 48))
path = SCENES / "whitted.toml"
reference = rtref.render(path, width=W, height=H, spp=lec.pick(256, 64), sampler="jittered").image
rows = []
for spp in lec.pick((1, 4, 16, 64), (1, 4, 16)):
    for spectral in (False, True):
        start = time.process_time()
        r = rtref.render(path, width=W, height=H, spp=spp, sampler="jittered", spectral=spectral, seed=1)
        cpu = time.process_time() - start
        rmse = float(np.sqrt(np.mean((r.image - reference) ** 2)))
        rows.append((spp, spectral, cpu, r.stats["rays_total"], rmse))
        print(f"spp {spp:3d} {'spectral' if spectral else 'RGB     '}  {cpu:6.2f} s CPU  "
              f"{r.stats['rays_total']:>9,} rays  RMSE {rmse:.4f}")
fig, ax = plt.subplots(figsize=(5.5, 3.6), layout="constrained")
for spectral, style in ((False, "o-"), (True, "s--")):
    pts = [(c, e) for s, sp, c, _, e in rows if sp == spectral]
    ax.plot(*zip(*pts), style, label="spectral" if spectral else "RGB")
ax.set_xscale("log")
ax.set_yscale("log")
ax.set_xlabel("CPU seconds")
ax.set_ylabel("RMSE against the reference")
ax.set_title("whitted.toml: error against time, RGB and spectral", fontsize=9)
ax.legend(fontsize=8)
lec.save(fig, "09_cost.png")

# %%
lec.finish()
