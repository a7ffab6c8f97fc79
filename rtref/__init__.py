"""rtref: an educational reference ray tracer in pure NumPy.

The public contract::

    scene = rtref.load_scene("scenes/whitted.toml")   # or a dict of the same shape
    result = rtref.render(scene, width=160, height=120)
    result.image        # (H, W, 3) linear RGB
    result.stats        # {"rays": {kind: count}, "seconds": ..., "effects": [...]}
    result.save("out.png")
    rtref.plan_effects(scene)
    rtref.trace_pixel(scene, x, y)
    rtref.view(scene, pixel=(x, y))   # the ray-tree viewer: in a notebook inline, else a window
    rtref.render(scene, kernels=rtref.Kernels(reflect=my_reflect))   # a formula replaced

Submodules are imported on first use, so ``import rtref`` stays fast and pulls in
nothing heavier than NumPy.
"""

from __future__ import annotations

import importlib

__version__ = "0.1.0"

_LAZY = {
    "load_scene": "rtref.scene",
    "render": "rtref.renderer",
    "RenderResult": "rtref.renderer",
    "plan_effects": "rtref.plan",
    "trace_pixel": "rtref.renderer",
    "SceneError": "rtref.scene",
    "Kernels": "rtref.integrator.kernels",
    "view": "rtref.viewer.notebook",
}
_SUBMODULES = {"optics", "scene", "camera", "film", "plan", "util", "shapes", "lights", "materials",
               "samplers", "integrator", "parallel"}

__all__ = sorted(_LAZY) + sorted(_SUBMODULES)


def __getattr__(name: str):
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    if name in _SUBMODULES:
        return importlib.import_module(f"rtref.{name}")
    raise AttributeError(f"module 'rtref' has no attribute {name!r}")


def __dir__():
    return __all__
