"""A student folder, and a student's functions as rtref calls them.

A student folder (written by ``rtref homework new``) holds a ``homework.toml`` naming its
assignment and module; :func:`load_student` reads it and imports the module. Each student
function then runs inside a :class:`StudentFunction`, which the renderer receives as a
field of a :class:`rtref.base.kernels.Kernels` (built by
:func:`rtref.homework.kernels.student_kernels`) and the grader's checks call directly:

- a function that raises ``NotImplementedError`` is replaced by rtref's own, with a notice
  on stderr (``homework: refract is not implemented yet ...: using rtref's own``);
- a function written for one ray at a time (``intersect_sphere(origin, direction, center,
  radius)`` with ``origin`` of shape ``(3,)``) is called once per ray, with a notice, when
  it fails on a batch or returns the wrong shape;
- its results are checked (shape, a pair for ``refract``) and cast to the render's dtype;
  a result of the wrong structure or shape is a :class:`HomeworkError` saying what was
  expected, and any exception the function raises becomes a :class:`HomeworkError` naming
  the function and the line of the student's file.

Nothing in rtref is replaced: the student's functions reach the tracer only through the
``Kernels`` it is given.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib.util
import sys
import tomllib
import traceback
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from rtref.homework.assignments import ASSIGNMENTS, Assignment, Function, get_assignment

__all__ = ["load_student", "Student", "StudentFunction", "HomeworkError", "MARKER", "OUTPUT_CHECKS",
           "reference_functions"]

MARKER = "homework.toml"
"""The file in a student folder that names its assignment and module."""


class HomeworkError(ValueError):
    """A student folder or function that cannot be used; the message says why and where."""


# --------------------------------------------------------------------------- the student folder


@dataclass
class Student:
    """A student folder: its assignment and the imported module."""

    folder: Path
    assignment: Assignment
    path: Path
    module: object


def read_marker(folder: Path) -> tuple[Assignment, Path]:
    """The assignment and module file of a student folder, from its ``homework.toml``.

    Without the marker, a folder holding exactly one assignment module (``optics.py``, ...)
    is taken as that assignment.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise HomeworkError(f"{folder}: no such folder")
    marker = folder / MARKER
    if marker.exists():
        try:
            data = tomllib.loads(marker.read_text())
            assignment = get_assignment(data["assignment"])
        except (tomllib.TOMLDecodeError, KeyError, ValueError) as exc:
            raise HomeworkError(f"{marker}: expected assignment = NAME and module = FILE, {exc}") from None
        path = folder / data.get("module", assignment.module)
    else:
        found = [a for a in ASSIGNMENTS.values() if (folder / a.module).exists()]
        if len(found) != 1:
            raise HomeworkError(f"{folder}: no {MARKER} (written by `rtref homework new`), and "
                                f"{'several' if found else 'no'} assignment modules found")
        assignment, path = found[0], folder / found[0].module
    if not path.exists():
        raise HomeworkError(f"{path}: the student module of assignment {assignment.name!r} is missing")
    return assignment, path


def import_path(path: Path):
    """Import a module from a file, with its folder first on ``sys.path`` during the import.

    The module gets a name of its own (``_rtref_student_optics_<hash>``), so that it never
    shadows or is shadowed by another module of the same file name.
    """
    path = Path(path).resolve()
    digest = hashlib.sha1(str(path).encode()).hexdigest()[:10]
    name = f"_rtref_student_{path.stem}_{digest}"
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.path.insert(0, str(path.parent))
    try:
        sys.modules[name] = module
        spec.loader.exec_module(module)
    except BaseException:
        sys.modules.pop(name, None)
        raise
    finally:
        with contextlib.suppress(ValueError):
            sys.path.remove(str(path.parent))
    return module


def load_student(folder) -> Student:
    """Read a student folder and import its module.

    Raises
    ------
    HomeworkError
        If the folder, its marker or its module is missing, or the module cannot be
        imported (the message names the file, the line and the error).
    """
    assignment, path = read_marker(Path(folder))
    try:
        module = import_path(path)
    except Exception as exc:  # the student's module: any error is theirs
        raise HomeworkError(f"could not import {path}: {describe_exception(exc, path)}") from None
    return Student(Path(folder), assignment, path, module)


