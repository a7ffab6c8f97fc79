"""What a study renders: a scene, or a 2D pattern with an exact reference.

Each is a :class:`rtref.study.model.Target`: a ``name``, a ``hash`` (its identity: rows with
another hash are not resumed), a ``reference_hash``, ``effects()``, ``reference()`` (the
image every row is compared with) and ``runner(setting)``, a function that renders the
setting once and returns ``(image, rays by kind, mean samples per pixel)``. Rendering a
setting needs nothing but the target and the setting, so rows can be measured in any
order, or elsewhere.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from rtref.study.model import Setting
from rtref.study.reference import REFERENCE_SEED_OFFSET, digest, reference_image, scene_hash
from rtref.study.settings import EFFECT_SWITCHES, sample_knobs

if TYPE_CHECKING:
    import numpy as np

__all__ = ["SceneTarget", "PatternTarget", "EXACT_PATTERNS", "REFERENCE_SAMPLER"]

REFERENCE_SAMPLER = "jittered"
"""The sampler of a scene's reference render: stratified, so that it converges fastest."""


class SceneTarget:
    """A scene to study: renders a :class:`Setting`, and its reference is a cached high-sample render.

    Parameters
    ----------
    scene : Scene, str, Path or dict
        What :func:`rtref.load_scene` takes.
    width, height : int, optional
        The study's image size (default the scene's own).
    seed : int, optional
        The seed of every row (default the scene's own).
    reference_spp : int
        Samples per pixel of the reference (:data:`REFERENCE_SAMPLER`, weight cutoff 0, float64,
        the scene's depth).
    cache_dir : str or Path
        Where references are cached.
    name : str, optional
        For the report; default the scene file's stem.
    """

    def __init__(self, scene, width=None, height=None, seed=None, reference_spp: int = 1024,
                 cache_dir=".rtref-cache/study", name=None):
        import rtref
        from rtref.scene import with_overrides

        if not hasattr(scene, "render"):
            if name is None and isinstance(scene, (str, os.PathLike)):
                name = Path(scene).stem
            scene = rtref.load_scene(scene)
        self.scene = with_overrides(scene, width=width, height=height, seed=seed, origin="study")
        self.name = name or (Path(scene.source).stem if scene.source else "scene")
        self.width, self.height = self.scene.render.width, self.scene.render.height
        self.hash = scene_hash(self.scene)
        self.reference_scene = with_overrides(
            self.scene, sampler=REFERENCE_SAMPLER, spp=reference_spp, weight_cutoff=0.0, dtype="float64",
            seed=self.scene.render.seed + REFERENCE_SEED_OFFSET, origin="study reference")
        self.reference_hash = scene_hash(self.reference_scene)
        self.reference_kind = f"{REFERENCE_SAMPLER} {reference_spp} spp render"
        self.cache_dir = Path(cache_dir)

    def effects(self) -> set[str]:
        """The effects the study's scene calls for."""
        from rtref.plan import plan_effects

        return plan_effects(self.scene)

    def reference(self, workers: int = 1, scheduler: str | None = None) -> np.ndarray:
        """The reference image (H, W, 3), from the cache or rendered once (:func:`reference_image`).

        ``workers`` and ``scheduler`` say where to render it (:func:`rtref.render`).
        """
        return reference_image(self.reference_scene, self.cache_dir, workers, scheduler)

    def scene_for(self, setting: Setting):
        """The scene a setting renders: the study's scene with its switch, knob and settings applied."""
        from rtref.scene import load_scene, scene_to_dict, with_overrides

        scene = self.scene
        if setting.off:
            switch = next(s for s in EFFECT_SWITCHES if s.name == setting.off)
            scene = load_scene(switch.apply(scene_to_dict(scene)), name=scene.source)
        if setting.knob:
            knob = next(k for k in sample_knobs(scene, self.effects()) if k.name == setting.knob)
            scene = knob.set(scene, setting.knob_value)
        return with_overrides(scene, origin="study", **setting.overrides())

    def runner(self, setting: Setting) -> Callable[[], tuple[np.ndarray, dict, float]]:
        """A function that renders the setting once: ``() -> (image, rays by kind, mean spp)``."""
        from rtref.renderer import render

        scene = self.scene_for(setting)

        def run():
            result = render(scene, spectral=setting.spectral)
            return result.image, dict(result.stats["rays"]), float(result.stats["mean_spp"])
        return run


