"""Benchmarks: ``rtref bench`` and the cost of each distributed effect.

- :mod:`rtref.bench.run`: ``rtref bench``, seconds, rays per second by kind and peak
  memory on fixed scenes (:func:`run_bench`);
- :mod:`rtref.bench.cost`: what each distributed effect costs, with it and without it
  (``python -m rtref.bench.cost``);
- :mod:`rtref.bench.timing`: the timing harness they and the study share.

:func:`run_bench` is loaded on first use, so that importing the timing harness loads
nothing else.
"""

from __future__ import annotations

import importlib

__all__ = ["run_bench"]


def __getattr__(name: str):
    if name in __all__:
        return getattr(importlib.import_module("rtref.bench.run"), name)
    raise AttributeError(f"module 'rtref.bench' has no attribute {name!r}")
