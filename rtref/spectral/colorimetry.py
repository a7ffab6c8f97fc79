"""Colour through colour-science: RGB to spectra, spectra to CIE XYZ, XYZ to linear sRGB.

RGB to spectrum
---------------
The scene's colours are linear sRGB. They become spectra by the spectral primary
decomposition of Mallett and Yuksel ("Spectral Primary Decomposition for Rendering with
sRGB Reflectance", EGSR 2019), ``colour.recovery.RGB_to_sd_Mallett2019`` and its basis
``colour.recovery.MSDS_BASIS_FUNCTIONS_sRGB_MALLETT2019``::

    rho(lambda) = r B_r(lambda) + g B_g(lambda) + b B_b(lambda)

Chosen over Smits (1999), Jakob and Hanika (2019) and Otsu et al. (2018), the other
methods colour-science implements, for the consistency that a spectral render of a
scene without dispersion must keep with its RGB render:

- it is *linear* in the RGB triple, so a sum or a scaled copy of colours (what a
  Whitted tracer makes of them) has the sum or scaled copy of their spectra;
- its three basis functions are bounded by [0, 1] and add up to 1 at every wavelength:
  white (1, 1, 1) is the constant reflectance 1, exactly, so white stays white, and no
  reflectance in [0, 1]^3 reflects more than all of the light at any wavelength;
- under the sRGB illuminant D65 the basis functions give back the sRGB primaries (to
  about 4e-4).

Lights, the ambient light and the background emit ``e(lambda) = rho_rgb(lambda) D65(lambda) / Y_D65``:
the same decomposition times the CIE illuminant D65, scaled so that white has luminance
Y = 1 (``colour.SDS_ILLUMINANTS["D65"]``).

Spectrum to colour
------------------
A pixel sample estimates ``XYZ = integral L(lambda) (xbar, ybar, zbar)(lambda) dlambda`` from
its ``m`` wavelengths ``lambda_k`` drawn with density ``p``::

    XYZ ~ (1 / m) sum_k L(lambda_k) cmf(lambda_k) / p(lambda_k)

with the CIE 1931 2-degree colour matching functions
(``colour.MSDS_CMFS["CIE 1931 2 Degree Standard Observer"]``), and XYZ becomes linear
sRGB by ``colour.XYZ_to_sRGB(..., apply_cctf_encoding=False)``.

The tables are colour-science's own, interpolated by colour-science onto a 1 nm grid
once; the tracer reads them with ``np.interp`` (0 outside 380-780 nm).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from rtref.spectral.wavelengths import LAMBDA_MAX, LAMBDA_MIN, visible_pdf

__all__ = ["Tables", "tables", "reflectance", "emission", "spectral_to_xyz", "xyz_to_linear_srgb",
           "spectral_to_linear_srgb", "wavelength_color"]


class Tables:
    """colour-science's basis, CMFs and D65 on a 1 nm grid from 380 to 780 nm.

    Attributes
    ----------
    grid : ndarray, shape (401,)
    basis : ndarray, shape (401, 3)
        ``B_r, B_g, B_b`` of Mallett and Yuksel (2019).
    cmfs : ndarray, shape (401, 3)
        ``xbar, ybar, zbar`` (CIE 1931, 2 degrees).
    illuminant : ndarray, shape (401,)
        ``D65(lambda) / Y_D65``, with ``Y_D65 = integral D65 ybar dlambda``.
    """

    def __init__(self):
        import colour  # heavy: only spectral renders load it

        shape = colour.SpectralShape(LAMBDA_MIN, LAMBDA_MAX, 1)
        self.grid = np.asarray(shape.wavelengths, dtype=np.float64)
        basis = colour.recovery.MSDS_BASIS_FUNCTIONS_sRGB_MALLETT2019.copy().align(shape)
        cmfs = colour.MSDS_CMFS["CIE 1931 2 Degree Standard Observer"].copy().align(shape)
        d65 = colour.SDS_ILLUMINANTS["D65"].copy().align(shape)
        self.basis = np.asarray(basis.values, dtype=np.float64)
        self.cmfs = np.asarray(cmfs.values, dtype=np.float64)
        y_d65 = np.trapezoid(d65.values * self.cmfs[:, 1], self.grid)
        self.illuminant = np.asarray(d65.values, dtype=np.float64) / y_d65

    def at(self, table: np.ndarray, wavelength_nm: np.ndarray) -> np.ndarray:
        """``table`` (401,) or (401, C) read at ``wavelength_nm`` (any shape), linearly: 0 outside 380-780 nm.

        The grid is uniform (1 nm), so the cell of ``lambda`` is ``floor(lambda - 380)``: two
        gathers and a blend (``np.interp`` would search for it).
        """
        lam = np.asarray(wavelength_nm, dtype=np.float64)
        x = lam - self.grid[0]
        cell = np.clip(np.floor(x), 0, len(self.grid) - 2).astype(np.intp)
        f = x - cell
        inside = (x >= 0) & (x <= len(self.grid) - 1)
        if table.ndim == 2:
            f, inside = f[..., None], inside[..., None]
        value = np.take(table, cell, axis=0) * (1 - f) + np.take(table, cell + 1, axis=0) * f
        return np.where(inside, value, 0.0)


@lru_cache(maxsize=1)
def tables() -> Tables:
    """The one :class:`Tables` of the process (built on first use)."""
    return Tables()


def reflectance(rgb, wavelength_nm):
    """``rho(lambda) = rgb . B(lambda)``: the spectrum of linear-sRGB colours ``rgb`` (..., 3) at ``wavelength_nm`` (..., m).

    Returns (..., m). White is 1 at every wavelength of 380-780 nm:

    >>> reflectance(np.ones(3), np.array([400.0, 550.0, 700.0])).round(4).tolist()
    [1.0, 1.0, 1.0]
    """
    basis = tables().at(tables().basis, wavelength_nm)                # (..., m, 3)
    return np.einsum("...mc,...c->...m", basis, np.asarray(rgb, dtype=np.float64))


def emission(rgb, wavelength_nm):
    """``e(lambda) = rho_rgb(lambda) D65(lambda) / Y_D65`` of light colours ``rgb`` (..., 3), (..., m)."""
    return reflectance(rgb, wavelength_nm) * tables().at(tables().illuminant, wavelength_nm)


def spectral_to_xyz(values, wavelength_nm):
    """``XYZ = (1 / m) sum_k L_k cmf(lambda_k) / p(lambda_k)`` per row, (N, 3), from ``values`` (N, m) at ``wavelength_nm`` (N, m).

    A wavelength of 0 (a channel a dispersed ray does not carry) counts as a sample of
    value 0: it must have been given its own row's value elsewhere (see
    :mod:`rtref.spectral.transport`).
    """
    lam = np.asarray(wavelength_nm, dtype=np.float64)
    pdf = visible_pdf(lam)
    weight = np.divide(np.asarray(values, dtype=np.float64), pdf, out=np.zeros(lam.shape), where=pdf > 0)
    cmf = tables().at(tables().cmfs, lam)                               # (N, m, 3)
    return np.einsum("nm,nmc->nc", weight, cmf) / lam.shape[1]


def xyz_to_linear_srgb(xyz):
    """CIE XYZ (Y = 1 for the white of D65) to linear sRGB, ``colour.XYZ_to_sRGB`` without the transfer function."""
    import colour

    return np.asarray(colour.XYZ_to_sRGB(np.asarray(xyz, dtype=np.float64), apply_cctf_encoding=False))


def spectral_to_linear_srgb(values, wavelength_nm):
    """Linear sRGB (N, 3) of spectral samples ``values`` (N, m) at ``wavelength_nm`` (N, m).

    Examples
    --------
    The illuminant itself, sampled finely, is white:

    >>> from rtref.spectral.wavelengths import sample_visible
    >>> lam = sample_visible((np.arange(4000) + 0.5) / 4000)[None, :]
    >>> spectral_to_linear_srgb(emission(np.ones(3), lam), lam).round(3).tolist()
    [[1.0, 1.0, 1.0]]
    """
    return xyz_to_linear_srgb(spectral_to_xyz(values, wavelength_nm))


def wavelength_color(wavelength_nm) -> np.ndarray:
    """A displayable sRGB colour in ``[0, 1]`` (..., 3) for each wavelength: the hue of monochromatic light.

    ``colour.wavelength_to_XYZ`` to linear sRGB, out-of-gamut negatives clipped, scaled so that
    the largest channel is 1, then sRGB-encoded (``colour.cctf_encoding``). For drawing rays.

    Examples
    --------
    >>> wavelength_color([650.0, 530.0, 450.0]).argmax(axis=-1).tolist()
    [0, 1, 2]
    """
    import colour

    lam = np.clip(np.asarray(wavelength_nm, dtype=np.float64), LAMBDA_MIN, LAMBDA_MAX)
    rgb = np.clip(xyz_to_linear_srgb(colour.wavelength_to_XYZ(lam)), 0, None)
    rgb = rgb / np.maximum(rgb.max(axis=-1, keepdims=True), 1e-12)
    return np.clip(colour.cctf_encoding(rgb, function="sRGB"), 0, 1)
