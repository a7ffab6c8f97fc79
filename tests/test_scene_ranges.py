"""The ranges that keep a render finite, and the film that must fit in memory (``rtref.scene``)."""

from __future__ import annotations

import numpy as np
import pytest

import rtref
from rtref import cli
from rtref.scene import RenderSettings, SceneError, check_film_memory, load_scene
from rtref.scene import memory
from rtref.scene.memory import film_bytes

from scenes import plane, point_light, scene_dict, sphere


def message(data) -> str:
    with pytest.raises(SceneError) as info:
        load_scene(data, name="x.toml")
    return str(info.value)


@pytest.mark.parametrize("data, expected", [
    ({"materials": {"m": {"reflection": 1e77}}},
     "materials.m.reflection: must be in [0, 1] to keep the render finite, got 1e+77"),
    ({"lights": [{"type": "rect", "size": [2.7e154, 1]}]},
     "lights[0].size[0]: must be in [1e-06, 1e+06] to keep the render finite, got 2.7e+154"),
    ({"materials": {"m": {"roughness": 1e-30}}},
     "materials.m.roughness: must be 0 or at least 1e-06 to keep the render finite, got 1e-30"),
    ({"camera": {"position": [0, 1, 1e7]}},
     "camera.position[2]: must be in [-1e+06, 1e+06] to keep the render finite, got 10000000.0"),
    ({"lights": [{"intensity": 1e7}]},
     "lights[0].intensity: must be in [0, 1e+06] to keep the render finite, got 10000000.0"),
    ({"render": {"max_depth": 65}},
     "render.max_depth: must be in [0, 64] to keep the render finite, got 65"),
])
def test_values_beyond_the_finite_range_are_refused(data, expected):
    assert message(data) == f"x.toml: {expected}"


def test_the_meaning_range_is_checked_first():
    """The messages of the key's own range stay as they were (a radius is > 0)."""
    data = scene_dict([sphere(radius=-1.0)])
    assert message(data) == "x.toml: objects[0].radius: must be > 0, got -1.0"


def _edges(dtype):
    """A scene at the edges of the ranges: the brightest lights and colours, the strongest
    coefficients, full reflection and transmission, far and tiny things."""
    materials = {
        "hot": {"color": [1e6] * 3, "ambient": 1e3, "diffuse": 1e3, "specular": 1e3,
                "shininess": 1e6, "reflection": 1.0, "transmission": 1.0, "ior": 1e3},
        "thin": {"color": [1e6] * 3, "reflection": 1.0, "transmission": 1.0, "ior": 1e-3,
                 "roughness": 1e-6, "checker": {"color": [1e6] * 3, "size": 1e-6}},
    }
    lights = [point_light([0.0, 2.0, 3.0], 1e6, color=[1e6] * 3, falloff="inverse_square"),
              {"type": "rect", "position": [0.0, 3.0, 0.0], "size": [1e-6, 1e-6],
               "intensity": 1e6, "color": [1e6] * 3, "falloff": "inverse_square", "samples": 2},
              {"type": "sphere", "position": [1e6, 1e6, 1e6], "radius": 1e6, "intensity": 1e6}]
    objects = [sphere([0.0, 0.0, 0.0], 1.0, "hot"), sphere([0.5, 0.5, 1.5], 1e-6, "thin"),
               sphere([-1e6, 0.0, -1e6], 1e6, "thin"), plane([0.0, -1.0, 0.0], material="thin")]
    data = scene_dict(objects, lights, materials, width=8, height=6, max_depth=4, dtype=dtype,
                      ambient=[1e6] * 3, background=[1e6] * 3, weight_cutoff=0.0)
    data["camera"] |= {"aperture": 1e-3, "focus_distance": 1e6, "fov": 179.999}
    return data


@pytest.mark.parametrize("dtype", ["float64", "float32"])
def test_a_scene_at_the_edges_of_the_ranges_renders_finite(dtype):
    image = rtref.render(load_scene(_edges(dtype))).image
    assert np.isfinite(image).all() and image.max() > 1e12


def test_the_film_size():
    assert film_bytes(4, 2, "float32") == 4 * 2 * (3 * 4 + 8)
    assert film_bytes(4, 2, np.float64) == 4 * 2 * (3 * 8 + 8)


def test_a_film_that_does_not_fit_is_refused_with_the_size_it_needs():
    settings = RenderSettings(width=1000, height=1000, dtype="float32")
    check_film_memory(settings, available=film_bytes(1000, 1000, "float32"))
    with pytest.raises(SceneError) as info:
        check_film_memory(settings, workers=2, available=film_bytes(1000, 1000, "float32"))
    assert str(info.value) == ("render: a 1000 x 1000 film (float32) needs 40.0 MB of memory "
                               "(twice, with 2 workers), more than the 20.0 MB available")


def test_the_machine_says_how_much_memory_is_available():
    available = memory.available_memory()
    assert available is None or available > 0


def test_the_command_line_refuses_a_huge_film_in_one_line(monkeypatch, capsys):
    monkeypatch.setattr(memory, "available_memory", lambda: 8 * 10 ** 9)
    assert cli.main(["render", "whitted", "--size", "100000x100000", "--workers", "1"]) == 2
    err = capsys.readouterr().err
    assert err == ("rtref: error: render: a 100000 x 100000 film (float64) needs 320.0 GB of "
                   "memory, more than the 8.0 GB available\n")
