"""Every shape of the registry ``rtref.shapes.SHAPES`` against the Shape interface.

The instances are drawn from the scene format itself: each key of a shape's record is drawn
from its checker (:mod:`rtref.base.schema`) in a modest range, and the table goes through
:func:`rtref.load_scene`, so a new shape in the registry is tested here without editing
this file. Rays come in batches from a seeded generator, aimed near each instance's
position key. Each property runs in float64 and float32.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, reject, settings, strategies as st

import rtref
from rtref.shapes.mesh_data import OptionalBool, Scale
from rtref.base.schema import LENGTH, Array, Bool, Choice, Invalid, Name, Number, key_of, keys_of
from rtref.scene.types import record_types
from rtref.base.shape import Shape
from rtref.shapes import SHAPES
from rtref.shapes.sphere import Spheres

DTYPES = [np.float64, np.float32]
CLASSES = list(SHAPES.values())
IDS = list(SHAPES)
SEEDS = st.integers(0, 2**32 - 1)
RAYS = 64
PROPERTY = settings(max_examples=max(5, settings().max_examples // 12))
"""Each example draws a few instances and traces a batch of ``RAYS`` rays in both dtypes:
a sixth of the profile's examples (16 by default, 166 with ``HYPOTHESIS_PROFILE=ci``)."""


# --------------------------------------------------------------------------- drawing records


def numbers(check: Number):
    """A number the checker accepts, in a modest range (lengths 0.25 .. 2.25, coordinates -3 .. 3)."""
    if check.integer:
        lo = int(check.lo or 0)
        return st.integers(lo, lo + 7)
    lo = -3.0 if check.lo is None else check.lo + (0.25 if check.lo_open else 0.0)
    hi = 3.0 if check.lo is None else lo + 2.0
    if check.hi is not None:
        hi = min(hi, check.hi - (1e-3 if check.hi_open else 0.0))
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


def directions():
    """A vector not too close to zero (the loader normalizes it); components 0 or at least 1e-3."""
    component = st.one_of(st.just(0.0), st.floats(-1, -1e-3), st.floats(1e-3, 1))
    return st.tuples(*[component] * 3).filter(lambda v: np.dot(v, v) > 0.04)


def values(check):
    """A strategy for one key's value, from its checker."""
    if isinstance(check, Array):
        if check.unit:
            return directions().map(list)
        return st.tuples(*[numbers(check.element)] * len(check.names)).map(list)
    if isinstance(check, Number):
        return numbers(check)
    if isinstance(check, Choice):
        return st.sampled_from(check.options)
    if isinstance(check, Bool):
        return st.booleans()
    if isinstance(check, Name):
        return st.just("m")
    if isinstance(check, Scale):
        return st.one_of(numbers(LENGTH), st.tuples(*[numbers(LENGTH)] * 3).map(list))
    if isinstance(check, OptionalBool):
        return st.booleans()
    raise TypeError(f"no strategy for the checker {check!r}: add one to tests/test_shapes.py")


def closed_meshes():
    """``vertices`` and ``faces`` of a closed mesh: an icosahedron subdivided 0 to 2 times, or a box."""
    import trimesh

    def mesh(kind):
        m = trimesh.creation.icosphere(subdivisions=kind) if kind < 3 else trimesh.creation.box()
        return {"vertices": m.vertices.tolist(), "faces": m.faces.tolist()}

    return st.integers(0, 3).map(mesh)


def tables(record_cls, skip=("velocity",)):
    """Scene-format tables of one record type; motion (``velocity``) belongs to the world, not the shape.

    A mesh's geometry is drawn whole (:func:`closed_meshes`), not key by key.
    """
    keys = keys_of(record_cls)
    geometry = {"file", "vertices", "faces"} if "vertices" in keys else set()
    table = st.fixed_dictionaries({name: values(key_of(f).checker) for name, f in keys.items()
                                   if name not in skip and name not in geometry})
    if geometry:
        return st.tuples(table, closed_meshes()).map(lambda pair: pair[0] | pair[1])
    return table


