"""The interfaces of rtref, one screen each (in the spirit of pbrt-v4's ``base/`` headers).

- :class:`rtref.base.shape.Shape`: every surface kind (sphere, plane, rect, disk, ...);
- :class:`rtref.base.light.Light`: every light kind (point, directional, area lights);
- :class:`rtref.base.sampler.PixelSampler`: where the eye rays of a pixel go;
- :class:`rtref.base.camera.Projection`: eye rays through image-plane positions (each camera ``type``);
- :class:`rtref.base.kernels.Kernels`: the formulas a student may replace;
- :class:`rtref.base.record.Record` and :func:`rtref.base.record.key`: the record of a table of
  the scene format, which each shape, light and camera class has beside it, with the kinds of
  values its keys take (:mod:`rtref.base.schema`).

Each kind has one registry, a dict from the type name of the scene format to the class:
``rtref.shapes.SHAPES``, ``rtref.lights.LIGHTS``, ``rtref.samplers.SAMPLERS``. The scene
loader, the renderer, :func:`rtref.plan_effects`, the viewer, the study and the generated
scene-format docs read the registries; none of them tests a type string.
"""
