"""Distributed ray tracing against exact references: penumbrae, disk lights, depth of field,
motion blur, fuzzy reflection, importance sampling, and what the effects cost when they are off."""

from pathlib import Path

import numpy as np
import pytest

import rtref
from rtref.context import render_context
from rtref.integrator.recorder import Recorder
from rtref.samplers.dimensions import HashedDimensions, PixelDimensions
from rtref.materials.glossy import glossy_directions, lobe_density, lobe_exponent, sample_lobe
from rtref.lights.importance import BlockTable
from rtref.signals.references import (circle_of_confusion, measured_blur_radius, moving_disk_coverage,
                                      penumbra_irradiance)
from tests.scenes import plane, point_light, scene_dict, sphere

SCENES = Path(__file__).resolve().parent.parent / "scenes"
EMISSIVE = {"color": [1.0, 1.0, 1.0], "ambient": 1.0, "diffuse": 0.0, "specular": 0.0}
WHITE = {"color": [1.0, 1.0, 1.0], "ambient": 0.0, "diffuse": 1.0, "specular": 0.0}
BLACK = {"color": [0.0, 0.0, 0.0], "ambient": 0.0, "diffuse": 0.0, "specular": 0.0}


def looking_down(height, view_height, **extra):
    """An orthographic camera at ``height`` over the floor ``y = 0``, image right = +x."""
    return {"type": "orthographic", "position": [0.0, height, 0.0], "look_at": [0.0, 0.0, 0.0],
            "up": [0.0, 0.0, -1.0], "view_height": view_height, **extra}


# --------------------------------------------------------------------------- soft shadows


def penumbra_scene(samples, importance=True):
    """A row of 41 receiver points at x = -2, -1.9, ..., 2 (pixel centres, orthographic).

    The light emits unit radiance: ``L_e = intensity / area = 4 / 4``, so each pixel is the
    irradiance of its point in the unit of the reference numbers.
    """
    light = {"type": "rect", "position": [0, 2, 0], "normal": [0, -1, 0], "up": [0, 0, 1],
             "size": [2, 2], "intensity": 4.0, "falloff": "inverse_square", "samples": samples}
    occluder = {"type": "rect", "center": [-50, 1, 0], "normal": [0, 1, 0], "up": [0, 0, 1],
                "size": [100, 100], "material": "black"}
    d = scene_dict([plane(), occluder], [light], {"white": WHITE, "black": BLACK},
                   looking_down(0.5, 0.1), width=41, height=1, max_depth=0, importance=importance)
    return rtref.load_scene(d)


def test_lambert_reference_numbers():
    values = penumbra_irradiance([-1.0, -0.5, 0.0, 0.5])[0]
    np.testing.assert_allclose(values, [0.0, 0.1164, 0.3761, 0.5841], atol=5e-5)


@pytest.mark.parametrize("importance", [True, False])
def test_penumbra_follows_lambert_polygon_formula(importance):
    x = -2 + 0.1 * np.arange(41)
    exact = penumbra_irradiance(x)[0]
    image = rtref.render(penumbra_scene(256, importance)).image[0, :, 0]
    assert np.all(image[x <= -1.0 + 1e-9] == 0)                   # the umbra
    assert np.all(np.diff(image[(x > -1) & (x <= 0.5)]) > 0)        # rising through the penumbra
    # 256 stratified samples per point: the error is a few thousandths (the shadow edge cuts strata)
    np.testing.assert_allclose(image, exact, atol=0.012)
    assert np.sqrt(np.mean((image - exact) ** 2)) < 0.005


def on_axis_value(light, importance=True):
    """The mean of 8 x 8 pixels within 0.001 of the axis under ``light``: 64 estimates of its value there."""
    d = scene_dict([plane()], [light], {"white": WHITE}, looking_down(light["position"][1] / 2, 0.001),
                   width=8, height=8, max_depth=0, importance=importance)
    return float(rtref.render(rtref.load_scene(d)).image[..., 0].mean())


def disk_light_value(radius, height, importance=True, samples=64):
    light = {"type": "disk", "position": [0, height, 0], "normal": [0, -1, 0], "radius": radius,
             "intensity": 2.0, "falloff": "inverse_square", "samples": samples}
    return on_axis_value(light, importance)


