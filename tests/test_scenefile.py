"""Scene loading: validation messages, defaults, round trips (``rtref.scene``)."""

from __future__ import annotations

import dataclasses
import importlib.util
import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

import rtref
from rtref import scene as sc
from rtref.base.schema import key_of, keys_of
from rtref.scene import SceneError, load_scene, record_types, scene_to_dict, with_overrides
from rtref.scene.load import type_keys

LIGHT_TYPE_KEYS = type_keys("lights")
OBJECT_TYPES = record_types("objects")

NAME = "scenes/x.toml"
ROOT = Path(__file__).resolve().parents[1]

MATERIALS = {"ivory": {"color": [0.4, 0.4, 0.3]}, "glass": {"transmission": 0.9, "ior": 1.5}}
SPHERE = {"type": "sphere", "center": [0, 1, 0], "radius": 1, "material": "ivory"}


def with_object(**changes):
    """A scene dict with one sphere, changed by ``changes`` (None deletes a key)."""
    obj = {key: value for key, value in (SPHERE | changes).items() if value is not None}
    return {"materials": MATERIALS, "objects": [obj]}


def message(data) -> str:
    """The SceneError message that loading ``data`` as ``scenes/x.toml`` gives."""
    with pytest.raises(SceneError) as info:
        load_scene(data, name=NAME)
    text = str(info.value)
    assert "\n" not in text
    return text


# ------------------------------------------------------------------ error messages


