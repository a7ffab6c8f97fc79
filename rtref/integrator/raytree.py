"""The ray tree of one pixel: every ray the tracer spawns for it, with its numbers.

:func:`trace_pixel` runs the same wavefront code as :func:`rtref.render`, on the
pixel's samples alone, with the tree log switched on; the sum of the nodes'
``contribution`` equals that pixel of the render.
"""

from __future__ import annotations

import numpy as np

from rtref.base.kernels import Kernels
from rtref.integrator.recorder import RayNode, RayTree, TreeLog
from rtref.integrator.whitted import Tracer

__all__ = ["RayNode", "RayTree", "trace_pixel"]


def trace_pixel(scene, x: int, y: int, **settings) -> RayTree:
    """The ray tree of pixel column ``x``, row ``y`` (row 0 at the top).

    It traces the same samples as :func:`rtref.render` with the same settings draws for that
    pixel, with the same lens, time, light and lobe samples, through the same tracer, so
    ``tree.color`` equals the rendered pixel (for the adaptive sampler the tree holds the
    centre sample only).

    Parameters
    ----------
    scene : Scene, str, Path or dict
    x, y : int
    **settings
        The overrides :func:`rtref.render` takes (``spp``, ``max_depth``, ..., ``kernels``,
        ``spectral``). In a spectral tree the nodes' ``weight`` and ``contribution`` hold the
        radiance at the sample's wavelengths, a dispersed ray's ``wavelength`` the one it
        carries, and ``tree.color`` the pixel's linear sRGB.

    Returns
    -------
    RayTree
    """
    from rtref.plan import plan_effects
    from rtref.renderer import resolve_settings, spectral_render, trace_positions
    from rtref.samplers import SAMPLERS
    from rtref.scene import Scene

    kernels = settings.pop("kernels", None)
    spectral = settings.pop("spectral", None)
    if not isinstance(scene, Scene):
        from rtref.scene import load_scene

        scene = load_scene(scene)
    s = resolve_settings(scene, **settings)
    for name, value, limit in (("x", x, s.width), ("y", y, s.height)):
        if not isinstance(value, (int, np.integer)) or not 0 <= value < limit:
            raise ValueError(f"{name}: expected an integer pixel index in [0, {limit}), got {value!r}")
    tracer_kernels = kernels or Kernels()
    xy, select, rows = SAMPLERS[s.sampler](s, tracer_kernels).pixel_positions(x, y)
    effects = plan_effects(scene, max_depth=s.max_depth, spp=s.spp, sampler=s.sampler)
    spectral = spectral_render(effects, spectral)
    log = TreeLog(scale=1.0 / len(xy))
    tracer = Tracer(scene, effects, s.max_depth, s.weight_cutoff, np.dtype(s.dtype), s.importance,
                    tracer_kernels, log, spectral=spectral)
    trace_samples = trace_positions
    if spectral:
        from rtref.spectral.transport import trace_spectral as trace_samples
    radiance = trace_samples(scene, s, tracer, xy, rows=rows, select=select)
    for node in log.nodes:
        if node.object_index >= 0:
            node.material = scene.objects[node.object_index].material
    return RayTree(x, y, log.nodes, radiance.mean(axis=0))
