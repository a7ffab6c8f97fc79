"""The value checkers of the scene format, and the reading of one table into a record.

Each key of the scene format is a field of a record (:class:`rtref.base.record.Record`, made
with :func:`rtref.base.record.key`) whose metadata holds a :class:`Key`: its meaning, its
unit, and its *check*, one of the value
kinds below (:class:`Number`, :class:`Array`, :class:`Choice`, ...) that checks one
value and converts it. :func:`read_record` checks a whole table against the keys of a
record class; the loader, the writer and the generated documentation all read the same
metadata (:func:`keys_of`).

A problem raises :class:`Invalid` with the key path; the public functions turn it into
a one-line :class:`rtref.scene.errors.SceneError` that starts with the file name.

Ranges that keep a render finite
--------------------------------
Besides the range that a key's meaning asks for (a radius is > 0, ``kr`` is in
[0, 1]), every number has a *finite range*, :attr:`Number.finite`: the values for which
no product in the tracer overflows, even in float32 (largest value about 3.4e38). The
products with the most factors are these:

- positions: coordinates up to ``COORDINATE = 1e6``, moved by a velocity of up to
  ``1e3`` a unit of time for shutter times up to ``1e3``, stay below ``2e6``; the ray-sphere
  and ray-plane products square them (``4e12``), the intersection offsets scale with them;
- radiance: colours and intensities up to ``BRIGHT = 1e6``, ambient, diffuse and specular
  coefficients up to ``1e3``: one light's Phong term is at most ``1e3 * 1e6 * 1e6 = 1e15``;
  an area light divides its intensity by its area, at least ``1e-12`` (sizes and radii from
  ``SMALL = 1e-6`` on), so ``L_e <= 1e24``;
- recursion: ``kr`` and ``kt`` in [0, 1], so the weights of the rays of one level of the
  ray tree add up to at most ``2^depth``, and ``max_depth <= 64``; only a full binary
  tree reaches that bound, and no render traces one beyond about 30 levels
  (``2^30 * 1e24 < 1e34``).
"""

from __future__ import annotations

import dataclasses
import datetime
import difflib
import math
import numbers
import re
from collections.abc import Mapping
from typing import Any

import numpy as np

# A vector whose length is within this of 1 counts as unit length, and an ``up``
# whose cosine with ``normal`` is within this of 0 counts as orthogonal: such
# vectors are kept bit for bit, so that loading a saved scene gives it back exactly.
_EXACT = 1e-15
# Directions whose angle's sine is below this count as parallel.
_PARALLEL = 1e-6

COORDINATE = 1e6   # the largest coordinate of a point, in world units
BRIGHT = 1e6       # the largest colour channel or light intensity
SMALL = 1e-6       # the smallest size or radius, in world units


class Invalid(Exception):
    """A problem with the value at ``path``; the public functions add the file name."""

    def __init__(self, path: str, reason: str):
        super().__init__(f"{path}: {reason}")
        self.path = path
        self.reason = reason


# --------------------------------------------------------------------------- messages

_TYPE_WORDS = (
    ((bool, np.bool_), "a boolean"),
    (str, "a string"),
    (numbers.Integral, "an integer"),
    (numbers.Real, "a float"),
    (Mapping, "a table"),
    ((list, tuple, np.ndarray), "an array"),
    ((datetime.date, datetime.time), "a date or time"),
)


def what(value: Any) -> str:
    """The kind of ``value`` in the words of the scene format ("a string")."""
    for types, word in _TYPE_WORDS:
        if isinstance(value, types):
            return word
    return f"a {type(value).__name__}"


def show(value: Any, limit: int = 60) -> str:
    """``value`` on one line, as a scene file spells it, cut to ``limit`` characters."""
    if isinstance(value, (bool, np.bool_)):
        text = "true" if value else "false"
    elif isinstance(value, numbers.Integral):
        text = str(int(value))
    elif isinstance(value, numbers.Real):
        text = repr(float(value))
    elif isinstance(value, (list, tuple, np.ndarray)):
        text = "[" + ", ".join(show(item, limit) for item in value) + "]"
    else:
        text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def got(value: Any) -> str:
    """``"got VALUE (KIND)"``, for messages about a value of the wrong type."""
    return f"got {show(value)} ({what(value)})"


def quoted(words) -> str:
    """``'a', 'b', 'c'``."""
    return ", ".join(repr(str(word)) for word in words)


def and_list(words) -> str:
    """``a, b and c``."""
    words = [str(word) for word in words]
    return words[0] if len(words) == 1 else ", ".join(words[:-1]) + " and " + words[-1]


