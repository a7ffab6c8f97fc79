"""Refractive index against wavelength: the Sellmeier and Cauchy formulas, and named media.

A material's ``ior`` is one of

- a number: the same index at every wavelength (no dispersion);
- the name of a medium of :data:`MEDIA` (``"BK7"``, ``"F2"``, ``"SF11"``, ``"fused_silica"``,
  ``"water"``, ``"diamond"``), each with published coefficients and their source;
- a formula table: ``{"sellmeier": {"B": [b1, b2, b3], "C": [c1, c2, c3]}}`` (C in square
  micrometres) or ``{"cauchy": {"A": a, "B": b}}`` (B in square micrometres).

Wavelengths are in nanometres at the public edge (:func:`refractive_index`); the formulas
take micrometres, as the glass catalogues give their coefficients.

Sellmeier (1871)::

    n(lambda)^2 = 1 + sum_i B_i lambda^2 / (lambda^2 - C_i)

Cauchy (1836), the first two terms::

    n(lambda) = A + B / lambda^2

The Abbe number measures how much a glass disperses (the larger, the less)::

    V_d = (n_d - 1) / (n_F - n_C)

with the Fraunhofer lines d (helium, 587.56 nm), F (hydrogen, 486.13 nm) and C (hydrogen,
656.27 nm).
"""

from __future__ import annotations

import numbers
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

__all__ = ["Sellmeier", "Cauchy", "Medium", "MEDIA", "LINE_D", "LINE_F", "LINE_C",
           "refractive_index", "formula_of", "is_dispersive", "abbe_number", "index_at_d"]

LINE_D = 587.56
"""The helium d line (nm): the wavelength at which glass catalogues quote ``n_d``."""
LINE_F = 486.13
"""The hydrogen F line (nm)."""
LINE_C = 656.27
"""The hydrogen C line (nm)."""


@dataclass(frozen=True)
class Sellmeier:
    """``n^2 = 1 + sum_i B_i lambda^2 / (lambda^2 - C_i)``, ``lambda`` in micrometres, ``C_i`` in um^2.

    Examples
    --------
    Schott's N-BK7 at the helium d line:

    >>> bk7 = Sellmeier((1.03961212, 0.231792344, 1.01046945), (0.00600069867, 0.0200179144, 103.560653))
    >>> round(float(bk7.index(0.58756)), 4)
    1.5168
    """

    B: tuple[float, ...]
    C: tuple[float, ...]

    def index(self, wavelength_um):
        l2 = np.square(np.asarray(wavelength_um, dtype=np.float64))[..., None]
        return np.sqrt(1 + np.sum(np.asarray(self.B) * l2 / (l2 - np.asarray(self.C)), axis=-1))


@dataclass(frozen=True)
class Cauchy:
    """``n = A + B / lambda^2``, ``lambda`` in micrometres, ``B`` in um^2.

    Examples
    --------
    >>> float(Cauchy(1.5, 0.01).index(0.5))
    1.54
    """

    A: float
    B: float

    def index(self, wavelength_um):
        return self.A + self.B / np.square(np.asarray(wavelength_um, dtype=np.float64))


@dataclass(frozen=True)
class Medium:
    """A named dispersive medium: its formula, where its coefficients come from, and their range."""

    name: str
    formula: Sellmeier | Cauchy
    description: str
    source: str
    range_nm: tuple[float, float]


MEDIA = {m.name: m for m in (
    Medium("BK7", Sellmeier((1.03961212, 0.231792344, 1.01046945), (0.00600069867, 0.0200179144, 103.560653)),
           "Schott N-BK7, borosilicate crown glass",
           "Schott optical glass data sheet N-BK7 (2014)", (300.0, 2500.0)),
    Medium("F2", Sellmeier((1.34533359, 0.209073176, 0.937357162), (0.00997743871, 0.0470450767, 111.886764)),
           "Schott F2, flint glass",
           "Schott optical glass data sheet F2 (2014)", (320.0, 2500.0)),
    Medium("SF11", Sellmeier((1.73759695, 0.313747346, 1.89878101), (0.013188707, 0.0623068142, 155.23629)),
           "Schott N-SF11, dense flint glass",
           "Schott optical glass data sheet N-SF11 (2014)", (370.0, 2500.0)),
    Medium("fused_silica", Sellmeier((0.6961663, 0.4079426, 0.8974794),
                                     (0.0684043 ** 2, 0.1162414 ** 2, 9.896161 ** 2)),
           "fused silica (amorphous SiO2)",
           "I. H. Malitson, J. Opt. Soc. Am. 55, 1205 (1965)", (210.0, 3710.0)),
    Medium("water", Sellmeier((5.684027565e-1, 1.726177391e-1, 2.086189578e-2, 1.130748688e-1),
                              (5.101829712e-3, 1.821153936e-2, 2.620722293e-2, 1.069792721e1)),
           "liquid water at 20 C",
           "M. Daimon and A. Masumura, Appl. Opt. 46, 3811 (2007)", (182.0, 1129.0)),
    Medium("diamond", Sellmeier((0.3306, 4.3356), (0.1750 ** 2, 0.1060 ** 2)),
           "diamond (C)",
           "F. Peter, Z. Phys. 15, 358 (1923)", (225.0, 1000.0)),
)}
"""The named media of the scene format's ``ior``, by name."""


