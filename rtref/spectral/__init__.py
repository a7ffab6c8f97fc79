"""Spectral rendering: refraction per wavelength (dispersion) and colour through colour-science.

- :mod:`rtref.spectral.media`: the Sellmeier and Cauchy formulas, named media, ``refractive_index``;
- :mod:`rtref.spectral.wavelengths`: the visible-wavelength density, hero-wavelength sampling;
- :mod:`rtref.spectral.colorimetry`: RGB to spectrum (Mallett and Yuksel 2019), CIE 1931 XYZ, linear sRGB;
- :mod:`rtref.spectral.transport`: what the tracer does differently when it renders spectrally.

A scene renders spectrally only where it calls for it (a material whose ``ior`` depends on
wavelength), or when asked (``rtref.render(scene, spectral=True)``); otherwise none of this runs.
"""