@pytest.mark.parametrize("importance", [True, False])
def test_disk_light_on_axis_irradiance(importance):
    # E = L_e pi R^2 / (h^2 + R^2) with L_e = I / (pi R^2): E = I / (h^2 + R^2). Relative
    # standard deviation of the 64-pixel mean over seeds: below 0.005; 0.014 (uniform) and
    # 0.004 (importance) for the light that is wide and close (3, 0.5), whose integrand is
    # peaked: uniform sampling there is also visibly skewed (0.97 on average over 6 seeds).
    cases = [(0.25, 1.0), (1.0, 1.0), (2.0, 1.0), (1.0, 3.0)] + [(3.0, 0.5)] * importance
    for radius, height in cases:
        value = disk_light_value(radius, height, importance)
        assert value == pytest.approx(2.0 / (height**2 + radius**2), rel=0.015), (radius, height)
        # the same, as the lecture's proportionality with L_e pi = I / R^2
        assert value * radius**2 / 2.0 == pytest.approx(radius**2 / (height**2 + radius**2), rel=0.015)


@pytest.mark.parametrize("importance", [True, False])
def test_sphere_light_on_axis_irradiance(importance):
    # A Lambertian sphere seen under the half-angle theta gives E = pi L_e sin^2(theta) on its axis;
    # with L_e = I / (pi R^2) and sin(theta) = R / d, E = I / d^2: the point light of the same I.
    # Relative standard deviation over seeds: up to 0.007 (importance) and 0.019 (uniform).
    for radius, distance in [(0.5, 50.0), (1.0, 3.0), (0.2, 1.0)]:
        light = {"type": "sphere", "position": [0, distance, 0], "radius": radius, "intensity": 2.0,
                 "falloff": "inverse_square", "samples": 64}
        value = on_axis_value(light, importance)
        assert value == pytest.approx(2.0 / distance**2, rel=0.025 if importance else 0.06)
    point = on_axis_value({"type": "point", "position": [0, 1.5, 0], "falloff": "inverse_square"})
    assert point == pytest.approx(1 / 1.5**2, rel=1e-6)


# --------------------------------------------------------------------------- depth of field


def blur_radius_px(z, aperture=0.25, focus=5.0, radius=0.1, spp=256):
    """The measured radius (pixels of the plane in focus) of a small bright sphere at depth ``z``.

    From the render's second moment (:func:`rtref.signals.references.measured_blur_radius`).
    """
    px = 0.02                                              # one pixel on the plane in focus
    fov = float(np.degrees(2 * np.arctan(41 / 2 * px / focus)))
    d = scene_dict([sphere([0, 0, -z], radius, "glow")], [], {"glow": EMISSIVE},
                   {"position": [0, 0, 0], "look_at": [0, 0, -1], "fov": fov,
                    "aperture": aperture, "focus_distance": focus},
                   width=41, height=41, spp=spp, sampler="jittered", max_depth=0, ambient=[1, 1, 1])
    image = rtref.render(rtref.load_scene(d)).image[..., 0]
    return measured_blur_radius(image, radius * focus / z / px), image.sum()


@pytest.mark.parametrize("z", [10.0, 2.5])
def test_depth_of_field_circle_of_confusion(z):
    aperture, focus = 0.25, 5.0
    expected = circle_of_confusion(aperture, focus, z) / 2 / 0.02       # the radius, pixels
    measured, _ = blur_radius_px(z, aperture, focus, radius=0.1 if z > focus else 0.05)
    assert measured == pytest.approx(expected, rel=0.05)


def test_in_focus_sphere_is_sharp_and_aperture_zero_is_the_pinhole():
    sharp, _ = blur_radius_px(5.0, aperture=0.25, radius=0.1)
    assert sharp < 0.5
    scene = rtref.load_scene(scene_dict([sphere()], [point_light([2, 3, 4])], width=24, height=16,
                                        sampler="jittered", spp=4))
    moved_focus = rtref.scene.replace(scene, camera=rtref.scene.replace(scene.camera, focus_distance=2.0))
    a, b = rtref.render(scene), rtref.render(moved_focus)
    np.testing.assert_array_equal(a.image, b.image)
    assert a.stats["lens_samples"] == b.stats["lens_samples"] == 0


