"""Rendering with a student's functions in place of rtref's own.

:func:`use_student` is a context manager: inside it, the tracer calls the functions of a
student folder (written by ``rtref homework new``) wherever rtref would call its own::

    with use_student("hw1"):
        result = rtref.render("scenes/glass_ball.toml")

``rtref render SCENE --use DIR`` wraps its render in it, and so does
``rtref homework render DIR SCENE``. Nothing in rtref's own modules is edited; the
replacements are made on entry and undone on exit:

===========  ==========================================================================
assignment   what is replaced while rendering
===========  ==========================================================================
optics       ``rtref.optics.reflect``, ``refract``, ``fresnel_dielectric``, ``schlick``
             (the tracer calls them through the module ``rtref.optics``)
intersect    the ``sphere``, ``plane``, ``rect`` and ``disk`` entries of
             ``rtref.shapes.SHAPE_KINDS`` by small subclasses whose ``distances`` (spheres)
             or ``plane_t`` (planes, rects, disks) call the student's function
shading      ``rtref.integrator.whitted.Tracer.light_term`` (the terms of one light, or of one sample
             of an area light, with their shadow rays) by a version whose Phong terms
             and shadow-ray origins come from the student's ``phong`` and ``shadow_origin``
sampling     ``rtref.samplers.pixel_samples`` (its ``"jittered"`` case) and
             ``rtref.samplers.adaptive_sample``
disk         ``concentric_disk`` wherever rtref's modules bound it (``rtref.samplers``, and
             the lens and disk-light sampling of ``rtref.samplers.dimensions``, ``rtref.lights.area``)
all          ``rtref.renderer.run_tiles``, so that the tiles render in this process
===========  ==========================================================================

Each student function is wrapped in a :class:`StudentFunction`:

- a function that raises ``NotImplementedError`` is replaced by rtref's own, with a notice
  on stderr (``homework: refract is not implemented yet ...: using rtref's own``);
- a function written for one ray at a time (``intersect_sphere(origin, direction, center,
  radius)`` with ``origin`` of shape ``(3,)``) is called once per ray, with a notice, when
  it fails on a batch or returns the wrong shape;
- its results are checked (shape, a pair for ``refract``) and cast to the render's dtype,
  and any exception it raises becomes a :class:`HomeworkError` naming the function and
  the line of the student's file.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib.util
import sys
import tomllib
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from rtref.homework.assignments import ASSIGNMENTS, Assignment, Function, get_assignment

__all__ = ["use_student", "plug_in", "load_student", "Student", "StudentFunction", "HomeworkError",
           "MARKER", "reference_functions"]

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
    try:
        a = np.asarray(value, dtype=bool if kind == "bool" else None)
    except (TypeError, ValueError):
        raise _BadOutput(f"{what} is not an array: {type(value).__name__}") from None
    if kind != "bool":
        if not np.issubdtype(a.dtype, np.number):
            raise _BadOutput(f"{what} is not numeric (dtype {a.dtype})")
        a = a.astype(dtype, copy=False)
    want = (n, 3) if kind == "vec" else (n,)
    if n is None:
        want = (3,) if kind == "vec" else ()
    if a.shape != want:
        if kind != "vec" and a.ndim == 0 and n is not None:
            return np.broadcast_to(a, want).copy()
        raise _BadOutput(f"{what} has shape {a.shape}, expected {want}")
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
    """A student's function as the tracer calls it (see the module notes).

    Parameters
    ----------
    spec : Function
        What the function is (its argument and return kinds).
    func : callable
        The student's function.
    reference : callable
        rtref's own, with the same signature: used while ``func`` is not implemented.
    path : Path
        The student's file, for error messages.
    notify : callable
        Receives each notice (one line of text).
    check : callable, optional
        ``check(out, args, kwargs) -> out`` for functions without argument kinds.
    """

    spec: Function
    func: Callable
    reference: Callable
    path: Path | None = None
    notify: Callable[[str], None] = print
    check: Callable | None = None
    mode: str = "batch"  # batch | rows | reference
    calls: int = 0
    active: int = 0      # > 0 while the student's function runs

    @property
    def name(self) -> str:
        return self.spec.name

    def __call__(self, *args, **kwargs):
        if self.mode == "reference" or self.active:
            # rtref's own; also when the student's function calls rtref's (``rtref.optics.refract``),
            # which is this wrapper while it is plugged in
            return self.reference(*args, **kwargs)
        self.calls += 1
        self.active += 1
        try:
            return self._call(args, kwargs)
        except NotImplementedError:
            self.mode = "reference"
            self.notify(f"homework: {self.name} is not implemented yet (it raises NotImplementedError): "
                        f"using rtref's own")
        finally:
            self.active -= 1
        return self.reference(*args, **kwargs)

    def _call(self, args, kwargs):
        kinds = self.spec.args
        if kinds is None or kwargs:
            out = self._run(self.func, _copy_args(args), kwargs)
            return self.check(out, args, kwargs) if self.check else out
        n = _batch_size(args, kinds)
        dtype = _float_dtype(args, kinds)
        if self.mode == "rows" and n is not None:
            return self._per_row(args, kinds, n, dtype)
        try:
            out = self.func(*_copy_args(args))
            return check_returns(self.spec.returns, out, n, dtype, self.name)
        except NotImplementedError:
            raise
        except Exception as batch_error:
            if n is None:
                raise self._error(batch_error) from None
            try:
                result = self._per_row(args, kinds, n, dtype)
            except NotImplementedError:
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

    def _run(self, func, args, kwargs):
        try:
            return func(*args, **kwargs)
        except NotImplementedError:
            raise
        except _BadOutput:
            raise
        except Exception as exc:
            raise self._error(exc) from None

    def _error(self, exc, where=""):
        if isinstance(exc, (_BadOutput, HomeworkError)):
            return HomeworkError(str(exc))
        return HomeworkError(f"{self.name} raised {describe_exception(exc, self.path)}{where}")


# --------------------------------------------------------------------------- rtref's own, per function


def reference_functions() -> dict[str, Callable]:
    """rtref's own implementation of every student function, with the student's signature."""
    from rtref import optics
    from rtref import samplers

    return {
        "reflect": optics.reflect,
        "refract": optics.refract,
        "fresnel_dielectric": optics.fresnel_dielectric,
        "schlick": optics.schlick,
        "intersect_sphere": reference_intersect_sphere,
        "intersect_plane": reference_intersect_plane,
        "phong": reference_phong,
        "shadow_origin": reference_shadow_origin,
        "jittered": reference_jittered,
        "adaptive_sample": samplers.adaptive_sample,
        "concentric_disk": samplers.concentric_disk,
        "disk_points": reference_disk_points,
    }


def _coords(v):
    return np.ascontiguousarray(np.asarray(v).T)


def reference_intersect_sphere(origin, direction, center, radius):
    """rtref's sphere intersection (:class:`rtref.shapes.Spheres`) with the student's signature."""
    from rtref.scene import Sphere
    from rtref.shapes import Spheres

    origin = np.asarray(origin)
    dtype = np.float32 if origin.dtype == np.float32 else np.float64
    spheres = Spheres([Sphere(tuple(map(float, center)), float(radius), "m")], dtype)
    single = origin.ndim == 1
    o, d = np.atleast_2d(origin).astype(dtype), np.atleast_2d(direction).astype(dtype)
    t = next(spheres.distances(_coords(o), _coords(d)))
    return t[0] if single else t


def reference_intersect_plane(origin, direction, point, normal):
    """rtref's plane intersection (:class:`rtref.shapes.Planes`) with the student's signature."""
    from rtref.scene import Plane
    from rtref.shapes import Planes

    origin = np.asarray(origin)
    dtype = np.float32 if origin.dtype == np.float32 else np.float64
    planes = Planes([Plane(tuple(map(float, point)), tuple(map(float, normal)), "m")], dtype)
    single = origin.ndim == 1
    o, d = np.atleast_2d(origin).astype(dtype), np.atleast_2d(direction).astype(dtype)
    t = planes.plane_t(_coords(o), _coords(d), 0)
    return t[0] if single else t


def reference_phong(normal, to_light, to_eye, diffuse_color, specular, shininess):
    """The Phong terms of rtref's tracer (``Tracer.light_term``) for one light, per unit of light.

    ``kd C max(0, N.L) + ks max(0, R.V)^n`` with ``R = 2 (N.L) N - L``, 0 where ``N.L <= 0``.
    """
    from rtref.integrator.whitted import phong_power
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
    """rtref's shadow-ray origin: ``P + 64 eps (1 + max_i |P_i|) N`` (:func:`rtref.integrator.rays.offset_scale`)."""
    from rtref.integrator.rays import offset_scale

    point = np.asarray(point)
    single = point.ndim == 1
    p, n = np.atleast_2d(point), np.atleast_2d(np.asarray(normal, dtype=point.dtype))
    out = p + offset_scale(p)[:, None] * n
    return out[0] if single else out


