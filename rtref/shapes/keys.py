"""The keys that several object types share, written once: each record of an object type
(beside its class, in the module of its shape) makes its shared keys here, so that a key
has one meaning, one unit and one range for every type that takes it.
"""

from __future__ import annotations

from rtref.base.record import WORLD, key
from rtref.base.schema import DIRECTION, LENGTH, VECTOR, Array, Name, Number

__all__ = ["center", "normal", "radius", "material", "velocity"]


def center():
    return key(check=VECTOR, unit=WORLD, doc="centre point")


def normal():
    return key(check=DIRECTION, doc="the surface normal")


def radius():
    return key(check=LENGTH, unit=WORLD, doc="radius")


def material():
    return key(check=Name(), doc="the name of a `[materials.NAME]` table")


def velocity():
    return key((0.0, 0.0, 0.0), check=Array(("x", "y", "z"), Number(finite=(-1e3, 1e3))),
               unit="world units per unit time",
               doc="the object moves during the shutter interval")
