"""Bad input, closed: the bundled scenes mutated key by key either fail to load or render finite.

Each example takes one bundled scene (``scenes/``, ``lectures/scenes/``, the homework's
scenes), picks one key path in it (a table, a key it has or one its record could have, an
item of an array) and puts a hostile value there: huge, tiny, negative, NaN, infinite,
of the wrong type, an empty array or an empty table. Loading must then either raise
``SceneError`` or give a scene whose small render (6 x 4, one sample a pixel, depth <= 2)
has only finite pixels, with no NumPy warning on the way (overflow, invalid value).
"""

from __future__ import annotations

import copy
import math
import tomllib
import warnings
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import rtref
from rtref.scene import SceneError, record_types, with_overrides
from rtref.scene import Camera, Material, RenderSettings
from rtref.base.schema import keys_of

ROOT = Path(__file__).resolve().parents[1]
FILES = sorted([*ROOT.glob("scenes/*.toml"), *ROOT.glob("lectures/scenes/*.toml"),
                *ROOT.glob("rtref/homework/templates/**/scenes/*.toml")])


def _seed(path):
    """The scene file as a dict; a mesh's file, relative to the scene file, made absolute (a dict has no folder)."""
    data = tomllib.loads(path.read_text(encoding="utf-8"))
    for item in data.get("objects", []):
        if "file" in item:
            item["file"] = str(path.parent / item["file"])
    return data


SCENES = [_seed(path) for path in FILES]

# Most examples fail to load (in well under a millisecond) and about one in five renders
# (6 x 4 pixels: about 10 ms), so this test can afford several times the profile's examples.
EXAMPLES = 3 * settings().max_examples

HOSTILE = st.one_of(
    st.sampled_from([1e300, -1e300, 1e39, 1e7, -1e7, 2.7e154, 1e-300, -1e-300, 5e-324, 1e-9,
                     0.0, -0.0, -1.0, math.nan, math.inf, -math.inf]),
    st.sampled_from([0, -1, 10 ** 7, 2 ** 63, 10 ** 30, -(2 ** 64)]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from(["", "x", True, False, [], {}, [0.0], [1e300, 1e300, 1e300], [[]], {"a": 1}]),
    # the edges of the documented ranges: these load, and must render finite
    st.sampled_from([1e6, -1e6, 1e-6, 1e3, -1e3, 1.0, 0.999, 179.999, 1e-3, 1, 2, 8, 64, 4096,
                     [1e6, 1e6, 1e6], [-1e6, 1e6, -1e6], [1e-6, 1e-6, 1e-6], [1e6, 0.0, 1e-6],
                     [1e-6, 1e-6], [1e6, 1e6], [1e6, 1e-6], [-1e3, 1e3], [1e3, 1e3]]),
)


def _key_paths(scene: dict) -> list[tuple]:
    """Every table, key and array item of ``scene``, and the keys its records could have."""
    paths = [(), *((name,) for name in ("render", "camera", "materials", "lights", "objects"))]

    def walk(value, path):
        paths.append(path)
        if isinstance(value, dict):
            for name, item in value.items():
                walk(item, (*path, name))
        elif isinstance(value, list):
            for i, item in enumerate(value):
                walk(item, (*path, i))

    for name, value in scene.items():
        walk(value, (name,))
    paths += [("render", name) for name in keys_of(RenderSettings)]
    paths += [("camera", name) for name in keys_of(Camera)]
    for material in scene.get("materials", {}):
        paths += [("materials", material, name) for name in keys_of(Material)]
    for kind in ("lights", "objects"):
        for i, item in enumerate(scene.get(kind, [])):
            cls = record_types(kind).get(item.get("type", "point"))
            paths += [(kind, i, name) for name in keys_of(cls)] if cls else []
    return sorted(set(paths), key=repr)


PATHS = [_key_paths(scene) for scene in SCENES]


def _mutated(scene: dict, path: tuple, value) -> dict:
    """A deep copy of ``scene`` with ``value`` at ``path`` (the whole scene for ``()``)."""
    if not path:
        return value
    out = copy.deepcopy(scene)
    parent = out
    for step in path[:-1]:
        parent = parent[step]
    parent[path[-1]] = value
    return out


@st.composite
def mutations(draw):
    index = draw(st.integers(0, len(SCENES) - 1))
    path = draw(st.sampled_from(PATHS[index]))
    return FILES[index].name, path, _mutated(SCENES[index], path, draw(HOSTILE))


def _small_render(scene, dtype):
    """6 x 4 pixels, one sample each, at most two bounces and two levels of subdivision."""
    r = scene.render
    small = with_overrides(scene, width=6, height=4, spp=1, max_depth=min(r.max_depth, 2),
                           adaptive_min_level=min(r.adaptive_min_level, 1),
                           adaptive_max_level=min(r.adaptive_max_level, 1), dtype=dtype)
    return rtref.render(small).image


def test_the_bundled_scenes_are_the_fuzzers_seeds():
    assert len(FILES) >= 10 and all(len(paths) > 20 for paths in PATHS)
    for path, scene in zip(FILES, SCENES):
        assert np.isfinite(_small_render(rtref.load_scene(scene, name=path.name), "float32")).all()


@settings(max_examples=EXAMPLES, suppress_health_check=[HealthCheck.too_slow])
@given(mutation=mutations(), dtype=st.sampled_from(["float64", "float32"]))
def test_a_mutated_scene_fails_to_load_or_renders_finite(mutation, dtype):
    name, path, data = mutation
    try:
        scene = rtref.load_scene(data, name=name)
    except SceneError as err:
        assert "\n" not in str(err) and str(err).startswith(f"{name}: ")
        return
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        image = _small_render(scene, dtype)
    assert np.isfinite(image).all(), f"{name}: {path}: non-finite pixels"