def reference_jittered(width, height, spp, rng, rows=None, dtype=np.float64):
    """rtref's jittered sampler, ``pixel_samples("jittered", ...)``."""
    from rtref import samplers

    return _ORIGINAL.get("pixel_samples", samplers.pixel_samples)("jittered", width, height, spp, rng,
                                                                  rows=rows, dtype=dtype)


def reference_disk_points(center, normal, radius, u):
    """Points ``C + R (x e1 + y e2)`` on a disk, from rtref's concentric map and basis."""
    from rtref import samplers
    from rtref.util.vecmath import normalize, orthonormal_basis

    n = normalize(np.asarray(normal, dtype=np.float64))
    e1, e2 = orthonormal_basis(n)
    xy = _ORIGINAL.get("concentric_disk", samplers.concentric_disk)(np.asarray(u))
    return np.asarray(center) + radius * (xy[:, :1] * e1 + xy[:, 1:] * e2)


DISK_USERS = ("rtref.samplers", "rtref.samplers.dimensions", "rtref.lights.area", "rtref.camera")
"""The modules whose ``concentric_disk`` is replaced by the student's (where they have one)."""

_ORIGINAL: dict[str, Callable] = {}  # rtref's functions while a student's are plugged in


# --------------------------------------------------------------------------- the replacements


