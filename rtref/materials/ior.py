"""The value kind of a material's ``ior``: a number, a named medium, or a dispersion formula table.

``ior = 1.5``, ``ior = "BK7"`` (one of :data:`rtref.spectral.media.MEDIA`),
``ior = { sellmeier = { B = [b1, b2, b3], C = [c1, c2, c3] } }`` (``C`` in square micrometres)
or ``ior = { cauchy = { A = a, B = b } }`` (``B`` in square micrometres). The records
below hold the formula tables as given, so that a scene written back
(:func:`rtref.scene.dump.scene_to_dict`) reads the same. The formulas themselves, and the
media, are :mod:`rtref.spectral.media`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from rtref.base.schema import Invalid, Key, Number, Table, did_you_mean, got, join, quoted, read_record, show
from rtref.spectral.media import MEDIA, Cauchy, Sellmeier, refractive_index
from rtref.spectral.wavelengths import LAMBDA_MAX, LAMBDA_MIN

__all__ = ["SellmeierTable", "CauchyTable", "IorFormula", "IndexOfRefraction", "IOR"]

_INDEX = Number(lo=0, lo_open=True, finite=(1e-3, 1e3))


@dataclass(frozen=True)
class Coefficients:
    """From 1 to 6 finite numbers (the terms of a Sellmeier sum)."""

    element: Number = Number(finite=(-1e6, 1e6))

    def check(self, value: Any, path: str) -> tuple[float, ...]:
        items = value.tolist() if isinstance(value, np.ndarray) else value
        if not isinstance(items, (list, tuple)) or not 1 <= len(items) <= 6:
            raise Invalid(path, f"expected an array of 1 to 6 numbers, {got(value)}")
        return tuple(self.element.check(x, f"{path}[{i}]") for i, x in enumerate(items))

    def describe(self) -> str:
        return "array of 1 to 6 floats"


def _key(check, doc, unit=None):
    return field(metadata={"key": Key(check, doc, unit)})


@dataclass(frozen=True)
class SellmeierTable:
    """``n^2 = 1 + sum_i B_i lambda^2 / (lambda^2 - C_i)``, lambda in micrometres."""

    B: tuple[float, ...] = _key(Coefficients(), "the Sellmeier coefficients `B_i` (dimensionless)")
    C: tuple[float, ...] = _key(Coefficients(Number(lo=0, finite=(0, 1e6))),
                                "the Sellmeier coefficients `C_i`, one per `B_i`", "square micrometres")

    def formula(self) -> Sellmeier:
        return Sellmeier(self.B, self.C)


@dataclass(frozen=True)
class CauchyTable:
    """``n = A + B / lambda^2``, lambda in micrometres."""

    A: float = _key(Number(lo=0, lo_open=True, finite=(1e-3, 1e3)), "`A`, the index at long wavelengths")
    B: float = _key(Number(finite=(-1e3, 1e3)), "`B`", "square micrometres")

    def formula(self) -> Cauchy:
        return Cauchy(self.A, self.B)


@dataclass(frozen=True)
class IorFormula:
    """An ``ior`` table: exactly one of ``sellmeier`` and ``cauchy``."""

    sellmeier: SellmeierTable | None = field(default=None, metadata={"key": Key(
        Table(SellmeierTable), "the Sellmeier formula")})
    cauchy: CauchyTable | None = field(default=None, metadata={"key": Key(
        Table(CauchyTable), "the Cauchy formula")})

    def formula(self):
        return (self.sellmeier or self.cauchy).formula()


class IndexOfRefraction:
    """The value kind of ``ior``: a number, a medium's name, or an :class:`IorFormula` table.

    A formula must give a finite index in ``[1e-3, 1e3]`` over the sampled wavelengths
    (380 to 780 nm), and a Sellmeier table as many ``C`` as ``B``.
    """

    def check(self, value: Any, path: str):
        if isinstance(value, str):
            if value not in MEDIA:
                raise Invalid(path, f"expected a number, a formula table or one of {quoted(MEDIA)}, "
                                    f"got {value!r}{did_you_mean(value, MEDIA)}")
            return value
        if not isinstance(value, Mapping):
            return _INDEX.check(value, path)
        table = IorFormula(**read_record(IorFormula, value, path))
        if (table.sellmeier is None) == (table.cauchy is None):
            raise Invalid(path, f"expected exactly one of 'sellmeier' and 'cauchy', got {show(sorted(value))}")
        if table.sellmeier and len(table.sellmeier.B) != len(table.sellmeier.C):
            raise Invalid(join(path, "sellmeier"), f"expected as many C as B, got {len(table.sellmeier.B)} B "
                                                   f"and {len(table.sellmeier.C)} C")
        with np.errstate(all="ignore"):
            n = refractive_index(table, np.linspace(LAMBDA_MIN, LAMBDA_MAX, 81))
        if not np.all(np.isfinite(n) & (n >= 1e-3) & (n <= 1e3)):
            raise Invalid(path, f"the formula must give a finite index in [0.001, 1000] from "
                                f"{LAMBDA_MIN:g} to {LAMBDA_MAX:g} nm, got {show(np.nanmin(n))} to {show(np.nanmax(n))}")
        return table

    def describe(self) -> str:
        return (f"{_INDEX.describe()}, or a medium name ({' | '.join(MEDIA)}), or a table "
                "{sellmeier = {B, C}} or {cauchy = {A, B}}")


IOR = IndexOfRefraction()