@pytest.mark.parametrize("data, expected", [
    (with_object(radius=-1),
     "objects[0].radius: must be > 0, got -1.0"),
    ({"camera": {"fvo": 30}},
     "camera: unknown key 'fvo' (did you mean 'fov'?)"),
    ({"rendr": {}},
     "unknown key 'rendr' (did you mean 'render'?)"),
    ({"camera": {"zzz": 1}},
     "camera: unknown key 'zzz' (expected one of 'type', 'position', 'look_at', 'up', 'fov', "
     "'view_height', 'aperture', 'focus_distance', 'shutter')"),
    ({"render": {"sampler": "jitered"}},
     "render.sampler: expected one of 'center', 'regular', 'random', 'jittered', 'adaptive', "
     "got 'jitered' (did you mean 'jittered'?)"),
    ({"camera": {"type": "persective"}},
     "camera.type: expected one of 'perspective', 'orthographic', got 'persective' "
     "(did you mean 'perspective'?)"),
    ({"render": {"dtype": 32}},
     "render.dtype: expected one of 'float64', 'float32', got 32 (an integer)"),
    (with_object(radius=None),
     "objects[0]: missing required key 'radius'"),
    (with_object(type=None),
     "objects[0]: missing required key 'type' (one of 'sphere', 'plane', 'rect', 'disk', 'prism', 'mesh')"),
    (with_object(type="sphree"),
     "objects[0].type: expected one of 'sphere', 'plane', 'rect', 'disk', 'prism', 'mesh', got 'sphree' "
     "(did you mean 'sphere'?)"),
    (with_object(type="plane", center=None, radius=None, point=[0, 0, 0], normal=[0, 1, 0],
                 size=[1, 1]),
     "objects[0]: key 'size' does not apply to a plane object (only rect objects take it)"),
    ({"lights": [{"type": "point", "radius": 1.0}]},
     "lights[0]: key 'radius' does not apply to a point light "
     "(only disk and sphere lights take it)"),
    ({"lights": [{"type": "directional", "falloff": "none"}]},
     "lights[0]: key 'falloff' does not apply to a directional light "
     "(only point, rect, disk and sphere lights take it)"),
    ({"lights": [{"type": "disk", "raduis": 1.0}]},
     "lights[0]: unknown key 'raduis' (did you mean 'radius'?)"),
    ({"lights": [{"falloff": "inverse_squared"}]},
     "lights[0].falloff: expected one of 'none', 'inverse_square', got 'inverse_squared' "
     "(did you mean 'inverse_square'?)"),
    ({"lights": [{"intensity": -2}]},
     "lights[0].intensity: must be >= 0, got -2.0"),
    ({"lights": [{"type": "rect", "samples": 0}]},
     "lights[0].samples: must be >= 1, got 0"),
    ({"lights": {"type": "point"}},
     "lights: expected an array of tables ([[lights]]), got a table "
     "(write [[lights]], not [lights])"),
    ({"objects": [3]},
     "objects[0]: expected a table, got 3 (an integer)"),
    ({"render": {"width": 0}},
     "render.width: must be >= 1, got 0"),
    ({"render": {"width": 320.0}},
     "render.width: expected an integer, got 320.0 (a float)"),
    ({"render": {"max_depth": -1}},
     "render.max_depth: must be >= 0, got -1"),
    ({"render": {"weight_cutoff": 1.5}},
     "render.weight_cutoff: must be in [0, 1], got 1.5"),
    ({"render": {"adaptive_threshold": 0}},
     "render.adaptive_threshold: must be > 0, got 0.0"),
    ({"render": {"adaptive_min_level": 3, "adaptive_max_level": 2}},
     "render.adaptive_min_level: must be <= adaptive_max_level (2), got 3"),
    ({"render": {"adaptive_jitter": 1}},
     "render.adaptive_jitter: expected true or false, got 1 (an integer)"),
    ({"render": {"background": [0, -0.5, 0]}},
     "render.background[1]: must be >= 0, got -0.5"),
    ({"render": {"background": [0, 0]}},
     "render.background: expected 3 numbers [r, g, b], got [0, 0] (length 2)"),
    ({"render": {"ambient": "white"}},
     "render.ambient: expected 3 numbers [r, g, b], got 'white' (a string)"),
    ({"camera": {"position": [0, "1", 0]}},
     "camera.position[1]: expected a number, got '1' (a string)"),
    ({"camera": {"fov": 180}},
     "camera.fov: must be in (0, 180), got 180.0"),
    ({"camera": {"fov": 0}},
     "camera.fov: must be in (0, 180), got 0.0"),
    ({"camera": {"view_height": 0}},
     "camera.view_height: must be > 0, got 0.0"),
    ({"camera": {"aperture": -0.1}},
     "camera.aperture: must be >= 0, got -0.1"),
    ({"camera": {"focus_distance": 0}},
     "camera.focus_distance: must be > 0, got 0.0"),
    ({"camera": {"shutter": [1, 0.5]}},
     "camera.shutter: close must be >= open, got [1.0, 0.5]"),
    ({"camera": {"position": [0, 0, 0], "look_at": [0, 0, -1], "up": [0, 0, 3]}},
     "camera.up: must not be parallel to the view direction look_at - position = "
     "[0.0, 0.0, -1.0], got [0, 0, 3]"),
    ({"lights": [{"type": "rect", "normal": [0, 0, 1]}]},
     "lights[0].up: must not be parallel to normal [0.0, 0.0, 1.0], "
     "got [0.0, 0.0, 1.0] (the default)"),
    ({"camera": {"position": [0, 1, 0], "look_at": [0, 1, 0]}},
     "camera.look_at: must differ from position, got [0.0, 1.0, 0.0] for both"),
    ({"camera": {"position": [0, 5, 0], "look_at": [0, 0, 0]}},
     "camera.up: must not be parallel to the view direction look_at - position = "
     "[0.0, -5.0, 0.0], got [0.0, 1.0, 0.0] (the default)"),
    ({"materials": {"ivory": {"ior": 0}}},
     "materials.ivory.ior: must be > 0, got 0.0"),
    ({"materials": {"ivory": {"shininess": -1}}},
     "materials.ivory.shininess: must be >= 0, got -1.0"),
    ({"materials": {"ivory": {"checker": {"size": 0}}}},
     "materials.ivory.checker.size: must be > 0, got 0.0"),
    ({"materials": {"ivory": {"checker": {"colour": [1, 1, 1]}}}},
     "materials.ivory.checker: unknown key 'colour' (did you mean 'color'?)"),
    ({"materials": {"my glass": {"iro": 1.5}}},
     "materials.\"my glass\": unknown key 'iro' (did you mean 'ior'?)"),
    ({"materials": {"color": [1, 1, 1]}},
     "materials.color: expected a table [materials.color], got [1, 1, 1] (an array)"),
    (with_object(type="plane", center=None, radius=None, point=[0, 0, 0], normal=[0, 0, 0]),
     "objects[0].normal: must be non-zero, got [0.0, 0.0, 0.0]"),
    (with_object(type="rect", radius=None, normal=[0, 1, 0], up=[0, -2, 0], size=[1, 1]),
     "objects[0].up: must not be parallel to normal [0.0, 1.0, 0.0], got [0, -2, 0]"),
    (with_object(type="rect", radius=None, normal=[0, 1, 0], up=[0, 0, 1], size=[1, -1]),
     "objects[0].size[1]: must be > 0, got -1.0"),
    (with_object(velocity=[0, 0, math.inf]),
     "objects[0].velocity[2]: must be finite, got inf"),
])
def test_error_message(data, expected):
    assert message(data) == f"{NAME}: {expected}"


