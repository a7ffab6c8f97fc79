"""The lights of the scene format, behind one interface (:class:`rtref.base.light.Light`).

``LIGHTS`` is the registry: the scene format's light ``type`` -> its class. Delta lights
(point, directional) are in :mod:`rtref.lights.point`; area lights, which emit from the
surface of a shape, in :mod:`rtref.lights.area`. The scene loader, the renderer,
:func:`rtref.plan_effects`, the viewer, the study and the generated docs read it; adding a
light is a class (its record, ``delta``, and what else :class:`rtref.base.light.Light`
declares) and one line below.
"""

from rtref.lights.area import DiskLight, RectLight, SphereLight
from rtref.lights.point import DirectionalLight, PointLight

__all__ = ["LIGHTS"]

LIGHTS = {"point": PointLight, "directional": DirectionalLight,
          "rect": RectLight, "disk": DiskLight, "sphere": SphereLight}
