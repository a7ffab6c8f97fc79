"""Dispersion: refractive index against wavelength, the spectral transport and its colour pipeline."""

from __future__ import annotations

import math

import numpy as np
import pytest

import rtref
from rtref import optics
from rtref.integrator.recorder import TreeLog
from rtref.integrator.whitted import Tracer
from rtref.plan import plan_effects
from rtref.scene import SceneError
from rtref.spectral.media import MEDIA, index_at_d
from rtref.spectral.transport import trace_wavelengths
from rtref.spectral.wavelengths import HEROES, sample_visible, visible_pdf



# --------------------------------------------------------------------------- refractive_index

def test_bk7_against_the_schott_data_sheet():
    """N-BK7: n_d = 1.5168, n_F = 1.5224, n_C = 1.5143 (to 1e-4), V_d = 64.17."""
    n_d, n_f, n_c = optics.refractive_index("BK7", [587.56, 486.13, 656.27])
    assert abs(n_d - 1.5168) < 1e-4 and abs(n_f - 1.5224) < 1e-4 and abs(n_c - 1.5143) < 1e-4
    assert abs(optics.abbe_number("BK7") - 64.17) < 0.05


@pytest.mark.parametrize("name, n_d, tol", [
    ("F2", 1.62004, 1e-4), ("SF11", 1.78472, 1e-4), ("fused_silica", 1.45846, 1e-4),
    ("water", 1.3333, 5e-4), ("diamond", 2.4175, 5e-4)])
def test_named_media_at_the_d_line(name, n_d, tol):
    """The published n_d of each medium (glass catalogues to 1e-4; water and diamond to 5e-4)."""
    assert abs(float(optics.refractive_index(name, 587.56)) - n_d) < tol


@pytest.mark.parametrize("ior", [*MEDIA, {"sellmeier": {"B": [1.03961212, 0.231792344, 1.01046945],
                                                       "C": [0.00600069867, 0.0200179144, 103.560653]}},
                                 {"cauchy": {"A": 1.5046, "B": 0.0042}}])
def test_normal_dispersion_decreases_over_the_visible(ior):
    n = optics.refractive_index(ior, np.linspace(380, 780, 401))
    assert (np.diff(n) < 0).all()


def test_forms_agree_and_broadcast():
    """A number is the same everywhere; the table of BK7's coefficients is BK7; shapes are kept."""
    lam = np.array([[400.0, 500.0, 600.0], [450.0, 550.0, 650.0]])
    assert optics.refractive_index(1.5, lam).shape == (2, 3) and (optics.refractive_index(1.5, lam) == 1.5).all()
    table = {"sellmeier": {"B": list(MEDIA["BK7"].formula.B), "C": list(MEDIA["BK7"].formula.C)}}
    np.testing.assert_array_equal(optics.refractive_index(table, lam), optics.refractive_index("BK7", lam))
    assert optics.refractive_index("SF11", 550.0).shape == ()
    cauchy = optics.refractive_index({"cauchy": {"A": 1.5, "B": 0.01}}, 500.0)
    assert float(cauchy) == pytest.approx(1.54)


@pytest.mark.parametrize("ior, wavelength, message", [
    ("BK8", 500, "unknown medium 'BK8'"), (-1.0, 500, "expected an index > 0"),
    ({"cauchy": {"A": 1.5}}, 500, "expected a number"), ("BK7", -5, "wavelength_nm"),
    ("BK7", float("nan"), "wavelength_nm")])
def test_refractive_index_refuses_bad_input(ior, wavelength, message):
    with pytest.raises(ValueError, match=message):
        optics.refractive_index(ior, wavelength)


def test_the_visible_density_is_a_density_and_its_sampler_inverts_it():
    lam = np.linspace(380, 780, 20001)
    assert np.trapezoid(visible_pdf(lam), lam) == pytest.approx(1, abs=1e-6)
    u = np.linspace(0.05, 0.95, 7)
    x = sample_visible(u)
    cdf = [np.trapezoid(visible_pdf(np.linspace(380, b, 4001)), np.linspace(380, b, 4001)) for b in x]
    np.testing.assert_allclose(cdf, u, atol=1e-6)


# --------------------------------------------------------------------------- the scene format

