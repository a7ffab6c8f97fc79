"""A student's function as rtref calls it: :class:`StudentFunction`.

Each student function runs inside a :class:`StudentFunction`, which the renderer receives as
a field of a :class:`rtref.base.kernels.Kernels` (built by
:func:`rtref.homework.kernels.student_kernels`) and the grader's checks call directly:

- a function that raises ``NotImplementedError`` is replaced by rtref's own, with a notice
  on stderr (``homework: refract is not implemented yet ...: using rtref's own``);
- a function written for one ray at a time (``intersect_sphere(origin, direction, center,
  radius)`` with ``origin`` of shape ``(3,)``) is called once per ray, with a notice, when
  it fails on a batch or returns the wrong shape;
- its results are checked (shape, a pair for ``refract``; :func:`check_returns`) and cast to
  the render's dtype; a result of the wrong structure or shape is a
  :class:`~rtref.homework.errors.HomeworkError` saying what was expected, and any exception
  the function raises becomes a ``HomeworkError`` naming the function and the line of the
  student's file. The functions that take no per-ray arguments have their results checked
  by :data:`rtref.homework.output_checks.OUTPUT_CHECKS`.

Nothing in rtref is replaced: the student's functions reach the tracer only through the
``Kernels`` it is given.
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from rtref.homework.assignments import Function
from rtref.homework.errors import HomeworkError, describe_exception

__all__ = ["StudentFunction", "check_returns"]


def _rows_of(args, kinds, i):
    out = []
    for a, kind in zip(args, kinds):
        a_arr = np.asarray(a) if kind != "const" else a
        if kind == "vec" and a_arr.ndim == 2:
            out.append(a_arr[i])
        elif kind == "scalar" and a_arr.ndim == 1:
            out.append(a_arr[i])
        else:
            out.append(a)
    return out


def _batch_size(args, kinds) -> int | None:
    for a, kind in zip(args, kinds):
        a = np.asarray(a) if kind != "const" else None
        if kind == "vec" and a.ndim == 2:
            return a.shape[0]
        if kind == "scalar" and a.ndim == 1:
            return a.shape[0]
    return None


def _float_dtype(args, kinds):
    for a, kind in zip(args, kinds):
        if kind in ("vec", "scalar"):
            a = np.asarray(a)
            if a.dtype == np.float32:
                return np.dtype(np.float32)
            if np.issubdtype(a.dtype, np.floating):
                return np.dtype(np.float64)
    return np.dtype(np.float64)


def _shape_one(value, kind, n, dtype, what):
    """Check and convert one returned value of the kind ``vec``, ``scalar`` or ``bool``."""
    want = (n, 3) if kind == "vec" else (n,)
    if n is None:
        want = (3,) if kind == "vec" else ()
    expected = f"expected {'a bool' if kind == 'bool' else 'a float'} array of shape {want}"
    try:
        a = np.asarray(value)
    except (TypeError, ValueError):
        raise _BadOutput(f"{what} is a {type(value).__name__}, {expected}") from None
    numeric = np.issubdtype(a.dtype, np.number) or a.dtype == bool
    if not numeric:
        raise _BadOutput(f"{what} is not numeric (dtype {a.dtype}), {expected}")
    if kind == "bool":
        a = a.astype(bool, copy=False)
    else:
        if np.issubdtype(a.dtype, np.complexfloating):
            raise _BadOutput(f"{what} is complex (dtype {a.dtype}), {expected}")
        a = a.astype(dtype, copy=False)
    if a.shape != want:
        if kind != "vec" and a.ndim == 0 and n is not None:
            return np.broadcast_to(a, want).copy()
        raise _BadOutput(f"{what} has shape {a.shape}, {expected}")
    return a


class _BadOutput(Exception):
    """A student function returned something of the wrong structure or shape."""


def check_returns(returns, out, n, dtype, name):
    """The student's return value, checked against ``returns`` and converted (see :class:`Function`)."""
    if isinstance(returns, tuple):
        if not isinstance(out, (tuple, list)) or len(out) != len(returns):
            got = f"a {type(out).__name__}" + (f" of length {len(out)}" if isinstance(out, (tuple, list)) else "")
            raise _BadOutput(f"{name} must return a tuple of {len(returns)} values, got {got}")
        return tuple(_shape_one(v, k, n, dtype, f"{name}'s result {j}") for j, (v, k) in enumerate(zip(out, returns)))
    return _shape_one(out, returns, n, dtype, f"{name}'s result")


def _copy_args(args):
    return [a.copy() if isinstance(a, np.ndarray) else a for a in args]