# --------------------------------------------------------------------------- motion blur


def test_motion_blur_of_a_moving_disk_is_its_time_averaged_coverage():
    W, H, px = 24, 12, 1 / 12
    disk = {"type": "disk", "center": [-0.5, 0.1, 0], "normal": [0, 0, 1], "radius": 0.3,
            "material": "glow", "velocity": [1.0, 0, 0]}
    camera = {"type": "orthographic", "position": [0, 0, 5], "look_at": [0, 0, 0], "view_height": 1.0,
              "shutter": [0.0, 1.0]}
    d = scene_dict([disk], [], {"glow": EMISSIVE}, camera, width=W, height=H, spp=64,
                   sampler="jittered", max_depth=0, ambient=[1, 1, 1])
    result = rtref.render(rtref.load_scene(d))
    image = result.image[..., 0]
    exact = moving_disk_coverage(-1.0, 0.5, px, W, H, (-0.5, 0.1), 0.3, 1.0, (0.0, 1.0))
    assert result.stats["time_samples"] == W * H * 64
    # 64 samples per pixel in (x, y, t): over seeds the mean error is 0.007-0.009, the largest 0.05-0.09
    assert np.abs(image - exact).mean() < 0.011
    assert np.abs(image - exact).max() < 0.12
    assert image.sum() == pytest.approx(exact.sum(), rel=0.015)


def moving_sphere_scene(shutter, **render):
    ball = sphere([-0.5, 0, 0], 0.3, "white", velocity=[1.0, 0.0, 0.0])      # at x = -0.5 + t
    light = {"type": "directional", "direction": [0, 0, -1]}
    camera = {"type": "orthographic", "position": [0, 0, 5], "look_at": [0, 0, 0], "view_height": 1.0,
              "shutter": shutter}
    d = scene_dict([ball], [light], {"white": WHITE}, camera, width=48, height=24, **render)
    return rtref.load_scene(d)


def test_shadow_rays_see_the_moving_object_at_their_own_time():
    # Lit from the camera, a sphere never shadows itself: the image holds the time average of
    # the lit disk, whose integral of N.L over the image is 2/3 pi r^2 at every time.
    result = rtref.render(moving_sphere_scene([0.0, 1.0], spp=16, sampler="jittered"))
    pixel_area = (1 / 24) ** 2
    assert result.image[..., 0].sum() * pixel_area == pytest.approx(2 / 3 * np.pi * 0.3**2, rel=0.01)
    assert "motion_blur" in result.stats["effects"]


class SeenRecorder(Recorder):
    """Calls ``see(rays, hits)`` at every batch of hits, ``see_shadows(rays, lit, origin, L, r, S, term)``
    at every light sample."""

    def __init__(self, see=None, see_shadows=None):
        self.see, self.see_shadows = see, see_shadows

    def hits(self, rays, hits):
        if self.see:
            self.see(rays, hits)

    def shadows(self, rays, lit, light_index, origin, L, r, S, term, kind="shadow"):
        if self.see_shadows:
            self.see_shadows(rays, lit, origin, L, r, S, term)


def traced(scene, recorder, **settings):
    """Render the whole of ``scene`` through its render context, telling ``recorder`` of every ray."""
    context = render_context(scene, **settings)
    return context.render_rows(context.tracer(recorder), (0, context.settings.height))[0]


def test_every_ray_of_a_sample_carries_the_eye_rays_time():
    seen = []
    mats = {"mirror": {"color": [0.2, 0.2, 0.2], "reflection": 0.8}, "white": WHITE}
    d = scene_dict([sphere([0, 0, 0], 0.5, "mirror", velocity=[1, 0, 0]), plane([0, -0.5, 0], material="mirror")],
                   [point_light([0, 3, 3])], mats, {"position": [0, 0.5, 4], "look_at": [0, 0, 0],
                                                     "shutter": [0.0, 0.5]},
                   width=16, height=12, spp=4, sampler="jittered")
    traced(rtref.load_scene(d), SeenRecorder(lambda rays, hits: seen.append((rays.sample.copy(), rays.time.copy()))))
    eye_sample, eye_time = seen[0]
    time_of = np.full(16 * 12 * 4, np.nan)
    time_of[eye_sample] = eye_time
    assert len(seen) > 2 and ((0 <= eye_time) & (eye_time <= 0.5)).all()
    for sample, time in seen[1:]:
        np.testing.assert_array_equal(time, time_of[sample].astype(time.dtype))


