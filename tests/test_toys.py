"""A toy shape, a toy light and a toy sampler, registered here and nowhere else, in every tool.

Each toy is defined in this file and added to its registry (``SHAPES``, ``LIGHTS``,
``SAMPLERS``) by the ``toys`` fixture, which removes it again afterwards. No other file
knows them: the renderer, :func:`rtref.plan_effects`, :func:`rtref.trace_pixel`, the
viewer's meshes, the study and the generated scene documentation must each learn about them
from the registries and the interfaces of ``rtref/base/``.

- ``tile`` (a shape): a horizontal square of side ``side``, facing up or down;
- ``panel`` (a light): an area light on a tile facing down, an :class:`AreaLight` like the
  ``rect`` light;
- ``diagonal`` (a sampler): ``spp`` samples evenly spaced along each pixel's diagonal.

A tile is a ``rect`` with ``normal = [0, ±1, 0]``, a panel a ``rect`` light facing down, and
the diagonal sampler with one sample is ``center``: the toy scene renders as its built-in
twin does.
"""

from __future__ import annotations

import importlib.util
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

import rtref
from rtref.base.shape import Shape, Surface
from rtref.lights import LIGHTS
from rtref.lights.area import AreaLight
from rtref.samplers import SAMPLERS, FixedSampler
from rtref.scene import SceneError, with_overrides
from rtref.scene import model
from rtref.base.record import Record, key
from rtref.base.schema import BOOLEAN, LENGTH, keys_of
from rtref.shapes import SHAPES
from rtref.shapes.instances import Instances

from test_viewer import offscreen  # noqa: E402  (the viewer tests' off-screen probe)

ROOT = Path(__file__).resolve().parent.parent


def same_key(record: type, name: str):
    """The key ``name`` of a built-in record, for a toy record: one meaning, written once."""
    f = keys_of(record)[name]
    return field(default=f.default, metadata=f.metadata)


# --------------------------------------------------------------------------- the toy shape


@dataclass(frozen=True)
class Tile(Record):
    """A horizontal square of side ``side`` centred at ``center``."""

    center: tuple = same_key(model.Sphere, "center")
    side: float = key(check=LENGTH, unit="world units", doc="the side of the square")
    material: str = same_key(model.Sphere, "material")
    faces_up: bool = key(True, check=BOOLEAN, doc="the side it faces: up (+y), or down")
    velocity: tuple = same_key(model.Sphere, "velocity")
    type: str = field(default="tile", init=False)


class Tiles(Instances, Shape):
    """All tiles: centre ``C``, half side ``h``, facing ``s = ±1`` (the normal ``(0, s, 0)``)."""

    type_name = "tile"
    record = Tile

    def __init__(self, objects, dtype, kernels=None):
        self.center = np.asarray([o.center for o in objects], dtype=dtype).reshape(-1, 3)
        self.half = np.asarray([o.side / 2 for o in objects], dtype=dtype)
        self.facing = np.asarray([1 if o.faces_up else -1 for o in objects], dtype=dtype)

    def __len__(self):
        return len(self.center)

    def distances(self, origin, direction, motion=None):
        """``t = (C_y - O_y) / D_y``, where the hit lies within ``h`` of ``C`` along x and z."""
        for i, o in enumerate(self.origins(origin, motion)):
            c, h = self.center[i], self.half[i]
            with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
                t = (c[1] - o[:, 1]) / direction[:, 1]
                x = o[:, 0] + t * direction[:, 0] - c[0]
                z = o[:, 2] + t * direction[:, 2] - c[2]
            yield np.where((t > 0) & (np.abs(x) <= h) & (np.abs(z) <= h), t, np.inf)

    def surface(self, point, index):
        q = point.copy()
        q[:, 1] = self.center[index, 1]
        n = np.zeros_like(point)
        n[:, 1] = self.facing[index]
        return Surface(q, n, n)

    def bounds(self):
        h = self.half[:, None] * np.array([1, 0, 1], dtype=self.center.dtype)
        return self.center - h, self.center + h

    def area(self):
        return (2 * self.half) ** 2

    def sample(self, u, index=0):
        """``Q = C + (2 u_1 - 1) h x + (2 u_2 - 1) h z``, uniform in area; the normal ``(0, s, 0)``."""
        ab = 2 * np.asarray(u, dtype=self.center.dtype) - 1
        h = self.half[index]
        x, z = np.array([h, 0, 0], dtype=self.center.dtype), np.array([0, 0, h], dtype=self.center.dtype)
        q = self.center[index] + ab[..., :1] * x + ab[..., 1:] * z
        normal = np.array([0, self.facing[index], 0], dtype=self.center.dtype)
        return q, np.broadcast_to(normal, q.shape)

    def bounding_sphere(self, index=0):
        return self.center[index], float(self.half[index] * np.sqrt(2))

    def projected_area(self, index=0):
        return self.area()[index]


