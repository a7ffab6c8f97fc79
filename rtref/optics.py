"""The optics formulas of the public contract: reflect, refract, Fresnel, Schlick, and n(lambda).

They live in :mod:`rtref.util.optics` with the rest of the pure maths, and the refractive
index against wavelength in :mod:`rtref.spectral.media`; this module is their public name,
``from rtref import optics``.
"""

from rtref.spectral.media import abbe_number, refractive_index  # noqa: F401  (the public names)
from rtref.util.optics import (  # noqa: F401  (the public names)
    FresnelSP, critical_angle, fresnel_dielectric, fresnel_dielectric_sp, reflect, refract, schlick,
)
from rtref.util.optics import __all__ as _formulas

__all__ = [*_formulas, "refractive_index", "abbe_number"]