def test_no_time_samples_when_nothing_moves_or_the_shutter_is_closed():
    # shutter closed at t = 0.5: one instant, and the ball (at x = -0.5 + t) is at x = 0 then
    closed = rtref.render(moving_sphere_scene([0.5, 0.5]))
    assert closed.stats["time_samples"] == 0 and "motion_blur" not in closed.stats["effects"]
    light = {"type": "directional", "direction": [0, 0, -1]}
    camera = {"type": "orthographic", "position": [0, 0, 5], "look_at": [0, 0, 0], "view_height": 1.0,
              "shutter": [0.0, 1.0]}
    still = rtref.render(rtref.load_scene(scene_dict([sphere([0.0, 0, 0], 0.3, "white")], [light],
                                                     {"white": WHITE}, camera, width=48, height=24)))
    assert still.stats["time_samples"] == 0                    # open shutter, nothing moves
    np.testing.assert_allclose(closed.image, still.image, atol=1e-12)


# --------------------------------------------------------------------------- fuzzy reflection


@pytest.mark.parametrize("n", [0.0, 1.0, 6.0, 48.0, 198.0, 20000.0])
def test_the_lobe_integrates_to_one(n):
    # p(w) = (n + 1) / (2 pi) cos^n(alpha) over the hemisphere: integral of p 2 pi sin(alpha) d alpha = 1
    alpha = np.linspace(0, np.pi / 2, 400001)
    p = lobe_density(np.cos(alpha), np.full_like(alpha, n)) * 2 * np.pi * np.sin(alpha)
    assert np.trapezoid(p, alpha) == pytest.approx(1.0, abs=2e-4)


def test_lobe_samples_follow_the_lobe_and_uniform_weights_average_to_one():
    rng = np.random.default_rng(1)
    u = rng.random((200000, 2))
    axis = np.tile([0.0, 0.0, 1.0], (len(u), 1))
    n = np.full(len(u), 20.0)
    d, cos_alpha = sample_lobe(axis, n, u, importance=True)
    np.testing.assert_allclose(np.linalg.norm(d, axis=1), 1, atol=1e-12)
    for c in (0.8, 0.9, 0.95, 0.99):     # P(cos alpha <= c) = c^(n + 1)
        assert np.mean(cos_alpha <= c) == pytest.approx(c**21, abs=4e-3)
    # uniform sampling, folded at a tilted surface: E[p / pdf] = 1 (the folded lobe integrates to 1)
    normal = np.tile([np.sin(1.2), 0.0, np.cos(1.2)], (len(u), 1))
    for roughness in (0.4, 1.0, 2.0):  # from 1 up the lobe is the uniform hemisphere: every weight is 1
        d, weight = glossy_directions(axis, normal, 1, np.full(len(u), roughness), u, importance=False)
        assert (np.einsum("ij,ij->i", d, normal) >= -1e-12).all()
        assert weight.mean() == pytest.approx(1.0, abs=0.02)
        if roughness >= 1:
            np.testing.assert_allclose(weight, 1, rtol=1e-12)
    assert lobe_density(np.array(-0.5), np.array(0.0)) == 0 and lobe_density(np.array(-0.5), np.array(3.0)) == 0
    d, weight = glossy_directions(axis, normal, -1, np.full(len(u), 0.4), u, importance=True)
    assert (np.einsum("ij,ij->i", d, normal) <= 1e-12).all() and (weight == 1).all()
    assert lobe_exponent(np.array([0.1]))[0] == pytest.approx(198.0)