def load(kind: str, items: list[dict]) -> list:
    """The records the scene loader makes of ``items`` (``kind``: ``objects`` or ``lights``).

    The keys are valid by construction, so the records are built as the loader builds them
    (the directions made unit, then the record's own checks of several keys), without
    reading a whole scene for each example; an invalid combination is rejected.
    """
    records = []
    for k, item in enumerate(items):
        cls = record_types(kind)[item["type"]]
        table = {name: _checked(cls, name, v) for name, v in item.items() if name != "type"}
        try:
            records.append(cls(**table).checked(f"{kind}[{k}]", item))
        except Invalid:              # e.g. a rectangle's up parallel to its normal
            reject()
    return records


def _checked(cls, name, v):
    """The value as the record holds it: directions unit, vectors tuples, other kinds through their checker."""
    check = key_of(keys_of(cls)[name]).checker
    if _is_direction(cls, name):
        return unit_vector(v)
    if isinstance(check, (Array, Number, Choice, Bool, Name)):
        return _as_value(v)
    return check.check(v, name)


def _is_direction(cls, name) -> bool:
    check = key_of(keys_of(cls)[name]).checker
    return isinstance(check, Array) and check.unit


def _as_value(v):
    return tuple(v) if isinstance(v, list) else v


def unit_vector(v) -> tuple:
    return tuple(float(x) for x in np.asarray(v, dtype=np.float64) / np.linalg.norm(v))


def test_records_are_those_of_the_loader():
    """The quick construction of :func:`load` gives the records :func:`rtref.load_scene` gives."""
    items = [{"type": "rect", "center": [1, 2, 3], "normal": [0, 2, 0], "up": [0, 1, 1],
              "size": [1, 2], "material": "m"},
             {"type": "sphere", "center": [0, 0, 0], "radius": 1.5, "material": "m"}]
    assert load("objects", items) == list(rtref.load_scene({"materials": {"m": {}}, "objects": items}).objects)


@st.composite
def instances(draw, cls, min_size=1, max_size=1):
    """Between ``min_size`` and ``max_size`` records of the shape class ``cls``."""
    items = draw(st.lists(tables(cls.record), min_size=min_size, max_size=max_size))
    return load("objects", [{"type": cls.type_name, **item} for item in items])


def anchor(record) -> np.ndarray:
    """The record's position key (its first 3-vector that is not a direction)."""
    for name, f in keys_of(type(record)).items():
        check = key_of(f).checker
        if isinstance(check, Array) and len(check.names) == 3 and not check.unit and name != "velocity":
            return np.asarray(getattr(record, name), dtype=np.float64)
    raise TypeError(f"{type(record).__name__} has no position key")


def rays_near(records, seed, n=RAYS, dtype=np.float64):
    """``n`` rays from random origins in ``[-6, 6]^3`` aimed near the instances' positions."""
    rng = np.random.default_rng(seed)
    anchors = np.array([anchor(r) for r in records])
    target = anchors[rng.integers(len(records), size=n)] + 0.5 * rng.standard_normal((n, 3))
    origin = rng.uniform(-6, 6, (n, 3))
    direction = target - origin
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    return origin.astype(dtype), direction.astype(dtype)


def tolerance(dtype, scale) -> float:
    """An absolute tolerance for quantities of magnitude ``scale``: a few dozen units in the last place."""
    return 64 * np.finfo(dtype).eps * (1 + scale)


def hits_of(shape, origin, direction):
    """The rays that hit: their rows, ``t``, instance, and the surface at the refined hit points."""
    t, index = shape.nearest(origin, direction)
    rows = np.flatnonzero(index >= 0)
    point = origin[rows] + t[rows, None] * direction[rows]
    return rows, t[rows], index[rows], shape.surface(point, index[rows])


def unit_length(v, dtype):
    return np.abs(np.linalg.norm(v.astype(np.float64), axis=-1) - 1) <= tolerance(dtype, 1)


