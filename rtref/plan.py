"""Deciding which effects a scene calls for, so that no stage runs that cannot change the image.

The rules, effect by effect (the names are those of ``result.stats["effects"]``):

- ``shadows``: there is a light and an object (shadow rays are cast at all);
- ``transparent_shadows``: shadows, and some object has ``transmission > 0``
  (its shadow is lighter);
- ``reflection``: ``max_depth > 0`` and some material reflects (``reflection > 0``), or
  some material transmits and either uses Fresnel weighting or some index differs from 1
  (then reflection rays carry the Fresnel part, or the weight of total internal reflection);
- ``transmission``: ``max_depth > 0`` and some material has ``transmission > 0``;
- ``attenuation``: some light has ``falloff = "inverse_square"``;
- ``supersampling``: more than one sample per pixel with the regular, random or jittered
  sampler; ``adaptive_sampling``: the adaptive sampler;
- ``total_internal_reflection`` is not planned but reported by a render in which it happened.
"""

from __future__ import annotations

from rtref.scene import Scene

__all__ = ["plan_effects", "EFFECT_NAMES"]

EFFECT_NAMES = (
    "shadows", "transparent_shadows", "reflection", "transmission", "total_internal_reflection",
    "attenuation", "supersampling", "adaptive_sampling",
)


def plan_effects(scene: Scene, *, max_depth: int | None = None, spp: int | None = None,
                 sampler: str | None = None) -> set[str]:
    """The set of effect names that ``scene`` (with these render settings) calls for.

    Parameters
    ----------
    scene : Scene
    max_depth, spp, sampler : optional
        Overrides of the scene's ``[render]`` settings, as :func:`rtref.render` takes them.

    Examples
    --------
    >>> import rtref
    >>> scene = rtref.load_scene({
    ...     "materials": {"glass": {"transmission": 0.9, "ior": 1.5}},
    ...     "lights": [{"type": "point", "position": [0, 5, 0]}],
    ...     "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "glass"}]})
    >>> sorted(plan_effects(scene))
    ['reflection', 'shadows', 'transmission', 'transparent_shadows']
    >>> sorted(plan_effects(scene, max_depth=0))
    ['shadows', 'transparent_shadows']
    """
    settings = scene.render
    max_depth = settings.max_depth if max_depth is None else max_depth
    spp = settings.spp if spp is None else spp
    sampler = settings.sampler if sampler is None else sampler
    mats = [scene.materials[o.material] for o in scene.objects]
    effects = set()
    if scene.lights and scene.objects:
        effects.add("shadows")
        if any(m.transmission > 0 for m in mats):
            effects.add("transparent_shadows")
    if max_depth > 0:
        transparent = [m for m in mats if m.transmission > 0]
        can_split = any(m.fresnel for m in transparent) or any(m.ior != 1 for m in mats)
        if any(m.reflection > 0 for m in mats) or (transparent and can_split):
            effects.add("reflection")
        if any(m.transmission > 0 for m in mats):
            effects.add("transmission")
    if any(light.falloff == "inverse_square" for light in scene.lights):
        effects.add("attenuation")
    if sampler == "adaptive":
        effects.add("adaptive_sampling")
    elif spp > 1:
        effects.add("supersampling")
    return effects