def glossy_floor_scene(roughness, **render):
    mats = {"floor": {"color": [0, 0, 0], "ambient": 0, "diffuse": 0, "specular": 0,
                      "reflection": 0.9, "roughness": roughness},
            "wall": {**EMISSIVE, "checker": {"color": [0.1, 0.1, 0.1], "size": 0.5}}}
    wall = {"type": "plane", "point": [0, 0, -3], "normal": [0, 0, 1], "material": "wall"}
    d = scene_dict([plane([0, -1, 0], material="floor"), wall], [], mats,
                   {"position": [0, 0, 3], "look_at": [0, -1, 0], "fov": 40},
                   width=32, height=24, max_depth=1, ambient=[1, 1, 1], background=[0.2, 0.2, 0.2], **render)
    return rtref.load_scene(d)


def test_fuzzy_reflection_converges_to_the_mirror_render():
    mirror = rtref.render(glossy_floor_scene(0.0))
    assert "glossy_reflection" not in mirror.stats["rays"]
    errors = []
    for roughness in (0.3, 0.1, 0.03, 0.01, 0.001):
        fuzzy = rtref.render(glossy_floor_scene(roughness))
        assert fuzzy.stats["rays"]["glossy_reflection"] == mirror.stats["rays"]["reflection"]
        errors.append(np.abs(fuzzy.image - mirror.image).mean())
    assert all(b < a for a, b in zip(errors, errors[1:])), errors
    assert errors[-1] < 0.01 * errors[0] and errors[-1] < 2e-3


# --------------------------------------------------------------------------- importance sampling


def pixel_variance(scene, importance, seeds=12):
    images = np.array([rtref.render(scene, seed=s, importance=importance).image for s in range(seeds)])
    return images.var(axis=0).mean(), images.mean()


def area_light_scene():
    light = {"type": "rect", "position": [0, 0.5, 0], "normal": [0, -1, 0], "up": [0, 0, 1],
             "size": [3, 3], "falloff": "inverse_square", "samples": 1}
    return rtref.load_scene(scene_dict([plane()], [light], {"white": WHITE}, looking_down(0.1, 3),
                                       width=16, height=16, spp=4, sampler="jittered", max_depth=0))


def test_importance_sampling_lowers_the_variance_of_area_light_pixels():
    uniform, mean_u = pixel_variance(area_light_scene(), False)
    importance, mean_i = pixel_variance(area_light_scene(), True)
    assert mean_i == pytest.approx(mean_u, rel=0.03)          # the same expectation
    assert uniform / importance > 4                           # measured: about 12


def test_importance_sampling_lowers_the_variance_of_glossy_pixels():
    scene = glossy_floor_scene(0.15, spp=4, sampler="jittered")
    uniform, mean_u = pixel_variance(scene, False)
    importance, mean_i = pixel_variance(scene, True)
    assert mean_i == pytest.approx(mean_u, rel=0.05)          # the uniform mean is noisy (2.5 %)
    assert uniform / importance > 10                          # measured: about 50


def test_block_table_samples_in_blocks_of_equal_weight():
    rng = np.random.default_rng(3)
    weight = rng.random((1, 4, 4)) + 0.01
    table = BlockTable(np.repeat(weight, 4000, axis=0))
    u = rng.random((4000, 2))
    xy, pdf = table.sample(u)
    cell = (xy * 4).astype(int)
    expected = weight[0] / weight.sum()
    counts = np.zeros((4, 4))
    np.add.at(counts, (cell[:, 0], cell[:, 1]), 1)
    np.testing.assert_allclose(counts / 4000, expected, atol=0.02)
    np.testing.assert_allclose(pdf, 16 * expected[cell[:, 0], cell[:, 1]], rtol=1e-12)


# --------------------------------------------------------------------------- sample dimensions


