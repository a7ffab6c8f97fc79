"""Helpers shared by the property tests: the dtypes, their epsilon, strict floating point."""

import functools

import numpy as np

DTYPES = [np.float64, np.float32]


def eps(dtype) -> float:
    return float(np.finfo(dtype).eps)


def strict_fp(test):
    """Run ``test`` with floating-point errors raised instead of silently giving NaN or Inf."""

    @functools.wraps(test)
    def wrapper(*args, **kwargs):
        with np.errstate(invalid="raise", divide="raise", over="raise"):
            return test(*args, **kwargs)

    return wrapper