def _example(cls):
    """One fixed instance of ``cls``: each key's value taken as the middle of its strategy's range."""
    item = {}
    directions_seen = 0
    if "vertices" in keys_of(cls.record):
        import trimesh

        m = trimesh.creation.icosphere(subdivisions=1)
        item = {"vertices": m.vertices.tolist(), "faces": m.faces.tolist()}
    for name, f in keys_of(cls.record).items():
        check = key_of(f).checker
        if name == "velocity" or name in item:
            continue
        if isinstance(check, Array) and check.unit:
            item[name] = [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]][directions_seen % 3]
            directions_seen += 1
        elif isinstance(check, Array):
            item[name] = [1.0 if check.element.lo is not None else 0.5] * len(check.names)
        elif isinstance(check, Name):
            item[name] = "m"
        elif isinstance(check, Number):
            item[name] = 1.0
    scene = rtref.load_scene({"materials": {"m": {}}, "objects": [{"type": cls.type_name, **item}]})
    return cls(list(scene.objects), np.float64)


EMITTERS = [cls for cls in CLASSES if cls.sample is not Shape.sample]       # those that can emit light
EMITTER_IDS = [cls.type_name for cls in EMITTERS]

IMPLICIT = {
    # the signed distance of a point P to the surface of instance i (0 on the surface)
    "sphere": lambda s, p, i: np.linalg.norm(p - s.center[i], axis=-1) - s.radius[i],
    "plane": lambda s, p, i: ((p - s.point[i]) * s.unit_normal[i]).sum(-1),
    "rect": lambda s, p, i: ((p - s.point[i]) * s.unit_normal[i]).sum(-1),
    "disk": lambda s, p, i: ((p - s.point[i]) * s.unit_normal[i]).sum(-1),
    # a convex solid: the largest of its faces' signed distances
    "prism": lambda s, p, i: (np.einsum("...j,...kj->...k", p, s.normal[i]) - s.offset[i]).max(-1),
}


def implicit(cls):
    if cls.type_name not in IMPLICIT:
        pytest.skip(f"no implicit equation known for {cls.type_name}: add one to IMPLICIT")
    return IMPLICIT[cls.type_name]


def on_surface(shape, cls, point, index, dtype):
    """Whether the points (float64) satisfy the implicit equation of their instances."""
    f = implicit(cls)
    p = point.astype(np.float64)
    d = f(shape, p, index) if np.ndim(index) else f(shape, p, np.full(len(p), index))
    return np.abs(d) <= tolerance(dtype, np.abs(p).max(axis=-1))


# --------------------------------------------------------------------------- rays and hits


@pytest.mark.parametrize("cls", CLASSES, ids=IDS)
@given(data=st.data(), seed=SEEDS)
@PROPERTY
def test_reintersection(cls, data, seed):
    """A hit point refined by surface(), moved off by h along the geometric normal and shot back
    along -normal, hits the same instance at distance h."""
    records = data.draw(instances(cls))
    for dtype in DTYPES:
        shape = cls(records, dtype)
        origin, direction = rays_near(records, seed, dtype=dtype)
        rows, t, index, s = hits_of(shape, origin, direction)
        scale = np.abs(s.point).max(axis=1).astype(np.float64)
        h = (1e-3 * (1 + scale)).astype(dtype)
        back_origin = s.point + h[:, None] * s.geometric_normal
        t2, index2 = shape.nearest(back_origin, -s.geometric_normal)
        assert (index2 == index).all(), f"shot back from {back_origin[index2 != index]}"
        assert (np.abs(t2 - h) <= tolerance(dtype, scale)).all()


@pytest.mark.parametrize("cls", CLASSES, ids=IDS)
@given(data=st.data(), seed=SEEDS)
@PROPERTY
def test_nearest_is_the_nearest_instance(cls, data, seed):
    """With several instances, nearest() is the closest of each instance's own nearest hit."""
    records = data.draw(instances(cls, min_size=2, max_size=4))
    for dtype in DTYPES:
        origin, direction = rays_near(records, seed, dtype=dtype)
        t, index = cls(records, dtype).nearest(origin, direction)
        alone = np.array([cls([r], dtype).nearest(origin, direction)[0] for r in records])   # (S, N)
        assert t.dtype == dtype
        np.testing.assert_array_equal(t, alone.min(axis=0))
        hit = np.isfinite(t)
        np.testing.assert_array_equal(index[~hit], -1)
        np.testing.assert_array_equal(alone[index[hit], np.flatnonzero(hit)], t[hit])


