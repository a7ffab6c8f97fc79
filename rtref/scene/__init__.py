"""The scene: its records, the checks of its keys, loading it, writing it back.

::

    model.py      the frozen dataclasses; each key's meaning, unit and range in its field metadata
    schema.py     the value checkers (numbers with ranges, arrays, directions, colours, choices)
    load.py       load_scene: a TOML file or a dict into a Scene
    dump.py       scene_to_dict: a Scene back into a plain dict
    overrides.py  with_overrides: render settings replaced by arguments or flags
    memory.py     check_film_memory: a film that cannot fit in memory is refused
    types.py      record_types: the record class of each light and object type (from the registries)
    errors.py     SceneError, a ValueError with a one-line message
"""

from rtref.scene.dump import scene_to_dict
from rtref.scene.errors import SceneError
from rtref.scene.load import load_scene
from rtref.scene.memory import check_film_memory
from rtref.scene.model import (
    Camera, Checker, DirectionalLight, Disk, DiskLight, LightRecord, Material, MeshObject, Plane, PointLight, Rect,
    RectLight, RenderSettings, Scene, Shape, Sphere, SphereLight, replace,
)
from rtref.scene.types import record_types
from rtref.scene.overrides import with_overrides

__all__ = [
    "Scene", "RenderSettings", "Camera", "Checker", "Material",
    "PointLight", "DirectionalLight", "RectLight", "DiskLight", "SphereLight", "LightRecord",
    "Sphere", "Plane", "Rect", "Disk", "MeshObject", "Shape", "record_types", "replace",
    "load_scene", "scene_to_dict", "with_overrides", "check_film_memory", "SceneError",
]
