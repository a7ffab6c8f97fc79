"""Every light of the registry ``rtref.lights.LIGHTS`` against the Light interface.

Lights are drawn from the scene format (each key from its checker, as in ``test_shapes``), so
a new light in the registry is tested here without editing this file. For area lights the
estimator ``samples * mean(f max(0, N.L))`` over ``u`` is the irradiance per unit of ``I``
(``E / I``); it is compared between uniform and importance sampling, with the point-light
limit of a small distant light, and with exact references (Lambert's polygon formula).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from rtref.lights import LIGHTS
from rtref.signals.references import lambert_polygon
from test_shapes import DTYPES, load, tables

CLASSES = list(LIGHTS.values())
IDS = list(LIGHTS)
AREA = [cls for cls in CLASSES if not cls.delta]
AREA_IDS = [cls.type_name for cls in AREA]
SEEDS = st.integers(0, 2**32 - 1)
SOME = settings(max_examples=max(5, settings().max_examples // 10))
"""Each example samples a light for a batch of shading points in both dtypes."""
FEW = settings(max_examples=max(3, settings().max_examples // 25))
"""Each example is a Monte Carlo estimate of 2^15 samples (4 by default, 40 with ``HYPOTHESIS_PROFILE=ci``)."""


@st.composite
def lights(draw, cls, **fixed):
    """A record of the light class ``cls``, with the keys ``fixed`` given."""
    item = draw(tables(cls.record, skip=tuple(fixed)))
    return load("lights", [{"type": cls.type_name, **item, **fixed}])[0]


def unit(v):
    v = np.asarray(v, dtype=np.float64)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def towards(light, point, normal, importance, u):
    return light.towards(point, normal, importance).sample(u)


# --------------------------------------------------------------------------- every light


@pytest.mark.parametrize("cls", CLASSES, ids=IDS)
@given(data=st.data(), seed=SEEDS)
@SOME
def test_samples_are_unit_directions_positive_distances_finite_factors(cls, data, seed):
    """L is unit, r > 0, f (where given) finite and >= 0, all in the render's dtype; the point
    ``P + r L`` is the point light, or lies on the area light."""
    record = data.draw(lights(cls))
    rng = np.random.default_rng(seed)
    point = rng.uniform(-4, 4, (128, 3))
    normal = unit(rng.standard_normal((128, 3)))
    u = rng.random((128, 2))
    for dtype in DTYPES:
        light = cls(record, dtype)
        assert light.kind == ("shadow" if cls.delta else "area_shadow")
        for importance in (False, True):
            s = towards(light, point.astype(dtype), normal.astype(dtype), importance, u.astype(dtype))
            assert s.L.shape == (128, 3) and s.r.shape == (128,)
            assert s.L.dtype == s.r.dtype == dtype
            assert np.allclose(np.linalg.norm(s.L, axis=1), 1, atol=8 * np.finfo(dtype).eps)
            assert (s.r > 0).all()
            if s.f is not None:
                assert s.f.shape == (128,) and s.f.dtype == dtype
                assert np.isfinite(s.f).all() and (s.f >= 0).all()
            if cls.delta:
                continue
            q = point + s.r[:, None].astype(np.float64) * s.L.astype(np.float64)
            centre, radius = np.asarray(record.position), light.extent
            assert (np.linalg.norm(q - centre, axis=1) <= radius * (1 + 1e-4) + 1e-4).all()


@given(data=st.data(), seed=SEEDS)
@SOME
def test_point_light_falls_off_with_the_inverse_square(data, seed):
    """``L = (Q - P) / r``, ``r = |Q - P|``; ``f = 1 / r^2`` with ``inverse_square``, else None (1)."""
    cls = LIGHTS["point"]
    record = data.draw(lights(cls))
    point = np.random.default_rng(seed).uniform(-4, 4, (64, 3))
    for dtype in DTYPES:
        s = towards(cls(record, dtype), point.astype(dtype), None, True, None)
        d = np.asarray(record.position) - point.astype(dtype).astype(np.float64)
        r = np.linalg.norm(d, axis=1)
        rtol = 16 * np.finfo(dtype).eps
        np.testing.assert_allclose(s.r, r, rtol=rtol)
        np.testing.assert_allclose(s.L, d / r[:, None], atol=rtol)
        if record.falloff == "inverse_square":
            np.testing.assert_allclose(s.f, 1 / r**2, rtol=4 * rtol)
            near, far = s.f[np.argmin(r)], s.f[np.argmax(r)]
            np.testing.assert_allclose(near / far, (r.max() / r.min()) ** 2, rtol=4 * rtol)
        else:
            assert s.f is None


@given(data=st.data(), seed=SEEDS)
@SOME
def test_directional_light_is_at_infinity(data, seed):
    """``L = -normalize(direction)`` everywhere, ``r = inf``, no falloff."""
    cls = LIGHTS["directional"]
    record = data.draw(lights(cls))
    point = np.random.default_rng(seed).uniform(-4, 4, (16, 3))
    for dtype in DTYPES:
        s = towards(cls(record, dtype), point.astype(dtype), None, True, None)
        assert np.isinf(s.r).all() and s.f is None
        np.testing.assert_allclose(s.L, np.broadcast_to(-unit(record.direction), (16, 3)),
                                   atol=8 * np.finfo(dtype).eps)


# --------------------------------------------------------------------------- area lights: the estimator


def irradiance(light, point, normal, importance, n=2**15, seed=0):
    """``E / I`` at one shading point: the mean of ``samples f max(0, N.L)`` over ``n`` uniform
    ``u``, and its standard error."""
    dtype = light.dtype
    p = np.broadcast_to(np.asarray(point, dtype=dtype), (n, 3)).copy()
    m = np.broadcast_to(np.asarray(normal, dtype=dtype), (n, 3)).copy()
    u = np.random.default_rng(seed).random((n, 2)).astype(dtype)
    s = towards(light, p, m, importance, u)
    g = light.samples * s.f.astype(np.float64) * np.maximum((m * s.L).sum(axis=1), 0)
    return g.mean(), g.std() / np.sqrt(n)


def facing(record):
    """The light's emitting side: its ``normal`` key (None for a light that emits all around)."""
    return unit(record.normal) if hasattr(record, "normal") else None