@pytest.mark.parametrize("cls", CLASSES, ids=IDS)
@given(data=st.data(), seed=SEEDS)
@PROPERTY
def test_transmittance_is_the_product_over_instances_crossed(cls, data, seed):
    """``S = prod kt_i`` over the instances whose first hit lies in ``(0, tmax)``."""
    records = data.draw(instances(cls, min_size=1, max_size=4))
    coefficients = st.one_of(st.just(0.0), st.floats(1e-3, 1))      # no underflow in float32 products
    kts = data.draw(st.lists(coefficients, min_size=len(records), max_size=len(records)))
    for dtype in DTYPES:
        kt = np.asarray(kts, dtype=dtype)
        origin, direction = rays_near(records, seed, dtype=dtype)
        tmax = np.random.default_rng(seed).uniform(0, 12, len(origin)).astype(dtype)
        tmax[::7] = np.inf                                             # directional lights
        s = cls(records, dtype).transmittance(origin, direction, tmax, kt)
        expected = np.ones(len(origin))
        for r, k in zip(records, kt):
            crossed = cls([r], dtype).nearest(origin, direction)[0] < tmax
            expected = np.where(crossed, expected * np.float64(k), expected)
        np.testing.assert_allclose(s, expected, rtol=8 * np.finfo(dtype).eps, atol=0)


@pytest.mark.parametrize("cls", CLASSES, ids=IDS)
@given(data=st.data(), seed=SEEDS)
@PROPERTY
def test_misses_are_inf_and_minus_one_never_nan(cls, data, seed):
    """Rays tangent to the surface (parallel to a plane, tangent to a sphere) off it, and rays
    from far away going away from the shape, miss: ``t = inf``, index -1; no ray gives NaN."""
    records = data.draw(instances(cls))
    for dtype in DTYPES:
        shape = cls(records, dtype)
        rng = np.random.default_rng(seed)
        origin, direction = rays_near(records, seed, dtype=dtype)
        rows, t, index, s = hits_of(shape, origin, direction)
        n = s.geometric_normal.astype(np.float64)
        tangent = np.cross(n, rng.standard_normal(n.shape))
        tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
        scale = 1 + np.abs(s.point).max(axis=1)
        off = s.point + (1e-2 * scale)[:, None] * n                 # off the surface, on its outer side
        far_dir = rng.standard_normal((len(origin), 3))
        far_dir /= np.linalg.norm(far_dir, axis=1, keepdims=True)
        distance = 10.0 ** rng.uniform(2, 5, len(origin))
        far = anchor(records[0]) + distance[:, None] * far_dir     # going straight away from the anchor
        miss_origin = np.concatenate([off, far]).astype(dtype)
        miss_direction = np.concatenate([tangent, far_dir]).astype(dtype)
        t_miss, i_miss = shape.nearest(miss_origin, miss_direction)
        # a tangent in floating point is off by about eps: off by 1e-2 scale, it meets an unbounded
        # surface (a plane) only beyond 1e-2 scale / eps, far outside the scene
        reach = np.concatenate([1e-2 * scale / (16 * np.finfo(dtype).eps), np.full(len(far), np.inf)])
        assert (np.isinf(t_miss) | (t_miss > reach)).all(), f"hits at t = {t_miss[np.isfinite(t_miss)]}"
        np.testing.assert_array_equal(np.isinf(t_miss), i_miss == -1)
        # rays along the tangent from the surface point itself, and from far away towards the shape
        touching = np.concatenate([s.point - tangent.astype(dtype), s.point, far[::-1]]).astype(dtype)
        touching_d = np.concatenate([tangent, tangent, -far_dir[::-1]]).astype(dtype)
        for o, d in ((origin, direction), (touching, touching_d)):
            t_all, i_all = shape.nearest(o, d)
            assert not np.isnan(t_all).any()
            assert ((t_all > 0) | np.isinf(t_all)).all()
            np.testing.assert_array_equal(np.isinf(t_all), i_all == -1)