# --------------------------------------------------------------------------- the toy light


@dataclass(frozen=True)
class Panel(Record):
    """A square area light of side ``side`` centred at ``position``, facing down."""

    type: str = field(default="panel", init=False)
    position: tuple = same_key(model.RectLight, "position")
    color: tuple = same_key(model.RectLight, "color")
    intensity: float = same_key(model.RectLight, "intensity")
    falloff: str = same_key(model.RectLight, "falloff")
    side: float = key(1.0, check=LENGTH, unit="world units", doc="the side of the square light")
    samples: int = same_key(model.RectLight, "samples")


class PanelLight(AreaLight):
    """A panel: a tile facing down that emits."""

    type_name = "panel"
    record = Panel
    shape = Tiles

    @staticmethod
    def emitter(light):
        return Tile(light.position, light.side, "", faces_up=False)


# --------------------------------------------------------------------------- the toy sampler


class DiagonalSampler(FixedSampler):
    """``spp`` samples evenly spaced on each pixel's diagonal, ``((k + 1/2) / spp, (k + 1/2) / spp)``."""

    type_name = "diagonal"

    @staticmethod
    def offsets(spp, width, rows, rng, dtype):
        c = (np.arange(spp, dtype=dtype) + 0.5) / spp
        return np.stack([c, c], axis=-1)[None]


@pytest.fixture
def toys(monkeypatch):
    """The three toys in their registries, for one test."""
    monkeypatch.setitem(SHAPES, "tile", Tiles)
    monkeypatch.setitem(LIGHTS, "panel", PanelLight)
    monkeypatch.setitem(SAMPLERS, "diagonal", DiagonalSampler)


def toy_scene(sampler="center", spp=1, twin=False) -> dict:
    """A tile floor and a ball under a panel; with ``twin``, the same scene built of rects."""
    floor = {"type": "tile", "center": [0, 0, 0], "side": 3.0, "material": "floor"}
    light = {"type": "panel", "position": [0.3, 2.5, 0.2], "side": 1.0, "samples": 2, "intensity": 3.0}
    if twin:
        floor = {"type": "rect", "center": [0, 0, 0], "normal": [0, 1, 0], "up": [0, 0, -1],
                 "size": [3.0, 3.0], "material": "floor"}
        light = {"type": "rect", "position": [0.3, 2.5, 0.2], "normal": [0, -1, 0], "up": [0, 0, 1],
                 "size": [1.0, 1.0], "samples": 2, "intensity": 3.0}
    return {
        "render": {"width": 16, "height": 12, "sampler": sampler, "spp": spp, "max_depth": 1},
        "camera": {"position": [0, 2.2, 4], "look_at": [0, 0.3, 0], "fov": 50},
        "materials": {"floor": {"color": [0.8, 0.7, 0.5]},
                      "ball": {"color": [0.2, 0.3, 0.9], "reflection": 0.3}},
        "lights": [light],
        "objects": [floor, {"type": "sphere", "center": [0, 0.6, 0], "radius": 0.6, "material": "ball"}],
    }


def with_sampler(scene, sampler: str, spp: int, **settings):
    """The scene with another pixel sampler, checked by the scene format as a file's would be."""
    return with_overrides(scene, sampler=sampler, spp=spp, **settings)


# --------------------------------------------------------------------------- the renderer and the plan


def test_the_toy_shape_and_light_render_as_their_built_in_twins(toys):
    scene = rtref.load_scene(toy_scene())
    assert [o.type for o in scene.objects] == ["tile", "sphere"] and scene.lights[0].type == "panel"
    result = rtref.render(scene)
    twin = rtref.render(toy_scene(twin=True))
    assert result.image.shape == (12, 16, 3) and np.isfinite(result.image).all()
    assert result.image.max() > 0.1 and result.stats["rays"]["area_shadow"] > 0
    np.testing.assert_allclose(result.image, twin.image, rtol=0, atol=1e-9)
    assert result.stats["rays"] == twin.stats["rays"]