def receiver(record, extent, rng, distance):
    """A shading point at ``distance`` (in light extents) on the emitting side, its normal towards the light."""
    n = facing(record)
    d = unit(rng.standard_normal(3))
    if n is not None:
        d = unit(n + 0.8 * d) if np.dot(n + 0.8 * d, n) > 0.3 else n    # within about 60 degrees of it
    p = np.asarray(record.position) + distance * extent * d
    normal = unit(-d + 0.5 * unit(rng.standard_normal(3)))
    return p, normal


@pytest.mark.parametrize("cls", AREA, ids=AREA_IDS)
@given(data=st.data(), seed=SEEDS)
@FEW
def test_uniform_and_importance_sampling_agree(cls, data, seed):
    """Near the light (where importance tables are built) both estimators converge to the same
    irradiance: their means differ by less than 5 combined standard errors."""
    record = data.draw(lights(cls))
    rng = np.random.default_rng(seed)
    for dtype in DTYPES:
        light = cls(record, dtype)
        p, n = receiver(record, light.extent, rng, distance=rng.uniform(1.2, 3.5))
        assert len(light.towards(p[None].astype(dtype), n[None].astype(dtype), True).near) == 1
        uniform, se_u = irradiance(light, p, n, importance=False, seed=seed)
        importance, se_i = irradiance(light, p, n, importance=True, seed=seed + 1)
        assert abs(uniform - importance) <= 5 * np.hypot(se_u, se_i) + 1e-6 * abs(uniform)