@pytest.mark.parametrize("dtype", DTYPES)
def test_rays_parallel_to_a_plane_and_tangent_to_a_sphere(dtype):
    """The cases of the design notes by hand: exactly parallel, in the plane, exactly tangent."""
    load_one = lambda item: list(rtref.load_scene({"materials": {"m": {}}, "objects": [item]}).objects)
    planes = SHAPES["plane"](load_one({"type": "plane", "point": [0, 1, 0], "normal": [0, 1, 0],
                                       "material": "m"}), dtype)
    o = np.array([[0, 2, 0], [0, 1, 0], [5, 1, -3]], dtype=dtype)         # above it, in it, in it
    d = np.array([[1, 0, 0], [0, 0, 1], [-1, 0, 0]], dtype=dtype)
    t, i = planes.nearest(o, d)
    assert np.isinf(t).all() and (i == -1).all()
    spheres = SHAPES["sphere"](load_one({"type": "sphere", "center": [0, 0, 0], "radius": 1,
                                         "material": "m"}), dtype)
    o = np.array([[-5, 1, 0], [-5, 0, 1], [-5, 1.0 + 1e-3, 0]], dtype=dtype)  # tangent, tangent, just off
    d = np.array([[1, 0, 0]] * 3, dtype=dtype)
    t, i = spheres.nearest(o, d)
    assert not np.isnan(t).any()
    np.testing.assert_array_equal(np.isinf(t), i == -1)
    assert np.isinf(t[2]) and i[2] == -1
    assert np.all((t[:2] == np.inf) | (np.abs(t[:2] - 5) < 1e-3))


# --------------------------------------------------------------------------- the surface


@pytest.mark.parametrize("cls", CLASSES, ids=IDS)
@given(data=st.data(), seed=SEEDS)
@PROPERTY
def test_surface_normals_are_unit_and_points_on_the_surface(cls, data, seed):
    """At hit points: unit normals, the refined point satisfies the implicit equation, the
    geometric normal faces the side of the instance's outside, and refining is idempotent."""
    records = data.draw(instances(cls, max_size=3))
    for dtype in DTYPES:
        shape = cls(records, dtype)
        origin, direction = rays_near(records, seed, dtype=dtype)
        rows, t, index, s = hits_of(shape, origin, direction)
        assert s.point.dtype == s.geometric_normal.dtype == dtype
        assert unit_length(s.geometric_normal, dtype).all()
        assert unit_length(s.shading_normal, dtype).all()
        assert on_surface(shape, cls, s.point, index, dtype).all()
        again = shape.surface(s.point, index)
        scale = np.abs(s.point).max(axis=1)
        assert (np.abs(again.point - s.point).max(axis=1) <= tolerance(dtype, scale)).all()


@pytest.mark.parametrize("cls", CLASSES, ids=IDS)
@given(data=st.data(), seed=SEEDS)
@PROPERTY
def test_bounds_hold_the_hit_points(cls, data, seed):
    """bounds() holds every point of the surface that rays find (boxes of unbounded shapes are
    infinite only along the directions the shape extends to)."""
    records = data.draw(instances(cls, max_size=3))
    for dtype in DTYPES:
        shape = cls(records, dtype)
        lower, upper = shape.bounds()
        assert lower.shape == upper.shape == (len(records), 3)
        assert (lower <= upper).all()
        origin, direction = rays_near(records, seed, dtype=dtype)
        rows, t, index, s = hits_of(shape, origin, direction)
        slack = tolerance(dtype, np.abs(s.point).max(axis=1))[:, None]
        assert (s.point >= lower[index] - slack).all()
        assert (s.point <= upper[index] + slack).all()


# --------------------------------------------------------------------------- emitters


@pytest.mark.parametrize("name, dtype, tilt", [
    ("plane", np.float32, 1e-4), ("plane", np.float64, 1e-9),    # n_y rounds to 1
    ("disk", np.float32, 1e-4), ("disk", np.float64, 1e-9),
    ("disk", np.float32, 1e-3)])                                 # 1 - n_y^2 cancels