def _glass(ior):
    """A glass ball of index ``ior`` in front of a checkerboard wall, under a white light."""
    return {"camera": {"position": [0, 0, 4], "look_at": [0, 0, 0]},
            "materials": {"g": {"transmission": 1.0, "diffuse": 0.0, "specular": 0.0, "ior": ior},
                          "wall": {"color": [0.9, 0.9, 0.9], "checker": {"color": [0.1, 0.1, 0.1], "size": 0.5}}},
            "lights": [{"type": "directional", "direction": [0, 0, -1]}],
            "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "g"},
                        {"type": "plane", "point": [0, 0, -3], "normal": [0, 0, 1], "material": "wall"}]}


@pytest.mark.parametrize("ior, message", [
    ("SF12", "materials.g.ior: expected a number, a formula table or one of 'BK7'"),
    ({"sellmeier": {"B": [1.0], "C": [0.1, 0.2]}}, "materials.g.ior.sellmeier: expected as many C as B"),
    ({"cauchy": {"A": 1.5}}, "materials.g.ior.cauchy: missing required key 'B'"),
    ({"sellmeier": {"B": [1.0], "C": [0.1]}, "cauchy": {"A": 1.5, "B": 0.0}}, "expected exactly one of"),
    ({"sellmier": {}}, "did you mean 'sellmeier'"),
    ({"sellmeier": {"B": [1.0], "C": [0.36]}}, "must give a finite index"),   # a pole at 600 nm
])
def test_bad_ior_tables_are_one_line_scene_errors(ior, message):
    with pytest.raises(SceneError, match=message.replace("(", r"\(").replace("[", r"\[")):
        rtref.load_scene(_glass(ior))


def test_ior_forms_survive_writing_the_scene_back():
    from rtref.scene.dump import scene_to_dict

    for ior in ("SF11", {"sellmeier": {"B": [1.0, 0.2], "C": [0.006, 0.02]}}, {"cauchy": {"A": 1.5, "B": 0.004}}, 1.5):
        scene = rtref.load_scene(_glass(ior))
        again = rtref.load_scene(scene_to_dict(scene))
        assert again == scene and scene_to_dict(again)["materials"]["g"]["ior"] == ior


def test_the_plan_reports_dispersion_only_for_transparent_dispersive_materials():
    assert "dispersion" in plan_effects(rtref.load_scene(_glass("BK7")))
    assert "dispersion" not in plan_effects(rtref.load_scene(_glass(1.5)))
    opaque = _glass("BK7")
    opaque["materials"]["g"]["transmission"] = 0.0
    assert "dispersion" not in plan_effects(rtref.load_scene(opaque))
    assert "dispersion" not in plan_effects(rtref.load_scene(_glass("BK7")), max_depth=0)


# --------------------------------------------------------------------------- the prism

def _prism_scene():
    return rtref.load_scene("scenes/prism.toml")


def test_the_deviation_of_traced_rays_is_the_closed_form():
    """An eye ray through the prism's two refracting faces, at HEROES wavelengths: the angle between
    the ray that leaves and the eye ray is ``delta = theta_1 + theta_4 - A`` with
    ``theta_4 = asin(n sin(A - asin(sin(theta_1) / n)))``, to 1e-9 radians."""
    scene = _prism_scene()
    prism = scene.objects[0]
    log = TreeLog()
    tracer = Tracer(scene, plan_effects(scene), 2, 0.0, np.float64, kernels=None, recorder=log, spectral=True)
    origin = np.array([[0.0, 0.0, 2.0]])
    direction = np.array([[0.0, 0.0, -1.0]])
    lam = np.array([[420.0, 470.0, 520.0, 570.0, 620.0, 670.0, 720.0, 770.0][:HEROES]])
    trace_wavelengths(tracer, origin, direction, lam)
    out = [n for n in log.nodes if n.kind == "transmission" and n.depth == 2]
    assert sorted(n.wavelength for n in out) == sorted(lam[0])
    A = math.radians(prism.apex_angle)
    up, axis = np.array(prism.apex_direction), np.array(prism.axis)
    side = np.cross(up, axis)
    faces = [sign * math.cos(A / 2) * side + math.sin(A / 2) * up for sign in (-1, 1)]
    normal_in = min(faces, key=lambda n: n @ direction[0])            # the face the eye ray enters by
    theta_1 = math.acos(-direction[0] @ normal_in)
    for node in out:
        n = float(optics.refractive_index("SF11", node.wavelength))
        theta_4 = math.asin(n * math.sin(A - math.asin(math.sin(theta_1) / n)))
        traced = math.acos(np.clip(node.direction @ direction[0], -1, 1))
        assert abs(traced - (theta_1 + theta_4 - A)) < 1e-9
    assert len({round(n.direction[0], 6) for n in out}) == HEROES    # each wavelength went its own way