@pytest.mark.parametrize("cls", AREA, ids=AREA_IDS)
@given(data=st.data(), seed=SEEDS)
@FEW
def test_a_small_distant_light_is_a_point_light(cls, data, seed):
    """Seen from 100 extents along its brightest direction an area light gives ``E / I = cos(theta) / d^2``
    (``inverse_square``) or ``cos(theta)`` (``none``), the point light of the same intensity."""
    record = data.draw(lights(cls))
    rng = np.random.default_rng(seed)
    for dtype in DTYPES:
        light = cls(record, dtype)
        n = facing(record)
        d = n if n is not None else unit(rng.standard_normal(3))
        p = np.asarray(record.position) + 100 * light.extent * d
        normal = unit(-d + 0.7 * unit(rng.standard_normal(3)))
        cos_theta = float(np.dot(normal, -d))
        expected = max(cos_theta, 0) / (100 * light.extent) ** light.exponent
        for importance in (False, True):
            e, se = irradiance(light, p, normal, importance, n=4096, seed=seed)
            assert abs(e - expected) <= 5 * se + 2e-3 * expected + 1e-12


def _rect_vertices(record):
    n, up = unit(record.normal), unit(record.up)
    right = np.cross(up, n)
    w, h = np.asarray(record.size) / 2
    c = np.asarray(record.position)
    return np.array([c - w * right - h * up, c + w * right - h * up, c + w * right + h * up, c - w * right + h * up])


def _disk_vertices(record, k=512):
    """A regular polygon of ``k`` vertices on the disk's rim: its area is the disk's to 3e-5."""
    n = unit(record.normal)
    e1 = unit(np.cross(n, [1.0, 0, 0] if abs(n[0]) < 0.9 else [0, 1.0, 0]))
    e2 = np.cross(n, e1)
    phi = 2 * np.pi * np.arange(k) / k
    return np.asarray(record.position) + record.radius * (np.cos(phi)[:, None] * e1 + np.sin(phi)[:, None] * e2)


EXACT = {
    # E / I of a light with inverse-square falloff, for a receiver facing it (normal -n_light)
    "rect": lambda rec, p, nr: lambert_polygon(p, nr, _rect_vertices(rec)) / np.prod(rec.size),
    "disk": lambda rec, p, nr: lambert_polygon(p, nr, _disk_vertices(rec)) / (np.pi * rec.radius**2),
}


@pytest.mark.parametrize("cls", AREA, ids=AREA_IDS)
@given(data=st.data(), seed=SEEDS)
@FEW
def test_irradiance_is_exact_near_the_light(cls, data, seed):
    """Both estimators match the exact irradiance: Lambert's polygon formula for a rectangle and a
    disk (a 512-gon) parallel to the receiver; ``E = cos(theta) / d^2`` for a sphere above the horizon."""
    record = data.draw(lights(cls, falloff="inverse_square"))
    rng = np.random.default_rng(seed)
    light = cls(record, np.float64)
    n = facing(record)
    if cls.type_name in EXACT:
        lateral = rng.standard_normal(3)
        lateral -= np.dot(lateral, n) * n
        p = np.asarray(record.position) + rng.uniform(0.3, 1.5) * light.extent * n + 0.7 * light.extent * lateral
        normal = -n
        expected = float(EXACT[cls.type_name](record, p, normal))
    elif n is None:                      # a sphere: its whole cap above the receiver's horizon
        p = np.asarray(record.position) + rng.uniform(1.5, 3.5) * light.extent * unit(rng.standard_normal(3))
        d = np.asarray(record.position) - p
        normal = unit(unit(d) + 0.3 * unit(rng.standard_normal(3)))
        cos_theta = np.dot(normal, unit(d))
        dist = np.linalg.norm(d)
        assert cos_theta > light.extent / dist, "the receiver sees the whole sphere"
        expected = cos_theta / dist**2
    else:
        pytest.skip(f"no exact irradiance known for {cls.type_name} lights: add one to EXACT")
    for importance in (False, True):
        e, se = irradiance(light, p, normal, importance, seed=seed)
        assert abs(e - expected) <= 5 * se + 1e-4 * expected