@dataclass
class StudentFunction:
    """A student's function as the tracer and the grader call it (see the module notes).

    Parameters
    ----------
    spec : Function
        What the function is (its argument and return kinds).
    func : callable
        The student's function.
    reference : callable
        rtref's own, called the way the tracer calls ``func``: used once ``func`` has raised
        ``NotImplementedError``.
    path : Path
        The student's file, for error messages.
    notify : callable
        Receives each notice (one line of text).
    check : callable, optional
        ``check(out, args, kwargs) -> out`` for functions without argument kinds.
    watch : callable, optional
        ``watch(name)``: a context manager around each call of ``func`` (the grader's
        :meth:`rtref.homework.ownwork.OwnWork.watch`).

    Attributes
    ----------
    mode : str
        ``"batch"`` (the student's function on whole arrays), ``"rows"`` (once per ray) or
        ``"reference"`` (not implemented: rtref's own).
    calls : int
        How many times the tracer called it.
    """

    spec: Function
    func: Callable
    reference: Callable
    path: Path | None = None
    notify: Callable[[str], None] = print
    check: Callable | None = None
    watch: Callable | None = None
    mode: str = "batch"  # batch | rows | reference
    calls: int = 0

    @property
    def name(self) -> str:
        return self.spec.name

    def __call__(self, *args, **kwargs):
        if self.mode == "reference":
            return self.reference(*args, **kwargs)
        self.calls += 1
        try:
            return self._call(args, kwargs)
        except NotImplementedError:
            self.mode = "reference"
            self.notify(f"homework: {self.name} is not implemented yet (it raises NotImplementedError): "
                        f"using rtref's own")
        return self.reference(*args, **kwargs)

    def _call(self, args, kwargs):
        kinds = self.spec.args
        if kinds is None:
            out = self._run(self.func, _copy_args(args), kwargs)
            return self.check(out, args, kwargs) if self.check else out
        if kwargs:
            raise TypeError(f"{self.name} takes its arguments by position, got keywords {sorted(kwargs)}")
        n = _batch_size(args, kinds)
        dtype = _float_dtype(args, kinds)
        if self.mode == "rows" and n is not None:
            return self._per_row(args, kinds, n, dtype)
        try:
            with self._watching():
                out = self.func(*_copy_args(args))
            return check_returns(self.spec.returns, out, n, dtype, self.name)
        except (NotImplementedError, MemoryError):
            raise
        except Exception as batch_error:
            if n is None:
                raise self._error(batch_error) from None
            try:
                result = self._per_row(args, kinds, n, dtype)
            except (NotImplementedError, MemoryError):
                raise
            except Exception:
                raise self._error(batch_error, f" on a batch of {n} ray{'s' if n != 1 else ''}") from None
            self.mode = "rows"
            self.notify(f"homework: {self.name} does not work on a batch of {n} ray{'s' if n != 1 else ''} "
                        f"({describe_exception(batch_error, self.path)}), but it does one ray at a time: "
                        f"calling it once per ray (slow)")
            return result

    def _per_row(self, args, kinds, n, dtype):
        outs = [self._run(self.func, _copy_args(_rows_of(args, kinds, i)), {}) for i in range(n)]
        returns = self.spec.returns
        try:
            if isinstance(returns, tuple):
                for o in outs:
                    if not isinstance(o, (tuple, list)) or len(o) != len(returns):
                        raise _BadOutput(f"{self.name} must return a tuple of {len(returns)} values")
                columns = [np.stack([np.asarray(o[j]) for o in outs]) if n else np.zeros((0,) + ((3,) if k == "vec" else ()))
                           for j, k in enumerate(returns)]
                return check_returns(returns, tuple(columns), n, dtype, self.name)
            stacked = np.stack([np.asarray(o) for o in outs]) if n else np.zeros((0, 3) if returns == "vec" else 0)
            return check_returns(returns, stacked, n, dtype, self.name)
        except ValueError as exc:
            raise _BadOutput(f"{self.name}: the results of single rays do not stack: {exc}") from None

    def _watching(self):
        return self.watch(self.name) if self.watch is not None else contextlib.nullcontext()

    def _run(self, func, args, kwargs):
        try:
            with self._watching():
                return func(*args, **kwargs)
        except (NotImplementedError, MemoryError):  # a MemoryError is the grader's memory limit: kept as it is
            raise
        except _BadOutput:
            raise
        except Exception as exc:
            raise self._error(exc) from None

    def _error(self, exc, where=""):
        if isinstance(exc, (_BadOutput, HomeworkError)):
            return HomeworkError(str(exc))
        return HomeworkError(f"{self.name} raised {describe_exception(exc, self.path)}{where}")