def test_bounds_of_nearly_axis_aligned_shapes(name, dtype, tilt):
    """A plane or disk (radius 2) of normal ``(0, 1, tilt)``: the hit at ``z = 1.99`` is at ``y = -1.99 tilt``.

    A normal whose ``n_y`` rounds to 1 is still tilted: a box computed from ``n_y`` alone
    (``sqrt(1 - n_y^2)``) would be too thin.
    """
    keys = {"point": [0, 0, 0]} if name == "plane" else {"center": [0, 0, 0], "radius": 2.0}
    records = load("objects", [{"type": name, "normal": [0, 1, tilt], "material": "m", **keys}])
    shape = SHAPES[name](records, dtype)
    origin, direction = np.array([[0, 1, 1.99]], dtype=dtype), np.array([[0, -1, 0]], dtype=dtype)
    rows, t, index, s = hits_of(shape, origin, direction)
    lower, upper = shape.bounds()
    assert len(rows) == 1
    slack = tolerance(dtype, 2)
    assert (s.point >= lower[0] - slack).all() and (s.point <= upper[0] + slack).all()


def uniform_grid(k: int, dtype) -> np.ndarray:
    """The centres of a ``k x k`` grid of cells of the unit square, (k, k, 2)."""
    c = (np.arange(k) + 0.5) / k
    return np.stack(np.meshgrid(c, c, indexing="ij"), axis=-1).astype(dtype)


@pytest.mark.parametrize("cls", EMITTERS, ids=EMITTER_IDS)
@given(data=st.data(), seed=SEEDS)
@PROPERTY
def test_samples_lie_on_the_surface_inside_the_bounds(cls, data, seed):
    """sample(u): points inside bounds() and the bounding sphere, on the surface (the implicit
    equation, and a ray shot back along -n hits there), with unit normals equal to surface()'s."""
    records = data.draw(instances(cls, max_size=3))
    for dtype in DTYPES:
        shape = cls(records, dtype)
        lower, upper = shape.bounds()
        u = np.random.default_rng(seed).random((256, 2)).astype(dtype)
        u[:4] = [[0, 0], [0, 1 - 1e-7], [1 - 1e-7, 0], [0.5, 0.5]]      # the edges of the square
        for i in range(len(records)):
            q, n = shape.sample(u, i)
            assert q.dtype == n.dtype == dtype and q.shape == n.shape == (len(u), 3)
            scale = np.abs(q).max(axis=1)
            slack = tolerance(dtype, scale)[:, None]
            assert ((q >= lower[i] - slack) & (q <= upper[i] + slack)).all()
            centre, radius = shape.bounding_sphere(i)
            assert (np.linalg.norm(q - centre, axis=1) <= radius + slack[:, 0]).all()
            assert unit_length(n, dtype).all()
            assert on_surface(shape, cls, q, i, dtype).all()
            s = shape.surface(q, np.full(len(q), i))
            assert (np.abs(s.geometric_normal - n) <= 1e3 * np.finfo(dtype).eps).all()
            h = (1e-3 * (1 + scale)).astype(dtype)
            inner = slice(4, None)           # not the points of the square's edges, on the shape's boundary
            t, index = cls([records[i]], dtype).nearest(q[inner] + h[inner, None] * n[inner], -n[inner])
            assert (index == 0).all()
            assert (np.abs(t - h[inner]) <= tolerance(dtype, scale[inner])).all()


@pytest.mark.parametrize("cls", EMITTERS, ids=EMITTER_IDS)
@given(data=st.data())
@PROPERTY
def test_area_is_the_mean_jacobian_of_the_sample_map(cls, data):
    """``A = mean over u of |dQ/du1 x dQ/du2|`` (central differences on a grid of cells), and
    ``0 < projected_area <= area``."""
    records = data.draw(instances(cls, max_size=2))
    for dtype in DTYPES:
        shape = cls(records, dtype)
        h = 1e-5 if dtype == np.float64 else 2e-3
        u = uniform_grid(64, np.float64)
        u = np.clip(u, h, 1 - h)
        du1, du2 = np.array([h, 0.0]), np.array([0.0, h])
        area = shape.area()
        assert area.shape == (len(records),)
        for i in range(len(records)):
            sample = lambda v: shape.sample(v.astype(dtype), i)[0].astype(np.float64)
            d1 = (sample(u + du1) - sample(u - du1)) / (2 * h)
            d2 = (sample(u + du2) - sample(u - du2)) / (2 * h)
            jacobian = np.linalg.norm(np.cross(d1, d2), axis=-1)
            np.testing.assert_allclose(jacobian.mean(), area[i], rtol=1e-2 if dtype == np.float32 else 2e-3)
            assert 0 < shape.projected_area(i) <= area[i] * (1 + 1e-12)