def _instance_origins(o, n, motion):
    """The ray origins ``(3, N)`` to intersect each of ``n`` instances with (moved back for motion blur)."""
    for i in range(n):
        yield o if motion is None else motion.origin(o, i)


def _sphere_class(base, intersect):
    class StudentSpheres(base):
        """Spheres whose ray parameters come from the student's ``intersect_sphere``."""

        def distances(self, o, d, motion=None, *args, **kwargs):
            if args or kwargs:  # a signature this adapter does not know: rtref's own
                yield from super().distances(o, d, motion, *args, **kwargs)
                return
            direction = _coords(d)
            for i, oi in enumerate(_instance_origins(o, len(self.radius), motion)):
                origin = np.stack([np.asarray(c) for c in oi], axis=1)
                yield intersect(origin, direction, self.center[i], self.radius[i]).astype(d.dtype, copy=False)

        def crossings(self, o, d, tmax, motion=None, *args, **kwargs):
            # the first hit t > 0 is before tmax exactly when some hit in (0, tmax) exists
            if args or kwargs:
                yield from super().crossings(o, d, tmax, motion, *args, **kwargs)
                return
            for t in self.distances(o, d, motion):
                yield t < tmax

    StudentSpheres.__name__ = f"Student{base.__name__}"
    return StudentSpheres


def _plane_class(base, intersect):
    class StudentPlanes(base):
        """Planes (or rects, disks) whose ray parameters come from the student's ``intersect_plane``."""

        def plane_t(self, o, d, i, *args, **kwargs):
            if args or kwargs:
                return super().plane_t(o, d, i, *args, **kwargs)
            origin = np.stack([np.asarray(c) for c in o], axis=1)
            t = intersect(origin, _coords(d), self.point[i], self.unit_normal[i])
            return t.astype(d.dtype, copy=False)

    StudentPlanes.__name__ = f"Student{base.__name__}"
    return StudentPlanes