def student_location(exc: BaseException, path: Path | None) -> str:
    """``file, line N`` of the deepest frame of ``exc`` in the student's file (or the last frame)."""
    frames = traceback.extract_tb(exc.__traceback__)
    if isinstance(exc, SyntaxError) and exc.lineno:
        return f"{Path(exc.filename or '?').name}, line {exc.lineno}"
    if path is not None:
        mine = [f for f in frames if Path(f.filename).resolve() == Path(path).resolve()]
        frames = mine or frames
    if not frames:
        return ""
    return f"{Path(frames[-1].filename).name}, line {frames[-1].lineno}"


def describe_exception(exc: BaseException, path: Path | None = None) -> str:
    """``ZeroDivisionError: float division by zero (optics.py, line 42)``."""
    where = student_location(exc, path)
    text = f"{type(exc).__name__}: {exc}".rstrip(": ")
    return f"{text} ({where})" if where else text


# --------------------------------------------------------------------------- wrapping a function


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


# --------------------------------------------------------------------------- the outputs of the samplers


def _check_samples(out, args, kwargs):
    """Check ``(xy, pixel)`` from a student's ``jittered``."""
    if not isinstance(out, (tuple, list)) or len(out) != 2:
        raise HomeworkError(f"jittered must return a pair (xy, pixel), got a {type(out).__name__}")
    xy, pixel = np.asarray(out[0]), np.asarray(out[1])
    if xy.ndim != 2 or xy.shape[1] != 2 or pixel.shape != (len(xy),) or not np.issubdtype(pixel.dtype, np.integer):
        raise HomeworkError(f"jittered must return xy of shape (N, 2) and integer pixel of shape (N,), "
                            f"got {xy.shape} and {pixel.shape} {pixel.dtype}")
    dtype = kwargs.get("dtype", np.float64)
    return xy.astype(dtype, copy=False), pixel.astype(np.int64, copy=False)


def _check_image(out, args, kwargs):
    """Check ``(image, samples_per_pixel)`` from a student's ``adaptive_sample``."""
    if not isinstance(out, (tuple, list)) or len(out) != 2:
        raise HomeworkError(f"adaptive_sample must return a pair (image, samples_per_pixel), got a {type(out).__name__}")
    image, counts = np.asarray(out[0], dtype=np.float64), np.asarray(out[1])
    width = args[1] if len(args) > 1 else kwargs.get("width")
    height = args[2] if len(args) > 2 else kwargs.get("height")
    r0, r1 = kwargs.get("rows") or (0, height)
    if image.shape[:2] != (r1 - r0, width) or counts.shape != (r1 - r0, width):
        raise HomeworkError(f"adaptive_sample must return an image of shape ({r1 - r0}, {width}, C) and "
                            f"samples_per_pixel of shape ({r1 - r0}, {width}), got {image.shape} and {counts.shape}")
    return image, counts


def _check_disk(out, args, kwargs):
    u = np.asarray(args[0])
    a = np.asarray(out)
    if a.shape != u.shape or not np.issubdtype(a.dtype, np.number):
        raise HomeworkError(f"concentric_disk must return points of the shape of u, {u.shape}, got {a.dtype} "
                            f"of shape {a.shape}")
    return a.astype(np.float32 if u.dtype == np.float32 else np.float64, copy=False)


OUTPUT_CHECKS = {"jittered": _check_samples, "adaptive_sample": _check_image, "concentric_disk": _check_disk}
"""The checks of the results of the functions that take no per-ray arguments."""


# --------------------------------------------------------------------------- rtref's own, per function


def reference_functions() -> dict[str, Callable]:
    """rtref's own implementation of every student function, with the student's signature.

    The kernels of :class:`rtref.base.kernels.Kernels` where they take a single ray too,
    else versions of them that do (``intersect_sphere`` with ``origin`` of shape ``(3,)``).
    """
    from rtref import optics, samplers

    return {
        "reflect": optics.reflect,
        "refract": optics.refract,
        "fresnel_dielectric": optics.fresnel_dielectric,
        "schlick": optics.schlick,
        "intersect_sphere": reference_intersect_sphere,
        "intersect_plane": reference_intersect_plane,
        "intersect_triangle": reference_intersect_triangle,
        "phong": reference_phong,
        "shadow_origin": reference_shadow_origin,
        "jittered": samplers.jittered,
        "adaptive_sample": samplers.adaptive_sample,
        "concentric_disk": samplers.concentric_disk,
        "disk_points": reference_disk_points,
    }