def test_the_toy_sampler_places_its_samples_and_renders(toys):
    xy, pixel = rtref.samplers.pixel_samples("diagonal", 2, 1, 2)
    assert xy.tolist() == [[0.25, 0.25], [0.75, 0.75], [1.25, 0.25], [1.75, 0.75]] and pixel.tolist() == [0, 0, 1, 1]
    scene = rtref.load_scene(toy_scene())
    one = rtref.render(with_sampler(scene, "diagonal", 1))           # one sample: the pixel centre
    assert np.array_equal(one.image, rtref.render(scene).image)
    four = rtref.render(with_sampler(scene, "diagonal", 4))
    assert four.stats["rays"]["eye"] == 4 * 16 * 12 and four.stats["mean_spp"] == 4
    assert not np.array_equal(four.image, one.image)
    for dtype in ("float32", "float64"):                             # bands of rows give the same image
        s = with_sampler(scene, "diagonal", 4, dtype=dtype)
        assert np.array_equal(rtref.render(s, tile_rows=3).image, rtref.render(s).image)


def test_plan_effects_of_the_toys(toys):
    scene = rtref.load_scene(toy_scene())
    assert rtref.plan_effects(scene) == {"shadows", "soft_shadows", "reflection"}
    assert rtref.plan_effects(scene, sampler="diagonal", spp=4) == {"shadows", "soft_shadows", "reflection",
                                                                     "supersampling"}
    assert rtref.plan_effects(scene, sampler="diagonal", spp=1) == rtref.plan_effects(scene)
    d = toy_scene()
    d["lights"][0]["falloff"] = "inverse_square"
    assert "attenuation" in rtref.plan_effects(rtref.load_scene(d))


def test_a_dict_scene_of_all_three_toys_renders(toys):
    result = rtref.render(toy_scene(sampler="diagonal", spp=4))
    assert result.stats["mean_spp"] == 4 and "supersampling" in result.stats["effects"]


# --------------------------------------------------------------------------- the viewer


def test_trace_pixel_follows_the_toys(toys):
    scene = with_sampler(rtref.load_scene(toy_scene()), "diagonal", 4)
    image = rtref.render(scene).image
    tree = rtref.trace_pixel(scene, 4, 8)                             # a pixel on the tile, beside the ball
    eye = tree.by_kind("eye")
    assert len(eye) == 4 and all(n.object_index == 0 for n in eye)
    assert tree.by_kind("area_shadow") and all(n.point[1] == 0 for n in eye)
    np.testing.assert_allclose(tree.color, image[8, 4], rtol=1e-12, atol=1e-15)


def test_the_viewer_meshes_the_toys(toys):
    pytest.importorskip("pyvista")
    from rtref.viewer.scene_meshes import light_meshes, scene_extent, shape_item

    scene = rtref.load_scene(toy_scene())
    extent = scene_extent(scene)
    assert np.allclose(extent.center[[0, 2]], [0.0, 0.9], atol=1.5)   # around the tile, the light and the camera
    mesh, style = shape_item(scene.objects[0], scene.materials["floor"], extent)
    assert mesh.n_points > 4 and np.allclose(mesh.bounds, [-1.5, 1.5, 0, 0, -1.5, 1.5])
    drawn = light_meshes(scene.lights[0], extent)
    points = np.concatenate([np.asarray(m.points) for m, _ in drawn])
    on_panel = (np.abs(points[:, 1] - 2.5) < 1e-9) & (np.abs(points[:, 0] - 0.3) <= 0.5 + 1e-9)
    assert on_panel.any()


@offscreen
def test_an_off_screen_view_of_the_toys(toys, tmp_path):
    from rtref.viewer import RayTreeViewer

    scene = with_sampler(rtref.load_scene(toy_scene()), "diagonal", 4)
    v = RayTreeViewer(scene, image=rtref.render(scene).image, tree=rtref.trace_pixel(scene, 4, 8),
                      off_screen=True, window_size=(160, 120))
    try:
        path = v.screenshot(tmp_path / "toys.png")
    finally:
        v.close()
    assert Path(path).stat().st_size > 1000


# --------------------------------------------------------------------------- the study