def test_undefined_material_lists_the_defined_ones():
    assert message(with_object(material="ivroy")) == (
        f"{NAME}: objects[0].material: undefined material 'ivroy' "
        "(did you mean 'ivory'? defined: 'ivory', 'glass')")
    assert message(with_object(material="steel")) == (
        f"{NAME}: objects[0].material: undefined material 'steel' (defined: 'ivory', 'glass')")


def test_material_without_any_materials_table():
    assert message({"objects": [SPHERE]}) == (
        f"{NAME}: objects[0].material: undefined material 'ivory' "
        "(no materials are defined; add a [materials.ivory] table)")


def test_regular_sampler_needs_a_square_spp():
    assert message({"render": {"sampler": "regular", "spp": 8}}) == (
        f"{NAME}: render.spp: must be a square number (an n x n grid) with sampler 'regular', "
        "got 8 (try 4 or 9)")
    assert load_scene({"render": {"sampler": "regular", "spp": 9}}).render.spp == 9
    assert load_scene({"render": {"sampler": "random", "spp": 8}}).render.spp == 8


def test_center_sampler_takes_one_sample():
    assert message({"render": {"spp": 4}}) == (
        f"{NAME}: render.spp: must be 1 with sampler 'center' (one ray through each pixel "
        "centre), got 4 (set sampler to 'regular', 'random' or 'jittered')")


@pytest.mark.parametrize("value", [True, False, np.bool_(True)])
def test_a_boolean_is_not_a_number(value):
    assert message({"camera": {"fov": value}}).startswith(
        f"{NAME}: camera.fov: expected a number, got ")
    assert "(a boolean)" in message({"render": {"spp": value}})
    assert "(a boolean)" in message(with_object(center=[0, value, 0]))


def test_an_int_is_a_float_but_a_float_is_not_an_int():
    scene = load_scene({"camera": {"fov": 30, "position": [0, 1, 5]}})
    assert scene.camera.fov == 30.0 and isinstance(scene.camera.fov, float)
    assert all(isinstance(c, float) for c in scene.camera.position)
    assert "expected an integer, got 2.0 (a float)" in message({"render": {"spp": 2.0}})


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_nan_and_infinity_are_rejected(value):
    assert message({"materials": {"m": {"ior": value}}}) == (
        f"{NAME}: materials.m.ior: must be finite, got {float(value)!r}")
    assert message({"render": {"ambient": [value, 0, 0]}}).startswith(
        f"{NAME}: render.ambient[0]: must be finite")


def test_nan_in_a_toml_file_is_rejected(tmp_path):
    path = tmp_path / "x.toml"
    path.write_text("[camera]\nfov = nan\n")
    with pytest.raises(SceneError, match=r"x\.toml: camera\.fov: must be finite, got nan$"):
        load_scene(path)