def _student_light_term(phong: Callable, shadow_origin: Callable, original: Callable):
    """A ``Tracer.light_term`` whose Phong terms and shadow-ray origins come from the student.

    ``light_term`` gives the terms of one light seen along ``L`` (a point or directional
    light, or one sample of an area light), with their shadow rays; this version computes
    the same as rtref's with the student's ``phong`` and ``shadow_origin``.
    """
    from rtref.lights.point import light_color
    from rtref.integrator.rays import take_rows
    from rtref.util.vecmath import dot

    cache = {}  # the shadow-ray origins of the hits being shaded (the same for every light)

    def light_term(self, rays, hits, coefficients, j, L, r, falloff, kind="shadow", log=None, *args, **kwargs):
        if args or kwargs:
            return original(self, rays, hits, coefficients, j, L, r, falloff, kind, log, *args, **kwargs)
        m, obj = self.materials, hits.obj
        L = np.ascontiguousarray(L)
        lit = (dot(hits.normal, L) > 0) & coefficients.receives
        if kind == "area_shadow":
            lit &= falloff > 0
        lit = np.flatnonzero(lit)
        term = np.zeros((len(obj), 3), dtype=self.dtype)
        if not len(lit):
            return term
        if cache.get("hits") is not hits:
            cache["hits"], cache["origin"] = hits, shadow_origin(hits.point, hits.normal)
        origin = take_rows(cache["origin"], lit)
        time = getattr(rays, "time", None)
        S = self.shadow_transmittance(origin, take_rows(L, lit), r[lit], None if time is None else time[lit], kind)
        received = S if falloff is None else S * falloff[lit]
        terms = phong(take_rows(hits.normal, lit), take_rows(L, lit), -take_rows(hits.direction, lit),
                      take_rows(coefficients.diffuse_color, lit), m.ks[obj[lit]], m.shininess[obj[lit]])
        term[lit] = terms * received[:, None] * light_color(self.lights[j], self.dtype)
        if log is not None:
            log.shadows(rays.node[lit], j, origin, L[lit], r[lit], S, rays.weight[lit, None] * term[lit], kind)
        return term

    return light_term


def _pixel_samples(jittered: Callable, original: Callable):
    def pixel_samples(sampler, width, height, spp, rng=None, rows=None, dtype=np.float64):
        if sampler == "jittered":
            return jittered(width, height, spp, rng, rows=rows, dtype=dtype)
        return original(sampler, width, height, spp, rng, rows=rows, dtype=dtype)

    return pixel_samples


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
    if a.shape != u.shape:
        raise HomeworkError(f"concentric_disk returned shape {a.shape} for points of shape {u.shape}")
    return a.astype(np.float32 if u.dtype == np.float32 else np.float64, copy=False)


OUTPUT_CHECKS = {"jittered": _check_samples, "adaptive_sample": _check_image, "concentric_disk": _check_disk}


@dataclass
class PluggedIn:
    """What :func:`plug_in` plugged in: the wrapped functions and the notices given."""

    assignment: Assignment
    functions: dict[str, StudentFunction]
    notices: list[str] = field(default_factory=list)


class _Patches:
    """Attribute and item replacements, undone in reverse order."""

    def __init__(self):
        self.undo = []

    def attr(self, obj, name, value):
        self.undo.append((setattr, obj, name, getattr(obj, name)))
        setattr(obj, name, value)

    def item(self, mapping, key, value):
        self.undo.append((mapping.__setitem__, key, mapping[key]))
        mapping[key] = value

    def restore(self):
        while self.undo:
            action, *rest = self.undo.pop()
            if action is setattr:
                setattr(*rest)
            else:
                action(*rest)


