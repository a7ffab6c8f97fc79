"""The validated scene: plain, frozen dataclasses whose fields are the keys of the scene format.

:func:`rtref.load_scene` builds a :class:`Scene` from a TOML file or a dict; the tracer
reads nothing else. Each field that is a key of the scene format carries its meaning
in its metadata (a :class:`rtref.scene.schema.Key`: the doc, the unit, the checker with
its range), and the loader, the writer and the generated ``docs/scene_format.md`` all
read it from there. Vectors are tuples of three floats here; the tracer turns them into
arrays of the render's dtype.

Lights and objects are one record class per type (:func:`record_types`), each with the
keys of its type only and a ``type`` attribute holding its type name. A record's checks
that involve several of its keys are its :meth:`Record.checked` method.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field, replace
from typing import Any, Mapping

import numpy as np

from rtref.samplers import SAMPLERS as PIXEL_SAMPLERS
from rtref.scene.meshes import MeshData, Rows, mesh_from_arrays, read_mesh_file
from rtref.scene.media import IOR, IorFormula
from rtref.scene.schema import (
    BOOLEAN, BRIGHTNESS, COEFFICIENT, COLOR, COORDINATE, DIRECTION, FRACTION, LENGTH, SIZE,
    VECTOR, Array, Choice, Invalid, Key, Name, Number, Table, as_given, count, got, join,
    orthogonal_up, parallel, show,
)

Vec3 = tuple[float, float, float]

__all__ = [
    "RenderSettings", "Camera", "Checker", "Material",
    "PointLight", "DirectionalLight", "RectLight", "DiskLight", "SphereLight", "LightRecord",
    "Sphere", "Plane", "Rect", "Disk", "MeshObject", "Shape", "Scene", "Record", "TypedSection",
    "typed_section", "replace",
]

_MISSING = dataclasses.MISSING
WORLD = "world units"


def key(default: Any = _MISSING, *, check, doc: str, unit: str | None = None, compare: bool = True):
    """A dataclass field that is a key of the scene format (no ``default``: required).

    ``compare=False`` for keys whose values are arrays (a mesh's ``vertices``), which records do not compare.
    """
    return field(default=default, compare=compare, metadata={"key": Key(check, doc, unit)})


class Record:
    """A table of the scene format: its keys are the fields that carry a :class:`Key`."""

    def checked(self, path: str, table: Mapping) -> Record:
        """The record after the checks that involve several keys (``table``: as given).

        Raises :class:`rtref.scene.schema.Invalid`; may return a corrected copy (a
        rectangle's ``up`` made orthogonal to its ``normal``).
        """
        return self

    def resolved(self, path: str, base: str | None) -> Record:
        """The record with the files it names read (``base``: the scene file's directory, or None)."""
        return self


# --------------------------------------------------------------------------- render, camera


SAMPLERS = tuple(PIXEL_SAMPLERS)
"""The names of ``sampler``: the registry of pixel samplers, ``rtref.samplers.SAMPLERS``."""


@dataclass(frozen=True)
class RenderSettings(Record):
    """The ``[render]`` table."""

    width: int = key(320, check=count(1, 1_000_000), doc="image width", unit="pixels")
    height: int = key(240, check=count(1, 1_000_000), doc="image height", unit="pixels")
    spp: int = key(1, check=count(1, 65536), doc=(
        "samples per pixel: 1 with `sampler = \"center\"`, a square number (n x n grid) "
        "with `\"regular\"`; the adaptive sampler chooses its own"))
    sampler: str = key("center", check=Choice(SAMPLERS), doc=(
        "where the samples of a pixel go: its centre, a regular grid, uniform random, "
        "jittered (one random sample per grid cell), or adaptive (see `adaptive_*`)"))
    max_depth: int = key(5, check=count(0, 64), doc=(
        "recursion depth: 0 = eye rays and local shading only, no reflection or "
        "transmission rays"))
    background: Vec3 = key((0.0, 0.0, 0.0), check=COLOR,
                           doc="radiance of rays that hit nothing (linear RGB)")
    ambient: Vec3 = key((0.1, 0.1, 0.1), check=COLOR,
                        doc="ambient light intensity `Ia` (linear RGB)")
    seed: int = key(0, check=count(0, 2 ** 63 - 1),
                    doc="seed of the random generator; the same seed gives the same image")
    weight_cutoff: float = key(1.0 / 256.0, check=FRACTION, doc=(
        "a reflection or transmission ray whose accumulated weight is below this "
        "is not traced; 0 traces every ray up to `max_depth`"))
    dtype: str = key("float64", check=Choice(("float64", "float32")),
                     doc="floating-point type of the whole render")
    adaptive_threshold: float = key(0.1, check=Number(lo=0, lo_open=True, finite=(1e-9, 1e6)), doc=(
        "adaptive: a square is subdivided where one of its five samples "
        "(corners and centre) differs from their mean by more than this "
        "in a channel (linear RGB)"))
    adaptive_min_level: int = key(0, check=count(0, 8),
                                  doc="adaptive: every pixel is subdivided at least this many times")
    adaptive_max_level: int = key(2, check=count(0, 8), doc=(
        "adaptive: no cell is subdivided more than this many times; at least `adaptive_min_level`"))
    adaptive_jitter: bool = key(False, check=BOOLEAN,
                                doc="adaptive: jitter the sample positions within their cells")
    importance: bool = key(True, check=BOOLEAN, doc=(
        "sample area lights and glossy lobes by importance, in blocks of equal "
        "weight (see below); `false`: uniformly, for comparison"))

    def checked(self, path: str, table: Mapping) -> RenderSettings:
        """The settings must agree: ``spp`` with the sampler (each sampler says), the levels."""
        problem = PIXEL_SAMPLERS[self.sampler].spp_problem(self.spp)
        if problem:
            raise Invalid(join(path, "spp"), problem)
        if self.adaptive_min_level > self.adaptive_max_level:
            raise Invalid(join(path, "adaptive_min_level"),
                          f"must be <= adaptive_max_level ({self.adaptive_max_level}), "
                          f"got {self.adaptive_min_level}")
        return self


@dataclass(frozen=True)
class Camera(Record):
    """The ``[camera]`` table."""

    type: str = key("perspective", check=Choice(("perspective", "orthographic")), doc=(
        "projection: perspective (rays from `position`) or orthographic (parallel rays)"))
    position: Vec3 = key((0.0, 1.0, 5.0), check=VECTOR, unit=WORLD,
                         doc="eye point (perspective), centre of the view (orthographic)")
    look_at: Vec3 = key((0.0, 1.0, 0.0), check=VECTOR, unit=WORLD,
                        doc="the point the camera looks at; must differ from `position`")
    up: Vec3 = key((0.0, 1.0, 0.0), check=DIRECTION,
                   doc="the image's up direction; must not be parallel to `look_at - position`")
    fov: float = key(45.0, check=Number(lo=0, hi=180, lo_open=True, hi_open=True,
                                        finite=(1e-3, 179.999)),
                     doc="perspective: vertical field of view", unit="degrees")
    view_height: float = key(4.0, check=LENGTH, unit=WORLD,
                             doc="orthographic: height of the view")
    aperture: float = key(0.0, check=Number(lo=0, finite=(0, COORDINATE)), unit=WORLD,
                          doc="lens radius; > 0 gives depth of field")
    focus_distance: float = key(5.0, check=LENGTH, unit=WORLD,
                                doc="distance from `position` to the plane in focus")
    shutter: tuple[float, float] = key(
        (0.0, 0.0), check=Array(("open", "close"), Number(finite=(-1e3, 1e3)), ordered=True),
        doc="open and close times; motion blur when close > open and an object moves",
        unit="units of time")

    def checked(self, path: str, table: Mapping) -> Camera:
        """The view direction must be defined and not along ``up``."""
        view = tuple(a - p for a, p in zip(self.look_at, self.position))
        if not any(view):
            raise Invalid(join(path, "look_at"),
                          f"must differ from position, got {show(self.look_at)} for both")
        if parallel(self.up, view):
            raise Invalid(join(path, "up"),
                          f"must not be parallel to the view direction look_at - position = "
                          f"{show(view)}, got {as_given('up', self.up, table)}")
        return self


# --------------------------------------------------------------------------- materials


@dataclass(frozen=True)
class Checker(Record):
    """A second colour in a 3D checkerboard of cubes of edge ``size``."""

    color: Vec3 = key((0.1, 0.1, 0.1), check=COLOR,
                      doc="the second colour of the checkerboard (linear RGB)")
    size: float = key(1.0, check=LENGTH, unit=WORLD, doc="edge of the checkerboard's cubes")


@dataclass(frozen=True)
class Material(Record):
    """A Whitted/Phong material (``[materials.NAME]``); ``name`` is the table's name."""

    name: str = "default"
    color: Vec3 = key((0.8, 0.8, 0.8), check=COLOR, doc="diffuse colour `C` (linear RGB)")
    ambient: float = key(0.1, check=COEFFICIENT, doc="ambient coefficient `ka`")
    diffuse: float = key(0.7, check=COEFFICIENT, doc="diffuse coefficient `kd`")
    specular: float = key(0.2, check=COEFFICIENT, doc="specular coefficient `ks`")
    shininess: float = key(50.0, check=Number(lo=0, finite=(0, 1e6)), doc="Phong exponent `n`")
    reflection: float = key(0.0, check=Number(lo=0, finite=(0, 1)),
                            doc="`kr`, weight of the reflection ray")
    transmission: float = key(0.0, check=Number(lo=0, finite=(0, 1)), doc=(
        "`kt`, weight of the transmission ray; also the material's shadow transmittance"))
    ior: float | str | IorFormula = key(1.0, check=IOR, doc=(
        "index of refraction of the material's inside: a number, a dispersive medium's name "
        "(`rtref optics --media`), or a formula table `{ sellmeier = { B = [...], C = [...] } }` "
        "or `{ cauchy = { A = a, B = b } }` (C, B in square micrometres); see below"))
    fresnel: bool = key(False, check=BOOLEAN,
                        doc="weight `kr` and `kt` by the exact dielectric Fresnel term")
    roughness: float = key(0.0, check=Number(lo=0, finite=(0, 1e3), nonzero_from=1e-6), doc=(
        "> 0: fuzzy (glossy) reflection and transmission: rays drawn in the lobe "
        "`cos^n` around the ideal ray, `n = 2 / roughness^2 - 2` (0 from 1 up); "
        "for small values about the lobe's RMS angle in radians"))
    checker: Checker | None = key(None, check=Table(Checker), doc=(
        "a 3D checkerboard of `color` and a second colour (see below); absent: a plain colour"))


# --------------------------------------------------------------------------- lights
# The keys that several light types share are written once, here.


def _light_position():
    return key((0.0, 10.0, 0.0), check=VECTOR, unit=WORLD,
               doc="the light's position (point), centre (area lights)")


def _light_color():
    return key((1.0, 1.0, 1.0), check=COLOR, doc="colour of the light (linear RGB)")


def _intensity():
    return key(1.0, check=BRIGHTNESS,
               doc="scale of `color`; the light's intensity is `intensity * color`")


def _falloff():
    return key("none", check=Choice(("none", "inverse_square")), doc=(
        "`\"inverse_square\"`: intensity divided by the squared distance (the "
        "lecture's `1/r^2`); `\"none\"`: constant"))


def _emitting_side():
    return key((0.0, -1.0, 0.0), check=DIRECTION, doc="the side that emits")


def _light_radius():
    return key(0.5, check=LENGTH, unit=WORLD, doc="radius of the disk or sphere")


def _samples():
    return key(1, check=count(1, 4096), doc=(
        "shadow rays per shading point towards the area light, to stratified points "
        "on it; with 1, the pixel's samples together cover the light"))


def _height_along_up():
    return key(check=DIRECTION, doc="the direction of the height; made orthogonal to `normal`")


@dataclass(frozen=True)
class PointLight(Record):
    """A point light at ``position``."""

    type: str = field(default="point", init=False)
    position: Vec3 = _light_position()
    color: Vec3 = _light_color()
    intensity: float = _intensity()
    falloff: str = _falloff()


@dataclass(frozen=True)
class DirectionalLight(Record):
    """A light infinitely far away whose rays all travel along ``direction``."""

    type: str = field(default="directional", init=False)
    direction: Vec3 = key((0.0, -1.0, 0.0), check=DIRECTION,
                          doc="the direction the light travels (not towards the light)")
    color: Vec3 = _light_color()
    intensity: float = _intensity()


@dataclass(frozen=True)
class RectLight(Record):
    """A rectangular area light centred at ``position``, facing ``normal``, ``size[1]`` along ``up``."""

    type: str = field(default="rect", init=False)
    position: Vec3 = _light_position()
    color: Vec3 = _light_color()
    intensity: float = _intensity()
    falloff: str = _falloff()
    normal: Vec3 = _emitting_side()
    up: Vec3 = key((0.0, 0.0, 1.0), check=DIRECTION,
                   doc="the direction of the height; made orthogonal to `normal`")
    size: tuple[float, float] = key((1.0, 1.0), check=SIZE, unit=WORLD,
                                    doc="width and height; the height runs along `up`")
    samples: int = _samples()

    def checked(self, path: str, table: Mapping) -> RectLight:
        """``up`` must not be parallel to ``normal``; it is made orthogonal to it."""
        return replace(self, up=orthogonal_up(self.normal, self.up, path, table))


@dataclass(frozen=True)
class DiskLight(Record):
    """A disk-shaped area light centred at ``position``, facing ``normal``."""

    type: str = field(default="disk", init=False)
    position: Vec3 = _light_position()
    color: Vec3 = _light_color()
    intensity: float = _intensity()
    falloff: str = _falloff()
    normal: Vec3 = _emitting_side()
    radius: float = _light_radius()
    samples: int = _samples()


@dataclass(frozen=True)
class SphereLight(Record):
    """A spherical area light centred at ``position``."""

    type: str = field(default="sphere", init=False)
    position: Vec3 = _light_position()
    color: Vec3 = _light_color()
    intensity: float = _intensity()
    falloff: str = _falloff()
    radius: float = _light_radius()
    samples: int = _samples()


LightRecord = PointLight | DirectionalLight | RectLight | DiskLight | SphereLight


# --------------------------------------------------------------------------- objects
# The keys that several object types share are written once, here.


def _center():
    return key(check=VECTOR, unit=WORLD, doc="centre point")


def _normal():
    return key(check=DIRECTION, doc="the surface normal")


def _radius():
    return key(check=LENGTH, unit=WORLD, doc="radius")


def _material():
    return key(check=Name(), doc="the name of a `[materials.NAME]` table")


def _velocity():
    return key((0.0, 0.0, 0.0), check=Array(("x", "y", "z"), Number(finite=(-1e3, 1e3))),
               unit="world units per unit time",
               doc="the object moves during the shutter interval")


@dataclass(frozen=True)
class Sphere(Record):
    """The sphere of centre ``center`` and radius ``radius``."""

    center: Vec3 = _center()
    radius: float = _radius()
    material: str = _material()
    velocity: Vec3 = _velocity()
    type: str = field(default="sphere", init=False)


@dataclass(frozen=True)
class Plane(Record):
    """The infinite plane through ``point`` with normal ``normal``."""

    point: Vec3 = key(check=VECTOR, unit=WORLD, doc="a point on the plane")
    normal: Vec3 = _normal()
    material: str = _material()
    velocity: Vec3 = _velocity()
    type: str = field(default="plane", init=False)


@dataclass(frozen=True)
class Rect(Record):
    """A rectangle centred at ``center``, facing ``normal``, ``size[1]`` tall along ``up``."""

    center: Vec3 = _center()
    normal: Vec3 = _normal()
    up: Vec3 = _height_along_up()
    size: tuple[float, float] = key(check=SIZE, unit=WORLD,
                                    doc="width and height; the height runs along `up`")
    material: str = _material()
    velocity: Vec3 = _velocity()
    type: str = field(default="rect", init=False)

    def checked(self, path: str, table: Mapping) -> Rect:
        """``up`` must not be parallel to ``normal``; it is made orthogonal to it."""
        return replace(self, up=orthogonal_up(self.normal, self.up, path, table))


@dataclass(frozen=True)
class Disk(Record):
    """The disk centred at ``center``, facing ``normal``, of radius ``radius``."""

    center: Vec3 = _center()
    normal: Vec3 = _normal()
    radius: float = _radius()
    material: str = _material()
    velocity: Vec3 = _velocity()
    type: str = field(default="disk", init=False)


class Scale:
    """A number (the same along every axis) or three, ``[sx, sy, sz]``; each > 0."""

    def check(self, value: Any, path: str) -> tuple[float, float, float]:
        if isinstance(value, (list, tuple, np.ndarray)):
            return SCALES.check(value, path)
        x = LENGTH.check(value, path)
        return (x, x, x)

    def describe(self) -> str:
        return f"float or {SCALES.describe()}"


SCALES = Array(("sx", "sy", "sz"), LENGTH)


class OptionalBool:
    """``true``, ``false``, or absent (None: decided by the data)."""

    def check(self, value: Any, path: str) -> bool:
        return BOOLEAN.check(value, path)

    def describe(self) -> str:
        return "boolean (default: true where the file has vertex normals)"


class MeshFile:
    """The path of a mesh file (a non-empty string)."""

    def check(self, value: Any, path: str) -> str:
        if not isinstance(value, str) or not value:
            raise Invalid(path, f"expected the path of a mesh file, {got(value)}")
        return value

    def describe(self) -> str:
        return "path (.obj, .ply, .stl, .off)"


@dataclass(frozen=True)
class MeshObject(Record):
    """A triangle mesh from a file (OBJ, PLY, STL, OFF) or from arrays, scaled, rotated, then moved to ``position``.

    A point ``v`` of the file is at ``position + R_z R_y R_x (s * v)`` in the scene, ``R_a``
    the rotations by ``rotate`` degrees about the axes. The geometry is read and checked
    when the scene is loaded (:mod:`rtref.scene.meshes`) and kept in ``data``.
    """

    material: str = _material()
    file: str | None = key(None, check=MeshFile(), doc=(
        "the mesh file, relative to the scene file; faces of more than three vertices are "
        "triangulated, triangles of zero area dropped (counted in the render's stats)"))
    vertices: Any = key(None, check=Rows(3), compare=False, doc=(
        "instead of `file`, in a scene given as a dict: the vertices, (V, 3)"))
    faces: Any = key(None, check=Rows(3, integer=True), compare=False, doc=(
        "with `vertices`: the triangles as indices into them, (F, 3), counter-clockwise seen from outside"))
    position: Vec3 = key((0.0, 0.0, 0.0), check=VECTOR, unit=WORLD,
                         doc="translation, applied after the scale and the rotation")
    scale: Vec3 = key((1.0, 1.0, 1.0), check=Scale(), doc="a number or [sx, sy, sz]")
    rotate: Vec3 = key((0.0, 0.0, 0.0), check=Array(("x", "y", "z"), Number(finite=(-1e4, 1e4))),
                       unit="degrees", doc="rotations about x, then y, then z")
    smooth: bool | None = key(None, check=OptionalBool(), doc=(
        "interpolate vertex normals (those of the file, else area-weighted ones); "
        "default: true where the file has vertex normals"))
    velocity: Vec3 = _velocity()
    type: str = field(default="mesh", init=False)
    data: MeshData | None = field(default=None, compare=False, repr=False)

    def checked(self, path: str, table: Mapping) -> MeshObject:
        """Exactly one of ``file`` and ``vertices`` with ``faces``."""
        if (self.file is None) == (self.vertices is None):
            raise Invalid(path, "expected either 'file' or 'vertices' with 'faces', "
                                f"got {'both' if self.file is not None else 'neither'}")
        if (self.vertices is None) != (self.faces is None):
            missing = "faces" if self.faces is None else "vertices"
            raise Invalid(path, f"missing required key {missing!r} ('vertices' and 'faces' go together)")
        if self.vertices is not None:
            return replace(self, data=mesh_from_arrays(self.vertices, self.faces, path))
        return self

    def resolved(self, path: str, base: str | None) -> MeshObject:
        """The mesh file read, relative to ``base`` (see :func:`rtref.scene.meshes.read_mesh_file`).

        ``file`` becomes the path it was read from, so that the scene written back
        (:func:`rtref.scene.dump.scene_to_dict`) loads from anywhere.
        """
        if self.data is not None:
            return self
        data = read_mesh_file(self.file, base, join(path, "file"))
        return replace(self, file=data.origin, data=data)


Shape = Sphere | Plane | Rect | Disk | MeshObject


# --------------------------------------------------------------------------- typed sections


@dataclass(frozen=True)
class TypedSection:
    """An array of tables whose ``type`` key chooses the record class (lights, objects).

    Attributes
    ----------
    noun : str
        One item, in messages ("light").
    doc : str
        The meaning of the ``type`` key.
    default : str or None
        The type of a table without a ``type`` key (None: the key is required).
    """

    noun: str
    doc: str
    default: str | None


_SECTIONS = {
    "lights": TypedSection("light", "kind of light", "point"),
    "objects": TypedSection("object", "kind of shape", None),
}


def typed_section(kind: str) -> TypedSection:
    """What the ``type`` key of ``kind`` ("lights" or "objects") means."""
    return _SECTIONS[kind]


# --------------------------------------------------------------------------- the scene


@dataclass(frozen=True)
class Scene:
    """A whole validated scene. ``source`` is the file it came from, if any."""

    render: RenderSettings = field(default_factory=RenderSettings)
    camera: Camera = field(default_factory=Camera)
    materials: dict[str, Material] = field(default_factory=dict)
    lights: tuple[LightRecord, ...] = ()
    objects: tuple[Shape, ...] = ()
    source: str | None = None
