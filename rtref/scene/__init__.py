"""The scene: its records, loading it, writing it back.

::

    model.py      Scene and RenderSettings; the unions of the records of the lights and objects
    load.py       load_scene: a TOML file or a dict into a Scene
    dump.py       scene_to_dict: a Scene back into a plain dict
    overrides.py  with_overrides: render settings replaced by arguments or flags
    memory.py     check_film_memory: a film that cannot fit in memory is refused
    types.py      record_types: the record class of each light and object type (from the registries)
    errors.py     SceneError, a ValueError with a one-line message

Each light, object, camera and material record lives beside the class that reads it (see
:mod:`rtref.scene.model`); the record machinery (``Record``, ``key``, the value checkers) is
:mod:`rtref.base.record` and :mod:`rtref.base.schema`. This package re-exports every record,
so that ``from rtref.scene import Sphere, PointLight, Camera, Material`` works.
"""

from rtref.camera import Camera
from rtref.lights.area import DiskLight, RectLight, SphereLight
from rtref.lights.point import DirectionalLight, PointLight
from rtref.materials.phong import Checker, Material
from rtref.scene.dump import scene_to_dict
from rtref.scene.errors import SceneError
from rtref.scene.load import load_scene
from rtref.scene.memory import check_film_memory
from rtref.scene.model import LightRecord, ObjectRecord, RenderSettings, Scene, replace
from rtref.scene.overrides import with_overrides
from rtref.scene.types import record_types
from rtref.shapes.mesh import MeshObject
from rtref.shapes.planar import Disk, Plane, Rect
from rtref.shapes.prism import Prism
from rtref.shapes.sphere import Sphere

__all__ = [
    "Scene", "RenderSettings", "Camera", "Checker", "Material",
    "PointLight", "DirectionalLight", "RectLight", "DiskLight", "SphereLight", "LightRecord",
    "Sphere", "Plane", "Rect", "Disk", "Prism", "MeshObject", "ObjectRecord", "record_types", "replace",
    "load_scene", "scene_to_dict", "with_overrides", "check_film_memory", "SceneError",
]
