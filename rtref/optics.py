"""The optics formulas of the public contract: reflect, refract, Fresnel, Schlick.

They live in :mod:`rtref.util.optics` with the rest of the pure maths; this module is
their public name, ``from rtref import optics``.
"""

from rtref.util.optics import (  # noqa: F401  (the public names)
    FresnelSP, __all__, critical_angle, fresnel_dielectric, fresnel_dielectric_sp, reflect, refract, schlick,
)