def test_the_prism_spreads_red_least_and_violet_most():
    """In the prism's image, red lies nearer the slit's true direction (the left) than violet."""
    image = rtref.render(_prism_scene(), width=96, height=60, spp=4).image
    row = image[15:45].sum(axis=0)              # the middle rows of the spectrum
    columns = np.arange(len(row))
    red, blue = row[:, 0], row[:, 2]
    assert red.sum() > 5 and blue.sum() > 5
    assert (columns * red).sum() / red.sum() < (columns * blue).sum() / blue.sum() - 1


# --------------------------------------------------------------------------- consistency

NON_DISPERSIVE = ["whitted", "bounces", "refraction_dense", "refraction_rare", "depth_of_field",
                  "penumbra_glossy", "motion_blur", "bench_spheres"]


def psnr(a, b):
    mse = np.mean((np.clip(a, 0, 1) - np.clip(b, 0, 1)) ** 2)
    return 10 * np.log10(1 / mse)


@pytest.mark.parametrize("name", NON_DISPERSIVE)
def test_a_scene_without_dispersion_renders_spectrally_as_in_rgb(name):
    """PSNR above 40 dB between spectral=True and the RGB render at equal samples (16, jittered)."""
    settings = dict(width=40, height=30, spp=16, sampler="jittered")
    rgb = rtref.render(f"scenes/{name}.toml", **settings)
    spectral = rtref.render(f"scenes/{name}.toml", spectral=True, **settings)
    assert not rgb.stats["spectral"] and spectral.stats["spectral"]
    assert psnr(rgb.image, spectral.image) > 40


def test_white_stays_white():
    """A white diffuse wall under a white light: the spectral pixel is the RGB pixel, white, to 1e-3
    (128 wavelengths a pixel: the colour-matching estimate is that close)."""
    scene = {"render": {"width": 8, "height": 6, "spp": 16, "sampler": "jittered", "ambient": [0, 0, 0]},
             "camera": {"position": [0, 0, 3], "look_at": [0, 0, 0]},
             "materials": {"white": {"color": [1, 1, 1], "diffuse": 1.0, "specular": 0.0, "ambient": 0.0}},
             "lights": [{"type": "directional", "direction": [0, 0, -1]}],
             "objects": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1], "material": "white"}]}
    rgb = rtref.render(scene).image
    spectral = rtref.render(scene, spectral=True).image
    np.testing.assert_allclose(rgb, 1.0)
    np.testing.assert_allclose(spectral, rgb, atol=1e-3)


def _rim_and_centre(image):
    h, w, _ = image.shape
    y, x = np.mgrid[0:h, 0:w]
    # the ball of radius 1 at distance 4 under a 40 degree field of view: its image radius in pixels
    radius = (1 / math.sqrt(15)) / math.tan(math.radians(20)) * (h / 2)
    r = np.hypot(x + 0.5 - w / 2, y + 0.5 - h / 2) / radius
    chroma = image.max(axis=-1) - image.min(axis=-1)
    return chroma[(r > 0.8) & (r < 0.97)], chroma[r < 0.3]