def test_pixel_dimensions_are_stratified_per_pixel_and_decorrelated():
    spp, width = 16, 50
    dims = PixelDimensions(7, width, spp, (0, 2), np.float64)
    time = dims.time().reshape(-1, spp)
    strata = np.sort((time * spp).astype(int), axis=1)
    assert (strata == np.arange(spp)).all()                          # one time per stratum
    lobe = dims.lobe("reflection", 1).reshape(-1, spp, 2)
    cells = np.sort((lobe[..., 1] * 4).astype(int) * 4 + (lobe[..., 0] * 4).astype(int), axis=1)
    assert (cells == np.arange(spp)).all()                           # one lobe sample per cell
    lens = dims.lens()
    assert (np.hypot(lens[:, 0], lens[:, 1]) <= 1 + 1e-12).all()
    # the strata are handed out by independent permutations: no correlation between dimensions
    t_stratum = (time * spp).astype(int).ravel()
    assert abs(np.corrcoef(t_stratum, cells.argsort(axis=1).ravel())[0, 1]) < 0.1
    assert abs(np.corrcoef(time.ravel(), lobe[..., 0].ravel())[0, 1]) < 0.1
    light = dims.light(0, 4).reshape(-1, spp, 4, 2)                  # 16 samples x 4 per point
    assert ((light[:, :, :, 0] < 0.5) == (np.arange(4) % 2 == 0)).all()   # sample k in cell k
    fine = (light[..., 1] * 8).astype(int) * 8 + (light[..., 0] * 8).astype(int)
    assert all(len(np.unique(f)) == 64 for f in fine.reshape(-1, 64))     # pixel covers all 64


def test_pixel_dimensions_do_not_depend_on_the_band():
    whole = PixelDimensions(3, 10, 4, (0, 6), np.float32)
    band = PixelDimensions(3, 10, 4, (2, 4), np.float32)
    np.testing.assert_array_equal(whole.lens()[80:160], band.lens())
    np.testing.assert_array_equal(whole.light(1, 2)[80:160], band.light(1, 2))
    assert whole.time().dtype == np.float32
    xy = np.array([[0.5, 0.5], [1.25, 0.5]])
    np.testing.assert_array_equal(HashedDimensions(3, xy, np.float64).time(),
                                  HashedDimensions(3, xy[::-1], np.float64).time()[::-1])


# --------------------------------------------------------------------------- contract and cost


def all_effects_scene(**render):
    mats = {"white": {"color": [0.8, 0.8, 0.8], "diffuse": 0.8, "specular": 0.2, "shininess": 20.0},
            "glossy": {"color": [0.2, 0.2, 0.2], "diffuse": 0.2, "reflection": 0.7, "roughness": 0.2},
            "frost": {"color": [1, 1, 1], "diffuse": 0.0, "transmission": 0.9, "ior": 1.5,
                      "fresnel": True, "roughness": 0.1}}
    lights = [{"type": "rect", "position": [0, 3, 1], "normal": [0, -1, 0], "size": [1.5, 1.5], "samples": 2},
              {"type": "sphere", "position": [3, 3, 3], "radius": 0.5, "intensity": 0.5},
              {"type": "disk", "position": [-3, 3, 3], "normal": [1, -1, -1], "radius": 0.5,
               "intensity": 20.0, "falloff": "inverse_square", "samples": 3},
              point_light([0, 5, 5], intensity=0.2)]
    d = scene_dict([sphere([-1, 0, 0], 0.8, "white", velocity=[0.5, 0, 0]), sphere([1, 0, 0], 0.8, "frost"),
                    plane([0, -0.8, 0], material="glossy")], lights, mats,
                   {"position": [0, 0.5, 5], "look_at": [0, 0, 0], "fov": 45, "aperture": 0.1,
                    "focus_distance": 5.0, "shutter": [0, 1]},
                   width=24, height=18, background=[0.2, 0.3, 0.5], **{"sampler": "jittered", "spp": 4, **render})
    return rtref.load_scene(d)


def test_all_effects_run_and_are_reported():
    result = rtref.render(all_effects_scene())
    assert {"glossy_reflection", "glossy_transmission", "soft_shadows", "depth_of_field",
            "motion_blur"} <= set(result.stats["effects"])
    assert {"eye", "shadow", "area_shadow", "glossy_reflection", "glossy_transmission"} <= set(result.stats["rays"])
    n = 24 * 18 * 4
    assert result.stats["lens_samples"] == n and result.stats["time_samples"] == n
    assert np.isfinite(result.image).all()


@pytest.mark.parametrize("sampler, spp", [("jittered", 4), ("random", 3), ("adaptive", 1)])
def test_chunking_does_not_change_a_distributed_render(sampler, spp):
    scene = all_effects_scene(sampler=sampler, spp=spp)
    a = rtref.render(scene, seed=5).image
    np.testing.assert_array_equal(rtref.render(scene, seed=5, chunk_samples=64).image, a)