def test_toml_syntax_error_keeps_line_and_column(tmp_path):
    path = tmp_path / "x.toml"
    path.write_text("[render]\nwidth = 64\nhei ght = 48\n")
    with pytest.raises(SceneError) as info:
        load_scene(path)
    assert str(info.value) == (
        f"{path}: invalid TOML: Expected '=' after a key in a key/value pair (at line 3, column 5)")


def test_missing_file_is_named(tmp_path):
    path = tmp_path / "nowhere.toml"
    with pytest.raises(SceneError) as info:
        load_scene(path)
    assert str(info.value) == f"{path}: cannot read the scene file: No such file or directory"


def test_the_name_of_a_dict_scene():
    with pytest.raises(SceneError, match=r"^<scene>: camera: unknown key 'fvo'"):
        load_scene({"camera": {"fvo": 1}})
    with pytest.raises(SceneError, match=r"^<scene>: expected a TOML file path or a dict, got 3"):
        load_scene(3)


def test_scene_error_is_a_value_error():
    with pytest.raises(ValueError):
        load_scene({"render": {"width": -1}})


# ------------------------------------------------------------------ loading


EXAMPLE = """\
[render]
width = 64
height = 48
spp = 4
sampler = "regular"
background = [0.1, 0.3, 0.8]

[camera]
position = [0, 1, 5]
look_at = [0, 1, 0]
fov = 40

[materials.ivory]
color = [0.4, 0.4, 0.3]
checker = { color = [0.1, 0.1, 0.1], size = 0.5 }

[materials.glass]
transmission = 0.9
ior = 1.5
fresnel = true

[[lights]]
type = "point"
position = [-5, 5, 5]
falloff = "inverse_square"

[[lights]]
type = "directional"
direction = [0, -2, 0]

[[lights]]
type = "rect"
position = [0, 5, 0]
normal = [0, -1, 0]
up = [0, 1, 1]
size = [2, 1]
samples = 4

[[lights]]
type = "disk"
position = [0, 5, 0]
normal = [1, -1, 0]
radius = 0.25

[[lights]]
type = "sphere"
position = [0, 5, 0]
radius = 0.25

[[objects]]
type = "sphere"
center = [0, 1, 0]
radius = 1
material = "glass"
velocity = [0, 0.5, 0]

[[objects]]
type = "plane"
point = [0, 0, 0]
normal = [0, 3, 0]
material = "ivory"

[[objects]]
type = "rect"
center = [0, 2, -3]
normal = [0, 0, 1]
up = [0, 1, 1]
size = [4, 2]
material = "ivory"

[[objects]]
type = "disk"
center = [2, 0.5, 0]
normal = [0, 0, -2]
radius = 0.5
material = "ivory"
"""


@pytest.fixture
def example(tmp_path) -> Path:
    path = tmp_path / "example.toml"
    path.write_text(EXAMPLE)
    return path


def test_a_file_loads_into_the_dataclasses(example):
    scene = load_scene(example)
    assert scene.source == str(example)
    assert scene.render == sc.RenderSettings(width=64, height=48, spp=4, sampler="regular",
                                             background=(0.1, 0.3, 0.8))
    assert scene.camera.fov == 40.0
    assert scene.materials["ivory"] == sc.Material(
        name="ivory", color=(0.4, 0.4, 0.3), checker=sc.Checker((0.1, 0.1, 0.1), 0.5))
    assert [light.type for light in scene.lights] == list(LIGHT_TYPE_KEYS)
    assert scene.lights[0].falloff == "inverse_square"
    assert scene.objects[0] == sc.Sphere((0.0, 1.0, 0.0), 1.0, "glass", velocity=(0.0, 0.5, 0.0))
    assert [type(shape) for shape in scene.objects] == [sc.Sphere, sc.Plane, sc.Rect, sc.Disk]


