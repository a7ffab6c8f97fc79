"""The optics formulas of the public contract: reflect, refract, Fresnel, Schlick.

They live in :mod:`rtref.util.optics` with the rest of the pure maths; this module is
their public name, ``from rtref import optics``.
"""

from rtref.util.optics import *  # noqa: F401,F403
from rtref.util.optics import __all__  # noqa: F401