@pytest.mark.parametrize("x, y", [(6, 9), (16, 9), (12, 16), (0, 0)])
def test_trace_pixel_draws_the_renders_samples(x, y):
    scene = all_effects_scene()
    image = rtref.render(scene).image
    tree = rtref.trace_pixel(scene, x, y)
    np.testing.assert_allclose(tree.color, image[y, x], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(sum(n.contribution for n in tree.nodes), image[y, x], rtol=1e-10, atol=1e-14)
    assert len(tree.by_kind("eye")) == 4


def test_trace_pixel_with_the_adaptive_sampler_traces_the_centre_sample():
    scene = all_effects_scene(sampler="adaptive", spp=1)
    tree = rtref.trace_pixel(scene, 12, 9)
    assert len(tree.by_kind("eye")) == 1 and tree.by_kind("area_shadow")


def test_float32_stays_float32_with_every_effect():
    seen = []

    def see_shadows(rays, lit, origin, L, r, S, term):
        seen.append((rays.origin.dtype, rays.direction.dtype, rays.time.dtype, L.dtype, r.dtype, S.dtype,
                     term.dtype, origin.dtype))

    traced(all_effects_scene(), SeenRecorder(see_shadows=see_shadows), dtype="float32")
    assert seen and all(dt == np.float32 for row in seen for dt in row)
    r32 = rtref.render(all_effects_scene(), dtype="float32")
    r64 = rtref.render(all_effects_scene(), dtype="float64")
    assert r32.image.dtype == np.float32
    # float32 draws other random numbers than float64: the two agree up to the noise
    assert abs(r32.image.mean() - r64.image.mean()) < 0.01
    assert np.abs(r32.image - r64.image).mean() < 0.05


def test_effects_that_are_not_called_for_cost_nothing():
    d = scene_dict([sphere([0, 0, 0], 1.0, "white"), plane([0, -1, 0])], [point_light([2, 4, 4])],
                   {"white": {**WHITE, "reflection": 0.3}}, width=20, height=16, sampler="jittered", spp=4)
    dims = []
    traced(rtref.load_scene(d), SeenRecorder(lambda rays, hits: dims.append(rays.dims)))
    assert dims and all(x is None for x in dims), "distributed samples drawn for a scene without distributed effects"
    result = rtref.render(rtref.load_scene(d))
    assert set(result.stats["rays"]) == {"eye", "shadow", "reflection"}
    assert result.stats["lens_samples"] == 0 and result.stats["time_samples"] == 0
    assert not {"glossy_reflection", "glossy_transmission", "soft_shadows", "depth_of_field",
                "motion_blur"} & set(result.stats["effects"])
    # a scene file that spells out the "off" values of every distributed key costs nothing either
    off = {**d, "camera": {**d["camera"], "aperture": 0.0, "shutter": [1.0, 1.0]},
           "objects": [{**o, "velocity": [1.0, 0.0, 0.0]} for o in d["objects"]]}
    assert rtref.render(rtref.load_scene(off)).stats["time_samples"] == 0


def test_plan_names_the_distributed_effects():
    scene = all_effects_scene()
    assert {"glossy_reflection", "glossy_transmission", "soft_shadows", "depth_of_field",
            "motion_blur"} <= rtref.plan_effects(scene)
    assert "glossy_reflection" not in rtref.plan_effects(scene, max_depth=0)


def test_importance_is_a_render_setting():
    scene = rtref.load_scene({"render": {"importance": False}})
    assert scene.render.importance is False
    with pytest.raises(rtref.SceneError, match="importance"):
        rtref.load_scene({"render": {"importance": 1}})


# --------------------------------------------------------------------------- the scenes


@pytest.mark.parametrize("name, effect", [("motion_blur", "motion_blur"),
                                          ("depth_of_field", "depth_of_field"),
                                          ("penumbra_glossy", "soft_shadows")])
def test_the_distributed_scenes_render_their_effect(name, effect):
    scene = rtref.load_scene(SCENES / f"{name}.toml")
    assert effect in rtref.plan_effects(scene)
    result = rtref.render(scene, width=32, height=24, spp=4)
    assert effect in result.stats["effects"] and np.isfinite(result.image).all()
