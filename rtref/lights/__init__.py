"""The lights of the scene format, behind one interface (:class:`rtref.base.light.Light`).

``LIGHTS`` is the registry: the scene format's light ``type`` -> its class, the *source*
that the renderer makes of each light's record (``PointSource`` of a ``PointLight``). Delta
lights (point, directional) are in :mod:`rtref.lights.point`; area lights, which emit from
the surface of a shape, in :mod:`rtref.lights.area`. Each record is beside its source. The
scene loader, the renderer, :func:`rtref.plan_effects`, the viewer, the study and the
generated docs read the registry; adding a light is a class (its record, ``delta``, and what
else :class:`rtref.base.light.Light` declares) and one line below.

For the path tracer, emitters sampled by solid angle (next-event estimation and MIS): one
glowing shape (:mod:`~rtref.lights.emitters`: ``Emitter``, its ``sample``, ``pdf`` and
``power``; the sphere's cone sampling in :mod:`~rtref.lights.sphere_emitter`), and several,
made from shapes, one chosen per sample in proportion to power
(:mod:`~rtref.lights.emitter_set`). They take shapes and radiances; no scene key makes them yet.
"""

from rtref.lights.area import DiskSource, RectSource, SphereSource
from rtref.lights.point import DirectionalSource, PointSource

__all__ = ["LIGHTS"]

LIGHTS = {"point": PointSource, "directional": DirectionalSource,
          "rect": RectSource, "disk": DiskSource, "sphere": SphereSource}
