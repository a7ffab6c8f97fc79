"""Physics that must hold, checked on small renders."""

import numpy as np
import pytest

import rtref
from tests.scenes import (directional_light, ortho_camera, plane, point_light, scene_dict, sphere)


def render(d, **kw):
    return rtref.render(rtref.load_scene(d), **kw)


def lit_floor(light, **render):
    """A white floor seen from above, lit by ``light``; no ambient."""
    cam = {"position": [0.0, 5.0, 0.001], "look_at": [0.0, 0.0, 0.0], "fov": 30.0}
    return scene_dict([plane()], [light], camera=cam, **render)


def test_doubling_intensity_doubles_pixels():
    one = render(lit_floor(point_light([0, 3, 0], intensity=1.0))).image
    two = render(lit_floor(point_light([0, 3, 0], intensity=2.0))).image
    assert one.max() > 0.1
    np.testing.assert_allclose(two, 2 * one, rtol=1e-12)


def test_inverse_square_quarters_at_twice_the_distance():
    # The pixel straight below the light: N.L = 1, so the value is I / r^2.
    near = render(lit_floor(point_light([0, 1, 0], falloff="inverse_square"), width=33, height=33))
    far = render(lit_floor(point_light([0, 2, 0], falloff="inverse_square"), width=33, height=33))
    centre = (16, 16)
    assert near.image[centre][0] == pytest.approx(1.0, rel=1e-3)
    assert far.image[centre][0] == pytest.approx(near.image[centre][0] / 4, rel=1e-3)
    assert "attenuation" in near.stats["effects"]


def test_no_falloff_is_independent_of_distance():
    near = render(lit_floor(point_light([0, 1, 0]), width=33, height=33)).image[16, 16, 0]
    far = render(lit_floor(point_light([0, 2, 0]), width=33, height=33)).image[16, 16, 0]
    assert near == pytest.approx(far, rel=1e-3) and near == pytest.approx(1.0, rel=1e-3)


def test_diffuse_sphere_follows_the_cosine_law():
    # Orthographic view along -z, light travelling along -z: at image-plane distance rho from
    # the centre the normal makes cos(theta) = sqrt(1 - rho^2) with the light.
    n = 65
    d = scene_dict([sphere()], [directional_light([0, 0, -1])], camera=ortho_camera(view_height=2.6),
                   width=n, height=n)
    image = render(d).image[..., 0]
    half = 1.3
    coords = (np.arange(n) + 0.5) / n * 2 * half - half
    x, y = np.meshgrid(coords, -coords)
    rho2 = x * x + y * y
    inside = rho2 < 0.95
    np.testing.assert_allclose(image[inside], np.sqrt(1 - rho2[inside]), atol=1e-9)
    assert np.all(image[rho2 > 1.05] == 0)


def test_orthographic_sphere_covers_pi_r_squared():
    n, view = 200, 2.5
    d = scene_dict([sphere(radius=0.8)], [directional_light([0, 0, -1])],
                   camera=ortho_camera(view_height=view), width=n, height=n, background=[1, 0, 0])
    image = render(d).image
    covered = np.sum(image[..., 1] > 0) * (view / n) ** 2  # background has green 0, the sphere > 0
    assert covered == pytest.approx(np.pi * 0.8**2, rel=0.01)


def shadow_scene(kt):
    mats = {"white": {"color": [1, 1, 1], "ambient": 0.0, "diffuse": 1.0, "specular": 0.0},
            "occluder": {"color": [1, 1, 1], "ambient": 0.0, "diffuse": 0.0, "specular": 0.0,
                         "transmission": kt, "ior": 1.0}}
    cam = {"position": [0.0, 5.0, 0.001], "look_at": [0.0, 0.0, 0.0], "fov": 30.0}
    return scene_dict([plane(), sphere([2.0, 1.0, 0.0], 0.5, "occluder")],
                      [directional_light([-1, -1, 0])], materials=mats, camera=cam,
                      width=41, height=41, max_depth=0)


