"""Scene files: TOML files or dicts, validated into a :class:`rtref.scene.Scene`.

The scene format is documented key by key in ``docs/scene_format.md``.
:func:`load_scene` checks every key of the input against the schema below and
builds the frozen dataclasses of :mod:`rtref.scene`; :func:`scene_to_dict`
turns a scene back into a plain dict that :func:`load_scene` accepts, and
:func:`with_overrides` replaces render settings (the ``render()`` arguments
and the command-line flags).

The schema is data: each section maps a key to a *kind* (``_Number``,
``_Array``, ``_Choice``, ...) that checks and converts one value. Defaults are
never written here: a key that is not given keeps the default of its
dataclass field. Lights and objects have a ``type``, and each type takes only
the keys listed for it in ``LIGHT_TYPE_KEYS`` and ``OBJECT_TYPE_KEYS``.

Every problem raises :class:`rtref.errors.SceneError` with a one-line message
``FILE: KEY.PATH: what was expected, got what was given``, for example
``scenes/x.toml: objects[2].radius: must be > 0, got -1.0``.
"""

from __future__ import annotations

import dataclasses
import datetime
import difflib
import math
import numbers
import os
import re
import tomllib
from collections.abc import Mapping
from typing import Any

import numpy as np

from rtref.errors import SceneError
from rtref.scene import (
    Camera, Checker, Disk, Light, Material, Plane, Rect, RenderSettings, Scene, Sphere,
)

__all__ = ["load_scene", "scene_to_dict", "with_overrides"]

# A vector whose length is within this of 1 counts as unit length, and an ``up``
# whose cosine with ``normal`` is within this of 0 counts as orthogonal: such
# vectors are kept bit for bit, so that loading a saved scene gives it back exactly.
_EXACT = 1e-15
# Directions whose angle's sine is below this count as parallel.
_PARALLEL = 1e-6


# --------------------------------------------------------------------------- messages


class _Invalid(Exception):
    """A problem with the value at ``path``; the public functions add the file name."""

    def __init__(self, path: str, reason: str):
        super().__init__(f"{path}: {reason}")
        self.path = path
        self.reason = reason


_TYPE_WORDS = (
    ((bool, np.bool_), "a boolean"),
    (str, "a string"),
    (numbers.Integral, "an integer"),
    (numbers.Real, "a float"),
    (Mapping, "a table"),
    ((list, tuple, np.ndarray), "an array"),
    ((datetime.date, datetime.time), "a date or time"),
)


def _what(value: Any) -> str:
    """The kind of ``value`` in the words of the scene format ("a string")."""
    for types, word in _TYPE_WORDS:
        if isinstance(value, types):
            return word
    return f"a {type(value).__name__}"


def _show(value: Any, limit: int = 60) -> str:
    """``value`` on one line, as a scene file spells it, cut to ``limit`` characters."""
    if isinstance(value, (bool, np.bool_)):
        text = "true" if value else "false"
    elif isinstance(value, numbers.Integral):
        text = str(int(value))
    elif isinstance(value, numbers.Real):
        text = repr(float(value))
    elif isinstance(value, (list, tuple, np.ndarray)):
        text = "[" + ", ".join(_show(item, limit) for item in value) + "]"
    else:
        text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _got(value: Any) -> str:
    """``"got VALUE (KIND)"``, for messages about a value of the wrong type."""
    return f"got {_show(value)} ({_what(value)})"


def _quoted(words) -> str:
    """``'a', 'b', 'c'``."""
    return ", ".join(repr(str(word)) for word in words)


def _and(words) -> str:
    """``a, b and c``."""
    words = [str(word) for word in words]
    return words[0] if len(words) == 1 else ", ".join(words[:-1]) + " and " + words[-1]