def test_the_study_sweeps_the_toys(toys, tmp_path):
    from rtref.study import SceneTarget, scene_settings, scene_study

    target = SceneTarget(toy_scene(), reference_spp=16, cache_dir=tmp_path / "cache")
    settings = scene_settings(target, max_spp=4)
    assert {s.sampler for s in settings if "sampler" in s.groups} == set(SAMPLERS)   # the toy sampler too
    assert [s.spp for s in settings if s.sampler == "diagonal"] == [1, 4]
    assert {"soft_shadows", "reflection"} <= {s.off for s in settings}
    assert "area_light_samples" in {s.knob for s in settings}
    off = target.scene_for(next(s for s in settings if s.off == "soft_shadows"))
    assert [light.type for light in off.lights] == ["point"] and off.lights[0].position == (0.3, 2.5, 0.2)
    more = target.scene_for(next(s for s in settings if s.knob == "area_light_samples" and s.knob_value == 4))
    assert more.lights[0].samples == 4

    result = scene_study(toy_scene(), tmp_path / "out", max_spp=4, samplers=("center", "random"),
                         reference_spp=16, cutoffs=(0.0,), depths=(1,), cache_dir=tmp_path / "cache",
                         repeat=1, memory=False, plots=False)
    assert "no soft_shadows" in result.markdown and "area_light_samples 4" in result.markdown
    assert all(np.isfinite(r["rmse"]) for r in result.rows)


def test_a_scene_study_of_the_toy_sampler(toys, tmp_path):
    from rtref.study import scene_study

    result = scene_study(toy_scene(), tmp_path / "out", max_spp=4, samplers=("center", "diagonal"),
                         reference_spp=16, cutoffs=(0.0,), depths=(1,), cache_dir=tmp_path / "cache",
                         repeat=1, memory=False, plots=True)
    assert "| sampler | diagonal 4 |" in result.markdown and "diagonal" in result.slopes["mean_spp"]
    assert (tmp_path / "out" / "error_vs_time.png").exists()


def test_a_pattern_study_of_the_toy_sampler(toys, tmp_path):
    pytest.importorskip("matplotlib")
    from rtref.study import pattern_study

    result = pattern_study("edge", tmp_path, width=16, height=12, max_spp=16, samplers=("diagonal", "jittered"),
                           repeat=1, memory=False, plots=True)
    assert [r["spp"] for r in result.rows if r["sampler"] == "diagonal"] == [1, 4, 16]
    assert "diagonal 16" in result.markdown and set(result.slopes["mean_spp"]) == {"diagonal", "jittered"}
    assert (tmp_path / "error_vs_time.png").stat().st_size > 1000
    assert json.loads((tmp_path / "summary.json").read_text())["slopes"]["mean_spp"]["diagonal"] < 0


# --------------------------------------------------------------------------- the command line and the docs


def _scene_format_generator():
    spec = importlib.util.spec_from_file_location("make_scene_format", ROOT / "docs" / "make_scene_format.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_scene_docs_list_the_toys_keys(toys):
    text = _scene_format_generator().reference()
    objects = text.split("### `[[objects]]`")[1]
    lights = text.split("### `[[lights]]`")[1].split("### ")[0]
    assert '"tile"' in objects and "| `faces_up` | boolean |" in objects and "the side of the square" in objects
    assert '"panel"' in lights and "the side of the square light" in lights
    assert "rect, disk, sphere, panel" in lights        # the area lights' shared keys, taken by the toy too
    samplers = text.split("### `sampler = ")[1].split("### ")[0]
    assert '| `"diagonal"` | `spp` samples evenly spaced on each pixel\'s diagonal' in samplers


def test_the_command_line_offers_the_toy_sampler(toys, tmp_path, capsys):
    from rtref.cli import build_parser, main

    assert build_parser().parse_args(["render", "toy.toml", "--sampler", "diagonal"]).sampler == "diagonal"
    assert main(["study", "--pattern", "edge", "--size", "16x12", "--max-spp", "4", "--samplers", "center,diagonal",
                 "--repeat", "1", "--no-memory", "--quiet", "-o", str(tmp_path)]) == 0
    assert "diagonal  slope" in capsys.readouterr().out
    assert "| sampler | diagonal 4 |" in (tmp_path / "study.md").read_text()


def test_the_scene_format_takes_the_toy_sampler(toys):
    assert rtref.load_scene(toy_scene(sampler="diagonal", spp=4)).render.sampler == "diagonal"
    sampler_key = next(line for line in _scene_format_generator().reference().splitlines()
                       if line.startswith("| `sampler` |"))
    assert '"diagonal"' in sampler_key