def did_you_mean(word: Any, choices) -> str:
    """``" (did you mean 'x'?)"`` for the closest of ``choices``, or ``""``."""
    close = difflib.get_close_matches(str(word), [str(c) for c in choices], n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def join(path: str, key: str) -> str:
    """The key path ``path.key`` (just ``key`` at the top level)."""
    return f"{path}.{key}" if path else key


def toml_key(name: str) -> str:
    """``name`` as a TOML key: bare if it can be, else a quoted string."""
    return name if re.fullmatch(r"[A-Za-z0-9_-]+", name) else '"' + name.replace('"', '\\"') + '"'


# --------------------------------------------------------------------------- value kinds


def _as_float(value: Any, path: str) -> float:
    """A finite float from an int or float (a boolean is not a number)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise Invalid(path, f"expected a number, {got(value)}")
    try:
        x = float(value)
    except OverflowError:
        x = math.inf
    if not math.isfinite(x):
        raise Invalid(path, f"must be finite, got {show(x)}")
    return x


def _as_int(value: Any, path: str) -> int:
    """An int (a float, even 3.0, or a boolean is not accepted)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise Invalid(path, f"expected an integer, {got(value)}")
    return int(value)


def _bound(x: float) -> str:
    """An int as it is, a float as ``%g`` (``1e+06``)."""
    return str(x) if isinstance(x, int) else f"{x:g}"


def _interval(lo, hi, lo_open=False, hi_open=False) -> str:
    """``"> 0"``, ``">= 1"``, ``"in [0, 1]"``, or ``""`` for no bound."""
    if hi is None:
        return "" if lo is None else f"{'>' if lo_open else '>='} {_bound(lo)}"
    if lo is None:
        return f"{'<' if hi_open else '<='} {_bound(hi)}"
    return f"in {'(' if lo_open else '['}{_bound(lo)}, {_bound(hi)}{')' if hi_open else ']'}"


@dataclasses.dataclass(frozen=True)
class Number:
    """A finite number in a range; ``lo`` and ``hi`` are excluded when ``*_open``.

    ``finite`` is the closed interval ``(low, high)`` of the values that keep a render
    finite (see the module's notes), checked after the range of the key's meaning: a
    value outside it is refused with its own message. ``nonzero_from``, where given,
    also refuses the values between 0 and it (0 itself is allowed): a roughness of
    ``1e-30`` would square to 0 in float32.
    """

    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    integer: bool = False
    finite: tuple[float, float] | None = None
    nonzero_from: float | None = None

    def check(self, value: Any, path: str) -> float | int:
        x = _as_int(value, path) if self.integer else _as_float(value, path)
        if not self._in_range(x):
            raise Invalid(path, f"must be {_interval(self.lo, self.hi, self.lo_open, self.hi_open)}, "
                                f"got {show(x)}")
        if self.finite and not self.finite[0] <= x <= self.finite[1]:
            raise Invalid(path, f"must be {_interval(*self.finite)} to keep the render finite, "
                                f"got {show(x)}")
        if self.nonzero_from and 0 < abs(x) < self.nonzero_from:
            raise Invalid(path, f"must be 0 or at least {_bound(self.nonzero_from)} to keep the "
                                f"render finite, got {show(x)}")
        return x

    def _in_range(self, x: float) -> bool:
        above = self.lo is None or (x > self.lo if self.lo_open else x >= self.lo)
        below = self.hi is None or (x < self.hi if self.hi_open else x <= self.hi)
        return above and below

    def bounds(self) -> str:
        """The range of accepted values in words, both limits combined: ``"in (0, 1e+06]"``."""
        lo, hi, lo_open, hi_open = self.lo, self.hi, self.lo_open, self.hi_open
        if self.finite:
            low, high = self.finite
            if lo is None or low > lo or (low == lo and not lo_open):
                lo, lo_open = low, False
            if hi is None or high < hi or (high == hi and not hi_open):
                hi, hi_open = high, False
        return _interval(lo, hi, lo_open, hi_open)

    def describe(self) -> str:
        bounds = self.bounds()
        if self.nonzero_from:
            low = self.nonzero_from
            rest = dataclasses.replace(self, lo=low, lo_open=False, nonzero_from=None,
                                       finite=self.finite and (max(self.finite[0], low), self.finite[1]))
            bounds = f"0 or {rest.bounds()}"
        return " ".join(filter(None, ["integer" if self.integer else "float", bounds]))


@dataclasses.dataclass(frozen=True)
class Array:
    """A fixed number of finite numbers, named ``names`` (``("x", "y", "z")``).

    ``element`` checks each item; ``unit`` normalizes the vector (the zero vector is
    an error); ``ordered`` requires each item to be >= the one before.
    """

    names: tuple[str, ...]
    element: Number = Number()
    unit: bool = False
    ordered: bool = False

    def check(self, value: Any, path: str) -> tuple[float, ...]:
        items = value.tolist() if isinstance(value, np.ndarray) else value
        expected = f"expected {len(self.names)} numbers {self.spelling()}"
        if not isinstance(items, (list, tuple)):
            raise Invalid(path, f"{expected}, {got(value)}")
        if len(items) != len(self.names):
            raise Invalid(path, f"{expected}, got {show(items)} (length {len(items)})")
        v = tuple(self.element.check(item, f"{path}[{i}]") for i, item in enumerate(items))
        if self.ordered and any(b < a for a, b in zip(v, v[1:])):
            first, second = self.names[:2]
            raise Invalid(path, f"{second} must be >= {first}, got {show(v)}")
        if self.unit:
            u = unit(v)
            if u is None:
                raise Invalid(path, f"must be non-zero, got {show(v)}")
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
class Bool:
    """``true`` or ``false``."""

    def check(self, value: Any, path: str) -> bool:
        if not isinstance(value, (bool, np.bool_)):
            raise Invalid(path, f"expected true or false, {got(value)}")
        return bool(value)

    def describe(self) -> str:
        return "boolean"


@dataclasses.dataclass(frozen=True)
class Choice:
    """One of a set of strings: a tuple, or a registry (a dict read at each check, so that a
    name registered after the records were defined is known)."""

    options: tuple[str, ...] | Mapping[str, Any]

    def check(self, value: Any, path: str) -> str:
        if isinstance(value, str) and value in self.options:
            return value
        expected = f"expected one of {quoted(self.options)}"
        if not isinstance(value, str):
            raise Invalid(path, f"{expected}, {got(value)}")
        raise Invalid(path, f"{expected}, got {value!r}{did_you_mean(value, self.options)}")

    def describe(self) -> str:
        return " | ".join(f'"{option}"' for option in self.options)


@dataclasses.dataclass(frozen=True)
class Name:
    """A non-empty string naming something defined elsewhere (a material)."""

    def check(self, value: Any, path: str) -> str:
        if not isinstance(value, str) or not value:
            raise Invalid(path, f"expected a material name, {got(value)}")
        return value

    def describe(self) -> str:
        return "material name"


@dataclasses.dataclass(frozen=True)
class Table:
    """An inline table read into the record class ``cls``."""

    cls: type

    def check(self, value: Any, path: str) -> Any:
        return self.cls(**read_record(self.cls, value, path))

    def describe(self) -> str:
        return "table {" + ", ".join(keys_of(self.cls)) + "}"


FRACTION = Number(lo=0, hi=1)
COEFFICIENT = Number(lo=0, finite=(0, 1e3))
LENGTH = Number(lo=0, lo_open=True, finite=(SMALL, COORDINATE))
BRIGHTNESS = Number(lo=0, finite=(0, BRIGHT))
BOOLEAN = Bool()
VECTOR = Array(("x", "y", "z"), Number(finite=(-COORDINATE, COORDINATE)))
DIRECTION = Array(("x", "y", "z"), Number(finite=(-COORDINATE, COORDINATE)), unit=True)
COLOR = Array(("r", "g", "b"), BRIGHTNESS)
SIZE = Array(("w", "h"), LENGTH)


def count(lo: int, most: int) -> Number:
    """An integer >= ``lo``, at most ``most`` (the finite range)."""
    return Number(lo=lo, integer=True, finite=(lo, most))


# --------------------------------------------------------------------------- keys


@dataclasses.dataclass(frozen=True)
class Key:
    """What a field of a record means in the scene format.

    Attributes
    ----------
    checker : value kind
        Checks and converts the value (``Number``, ``Array``, ``Choice``, ...).
    doc : str
        The meaning of the key, for the generated documentation.
    unit : str, optional
        The unit of the value, where it has one ("world units", "degrees").
    """

    checker: Any
    doc: str
    unit: str | None = None


def keys_of(cls: type) -> dict[str, dataclasses.Field]:
    """The fields of record class ``cls`` that are scene keys, in order."""
    return {f.name: f for f in dataclasses.fields(cls) if "key" in f.metadata}


def key_of(f: dataclasses.Field) -> Key:
    return f.metadata["key"]


def required(cls: type) -> list[str]:
    """The keys of record class ``cls`` that have no default."""
    return [name for name, f in keys_of(cls).items()
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING]


# --------------------------------------------------------------------------- tables


def expect_table(value: Any, path: str, spelling: str = "a table") -> Mapping:
    if not isinstance(value, Mapping):
        raise Invalid(path, f"expected {spelling}, {got(value)}")
    return value


def expect_array(value: Any, path: str) -> list[tuple[Any, str]]:
    """The items of an array of tables with their key paths ``path[i]``."""
    expected = f"expected an array of tables ([[{path}]])"
    if isinstance(value, Mapping):
        raise Invalid(path, f"{expected}, got a table (write [[{path}]], not [{path}])")
    if not isinstance(value, (list, tuple)):
        raise Invalid(path, f"{expected}, {got(value)}")
    return [(item, f"{path}[{i}]") for i, item in enumerate(value)]


def unknown_key(key: Any, allowed, typed: tuple | None = None) -> str:
    """Why ``key`` is not allowed here, with the nearest allowed key.

    ``typed`` is ``(type, noun, keys_by_type)`` for the tables that have a type,
    so that a key of another type is named as such.
    """
    if typed is not None:
        this_type, noun, keys_by_type = typed
        takers = [t for t, keys in keys_by_type.items() if key in keys]
        if takers:
            return (f"key {key!r} does not apply to a {this_type} {noun} "
                    f"(only {and_list(takers)} {noun}s take it)")
    suggestion = did_you_mean(key, allowed)
    return f"unknown key {key!r}" + (suggestion or f" (expected one of {quoted(allowed)})")


def read_record(cls: type, raw: Any, path: str, *, extra=(), typed: tuple | None = None) -> dict:
    """Check one table against the keys of record class ``cls``; its values by key.

    Parameters
    ----------
    cls : type
        The record class; its keys without a default are required.
    raw : Any
        The table as read (a mapping, or anything else, which is an error).
    path : str
        The key path of the table, for messages.
    extra : collection of str
        Keys allowed here that the caller reads itself (a light's ``type``).
    typed : tuple, optional
        ``(type, noun, keys_by_type)`` for messages about keys of another type.

    Returns
    -------
    dict
        Only the keys given (without ``extra``); the record supplies the defaults of the others.
    """
    table = expect_table(raw, path)
    keys = keys_of(cls)
    allowed = [*extra, *keys]
    for name in table:
        if name not in allowed:
            raise Invalid(path, unknown_key(name, allowed, typed))
    for name in required(cls):
        if name not in table:
            raise Invalid(path, f"missing required key {name!r}")
    return {name: key_of(keys[name]).checker.check(value, join(path, name))
            for name, value in table.items() if name in keys}


# --------------------------------------------------------------------------- geometry


def dot(a, b) -> float:
    return sum(x * y for x, y in zip(a, b))


def unit(v: tuple[float, ...]) -> tuple[float, ...] | None:
    """``v / |v|`` (``v`` itself if already of unit length), or None for the zero vector."""
    if abs(math.hypot(*v) - 1.0) <= _EXACT:
        return v
    scale = max(abs(c) for c in v)            # scaling first avoids overflow and underflow
    if scale == 0.0:
        return None
    w = [c / scale for c in v]
    length = math.hypot(*w)
    return tuple(c / length for c in w)


def parallel(a, b) -> bool:
    """Whether non-zero vectors ``a`` and ``b`` are parallel (or antiparallel)."""
    ua, ub = unit(tuple(a)), unit(tuple(b))
    cross = (ua[1] * ub[2] - ua[2] * ub[1], ua[2] * ub[0] - ua[0] * ub[2],
             ua[0] * ub[1] - ua[1] * ub[0])
    return math.hypot(*cross) <= _PARALLEL


def as_given(key: str, value: Any, table: Mapping) -> str:
    """``value`` as the table gave it, or noted as the default if it did not."""
    return show(table[key]) if key in table else f"{show(value)} (the default)"


def orthogonal_up(normal, up, path: str, table: Mapping, keys: tuple[str, str] = ("normal", "up")) -> tuple[float, ...]:
    """``up`` made orthogonal to the unit ``normal`` and normalized.

    ``keys``: the names of the two keys in the table (a prism's ``axis`` and ``apex_direction``).
    Gram-Schmidt, done twice: for an ``up`` nearly along ``normal`` one pass leaves
    a residual cosine of about ``eps / sin(angle)``, the second brings it to ``eps``.
    """
    if parallel(up, normal):
        raise Invalid(join(path, keys[1]), f"must not be parallel to {keys[0]} {show(normal)}, "
                                           f"got {as_given(keys[1], up, table)}")
    for _ in range(2):
        along = dot(up, normal)
        if abs(along) <= _EXACT:
            break
        up = unit(tuple(u - along * n for u, n in zip(up, normal)))
    return up