def formula_of(ior, name: str = "ior"):
    """The dispersion formula that ``ior`` stands for, or None for a plain number.

    Accepts what :func:`refractive_index` does, and records that have a ``formula()``
    method (the scene's ``ior`` tables).

    Raises
    ------
    ValueError
        Naming ``name``, what was expected and what was given.
    """
    if isinstance(ior, (Sellmeier, Cauchy)):
        return ior
    if isinstance(ior, numbers.Real) and not isinstance(ior, bool):
        if not (np.isfinite(ior) and ior > 0):
            raise ValueError(f"{name}: expected an index > 0, got {ior!r}")
        return None
    if isinstance(ior, str):
        if ior not in MEDIA:
            raise ValueError(f"{name}: unknown medium {ior!r}; expected one of {', '.join(MEDIA)}")
        return MEDIA[ior].formula
    if hasattr(ior, "formula"):
        return ior.formula()
    if isinstance(ior, Mapping) and len(ior) == 1:
        kind, table = next(iter(ior.items()))
        if kind == "sellmeier" and isinstance(table, Mapping) and set(table) == {"B", "C"}:
            B, C = (tuple(float(x) for x in np.atleast_1d(table[k])) for k in "BC")
            if len(B) == len(C) >= 1:
                return Sellmeier(B, C)
        if kind == "cauchy" and isinstance(table, Mapping) and set(table) == {"A", "B"}:
            return Cauchy(float(table["A"]), float(table["B"]))
    raise ValueError(f"{name}: expected a number, a medium name ({', '.join(MEDIA)}), "
                     f"{{'sellmeier': {{'B': [...], 'C': [...]}}}} or {{'cauchy': {{'A': a, 'B': b}}}}, "
                     f"got {ior!r}")


def refractive_index(ior, wavelength_nm):
    """The refractive index ``n(lambda)`` of ``ior`` at ``wavelength_nm``, vectorized.

    Parameters
    ----------
    ior : float, str, or mapping
        A number (the same ``n`` everywhere), a name of :data:`MEDIA`, or a formula table
        ``{"sellmeier": {"B": [...], "C": [...]}}`` / ``{"cauchy": {"A": a, "B": b}}``
        (``C`` and ``B`` in square micrometres).
    wavelength_nm : float or array_like
        Vacuum wavelengths in nanometres, > 0.

    Returns
    -------
    ndarray
        ``n``, float64, the shape of ``wavelength_nm``.

    Examples
    --------
    >>> round(float(refractive_index("BK7", 587.56)), 4)
    1.5168
    >>> refractive_index(1.5, [400.0, 700.0]).tolist()
    [1.5, 1.5]
    """
    lam = np.asarray(wavelength_nm, dtype=np.float64)
    if not np.all(np.isfinite(lam) & (lam > 0)):
        raise ValueError(f"wavelength_nm: expected wavelengths > 0 in nanometres, got {wavelength_nm!r}")
    formula = formula_of(ior)
    if formula is None:
        return np.full(lam.shape, float(ior))
    return np.asarray(formula.index(lam / 1000.0), dtype=np.float64)


def is_dispersive(ior) -> bool:
    """Whether ``ior`` depends on wavelength (a medium name or a formula, not a number)."""
    return formula_of(ior) is not None


def index_at_d(ior) -> float:
    """``n_d``: the index at the helium d line (587.56 nm); a number is itself."""
    if isinstance(ior, numbers.Real) and not isinstance(ior, bool):
        return ior
    return float(refractive_index(ior, LINE_D))


def abbe_number(ior) -> float:
    """``V_d = (n_d - 1) / (n_F - n_C)``; infinite for a number (no dispersion).

    Examples
    --------
    >>> round(abbe_number("BK7"), 1)
    64.2
    """
    n_d, n_f, n_c = refractive_index(ior, [LINE_D, LINE_F, LINE_C])
    return float("inf") if n_f == n_c else float((n_d - 1) / (n_f - n_c))
