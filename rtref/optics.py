"""The optics formulas of the public contract: reflect, refract, Fresnel, Schlick, and n(lambda).

They live in :mod:`rtref.util.optics` and :mod:`rtref.util.fresnel` with the rest of the pure maths, and the refractive
index against wavelength in :mod:`rtref.spectral.media`; this module is their public name,
``from rtref import optics``.
"""

from rtref.spectral.media import abbe_number, refractive_index  # noqa: F401  (the public names)
from rtref.util.fresnel import FresnelSP, fresnel_dielectric, fresnel_dielectric_sp, schlick  # noqa: F401
from rtref.util.fresnel import __all__ as _fresnel
from rtref.util.optics import critical_angle, reflect, refract  # noqa: F401  (the public names)
from rtref.util.optics import __all__ as _optics

__all__ = [*_optics, *_fresnel, "refractive_index", "abbe_number"]