@pytest.mark.parametrize("kt, expected", [(0.5, 0.5), (0.0, 0.0), (0.25, 0.25)])
def test_transparent_occluder_scales_the_shadowed_light(kt, expected):
    # The sphere at (2, 1, 0) shadows the floor around (1, 0, 0) from a light along (-1, -1, 0).
    image = render(shadow_scene(kt)).image[..., 0]
    lit = image[20, 5]                      # far from the shadow
    cam_x = np.linspace(-1, 1, 41)          # the shadow's centre is the floor point x = 1
    shadowed = image[20, 20 + int(round(1 / (5 * np.tan(np.radians(15))) * 20))]
    assert lit == pytest.approx(np.cos(np.radians(45)), rel=1e-6)
    assert shadowed == pytest.approx(expected * lit, rel=1e-6, abs=1e-12)


def test_sphere_seen_from_inside_a_mirror_gives_finite_image():
    mats = {"mirror": {"color": [0.5, 0.5, 0.5], "reflection": 0.95, "diffuse": 0.2}}
    d = scene_dict([sphere(radius=3.0, material="mirror")], [point_light([0.5, 0.5, 0.5])],
                   materials=mats, camera={"position": [0, 0, 1], "look_at": [0, 0, 0]},
                   max_depth=8, weight_cutoff=0.0)
    result = render(d)
    assert np.isfinite(result.image).all() and result.image.max() > 0
    assert result.stats["rays"]["reflection"] >= 8 * 32 * 24 * 0.99


def test_closed_mirror_box_gives_finite_image():
    mats = {"mirror": {"color": [0.3, 0.3, 0.3], "reflection": 0.9}}
    walls = [plane([0, 0, 0], n, "mirror") for n in ([0, 1, 0],)]
    walls += [plane(p, n, "mirror") for p, n in (([0, 2, 0], [0, -1, 0]), ([-2, 0, 0], [1, 0, 0]),
              ([2, 0, 0], [-1, 0, 0]), ([0, 0, -2], [0, 0, 1]), ([0, 0, 2], [0, 0, -1]))]
    d = scene_dict(walls, [point_light([0, 1.5, 0])], materials=mats,
                   camera={"position": [0, 1, 1.5], "look_at": [0, 1, 0]}, max_depth=6)
    assert np.isfinite(render(d).image).all()


def glass_scene(**render_settings):
    mats = {"glass": {"color": [1, 1, 1], "diffuse": 0.0, "specular": 0.5, "reflection": 0.1,
                      "transmission": 0.9, "ior": 1.5},
            "white": {"color": [0.8, 0.8, 0.8], "checker": {"color": [0.1, 0.1, 0.1], "size": 0.5}}}
    return scene_dict([sphere(radius=1.0, material="glass"), plane([0, -1, 0])],
                      [point_light([2, 4, 4])], materials=mats, **render_settings)


def test_depth_zero_casts_no_secondary_rays():
    result = render(glass_scene(max_depth=0))
    assert set(result.stats["rays"]) <= {"eye", "shadow"}
    assert result.stats["rays"]["eye"] == 32 * 24
    assert "reflection" not in result.stats["effects"]


def test_opaque_scene_casts_no_transmission_rays():
    mats = {"white": {"reflection": 0.5}}
    result = render(scene_dict([sphere(), plane([0, -1, 0])], [point_light([2, 4, 4])], materials=mats))
    assert "transmission" not in result.stats["rays"]
    assert "transmission" not in result.stats["effects"]
    assert result.stats["rays"]["reflection"] > 0


def test_no_lights_means_no_shadow_rays():
    result = render(scene_dict([sphere()], [], ambient=[0.5, 0.5, 0.5]))
    assert "shadow" not in result.stats["rays"]


def test_total_internal_reflection_is_reported():
    mats = {"bubble": {"diffuse": 0.0, "transmission": 1.0, "ior": 0.75}}
    result = render(scene_dict([sphere(material="bubble"), plane([0, -1, 0])], [point_light([2, 4, 4])],
                               materials={**mats, "white": {}}))
    assert "total_internal_reflection" in result.stats["effects"]
