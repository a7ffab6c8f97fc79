"""Hard cases must give finite images, and the right ones."""

import numpy as np
import pytest

import rtref
from tests.scenes import directional_light, ortho_camera, plane, point_light, scene_dict, sphere

GLASS = {"glass": {"color": [1, 1, 1], "diffuse": 0.0, "specular": 0.3, "reflection": 0.05,
                   "transmission": 0.9, "ior": 1.5, "fresnel": True},
         "white": {"color": [0.8, 0.8, 0.8], "checker": {"color": [0.1, 0.2, 0.6], "size": 0.5}}}


def render(d, **kw):
    result = rtref.render(rtref.load_scene(d), **kw)
    assert np.isfinite(result.image).all(), "NaN or Inf in the image"
    return result


@pytest.mark.parametrize("dtype", ["float64", "float32"])
def test_camera_inside_a_glass_sphere(dtype):
    d = scene_dict([sphere(radius=2.0, material="glass"), plane([0, -3, 0])], [point_light([0, 5, 5])],
                   materials=GLASS, camera={"position": [0, 0, 0.5], "look_at": [0, 0, -1]},
                   max_depth=6, background=[0.2, 0.3, 0.5])
    result = render(d, dtype=dtype)
    assert result.image.max() > 0
    # The eye ray meets the sphere from inside: it leaves glass (n1 = 1.5) for air (n2 = 1).
    eye = rtref.trace_pixel(rtref.load_scene(d), 16, 12, dtype=dtype).nodes[0]
    assert eye.inside and (eye.n1, eye.n2) == (1.5, 1.0)


@pytest.mark.parametrize("dtype", ["float64", "float32"])
def test_rays_tangent_to_a_sphere(dtype):
    # Orthographic rays at x = +-1 graze the unit sphere exactly.
    d = scene_dict([sphere(material="glass")], [directional_light([0, 0, -1])], materials=GLASS,
                   camera=ortho_camera(view_height=2.0), width=2, height=2, max_depth=4)
    render(d, dtype=dtype)
    d["render"].update(width=65, height=65)
    render(d, dtype=dtype)


@pytest.mark.parametrize("dtype", ["float64", "float32"])
def test_plane_at_grazing_angles(dtype):
    mats = {"white": {"reflection": 0.5, "checker": {"color": [0, 0, 0], "size": 1.0}}}
    d = scene_dict([plane()], [point_light([0, 1e-6, -10])], materials=mats,
                   camera={"position": [0, 1e-7, 0], "look_at": [0, 1e-7, -1]}, max_depth=3,
                   background=[0.5, 0.5, 0.5])
    result = render(d, dtype=dtype)
    assert result.image[0, 0, 0] == pytest.approx(0.5)     # the upper half is sky
    assert result.image[-1].max() > 0


@pytest.mark.parametrize("dtype", ["float64", "float32"])
@pytest.mark.filterwarnings("error::RuntimeWarning")
def test_a_light_a_hair_above_the_plane_gives_shadow_rays_that_graze_it(dtype):
    """Shadow rays towards a light at y = 9.3e-44 run along the floor: D.n is subnormal and
    ``t = (Q - O).n / D.n`` overflows to inf, a miss, not an error (found by the scene fuzzer)."""
    d = scene_dict([plane(), sphere([0, 0.5, -3], 0.5)], [point_light([4.0, 9.32757598878644e-44, 5.0])],
                   camera={"position": [0, 2.6, 4.6], "look_at": [0, 0.2, -0.2]})
    result = render(d, dtype=dtype)
    assert np.isfinite(result.image).all()


def test_far_small_sphere_in_float32_is_where_it_should_be():
    # A unit sphere 1e4 units away, seen orthographically: float32 must cover the same pixels.
    def coverage(offset, dtype):
        c = [offset, offset, offset]
        cam = ortho_camera(position=[offset, offset, offset + 5], look_at=c, view_height=2.5)
        d = scene_dict([sphere(c)], [directional_light([0, 0, -1])], camera=cam, width=64, height=64)
        return render(d, dtype=dtype).image[..., 0] > 0

    near = coverage(0.0, "float64")
    far32 = coverage(1e4, "float32")
    assert near.sum() > 500
    assert np.sum(near != far32) <= 4   # at most a few edge pixels differ


def test_nested_dielectrics_use_the_ratio_of_the_media_that_meet():
    # A sphere of the same glass inside a glass sphere: at the inner surface n1 = n2, so rays
    # pass straight through and the image equals the one without the inner sphere.
    mats = {"glass": {"diffuse": 0.0, "specular": 0.0, "transmission": 1.0, "ior": 1.5},
            "white": {"color": [0.8, 0.6, 0.4]}}  # smooth: no checker edge for rounding to flip
    outer = sphere(radius=1.0, material="glass")
    inner = sphere([0.2, 0.1, 0.0], radius=0.4, material="glass")
    base = dict(lights=[point_light([2, 4, 4])], materials=mats, max_depth=12, weight_cutoff=0.0,
                background=[0.3, 0.3, 0.3])
    without = render(scene_dict([outer, plane([0, -1, 0])], **base)).image
    nested = render(scene_dict([outer, inner, plane([0, -1, 0])], **base)).image
    assert without.max() > 0.05
    # (Paths through the inner sphere take two more levels, hence the depth of 12.)
    np.testing.assert_allclose(nested, without, atol=1e-9)


def test_water_inside_glass_differs_from_glass_alone():
    mats = {"glass": {"diffuse": 0.0, "specular": 0.0, "transmission": 1.0, "ior": 1.5},
            "water": {"diffuse": 0.0, "specular": 0.0, "transmission": 1.0, "ior": 1.33},
            "white": GLASS["white"]}
    base = dict(lights=[point_light([2, 4, 4])], materials=mats, max_depth=6, background=[0.3, 0.3, 0.3])
    outer = sphere(radius=1.0, material="glass")
    glass_only = render(scene_dict([outer, plane([0, -1, 0])], **base)).image
    nested = render(scene_dict([outer, sphere(radius=0.5, material="water"), plane([0, -1, 0])],
                               **base)).image
    assert np.abs(nested - glass_only).max() > 0.05
