"""Checks of the arguments of the public sampling functions: one-line errors naming the argument."""

from __future__ import annotations

import numpy as np

__all__ = ["as_seed", "check_size", "check_rows", "check_dtype"]


def as_seed(seed) -> int:
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ValueError(f"seed: expected a non-negative integer, got {seed!r}")
    return int(seed)


def check_size(value, name: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
        raise ValueError(f"{name}: expected a positive integer, got {value!r}")
    return int(value)


def check_rows(rows, height: int) -> tuple[int, int]:
    if rows is None:
        return 0, height
    r0, r1 = (int(r) for r in rows)
    if not 0 <= r0 <= r1 <= height:
        raise ValueError(f"rows: expected (r0, r1) with 0 <= r0 <= r1 <= height={height}, got {tuple(rows)}")
    return r0, r1


def check_dtype(dtype) -> np.dtype:
    dtype = np.dtype(dtype)
    if dtype not in (np.float32, np.float64):
        raise ValueError(f"dtype: expected float32 or float64, got {dtype}")
    return dtype