def _one_or_many(kernel, origin, direction, *rest):
    """``kernel`` on rays of shape (N, 3), or on one ray of shape (3,), in the dtype of ``origin``."""
    origin = np.asarray(origin)
    dtype = np.float32 if origin.dtype == np.float32 else np.float64
    single = origin.ndim == 1
    o, d = np.atleast_2d(origin).astype(dtype), np.atleast_2d(direction).astype(dtype)
    t = kernel(o, d, *(np.asarray(a, dtype=dtype) for a in rest))
    return t[0] if single else t


def reference_intersect_sphere(origin, direction, center, radius):
    """rtref's sphere intersection (:func:`rtref.shapes.sphere.intersect_sphere`), also for one ray."""
    from rtref.shapes.sphere import intersect_sphere

    return _one_or_many(intersect_sphere, origin, direction, center, radius)


def reference_intersect_plane(origin, direction, point, normal):
    """rtref's plane intersection (:func:`rtref.shapes.planar.intersect_plane`), also for one ray."""
    from rtref.shapes.planar import intersect_plane

    return _one_or_many(intersect_plane, origin, direction, point, normal)


def reference_intersect_triangle(origin, direction, v0, v1, v2):
    """rtref's ray-triangle intersection (:func:`rtref.shapes.triangle.intersect_triangle`), also for one ray.

    Returns ``(t, u, v)``, each of shape (N,), or numbers for one ray of shape (3,).
    """
    from rtref.shapes.triangle import intersect_triangle

    origin = np.asarray(origin)
    dtype = np.float32 if origin.dtype == np.float32 else np.float64
    single = origin.ndim == 1
    args = [np.atleast_2d(np.asarray(a)).astype(dtype) for a in (origin, direction, v0, v1, v2)]
    t, u, v = intersect_triangle(*args)
    return (t[0], u[0], v[0]) if single else (t, u, v)


def reference_phong(normal, to_light, to_eye, diffuse_color, specular, shininess):
    """The Phong terms of one light, per unit of light, for arrays of any leading shape.

    ``kd C max(0, N.L) + ks max(0, R.V)^n`` with ``R = 2 (N.L) N - L``, 0 where ``N.L <= 0``
    (the formula of :func:`rtref.materials.phong.phong`, which takes (N, 3) arrays).
    """
    from rtref.materials.phong import phong_power
    from rtref.util.vecmath import dot

    N, L, V = (np.asarray(a) for a in (normal, to_light, to_eye))
    n_dot_l = dot(N, L)
    R = 2 * n_dot_l[..., None] * N - L
    r_dot_v = np.maximum(dot(R, V), 0)
    shininess = np.broadcast_to(np.asarray(shininess, dtype=r_dot_v.dtype), r_dot_v.shape)
    spec = np.asarray(specular) * phong_power(r_dot_v, shininess)
    term = np.asarray(diffuse_color) * n_dot_l[..., None] + spec[..., None]
    return np.where((n_dot_l > 0)[..., None], term, 0).astype(N.dtype)


def reference_shadow_origin(point, normal):
    """rtref's shadow-ray origin (:func:`rtref.integrator.rays.shadow_origin`), also for one point."""
    from rtref.integrator.rays import shadow_origin

    point = np.asarray(point)
    single = point.ndim == 1
    out = shadow_origin(np.atleast_2d(point), np.atleast_2d(np.asarray(normal, dtype=point.dtype)))
    return out[0] if single else out


def reference_disk_points(center, normal, radius, u):
    """Points ``C + R (x e1 + y e2)`` on a disk, from rtref's concentric map and basis."""
    from rtref import samplers
    from rtref.util.vecmath import normalize, orthonormal_basis

    n = normalize(np.asarray(normal, dtype=np.float64))
    e1, e2 = orthonormal_basis(n)
    xy = samplers.concentric_disk(np.asarray(u))
    return np.asarray(center) + radius * (xy[:, :1] * e1 + xy[:, 1:] * e2)
