"""The structure of every bundled scene taken apart, case by case: each case loads and renders, or says where.

For every scene of ``scenes/``, every table and every array in it (a top-level table, a
material, a light, an object, an inline table, a vector) is removed, and emptied, and
every key of every light and object is removed. Each case either loads and renders
(8 x 6 pixels, finite, with no NumPy warning) or raises a one-line :class:`rtref.SceneError`
``SCENE: KEY.PATH: reason`` whose key path is where the case cut or what depended on it (an
object's ``material`` when its material is gone). Nothing else: no other exception, in
loading or in a tile. The cases are listed, not drawn at random (``test_scene_fuzz`` draws
hostile values), so each one runs on every run.
"""

from __future__ import annotations

import copy
import re
import tomllib
import warnings
from pathlib import Path

import numpy as np
import pytest

import rtref
from rtref.scene import SceneError, with_overrides

SCENES = Path(__file__).resolve().parents[1] / "scenes"
FILES = sorted(SCENES.glob("*.toml"))
TOP = ("render", "camera", "materials", "lights", "objects")


def _seed(path: Path) -> dict:
    """The scene file as a dict; a mesh's file made absolute (a dict has no folder to be relative to)."""
    data = tomllib.loads(path.read_text(encoding="utf-8"))
    for item in data.get("objects", []):
        if "file" in item:
            item["file"] = str(path.parent / item["file"])
    return data


def _containers(value, path=()):
    """The key path of every table and array inside ``value`` (not ``value`` itself)."""
    items = value.items() if isinstance(value, dict) else enumerate(value) if isinstance(value, list) else ()
    for key, item in items:
        if isinstance(item, (dict, list)):
            yield (*path, key)
            yield from _containers(item, (*path, key))


def structural_cases(data: dict) -> list[tuple[str, tuple]]:
    """``("remove" | "empty", key path)`` for every table and array, and ``("remove", path)`` for every key of a light or object."""
    cases = [(how, path) for path in _containers(data) for how in ("remove", "empty")]
    cases += [("remove", (kind, i, key)) for kind in ("lights", "objects")
              for i, item in enumerate(data.get(kind, [])) for key in item]
    cases += [("remove", (name,)) for name in TOP if name in data and not isinstance(data[name], (dict, list))]
    return sorted(set(cases), key=repr)


def cut(data: dict, how: str, path: tuple) -> dict:
    """A deep copy of ``data`` with the value at ``path`` removed, or emptied (``{}`` or ``[]``)."""
    out = copy.deepcopy(data)
    parent = out
    for step in path[:-1]:
        parent = parent[step]
    if how == "remove":
        del parent[path[-1]]
    else:
        parent[path[-1]] = type(parent[path[-1]])()
    return out


def key_path(path: tuple) -> str:
    """``("objects", 2, "center")`` -> ``objects[2].center``, as the loader's messages write it."""
    text = ""
    for step in path:
        text += f"[{step}]" if isinstance(step, int) else (f".{step}" if text else str(step))
    return text


CASES = [(f.stem, how, path) for f in FILES for how, path in structural_cases(_seed(f))]
DATA = {f.stem: _seed(f) for f in FILES}

#: ``NAME: PATH: reason``: a path of keys and indices, a material's name perhaps quoted.
MESSAGE = re.compile(r"^(?P<name>[\w.]+): (?P<path>[a-z_]+(?:\[\d+\]|\.[\w\"'-]+)*): \S")


def _parent(path: str) -> str:
    return re.sub(r"(\[\d+\]|\.[^.\[]+)$", "", path)


def _related(error_path: str, cut_path: str) -> bool:
    """The error is where the cut was (inside it, around it, or at a key beside it that a
    check compares with it), or at an object's ``material`` after a material was cut."""
    near = error_path.startswith(cut_path) or cut_path.startswith(error_path)
    beside = _parent(error_path) == _parent(cut_path)
    return near or beside or (cut_path.startswith("materials") and error_path.endswith(".material"))


def test_the_cases_cover_every_scene():
    """Every bundled scene has cases, among them its top-level tables removed and emptied."""
    assert {name for name, _, _ in CASES} == {f.stem for f in FILES} and len(FILES) >= 10
    for f in FILES:
        paths = {(how, path) for name, how, path in CASES if name == f.stem}
        assert {("remove", ("objects",)), ("empty", ("objects",))} <= paths or "objects" not in DATA[f.stem]


@pytest.mark.parametrize("name, how, path", CASES,
                         ids=[f"{name}-{how}-{key_path(path)}" for name, how, path in CASES])
def test_a_scene_cut_loads_and_renders_or_names_the_key(name, how, path):
    data = cut(DATA[name], how, path)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", rtref.scene.load.SceneWarning)   # an open glass mesh still renders
            scene = rtref.load_scene(data, name=f"{name}.toml")
    except SceneError as err:
        message = str(err)
        match = MESSAGE.match(message)
        assert "\n" not in message and match and match["name"] == f"{name}.toml", message
        assert _related(match["path"], key_path(path)), f"{how} {key_path(path)}: {message}"
        return
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        image = rtref.render(with_overrides(scene, width=8, height=6), workers=1).image
    assert image.shape == (6, 8, 3) and np.isfinite(image).all()