def _edge(width: int, height: int):
    from rtref.signals import patterns, references

    normal = (1.0, -0.37)  # an edge 20 degrees off the vertical, through the image centre
    offset = normal[0] * width / 2 + normal[1] * height / 2
    return (lambda xy: patterns.halfplane(xy, normal, offset),
            references.halfplane_coverage(width, height, normal, offset))


def _disk(width: int, height: int):
    from rtref.signals import patterns, references

    center, radius = (width / 2 + 0.13, height / 2 + 0.29), 0.4 * min(width, height)
    return (lambda xy: patterns.disk(xy, center, radius), references.disk_coverage(width, height, center, radius))


def _comb(width: int, height: int):
    from rtref.signals import patterns, references

    teeth = dict(n_teeth=max(1, int(width / 1.01)), tooth_width=1.01, tooth_height=float(height))
    return (lambda xy: patterns.comb(xy, **teeth), references.comb_coverage(width, height, **teeth))


def _zone_plate(width: int, height: int):
    from rtref.signals import patterns, references

    k = math.pi / (3 * min(width, height) / 8)  # one cycle per pixel at 3/8 of the size from the centre
    center = (width / 2, height / 2)
    return (lambda xy: patterns.zone_plate(xy, k, center), references.zone_plate_pixel_average(width, height, k, center))


EXACT_PATTERNS = {"edge": _edge, "disk": _disk, "comb": _comb, "zone_plate": _zone_plate}
"""The 2D patterns of :mod:`rtref.signals.patterns` with exact references:
``name -> f(width, height) -> (pattern(xy), exact pixel averages (H, W))``.

``edge``: a half-plane through the centre, 20 degrees off the vertical (the jaggies);
``disk``: a disk of radius 0.4 of the smaller side; ``comb``: Cook's comb of teeth 1.01
pixels wide; ``zone_plate``: a chirp reaching one cycle per pixel at 3/8 of the size.
"""


class PatternTarget:
    """A 2D coverage pattern to study, rendered with :func:`rtref.signals.demos.render_pattern`.

    The reference is exact (the pattern's box-filtered pixel values), and every sample is
    one ``eye`` ray.

    Parameters
    ----------
    pattern : str
        A name from :data:`EXACT_PATTERNS`.
    width, height : int
    seed : int
    """

    def __init__(self, pattern: str = "edge", width: int = 64, height: int = 64, seed: int = 0):
        if pattern not in EXACT_PATTERNS:
            raise ValueError(f"pattern: expected one of {', '.join(EXACT_PATTERNS)}, got {pattern!r}")
        self.pattern, self.seed = pattern, seed
        self.name = f"pattern-{pattern}"
        self.width, self.height = width, height
        self.function, self.exact = EXACT_PATTERNS[pattern](width, height)
        import rtref

        self.hash = digest({"pattern": pattern, "width": width, "height": height, "seed": seed,
                            "rtref": rtref.__version__})
        self.reference_hash = "exact"
        self.reference_kind = "exact pixel coverage"

    def effects(self) -> set[str]:
        """None: a pattern has no rays to shade."""
        return set()

    def reference(self, workers: int = 1, scheduler: str | None = None) -> np.ndarray:
        """The exact pixel averages (H, W); nothing to render, so ``workers`` and ``scheduler`` are unused."""
        return self.exact

    def runner(self, setting: Setting) -> Callable[[], tuple[np.ndarray, dict, float]]:
        """A function that renders the setting once: ``() -> (image, rays by kind, mean spp)``."""
        import numpy as np

        from rtref.signals.demos import render_pattern

        if setting.refines:
            extra = dict(threshold=setting.adaptive_threshold, max_level=setting.adaptive_max_level)
        else:
            extra = {}
        dtype = np.dtype(setting.dtype)

        def run():
            image, spp = render_pattern(self.function, self.width, self.height, setting.sampler,
                                        setting.spp, rng=self.seed, dtype=dtype, **extra)
            return image, {"eye": int(spp.sum())}, float(spp.mean())
        return run
