"""Visible tests of disk.py: the concentric map and points on a disk, against exact statistics.

Run them with ``python -m pytest`` in this folder. The grader checks the same properties
with more samples, and compares your concentric map with rtref's.
"""

import math

import numpy as np
from hypothesis import Phase, given, settings
from hypothesis import strategies as st

import disk as hw

# hypothesis: examples per test; no "explain" phase, so that a failure is reported at once
SETTINGS = settings(max_examples=40, deadline=None, phases=[p for p in Phase if p != Phase.explain])

units = (st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1)).map(np.array)
         .filter(lambda v: np.linalg.norm(v) > 0.1).map(lambda v: v / np.linalg.norm(v)))
AXES = [np.array(v, dtype=float) for v in [(0, 0, 1), (0, 0, -1), (1, 0, 0), (0, 1, 0)]]


def test_concentric_disk_hand_values():
    got = np.asarray(hw.concentric_disk(np.array([[1.0, 0.5], [0.5, 0.5], [0.5, 1.0], [0.0, 0.5]])))
    np.testing.assert_allclose(got, [[1, 0], [0, 0], [0, 1], [-1, 0]], atol=1e-12)


@SETTINGS
@given(st.lists(st.tuples(st.floats(0, 1), st.floats(0, 1)), min_size=1, max_size=20))
def test_concentric_disk_lands_in_the_disk(points):
    got = np.asarray(hw.concentric_disk(np.array(points)))
    assert got.shape == (len(points), 2) and np.all(np.isfinite(got))
    assert np.all(np.hypot(got[:, 0], got[:, 1]) <= 1 + 1e-12)


def test_concentric_disk_is_uniform():
    u = np.random.default_rng(5).random((20000, 2))
    p = np.asarray(hw.concentric_disk(u))
    r2 = p[:, 0] ** 2 + p[:, 1] ** 2  # uniform over the disk: r^2 is uniform in [0, 1]
    counts, _ = np.histogram(r2, bins=10, range=(0, 1))
    assert counts.min() > 1800 and counts.max() < 2200
    angle = np.arctan2(p[:, 1], p[:, 0])
    counts, _ = np.histogram(angle, bins=8, range=(-math.pi, math.pi))
    assert counts.min() > 2200 and counts.max() < 2800


def test_concentric_disk_is_continuous():
    t = np.linspace(0, 1, 2001)
    for path in (np.stack([t, 0.3 + 0 * t], 1), np.stack([0.7 + 0 * t, t], 1), np.stack([t, t], 1)):
        p = np.asarray(hw.concentric_disk(path))
        assert np.max(np.linalg.norm(np.diff(p, axis=0), axis=1)) < 0.01, "a jump: neighbours map far apart"


@SETTINGS
@given(st.one_of(st.sampled_from(AXES), units), st.floats(0.1, 3))
def test_disk_points_lie_on_the_disk(n, radius):
    c = np.array([1.0, -2.0, 0.5])
    u = np.random.default_rng(1).random((500, 2))
    p = np.asarray(hw.disk_points(c, n, radius, u))
    assert p.shape == (500, 3) and np.all(np.isfinite(p))
    np.testing.assert_allclose((p - c) @ n, 0, atol=1e-9)  # in the plane of the disk
    s = np.linalg.norm(p - c, axis=1)
    assert np.all(s <= radius * (1 + 1e-12))
    np.testing.assert_allclose(s, radius * np.linalg.norm(np.asarray(hw.concentric_disk(u)), axis=1), atol=1e-9)