def test_the_flint_ball_is_coloured_at_its_rim_and_grey_without_dispersion():
    """The rim's mean chroma (max - min of linear RGB) is above 0.03 with dispersion, below it for
    the same ball of the constant index n_d rendered spectrally, and exactly 0 with spectral=False
    (a grey scene under a white light stays exactly grey in RGB).

    0.03 lies between the two spectral renders (measured at these settings: 0.20 for the
    dispersive ball, 0.008 for the constant index, whose chroma is wavelength noise alone)."""
    from rtref.scene.dump import scene_to_dict

    settings = dict(width=80, height=60, spp=4)
    scene = rtref.load_scene("scenes/dispersion_sphere.toml")
    dispersed = rtref.render(scene, **settings)
    grey = rtref.render(scene, spectral=False, **settings)
    constant = scene_to_dict(scene)
    constant["materials"]["flint"]["ior"] = index_at_d("SF11")
    noise = rtref.render(constant, spectral=True, **settings)
    rim, centre = _rim_and_centre(dispersed.image)
    assert rim.mean() > 0.03 and rim.mean() > 3 * centre.mean()
    assert _rim_and_centre(noise.image)[0].mean() < 0.03
    assert _rim_and_centre(grey.image)[0].max() == 0
    assert "dispersion" in dispersed.stats["effects"] and "dispersion" not in grey.stats["effects"]


def test_stats_count_the_wavelength_samples():
    scene = rtref.load_scene(_glass("BK7"))
    spectral = rtref.render(scene, width=8, height=6)
    assert spectral.stats["spectral"] and spectral.stats["wavelength_samples"] == HEROES * 8 * 6
    rgb = rtref.render(scene, width=8, height=6, spectral=False)
    assert not rgb.stats["spectral"] and rgb.stats["wavelength_samples"] == 0
    with pytest.raises(ValueError, match="spectral: expected None, True or False"):
        rtref.render(scene, width=8, height=6, spectral="yes")


def test_rgb_refracts_a_dispersive_medium_at_the_d_line():
    """spectral=False: the same image as the number n_d."""
    by_name = rtref.render(_glass("SF11"), width=12, height=9, spectral=False).image
    by_number = rtref.render(_glass(index_at_d("SF11")), width=12, height=9).image
    np.testing.assert_array_equal(by_name, by_number)


# --------------------------------------------------------------------------- the ray tree and the viewer

def test_a_spectral_ray_tree_adds_up_to_the_pixel_and_colours_dispersed_rays_by_wavelength():
    from rtref.spectral.colorimetry import wavelength_color
    from rtref.viewer.ray_layers import HIGHLIGHT, STYLES, Lengths, build_layers
    from rtref.viewer.steps import step_plan

    settings = dict(width=64, height=40, spp=2)
    image = rtref.render("scenes/prism.toml", **settings).image
    x = int(np.argmax(image[20].sum(axis=-1)))                 # a pixel of the spectrum
    tree = rtref.trace_pixel("scenes/prism.toml", x, 20, **settings)
    np.testing.assert_allclose(tree.color, image[20, x], rtol=1e-12, atol=1e-12)
    dispersed = [n for n in tree.nodes if np.isfinite(n.wavelength)]
    assert dispersed and all(n.kind in ("transmission", "reflection") and n.depth >= 1 for n in dispersed)
    assert all(np.isnan(n.wavelength) for n in tree.nodes if n.depth == 0)
    layers = build_layers(tree, step_plan(tree, "level").step_of_node, Lengths())
    colors = {tuple(np.round(c, 9)) for c in layers[HIGHLIGHT].colors}
    for node in dispersed[:5]:
        assert tuple(np.round(wavelength_color(node.wavelength), 9)) in colors
    assert tuple(np.round(STYLES["eye"].color, 9)) in colors     # the eye ray keeps its kind's colour


# --------------------------------------------------------------------------- the study

def test_the_study_measures_wavelength_samples_per_pixel(tmp_path):
    """The spectral group renders with spectral=True, and its rows count HEROES wavelengths a sample;
    a dispersive scene's group adds the base setting in RGB."""
    from rtref import study
    from rtref.study.measure import measure_setting

    target = study.SceneTarget(rtref.load_scene(_glass("SF11")), width=16, height=12,
                               reference_spp=4, cache_dir=tmp_path)
    sweep = study.scene_settings(target, max_spp=4)
    spectral = [s for s in sweep if "spectral" in s.groups]
    assert [s.spectral for s in spectral] == [True, True, False]
    row = measure_setting(target, spectral[1], target.reference(), repeat=1, memory=False)
    assert row["spectral"] == "True" and row["wavelengths_per_pixel"] == HEROES * 4
    rgb = measure_setting(target, spectral[2], target.reference(), repeat=1, memory=False)
    assert rgb["spectral"] == "False" and rgb["wavelengths_per_pixel"] == 0 and rgb["rmse"] > 0