def test_directions_are_normalized_and_up_orthogonalized(example):
    scene = load_scene(example)
    assert scene.lights[1].direction == (0.0, -1.0, 0.0)
    assert scene.objects[1].normal == (0.0, 1.0, 0.0)
    assert scene.objects[3].normal == (0.0, 0.0, -1.0)
    np.testing.assert_allclose(scene.lights[3].normal, np.array([1, -1, 0]) / math.sqrt(2))
    for thing in (scene.objects[2], scene.lights[2]):
        assert math.isclose(np.dot(thing.up, thing.normal), 0.0, abs_tol=1e-15)
        assert math.isclose(np.linalg.norm(thing.up), 1.0, rel_tol=1e-15)
    assert scene.objects[2].up == (0.0, 1.0, 0.0)
    assert scene.lights[2].up == (0.0, 0.0, 1.0)


def test_a_dict_loads_like_the_file(example):
    import tomllib

    data = tomllib.loads(EXAMPLE)
    assert load_scene(data, name=str(example)) == load_scene(example)
    assert load_scene(data).source is None


def test_the_public_entry_point():
    assert rtref.load_scene is load_scene


def test_an_empty_scene_takes_every_default():
    assert load_scene({}) == sc.Scene()
    assert load_scene({"render": {}, "camera": {}, "materials": {}, "lights": [], "objects": []}) \
        == sc.Scene()


def test_defaults_come_from_the_dataclasses():
    scene = load_scene({"materials": {"m": {}}, "lights": [{}],
                        "objects": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0],
                                     "material": "m"}]})
    assert scene.materials["m"] == sc.Material(name="m")
    assert scene.lights == (sc.PointLight(),)
    assert scene.objects == (sc.Plane((0.0, 0.0, 0.0), (0.0, 1.0, 0.0), "m"),)
    checker = load_scene({"materials": {"m": {"checker": {}}}}).materials["m"].checker
    assert checker == sc.Checker()


def test_numpy_values_are_accepted():
    scene = load_scene({"camera": {"position": np.array([0.0, 2.0, 5.0]), "fov": np.float32(30)},
                        "render": {"width": np.int64(8)}})
    assert scene.camera.position == (0.0, 2.0, 5.0)
    assert type(scene.render.width) is int and type(scene.camera.fov) is float


# ------------------------------------------------------------------ round trips


def test_round_trip(example):
    scene = load_scene(example)
    data = scene_to_dict(scene)
    assert load_scene(data, name=scene.source) == scene
    assert scene_to_dict(load_scene(data)) == data
    assert json.loads(json.dumps(data)) == data          # plain: usable as a cache key


def test_scene_to_dict_gives_lights_only_their_keys(example):
    lights = scene_to_dict(load_scene(example))["lights"]
    for light in lights:
        assert set(light) == set(LIGHT_TYPE_KEYS[light["type"]])
    materials = scene_to_dict(load_scene(example))["materials"]
    assert "name" not in materials["ivory"] and "checker" not in materials["glass"]


finite = st.floats(-1e6, 1e6, allow_nan=False)
vectors = st.tuples(finite, finite, finite).filter(lambda v: math.hypot(*v) > 1e-6)


@given(normal=vectors, up=vectors)
def test_round_trip_keeps_normalized_vectors_exactly(normal, up):
    n, u = np.array(normal) / np.linalg.norm(normal), np.array(up) / np.linalg.norm(up)
    assume(np.linalg.norm(np.cross(n, u)) > 1e-5)           # parallel: an error, tested above
    data = {"materials": {"m": {}}, "objects": [
        {"type": "rect", "center": [0, 0, 0], "normal": list(normal), "up": list(up),
         "size": [1, 2], "material": "m"}]}
    scene = load_scene(data)
    rect = scene.objects[0]
    assert math.isclose(np.linalg.norm(rect.normal), 1.0, rel_tol=1e-14)
    assert abs(np.dot(rect.up, rect.normal)) <= 1e-12
    assert load_scene(scene_to_dict(scene)) == scene


# ------------------------------------------------------------------ overrides


