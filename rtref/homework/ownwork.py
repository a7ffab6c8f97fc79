"""Own work: does a student's function call rtref's own implementation of the same formula?

A student could hand in ``from rtref.optics import refract``, or a ``refract`` that calls
``rtref.optics.refract`` (or reaches it through the package, ``rtref.base.kernels.Kernels().refract``,
``importlib``, ...): every check would pass, and none of it would be theirs. The grader watches
the first calls of each student function (:data:`PROBES` of them) with a profile hook
(``sys.setprofile``) and records a call of rtref's own code for the same formula, whatever
name it was reached by: the function's code object is what is recognised. The grader then
reports the function and gives 0 points to every check of it.

rtref's own functions "of the same formula" as a student function ``f`` are:

- rtref's own version of it, ``reference_functions()[f]`` (:mod:`rtref.homework.reference_functions`);
- the default of the ``Kernels`` field it fills (its ``stands_for``);
- the further functions its assignment names in ``Function.own`` (dotted names).

Calls of other rtref functions (``rtref.samplers.grid_shape``, vector helpers) are allowed.
Code copied out of rtref is not recognised: the grader checks behaviour and this one kind
of borrowing, not authorship.
"""

from __future__ import annotations

import contextlib
import importlib
import inspect
import sys
from collections import Counter

__all__ = ["OwnWork", "own_code", "PROBES"]

PROBES = 3
"""How many calls of each student function are watched (the hook slows the calls it watches)."""


def _resolve(dotted: str):
    module, _, name = dotted.rpartition(".")
    return getattr(importlib.import_module(module), name)


def own_code(assignment) -> dict[str, dict]:
    """For each function of ``assignment``: the code objects of rtref's own of the same formula, by name.

    Returns
    -------
    dict
        ``{function name: {code object: "module.qualname"}}``.
    """
    from rtref.homework.reference_functions import reference_functions
    from rtref.integrator.kernels import Kernels

    references, defaults = reference_functions(), Kernels()
    out = {}
    for spec in assignment.functions:
        candidates = [references.get(spec.name)]
        if spec.stands_for:
            candidates.append(getattr(defaults, spec.stands_for))
        candidates += [_resolve(dotted) for dotted in spec.own]
        codes = {}
        for func in candidates:
            func = inspect.unwrap(func) if func is not None else None
            code = getattr(func, "__code__", None)
            if code is not None:
                codes[code] = f"{func.__module__}.{func.__qualname__}"
        out[spec.name] = codes
    return out


class OwnWork:
    """Watches calls of student functions for rtref's own code of the same formula.

    Attributes
    ----------
    found : dict
        ``{student function: "module.qualname" of rtref's function it called}``.
    """

    def __init__(self, assignment):
        self.codes = own_code(assignment)
        self.probed: Counter = Counter()
        self.found: dict[str, str] = {}

    @contextlib.contextmanager
    def watch(self, name: str):
        """``with own_work.watch("refract"): call the student's refract``."""
        codes = self.codes.get(name)
        if not codes or name in self.found or self.probed[name] >= PROBES:
            yield
            return
        self.probed[name] += 1
        previous = sys.getprofile()

        def profile(frame, event, arg):
            if event == "call" and frame.f_code in codes:
                self.found.setdefault(name, codes[frame.f_code])

        sys.setprofile(profile)
        try:
            yield
        finally:
            sys.setprofile(previous)


def verdict(name: str, borrowed: str) -> str:
    """The one line that a borrowed function's checks report."""
    return (f"not your own work: {name} calls rtref's own {borrowed}, so its checks score 0; "
            f"write the formula of {name} yourself")