@contextlib.contextmanager
def plug_in(assignment: Assignment, module, notify: Callable[[str], None] | None = None, path=None):
    """Plug the functions of an imported student ``module`` into rtref (see the module notes).

    Yields
    ------
    PluggedIn
    """
    from rtref import optics, shapes
    from rtref import samplers
    from rtref.integrator import whitted as tracer

    plugged = PluggedIn(assignment, {})

    def tell(text):
        plugged.notices.append(text)
        if notify is not None:
            notify(text)

    refs = reference_functions()
    funcs = {}
    for spec in assignment.functions:
        student = getattr(module, spec.name, None)
        if not callable(student):
            tell(f"homework: {path.name if path else 'the module'} has no function {spec.name}: using rtref's own")
            student = refs[spec.name]
        funcs[spec.name] = StudentFunction(spec, student, refs[spec.name], path, tell, OUTPUT_CHECKS.get(spec.name))
    plugged.functions = funcs

    patches = _Patches()
    try:
        _render_here(patches, tell)
        if assignment.name == "optics":
            for name in ("reflect", "refract", "fresnel_dielectric", "schlick"):
                patches.attr(optics, name, funcs[name])
        elif assignment.name == "intersect":
            kinds = shapes.SHAPE_KINDS
            patches.item(kinds, "sphere", _sphere_class(kinds["sphere"], funcs["intersect_sphere"]))
            for kind in ("plane", "rect", "disk"):
                if kind in kinds:
                    patches.item(kinds, kind, _plane_class(kinds[kind], funcs["intersect_plane"]))
        elif assignment.name == "shading":
            patches.attr(tracer.Tracer, "light_term",
                         _student_light_term(funcs["phong"], funcs["shadow_origin"], tracer.Tracer.light_term))
        elif assignment.name == "sampling":
            _ORIGINAL["pixel_samples"] = samplers.pixel_samples
            patches.attr(samplers, "pixel_samples", _pixel_samples(funcs["jittered"], samplers.pixel_samples))
            patches.attr(samplers, "adaptive_sample", funcs["adaptive_sample"])
        elif assignment.name == "disk":
            original = samplers.concentric_disk
            _ORIGINAL["concentric_disk"] = original
            for name in DISK_USERS:  # every module that took rtref's concentric_disk by name
                try:
                    user = importlib.import_module(name)
                except ImportError:
                    continue
                if getattr(user, "concentric_disk", None) is original:
                    patches.attr(user, "concentric_disk", funcs["concentric_disk"])
        yield plugged
    finally:
        patches.restore()
        _ORIGINAL.clear()


def _render_here(patches: _Patches, tell) -> None:
    """Render the tiles in this process: other processes (or a cluster) would not see the replacements.

    Replaces ``rtref.renderer.run_tiles`` (where the renderer has one) by a version that runs
    with one worker and no scheduler; student renders are small.
    """
    from rtref import renderer

    original = getattr(renderer, "run_tiles", None)
    if original is None:
        return
    told = []

    def run_tiles(task, bands, out, workers=1, scheduler=None, progress=None):
        if (workers > 1 or scheduler) and not told:
            told.append(True)
            tell("homework: rendering in this process (a student's functions are not sent to other "
                 "processes or to a cluster)")
        return original(task, bands, out, 1, None, progress)

    patches.attr(renderer, "run_tiles", run_tiles)


def _stderr(text: str) -> None:
    print(text, file=sys.stderr)


@contextlib.contextmanager
def use_student(folder, notify: Callable[[str], None] | None = _stderr):
    """Render with the functions of a student folder in place of rtref's own.

    Parameters
    ----------
    folder : str, Path or None
        A folder written by ``rtref homework new``. None: do nothing (so that
        ``with use_student(args.use):`` works whether or not ``--use`` was given).
    notify : callable, optional
        Receives the notices (one line each); default: print them on stderr.

    Yields
    ------
    PluggedIn or None

    Raises
    ------
    HomeworkError
        (a ``ValueError``) if the folder or module cannot be used, or a student function
        fails while rendering; the message names the function, the file and the line.

    Examples
    --------
    ::

        with use_student("hw1"):
            rtref.render("hw1/scenes/glass_ball.toml").save("mine.png")
    """
    if folder is None:
        yield None
        return
    student = load_student(folder)
    if notify is not None:
        names = ", ".join(student.assignment.function_names)
        notify(f"homework: rendering with {student.path} (assignment {student.assignment.number}, "
               f"{student.assignment.name}: {names})")
    with plug_in(student.assignment, student.module, notify, student.path) as plugged:
        yield plugged