def test_with_overrides():
    scene = load_scene({"render": {"sampler": "regular", "spp": 4}})
    assert with_overrides(scene, width=None, spp=None) is scene
    small = with_overrides(scene, width=16, height=12, spp=9, dtype=np.float32)
    assert (small.render.width, small.render.height, small.render.spp) == (16, 12, 9)
    assert small.render.dtype == "float32" and small.render.sampler == "regular"
    assert small.camera == scene.camera


@pytest.mark.parametrize("settings, expected", [
    ({"spp": 3}, "spp: must be a square number (an n x n grid) with sampler 'regular', got 3 "
                 "(try 1 or 4)"),
    ({"width": -4}, "width: must be >= 1, got -4"),
    ({"sp": 4}, "unknown key 'sp' (did you mean 'spp'?)"),
    ({"dtype": "float16"}, "dtype: expected one of 'float64', 'float32', got 'float16' "
                           "(did you mean 'float64'?)"),
])
def test_with_overrides_errors(settings, expected):
    scene = load_scene({"render": {"sampler": "regular", "spp": 4}})
    with pytest.raises(SceneError) as info:
        with_overrides(scene, origin="command line", **settings)
    assert str(info.value) == f"command line: {expected}"


# ------------------------------------------------------------------ the schema and its document


def test_every_key_has_a_checker_and_a_meaning():
    classes = [sc.RenderSettings, sc.Camera, sc.Material, sc.Checker,
               *record_types("lights").values(), *OBJECT_TYPES.values()]
    for cls in classes:
        fields = {f.name for f in dataclasses.fields(cls) if f.init}
        derived = {"name"} if cls is sc.Material else {"data"} if cls is sc.MeshObject else set()   # not keys
        assert set(keys_of(cls)) == fields - derived
        for f in keys_of(cls).values():
            assert key_of(f).doc and hasattr(key_of(f).checker, "check")


def test_each_type_record_holds_its_type_name():
    for kind in ("lights", "objects"):
        for type_name, cls in record_types(kind).items():
            assert cls.type == type_name and cls.__dataclass_fields__["type"].init is False



def test_the_scene_format_knows_the_types_of_the_registries():
    from rtref.lights import LIGHTS
    from rtref.shapes import SHAPES

    assert record_types("objects") == {name: cls.record for name, cls in SHAPES.items()}
    assert record_types("lights") == {name: cls.record for name, cls in LIGHTS.items()}
    assert all(cls.type_name == name for registry in (SHAPES, LIGHTS) for name, cls in registry.items())


def test_a_light_takes_only_the_keys_of_its_type():
    assert set(LIGHT_TYPE_KEYS["point"]) == {"type", "position", "color", "intensity", "falloff"}
    assert set(LIGHT_TYPE_KEYS["directional"]) == {"type", "direction", "color", "intensity"}
    assert set(LIGHT_TYPE_KEYS["sphere"]) == {"type", "position", "color", "intensity", "falloff",
                                              "radius", "samples"}
    assert not hasattr(sc.PointLight(), "radius") and not hasattr(sc.DiskLight(), "up")


def test_the_document_is_current():
    spec = importlib.util.spec_from_file_location("make_scene_format",
                                                  ROOT / "docs" / "make_scene_format.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    text = module.DOC.read_text(encoding="utf-8")
    assert module.updated(text) == text, "run: python docs/make_scene_format.py"


def test_the_documents_example_loads_and_round_trips():
    import re
    import tomllib

    text = (ROOT / "docs" / "scene_format.md").read_text(encoding="utf-8")
    example = re.search(r"```toml\n(.*?)```", text, re.S).group(1)
    scene = load_scene(tomllib.loads(example), name="docs/scene_format.md")
    assert {shape.type for shape in scene.objects} == set(OBJECT_TYPES)
    assert load_scene(scene_to_dict(scene), name=scene.source) == scene


@pytest.mark.parametrize("path", sorted((ROOT / "scenes").glob("*.toml")), ids=lambda p: p.name)
def test_the_bundled_scenes_load_and_round_trip(path):
    scene = load_scene(path)
    assert load_scene(scene_to_dict(scene), name=scene.source) == scene
