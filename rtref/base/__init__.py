"""The interfaces of rtref, one screen each (in the spirit of pbrt-v4's ``base/`` headers).

- :class:`rtref.base.shape.Shape`: every surface kind (sphere, plane, rect, disk, ...);
- :class:`rtref.base.light.Light`: every light kind (point, directional, area lights);
- :class:`rtref.base.sampler.PixelSampler`: where the eye rays of a pixel go;
- :class:`rtref.base.camera.Projection`: eye rays through image-plane positions (each camera ``type``);
- :class:`rtref.base.kernels.Kernels`: the formulas a student may replace.

Each kind has one registry, a dict from the type name of the scene format to the class:
``rtref.shapes.SHAPES``, ``rtref.lights.LIGHTS``, ``rtref.samplers.SAMPLERS``. The scene
loader, the renderer, :func:`rtref.plan_effects`, the viewer, the study and the generated
scene-format docs read the registries; none of them tests a type string.
"""