@pytest.mark.parametrize("cls", [cls for cls in CLASSES if cls not in EMITTERS
                                 and not np.isfinite(_example(cls).bounds()[1]).all()], ids=lambda c: c.type_name)
def test_unbounded_shapes_have_infinite_area(cls):
    """A shape that is not an emitter reports ``area = inf``; its sample() says why it cannot emit."""
    shape = _example(cls)
    assert np.isinf(shape.area()).all()


def test_the_registry_is_complete():
    """Every registered class names its type and record, and the records name their type."""
    for name, cls in SHAPES.items():
        assert cls.type_name == name
        assert cls.record.__dataclass_fields__["type"].default == name
    assert Spheres in EMITTERS


# --------------------------------------------------------------------------- drawing


def _area_vectors(vertices, faces):
    """Each face's area vector ``sum of (v_0 - c) x (v_k - c)/2`` over its fan, and its centroid."""
    corners = vertices[faces]                                            # (F, k, 3)
    fan = np.cross(corners[:, 1:-1] - corners[:, :1], corners[:, 2:] - corners[:, :1]) / 2
    return fan.sum(axis=1), corners.mean(axis=1)


@pytest.mark.parametrize("cls", CLASSES, ids=IDS)
@given(data=st.data())
@PROPERTY
def test_mesh_draws_the_surface_facing_outwards(cls, data):
    """mesh(): faces that index its vertices, on the surface, each facing the side of
    surface()'s geometric normal; of the area of the surface where that is finite."""
    records = data.draw(instances(cls, max_size=2))
    shape = cls(records, np.float64)
    lower, upper = shape.bounds()
    area = shape.area()
    for i in range(len(records)):
        vertices, faces = shape.mesh(i, (48, 32), around=(np.zeros(3), 8.0))
        assert vertices.dtype == np.float64 and vertices.ndim == 2 and vertices.shape[1] == 3
        assert faces.ndim == 2 and faces.shape[1] in (3, 4) and (faces >= 0).all() and (faces < len(vertices)).all()
        slack = tolerance(np.float64, np.abs(vertices).max())
        assert ((vertices >= lower[i] - slack) & (vertices <= upper[i] + slack)).all()
        if cls.type_name in IMPLICIT:
            assert on_surface(shape, cls, vertices, i, np.float64).all()
        a, centroid = _area_vectors(vertices, faces)
        size = np.linalg.norm(a, axis=1)
        real = size > 1e-9 * size.max()                          # not the collapsed quads at a sphere's poles
        normal = shape.surface(centroid[real], np.full(real.sum(), i)).geometric_normal
        assert (np.einsum("ij,ij->i", a[real], normal) > 0).all()
        if np.isfinite(area[i]):
            np.testing.assert_allclose(size.sum(), area[i], rtol=0.02)


def test_the_abilities_a_shape_lacks_have_their_defaults():
    """A sphere has no triangles, no boxes and nothing to prepare; a prism draws without sample()."""
    sphere, prism = _example(Spheres), _example(SHAPES["prism"])
    assert sphere.triangles(0) is None and sphere.visits([0, 0, 5], [0, 0, -1]) == []
    assert sphere.boxes(0)[0].shape == (0, 3) and len(sphere.leaf_triangles(0)) == 0
    assert Spheres.prepare([]) == {} and Spheres.open_surface(None) is None
    assert sphere.smooth(0) and not prism.smooth(0)
    with pytest.raises(NotImplementedError, match="^Prisms has no sample") as err:
        prism.sample(np.zeros((1, 2)))
    assert "light" not in str(err.value)
    vertices, faces = prism.mesh(0)
    assert vertices.shape == (6, 3) and faces.shape == (8, 3)


def test_each_shape_names_the_key_that_places_it():
    """``position_key`` is a 3-vector key of the record (motion blur moves it by ``velocity * t``)."""
    for cls in CLASSES:
        check = key_of(keys_of(cls.record)[cls.position_key]).checker
        assert isinstance(check, Array) and len(check.names) == 3 and not check.unit, cls.type_name