def _did_you_mean(word: Any, choices) -> str:
    """``" (did you mean 'x'?)"`` for the closest of ``choices``, or ``""``."""
    close = difflib.get_close_matches(str(word), [str(c) for c in choices], n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _join(path: str, key: str) -> str:
    """The key path ``path.key`` (just ``key`` at the top level)."""
    return f"{path}.{key}" if path else key


def _key(name: str) -> str:
    """``name`` as a TOML key: bare if it can be, else a quoted string."""
    return name if re.fullmatch(r"[A-Za-z0-9_-]+", name) else '"' + name.replace('"', '\\"') + '"'


def _error(origin: str, problem: _Invalid) -> SceneError:
    """The public one-line error: ``ORIGIN: PATH: REASON``."""
    where = f"{problem.path}: " if problem.path else ""
    return SceneError(f"{origin}: {where}{problem.reason}")


# --------------------------------------------------------------------------- value kinds


def _as_float(value: Any, path: str) -> float:
    """A finite float from an int or float (a boolean is not a number)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise _Invalid(path, f"expected a number, {_got(value)}")
    try:
        x = float(value)
    except OverflowError:
        x = math.inf
    if not math.isfinite(x):
        raise _Invalid(path, f"must be finite, got {_show(x)}")
    return x


def _as_int(value: Any, path: str) -> int:
    """An int (a float, even 3.0, or a boolean is not accepted)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise _Invalid(path, f"expected an integer, {_got(value)}")
    return int(value)


@dataclasses.dataclass(frozen=True)
class _Number:
    """A finite number in a range; ``lo`` and ``hi`` are excluded when ``*_open``."""

    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    integer: bool = False

    def check(self, value: Any, path: str) -> float | int:
        x = _as_int(value, path) if self.integer else _as_float(value, path)
        if not self.contains(x):
            raise _Invalid(path, f"must be {self.bounds()}, got {_show(x)}")
        return x

    def contains(self, x: float) -> bool:
        above = self.lo is None or (x > self.lo if self.lo_open else x >= self.lo)
        below = self.hi is None or (x < self.hi if self.hi_open else x <= self.hi)
        return above and below

    def bounds(self) -> str:
        """The range in words: ``"> 0"``, ``"in [0, 1]"``, or ``""`` for any value."""
        if self.hi is None:
            return "" if self.lo is None else f"{'>' if self.lo_open else '>='} {self.lo:g}"
        left, right = "(" if self.lo_open else "[", ")" if self.hi_open else "]"
        return f"in {left}{self.lo:g}, {self.hi:g}{right}"

    def describe(self) -> str:
        return " ".join(filter(None, ["integer" if self.integer else "float", self.bounds()]))


@dataclasses.dataclass(frozen=True)
class _Array:
    """A fixed number of finite numbers, named ``names`` (``("x", "y", "z")``).

    ``element`` checks each item; ``unit`` normalizes the vector (the zero vector is
    an error); ``ordered`` requires each item to be >= the one before.
    """

    names: tuple[str, ...]
    element: _Number = _Number()
    unit: bool = False
    ordered: bool = False

    def check(self, value: Any, path: str) -> tuple[float, ...]:
        items = value.tolist() if isinstance(value, np.ndarray) else value
        expected = f"expected {len(self.names)} numbers {self.spelling()}"
        if not isinstance(items, (list, tuple)):
            raise _Invalid(path, f"{expected}, {_got(value)}")
        if len(items) != len(self.names):
            raise _Invalid(path, f"{expected}, got {_show(items)} (length {len(items)})")
        v = tuple(self.element.check(item, f"{path}[{i}]") for i, item in enumerate(items))
        if self.ordered and any(b < a for a, b in zip(v, v[1:])):
            first, second = self.names[:2]
            raise _Invalid(path, f"{second} must be >= {first}, got {_show(v)}")
        if self.unit:
            u = _unit(v)
            if u is None:
                raise _Invalid(path, f"must be non-zero, got {_show(v)}")
            v = u
        return v

    def spelling(self) -> str:
        return "[" + ", ".join(self.names) + "]"

    def describe(self) -> str:
        bounds = self.element.bounds()
        return "".join([
            self.spelling(),
            f", each {bounds}" if bounds else "",
            ", non-zero (normalized)" if self.unit else "",
            f", {self.names[1]} >= {self.names[0]}" if self.ordered else "",
        ])


@dataclasses.dataclass(frozen=True)
class _Bool:
    """``true`` or ``false``."""

    def check(self, value: Any, path: str) -> bool:
        if not isinstance(value, (bool, np.bool_)):
            raise _Invalid(path, f"expected true or false, {_got(value)}")
        return bool(value)

    def describe(self) -> str:
        return "boolean"


@dataclasses.dataclass(frozen=True)
class _Choice:
    """One of a fixed set of strings."""

    options: tuple[str, ...]

    def check(self, value: Any, path: str) -> str:
        if isinstance(value, str) and value in self.options:
            return value
        expected = f"expected one of {_quoted(self.options)}"
        if not isinstance(value, str):
            raise _Invalid(path, f"{expected}, {_got(value)}")
        raise _Invalid(path, f"{expected}, got {value!r}{_did_you_mean(value, self.options)}")

    def describe(self) -> str:
        return " | ".join(f'"{option}"' for option in self.options)


@dataclasses.dataclass(frozen=True)
class _Name:
    """A non-empty string naming something defined elsewhere (a material)."""

    def check(self, value: Any, path: str) -> str:
        if not isinstance(value, str) or not value:
            raise _Invalid(path, f"expected a material name, {_got(value)}")
        return value

    def describe(self) -> str:
        return "material name"


@dataclasses.dataclass(frozen=True)
class _Table:
    """An inline table checked against ``keys`` and built into ``cls``."""

    keys: Mapping[str, Any]
    cls: type

    def check(self, value: Any, path: str) -> Any:
        return self.cls(**_read_table(value, self.keys, path, self.cls))

    def describe(self) -> str:
        return "table {" + ", ".join(self.keys) + "}"


# --------------------------------------------------------------------------- the schema

NON_NEGATIVE = _Number(lo=0)
POSITIVE = _Number(lo=0, lo_open=True)
FRACTION = _Number(lo=0, hi=1)
COUNT = _Number(lo=0, integer=True)
POSITIVE_COUNT = _Number(lo=1, integer=True)
BOOLEAN = _Bool()
VECTOR = _Array(("x", "y", "z"))
DIRECTION = _Array(("x", "y", "z"), unit=True)
COLOR = _Array(("r", "g", "b"), NON_NEGATIVE)
SIZE = _Array(("w", "h"), POSITIVE)
INTERVAL = _Array(("open", "close"), ordered=True)

TOP_KEYS = ("render", "camera", "materials", "lights", "objects")

RENDER_KEYS = {
    "width": POSITIVE_COUNT,
    "height": POSITIVE_COUNT,
    "spp": POSITIVE_COUNT,
    "sampler": _Choice(("center", "regular", "random", "jittered", "adaptive")),
    "max_depth": COUNT,
    "background": COLOR,
    "ambient": COLOR,
    "seed": COUNT,
    "weight_cutoff": FRACTION,
    "dtype": _Choice(("float64", "float32")),
    "adaptive_threshold": POSITIVE,
    "adaptive_min_level": COUNT,
    "adaptive_max_level": COUNT,
    "adaptive_jitter": BOOLEAN,
    "importance": BOOLEAN,
}

CAMERA_KEYS = {
    "type": _Choice(("perspective", "orthographic")),
    "position": VECTOR,
    "look_at": VECTOR,
    "up": DIRECTION,
    "fov": _Number(lo=0, hi=180, lo_open=True, hi_open=True),
    "view_height": POSITIVE,
    "aperture": NON_NEGATIVE,
    "focus_distance": POSITIVE,
    "shutter": INTERVAL,
}

CHECKER_KEYS = {"color": COLOR, "size": POSITIVE}

MATERIAL_KEYS = {
    "color": COLOR,
    "ambient": NON_NEGATIVE,
    "diffuse": NON_NEGATIVE,
    "specular": NON_NEGATIVE,
    "shininess": NON_NEGATIVE,
    "reflection": NON_NEGATIVE,
    "transmission": NON_NEGATIVE,
    "ior": POSITIVE,
    "fresnel": BOOLEAN,
    "roughness": NON_NEGATIVE,
    "checker": _Table(CHECKER_KEYS, Checker),
}

_LIGHT_COMMON = ("type", "color", "intensity")
LIGHT_TYPE_KEYS = {
    light_type: _LIGHT_COMMON + extra
    for light_type, extra in {
        "point": ("position", "falloff"),
        "directional": ("direction",),
        "rect": ("position", "falloff", "normal", "up", "size", "samples"),
        "disk": ("position", "falloff", "normal", "radius", "samples"),
        "sphere": ("position", "falloff", "radius", "samples"),
    }.items()
}

LIGHT_KEYS = {
    "type": _Choice(tuple(LIGHT_TYPE_KEYS)),
    "position": VECTOR,
    "direction": DIRECTION,
    "color": COLOR,
    "intensity": NON_NEGATIVE,
    "falloff": _Choice(("none", "inverse_square")),
    "size": SIZE,
    "normal": DIRECTION,
    "up": DIRECTION,
    "radius": POSITIVE,
    "samples": POSITIVE_COUNT,
}

OBJECT_TYPES = {"sphere": Sphere, "plane": Plane, "rect": Rect, "disk": Disk}
OBJECT_TYPE_KEYS = {
    object_type: ("type",) + tuple(f.name for f in dataclasses.fields(cls) if f.init)
    for object_type, cls in OBJECT_TYPES.items()
}

OBJECT_KEYS = {
    "type": _Choice(tuple(OBJECT_TYPES)),
    "center": VECTOR,
    "point": VECTOR,
    "normal": DIRECTION,
    "up": DIRECTION,
    "radius": POSITIVE,
    "size": SIZE,
    "material": _Name(),
    "velocity": VECTOR,
}


# --------------------------------------------------------------------------- tables


def _expect_table(value: Any, path: str, spelling: str = "a table") -> Mapping:
    if not isinstance(value, Mapping):
        raise _Invalid(path, f"expected {spelling}, {_got(value)}")
    return value


def _expect_array(value: Any, path: str) -> list[tuple[Any, str]]:
    """The items of an array of tables with their key paths ``path[i]``."""
    expected = f"expected an array of tables ([[{path}]])"
    if isinstance(value, Mapping):
        raise _Invalid(path, f"{expected}, got a table (write [[{path}]], not [{path}])")
    if not isinstance(value, (list, tuple)):
        raise _Invalid(path, f"{expected}, {_got(value)}")
    return [(item, f"{path}[{i}]") for i, item in enumerate(value)]


def _required(cls: type) -> list[str]:
    """The fields of dataclass ``cls`` that have no default."""
    return [
        f.name for f in dataclasses.fields(cls)
        if f.init and f.default is dataclasses.MISSING
        and f.default_factory is dataclasses.MISSING
    ]


def _unknown_key(key: Any, allowed, typed: tuple | None) -> str:
    """Why ``key`` is not allowed here, with the nearest allowed key.

    ``typed`` is ``(type, noun, keys_by_type)`` for the tables that have a type,
    so that a key of another type is named as such.
    """
    if typed is not None:
        this_type, noun, keys_by_type = typed
        takers = [t for t, keys in keys_by_type.items() if key in keys]
        if takers:
            return (f"key {key!r} does not apply to a {this_type} {noun} "
                    f"(only {_and(takers)} {noun}s take it)")
    suggestion = _did_you_mean(key, allowed)
    return f"unknown key {key!r}" + (suggestion or f" (expected one of {_quoted(allowed)})")


def _read_table(raw: Any, keys: Mapping[str, Any], path: str, cls: type, *,
                allowed=None, typed: tuple | None = None) -> dict[str, Any]:
    """Check one table and return its values, converted, by key.

    Parameters
    ----------
    raw : Any
        The table as read (a mapping, or anything else, which is an error).
    keys : mapping of str to kind
        The kind of each key.
    path : str
        The key path of the table, for messages.
    cls : type
        The dataclass the table becomes; its fields without a default are required.
    allowed : collection of str, optional
        The keys allowed here (default: all of ``keys``).
    typed : tuple, optional
        ``(type, noun, keys_by_type)`` for messages about keys of another type.

    Returns
    -------
    dict
        Only the keys given; the dataclass supplies the defaults of the others.
    """
    table = _expect_table(raw, path)
    allowed = keys if allowed is None else allowed
    for key in table:
        if key not in allowed:
            raise _Invalid(path, _unknown_key(key, allowed, typed))
    for key in _required(cls):
        if key not in table:
            raise _Invalid(path, f"missing required key {key!r}")
    return {key: keys[key].check(value, _join(path, key)) for key, value in table.items()}


def _type_of(table: Mapping, path: str, choice: _Choice, default: str | None = None) -> str:
    """The checked ``type`` key of a light or object table."""
    if "type" in table:
        return choice.check(table["type"], _join(path, "type"))
    if default is None:
        raise _Invalid(path, f"missing required key 'type' (one of {_quoted(choice.options)})")
    return default


def _field_default(cls: type, name: str) -> Any:
    return next(f.default for f in dataclasses.fields(cls) if f.name == name)


# --------------------------------------------------------------------------- geometry


def _dot(a, b) -> float:
    return sum(x * y for x, y in zip(a, b))


def _unit(v: tuple[float, ...]) -> tuple[float, ...] | None:
    """``v / |v|`` (``v`` itself if already of unit length), or None for the zero vector."""
    if abs(math.hypot(*v) - 1.0) <= _EXACT:
        return v
    scale = max(abs(c) for c in v)            # scaling first avoids overflow and underflow
    if scale == 0.0:
        return None
    w = [c / scale for c in v]
    length = math.hypot(*w)
    return tuple(c / length for c in w)


def _parallel(a, b) -> bool:
    """Whether non-zero vectors ``a`` and ``b`` are parallel (or antiparallel)."""
    ua, ub = _unit(tuple(a)), _unit(tuple(b))
    cross = (ua[1] * ub[2] - ua[2] * ub[1], ua[2] * ub[0] - ua[0] * ub[2],
             ua[0] * ub[1] - ua[1] * ub[0])
    return math.hypot(*cross) <= _PARALLEL


def _as_given(key: str, value: Any, table: Mapping) -> str:
    """``value`` as the table gave it, or noted as the default if it did not."""
    return _show(table[key]) if key in table else f"{_show(value)} (the default)"


def _orthogonal_up(normal, up, path: str, table: Mapping) -> tuple[float, ...]:
    """``up`` made orthogonal to the unit ``normal`` and normalized.

    Gram-Schmidt, done twice: for an ``up`` nearly along ``normal`` one pass leaves
    a residual cosine of about ``eps / sin(angle)``, the second brings it to ``eps``.
    """
    if _parallel(up, normal):
        raise _Invalid(_join(path, "up"), f"must not be parallel to normal {_show(normal)}, "
                                          f"got {_as_given('up', up, table)}")
    for _ in range(2):
        along = _dot(up, normal)
        if abs(along) <= _EXACT:
            break
        up = _unit(tuple(u - along * n for u, n in zip(up, normal)))
    return up


# --------------------------------------------------------------------------- sections


def _build_render(raw: Any, path: str) -> RenderSettings:
    """The ``[render]`` table; the sampler's settings must agree."""
    settings = RenderSettings(**_read_table(raw, RENDER_KEYS, path, RenderSettings))
    if settings.sampler == "center" and settings.spp != 1:
        raise _Invalid(_join(path, "spp"),
                       f"must be 1 with sampler 'center' (one ray through each pixel centre), "
                       f"got {settings.spp} (set sampler to 'regular', 'random' or 'jittered')")
    n = math.isqrt(settings.spp)
    if settings.sampler == "regular" and n * n != settings.spp:
        raise _Invalid(_join(path, "spp"),
                       f"must be a square number (an n x n grid) with sampler 'regular', "
                       f"got {settings.spp} (try {n * n} or {(n + 1) ** 2})")
    if settings.adaptive_min_level > settings.adaptive_max_level:
        raise _Invalid(_join(path, "adaptive_min_level"),
                       f"must be <= adaptive_max_level ({settings.adaptive_max_level}), "
                       f"got {settings.adaptive_min_level}")
    return settings


def _build_camera(raw: Any, path: str) -> Camera:
    """The ``[camera]`` table; the view direction must be defined and not along ``up``."""
    table = _expect_table(raw, path)
    camera = Camera(**_read_table(table, CAMERA_KEYS, path, Camera))
    view = tuple(a - p for a, p in zip(camera.look_at, camera.position))
    if not any(view):
        raise _Invalid(_join(path, "look_at"),
                       f"must differ from position, got {_show(camera.look_at)} for both")
    if _parallel(camera.up, view):
        raise _Invalid(_join(path, "up"),
                       f"must not be parallel to the view direction look_at - position = "
                       f"{_show(view)}, got {_as_given('up', camera.up, table)}")
    return camera


def _build_materials(raw: Any, path: str) -> dict[str, Material]:
    """The ``[materials.NAME]`` tables, by name, in the order of the file."""
    table = _expect_table(raw, path, "a table of [materials.NAME] tables")
    materials = {}
    for name, entry in table.items():
        entry_path = _join(path, _key(str(name)))
        if not isinstance(name, str) or not name:
            raise _Invalid(entry_path, f"a material name must be a non-empty string, {_got(name)}")
        if not isinstance(entry, Mapping):
            raise _Invalid(entry_path, f"expected a table [materials.{_key(name)}], {_got(entry)}")
        values = _read_table(entry, MATERIAL_KEYS, entry_path, Material)
        materials[name] = Material(name=name, **values)
    return materials


def _build_light(raw: Any, path: str) -> Light:
    """One ``[[lights]]`` table; only the keys of its type are allowed."""
    table = _expect_table(raw, path)
    light_type = _type_of(table, path, LIGHT_KEYS["type"], _field_default(Light, "type"))
    given = _read_table(table, LIGHT_KEYS, path, Light, allowed=LIGHT_TYPE_KEYS[light_type],
                        typed=(light_type, "light", LIGHT_TYPE_KEYS))
    light = Light(**given)
    if light_type == "rect":
        light = dataclasses.replace(light, up=_orthogonal_up(light.normal, light.up, path, table))
    return light


def _check_material(name: str, path: str, materials: Mapping[str, Material]) -> None:
    """An object's material must be defined; the message lists the defined ones."""
    if name in materials:
        return
    if not materials:
        raise _Invalid(path, f"undefined material {name!r} (no materials are defined; "
                             f"add a [materials.{_key(name)}] table)")
    close = difflib.get_close_matches(name, list(materials), n=1)
    hint = f"did you mean {close[0]!r}? " if close else ""
    raise _Invalid(path, f"undefined material {name!r} ({hint}defined: {_quoted(materials)})")


def _build_object(raw: Any, path: str, materials: Mapping[str, Material]):
    """One ``[[objects]]`` table, built into the shape class of its type."""
    table = _expect_table(raw, path)
    object_type = _type_of(table, path, OBJECT_KEYS["type"])
    cls = OBJECT_TYPES[object_type]
    given = _read_table(table, OBJECT_KEYS, path, cls, allowed=OBJECT_TYPE_KEYS[object_type],
                        typed=(object_type, "object", OBJECT_TYPE_KEYS))
    del given["type"]                               # fixed by the class
    _check_material(given["material"], _join(path, "material"), materials)
    shape = cls(**given)
    if object_type == "rect":
        shape = dataclasses.replace(shape, up=_orthogonal_up(shape.normal, shape.up, path, table))
    return shape


def _build_scene(data: Any, source: str | None) -> Scene:
    """The whole scene from the top-level table; every table is optional."""
    top = _expect_table(data, "")
    for key in top:
        if key not in TOP_KEYS:
            raise _Invalid("", _unknown_key(key, TOP_KEYS, None))
    materials = _build_materials(top.get("materials", {}), "materials")
    return Scene(
        render=_build_render(top.get("render", {}), "render"),
        camera=_build_camera(top.get("camera", {}), "camera"),
        materials=materials,
        lights=tuple(_build_light(item, path)
                     for item, path in _expect_array(top.get("lights", []), "lights")),
        objects=tuple(_build_object(item, path, materials)
                      for item, path in _expect_array(top.get("objects", []), "objects")),
        source=source,
    )


# --------------------------------------------------------------------------- public API


def _read_toml(path: str | os.PathLike, origin: str) -> dict:
    """The parsed TOML file; read and syntax errors become one-line SceneErrors."""
    try:
        with open(path, "rb") as file:
            return tomllib.load(file)
    except OSError as err:
        raise SceneError(f"{origin}: cannot read the scene file: {err.strerror}") from err
    except tomllib.TOMLDecodeError as err:
        raise SceneError(f"{origin}: invalid TOML: {err}") from err
    except UnicodeDecodeError as err:
        raise SceneError(f"{origin}: invalid TOML: not UTF-8 text (byte {err.start})") from err


def load_scene(path_or_dict: str | os.PathLike | Mapping, *, name: str | None = None) -> Scene:
    """Read and validate a scene.

    Parameters
    ----------
    path_or_dict : str, os.PathLike or mapping
        A TOML scene file, or a dict of the same shape (``docs/scene_format.md``).
        Every table is optional; a key that is not given takes the default of
        its field in :mod:`rtref.scene`.
    name : str, optional
        The name that messages give the scene (default: the file's path, or
        ``"<scene>"`` for a dict). It is also the scene's ``source``.

    Returns
    -------
    Scene
        Direction vectors normalized; a rectangle's ``up`` made orthogonal to
        its ``normal``.

    Raises
    ------
    SceneError
        One line, ``FILE: KEY.PATH: what was expected, got what was given``:
        unknown keys (with the nearest valid key), wrong types, values out of
        range, undefined materials, TOML syntax errors (with line and column),
        a file that cannot be read.

    Examples
    --------
    >>> scene = load_scene({"objects": [{"type": "sphere", "center": [0, 1, 0],
    ...                                  "radius": 1, "material": "m"}],
    ...                     "materials": {"m": {"color": [1, 0, 0]}}})
    >>> scene.objects[0].radius, scene.render.width
    (1.0, 320)
    >>> load_scene({"camera": {"fvo": 30}}, name="x.toml")
    Traceback (most recent call last):
    ...
    rtref.errors.SceneError: x.toml: camera: unknown key 'fvo' (did you mean 'fov'?)
    """
    if isinstance(path_or_dict, Mapping):
        origin, source, data = name or "<scene>", name, path_or_dict
    elif isinstance(path_or_dict, (str, os.PathLike)):
        source = os.fspath(path_or_dict)
        origin = name or source
        data = _read_toml(path_or_dict, origin)
    else:
        raise SceneError(f"{name or '<scene>'}: expected a TOML file path or a dict, "
                         f"{_got(path_or_dict)}")
    try:
        return _build_scene(data, name or source)
    except _Invalid as problem:
        raise _error(origin, problem) from None


def _plain(value: Any) -> Any:
    """Tuples as lists and dataclasses as dicts, recursively; None values dropped."""
    if dataclasses.is_dataclass(value):
        return _fields_dict(value)
    if isinstance(value, (tuple, list)):
        return [_plain(item) for item in value]
    return value


def _fields_dict(obj: Any, keys=None) -> dict[str, Any]:
    """The init fields of dataclass ``obj`` (those in ``keys``, if given) as plain values."""
    return {
        f.name: _plain(getattr(obj, f.name)) for f in dataclasses.fields(obj)
        if f.init and getattr(obj, f.name) is not None and (keys is None or f.name in keys)
    }


def scene_to_dict(scene: Scene) -> dict[str, Any]:
    """The scene as a plain dict, every key explicit, that :func:`load_scene` accepts.

    Lists, dicts, strings, numbers and booleans only, so that it can be written as
    JSON (a cache key) or TOML. ``load_scene(scene_to_dict(s), name=s.source) == s``.

    Parameters
    ----------
    scene : Scene

    Returns
    -------
    dict
        With the tables ``render``, ``camera``, ``materials``, ``lights`` and
        ``objects``; lights carry only the keys of their type.
    """
    return {
        "render": _fields_dict(scene.render),
        "camera": _fields_dict(scene.camera),
        "materials": {name: _fields_dict(material, MATERIAL_KEYS)
                      for name, material in scene.materials.items()},
        "lights": [_fields_dict(light, LIGHT_TYPE_KEYS[light.type]) for light in scene.lights],
        "objects": [{"type": shape.type} | _fields_dict(shape) for shape in scene.objects],
    }


def _dtype_name(value: Any) -> Any:
    """``"float32"`` for ``np.float32`` or ``np.dtype("float32")``; other values unchanged."""
    if isinstance(value, str):
        return value
    try:
        return np.dtype(value).name
    except TypeError:
        return value


def with_overrides(scene: Scene, *, origin: str = "arguments", **settings: Any) -> Scene:
    """The scene with some render settings replaced, checked like the ``[render]`` table.

    Parameters
    ----------
    scene : Scene
    origin : str
        Where the settings come from, the first part of error messages
        (``"arguments"``; the command line passes its own name).
    **settings
        ``[render]`` keys (``width=640``, ``spp=4``, ...). None means "keep the
        scene's own setting". ``dtype`` also accepts NumPy dtypes (``np.float32``).

    Returns
    -------
    Scene
        ``scene`` itself when nothing changes.

    Raises
    ------
    SceneError
        For an unknown setting or an invalid value, e.g. ``arguments: spp: must
        be a square number (an n x n grid) with sampler 'regular', got 3 (try 1 or 4)``.
    """
    given = {key: value for key, value in settings.items() if value is not None}
    if not given:
        return scene
    if "dtype" in given:
        given["dtype"] = _dtype_name(given["dtype"])
    merged = _fields_dict(scene.render) | given
    try:
        render = _build_render(merged, "")
    except _Invalid as problem:
        raise _error(origin, problem) from None
    return dataclasses.replace(scene, render=render)
