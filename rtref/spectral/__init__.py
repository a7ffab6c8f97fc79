"""Spectral rendering: refraction per wavelength (dispersion) and colour through colour-science.

- :mod:`rtref.spectral.media`: the Sellmeier and Cauchy formulas, named media, ``refractive_index``;
- :mod:`rtref.spectral.wavelengths`: the visible-wavelength density, hero-wavelength sampling;
- :mod:`rtref.spectral.colorimetry`: RGB to spectrum (Mallett and Yuksel 2019), CIE 1931 XYZ, linear sRGB;
- :mod:`rtref.spectral.transport`: what the tracer does differently when it renders spectrally.

The first three are data: they import nothing of rtref but each other, and sit low in the
layers (``docs/architecture.md``), under the materials, whose ``ior`` they give. The fourth is the
tracer's spectral path, which uses the camera and the samplers: it belongs with the tracer.

A scene renders spectrally only where it calls for it (a material whose ``ior`` depends on
wavelength), or when asked (``rtref.render(scene, spectral=True)``); otherwise none of this runs.
"""
