"""Both projections of ``rtref.camera.CAMERAS`` against the Camera interface.

Positions ``xy`` are in pixel units, ``y`` down; the camera frame is ``u`` (right), ``v``
(up), ``w`` (backwards), and the view direction ``-w`` points from the eye to ``look_at``.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings, strategies as st

from rtref.camera import CAMERAS, camera_frame
from rtref.camera import Camera

SOME = settings(max_examples=max(5, settings().max_examples // 10))   # 10 by default, 100 in ci

DTYPES = [np.float64, np.float32]
coordinate = st.floats(-5, 5, allow_subnormal=False)
point = st.tuples(coordinate, coordinate, coordinate)


@st.composite
def cameras(draw, kind):
    """A camera of projection ``kind`` whose ``up`` is not along its view direction, and an image size."""
    position, look_at = draw(point), draw(point)
    up = draw(st.tuples(*[st.floats(-1, 1)] * 3))
    view = np.subtract(look_at, position)
    assume(np.linalg.norm(view) > 0.5 and np.linalg.norm(up) > 0.2)
    assume(abs(np.dot(view, up)) < 0.95 * np.linalg.norm(view) * np.linalg.norm(up))
    camera = Camera(type=kind, position=position, look_at=look_at, up=tuple(np.divide(up, np.linalg.norm(up))),
                    fov=draw(st.floats(5, 150)), view_height=draw(st.floats(0.1, 10)))
    width = draw(st.integers(1, 400))
    return camera, width, draw(st.integers(max(1, width // 8), 8 * width))    # aspect ratios 1/8 .. 8


def view_direction(camera):
    d = np.subtract(camera.look_at, camera.position)
    return d / np.linalg.norm(d)


def rays(camera, width, height, xy, dtype):
    return CAMERAS[camera.type](camera, width, height, dtype).rays(np.asarray(xy, dtype=dtype))


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("kind", list(CAMERAS))
@given(data=st.data())
@SOME
def test_the_image_centre_looks_along_the_view_direction(kind, dtype, data):
    """The ray through the centre of the image points from the eye's side towards ``look_at``;
    every direction is unit and in the dtype of the positions."""
    camera, width, height = data.draw(cameras(kind))
    xy = np.random.default_rng(width * height).uniform(0, 1, (32, 2)) * [width, height]
    xy[0] = [width / 2, height / 2]
    origin, direction = rays(camera, width, height, xy, dtype)
    assert origin.dtype == direction.dtype == dtype and direction.shape == (32, 3)
    eps = 16 * np.finfo(dtype).eps
    half_width = CAMERAS[kind](camera, width, height).half_height() * width / height
    np.testing.assert_allclose(np.linalg.norm(direction, axis=1), 1, atol=eps)
    # x (2 / W) - 1 rounds to about eps, not 0: an error of eps times the image plane's half width
    np.testing.assert_allclose(direction[0], view_direction(camera), atol=eps * (1 + half_width))
    np.testing.assert_allclose(origin[0], camera.position,
                               atol=eps * (1 + np.abs(camera.position).max() + half_width))


@pytest.mark.parametrize("dtype", DTYPES)
@given(data=st.data())
@SOME
def test_perspective_rays_start_at_the_eye(dtype, data):
    camera, width, height = data.draw(cameras("perspective"))
    xy = np.random.default_rng(width).uniform(0, 1, (32, 2)) * [width, height]
    origin, _ = rays(camera, width, height, xy, dtype)
    np.testing.assert_array_equal(origin, np.broadcast_to(np.asarray(camera.position, dtype=dtype), origin.shape))


@pytest.mark.parametrize("dtype", DTYPES)
@given(data=st.data())
@SOME
def test_orthographic_rays_are_parallel_from_the_image_plane(dtype, data):
    """Every orthographic ray travels along the view direction, from the plane through the eye
    orthogonal to it."""
    camera, width, height = data.draw(cameras("orthographic"))
    xy = np.random.default_rng(height).uniform(0, 1, (32, 2)) * [width, height]
    origin, direction = rays(camera, width, height, xy, dtype)
    eps = 16 * np.finfo(dtype).eps
    np.testing.assert_allclose(direction, np.broadcast_to(view_direction(camera), direction.shape), atol=eps)
    offset = origin.astype(np.float64) - camera.position
    scale = 1 + np.abs(camera.position).max() + camera.view_height * max(width / height, 1)
    np.testing.assert_allclose(offset @ view_direction(camera), 0, atol=4 * eps * scale)


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("kind", list(CAMERAS))
@given(data=st.data())
@SOME
def test_the_image_edges_span_the_field_of_view(kind, dtype, data):
    """The midpoints of the top and right edges: ``tan(fov / 2)`` and ``tan(fov / 2) W / H`` off
    the axis (perspective, as the ratio of the direction's components), ``view_height / 2`` and
    ``(view_height / 2) W / H`` (orthographic, as the origin's offset); up is ``+v``, right ``+u``."""
    camera, width, height = data.draw(cameras(kind))
    u, v, w = camera_frame(camera)
    edges = [[width / 2, 0], [width, height / 2], [0, height], [0, 0]]    # top, right, bottom-left, top-left
    origin, direction = (a.astype(np.float64) for a in rays(camera, width, height, edges, dtype))
    aspect = width / height
    if kind == "perspective":
        half = np.tan(np.radians(camera.fov) / 2)
        forward = direction @ -w
        measured = np.stack([direction @ u, direction @ v], axis=1) / forward[:, None]
    else:
        half = camera.view_height / 2
        offset = origin - camera.position
        measured = np.stack([offset @ u, offset @ v], axis=1)
    expected = half * np.array([[0, 1], [aspect, 0], [-aspect, -1], [-aspect, 1]])
    if kind == "perspective":          # a ratio R of unit-vector components is good to eps (1 + R^2)
        scale = (1 + half * max(aspect, 1)) ** 2
    else:
        scale = 1 + half * max(aspect, 1) + np.abs(camera.position).max()
    np.testing.assert_allclose(measured, expected, atol=64 * np.finfo(dtype).eps * scale)


def test_the_registry_names_the_projections():
    assert set(CAMERAS) == set(Camera.__dataclass_fields__["type"].metadata["key"].checker.options)
    for name, cls in CAMERAS.items():
        assert cls.type_name == name



class _Mirror(CAMERAS["perspective"]):
    """A toy projection: the perspective camera's image mirrored left to right."""

    type_name = "mirror"

    def pinhole_rays(self, xy):
        return super().pinhole_rays(np.stack([self.width - xy[:, 0], xy[:, 1]], axis=1))


def test_a_camera_is_one_class_and_one_registry_line(monkeypatch):
    """The scene format, its reference and the renderer take a camera as soon as it is registered."""
    import importlib.util
    from pathlib import Path

    import rtref

    monkeypatch.setitem(CAMERAS, "mirror", _Mirror)
    spec = importlib.util.spec_from_file_location(
        "make_scene_format", Path(__file__).resolve().parent.parent / "docs" / "make_scene_format.py")
    docs = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(docs)
    assert '"perspective" \\| "orthographic" \\| "mirror"' in docs.reference()
    scene = {"render": {"width": 16, "height": 12}, "camera": {"position": [0, 0, 5], "look_at": [0, 0, 0]},
             "materials": {"m": {"color": [1, 1, 1]}}, "lights": [{"type": "point", "position": [0, 0, 5]}],
             "objects": [{"type": "sphere", "center": [1, 0, 0], "radius": 0.5, "material": "m"}]}
    image = rtref.render(scene, progress=False).image
    mirrored = rtref.render({**scene, "camera": {**scene["camera"], "type": "mirror"}}, progress=False).image
    assert image[:, 8:].sum() > 0 and image[:, :8].sum() == 0          # the sphere on the right
    np.testing.assert_allclose(mirrored, image[:, ::-1], atol=1e-12)
