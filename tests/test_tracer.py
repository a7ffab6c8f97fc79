"""The renderer's contract: stats, dtypes, seeds, ray trees, chunking, memory."""

import subprocess
import sys
import tracemalloc

import numpy as np
import pytest

import rtref
from rtref.context import render_context
from rtref.integrator.recorder import Recorder
from tests.scenes import plane, point_light, scene_dict, sphere

MATS = {"glass": {"color": [1, 1, 1], "diffuse": 0.0, "specular": 0.5, "shininess": 80.0,
                  "reflection": 0.1, "transmission": 0.85, "ior": 1.5},
        "mirror": {"color": [0.2, 0.2, 0.2], "reflection": 0.7},
        "floor": {"color": [0.9, 0.1, 0.1], "checker": {"color": [0.9, 0.9, 0.1], "size": 1.0}}}


def demo_scene(**render):
    d = scene_dict([sphere([-1.1, 0, 0], 1.0, "mirror"), sphere([1.0, 0, 0.8], 0.8, "glass"),
                    plane([0, -1, 0], material="floor")],
                   [point_light([-3, 5, 5]), point_light([4, 3, 2], intensity=0.5)], materials=MATS,
                   camera={"position": [0, 0.5, 6], "look_at": [0, 0, 0], "fov": 45.0},
                   background=[0.2, 0.3, 0.8], ambient=[0.1, 0.1, 0.1], **render)
    return rtref.load_scene(d)


def test_eye_rays_one_per_sample_and_kinds_named():
    result = rtref.render(demo_scene(), width=20, height=10)
    rays = result.stats["rays"]
    assert rays["eye"] == 200
    assert set(rays) == {"eye", "shadow", "reflection", "transmission"}
    assert result.image.shape == (10, 20, 3)
    assert result.stats["rays_total"] == sum(rays.values())


@pytest.mark.parametrize("x, y", [(0, 0), (10, 12), (21, 12), (31, 23), (8, 12)])
def test_trace_pixel_sums_to_the_rendered_pixel(x, y):
    scene = demo_scene()
    image = rtref.render(scene).image
    tree = rtref.trace_pixel(scene, x, y)
    total = sum(node.contribution for node in tree.nodes)
    np.testing.assert_allclose(tree.color, image[y, x], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(total, image[y, x], rtol=1e-12, atol=1e-15)


GLASS_PIXEL = (21, 12)   # a pixel of demo_scene() on the glass sphere


def test_trace_pixel_through_glass_has_a_transmission_subtree():
    scene = demo_scene()
    image = rtref.render(scene).image
    tree = rtref.trace_pixel(scene, *GLASS_PIXEL)
    eye = tree.nodes[0]
    assert eye.material == "glass" and (eye.n1, eye.n2) == (1.0, 1.5) and not eye.inside
    inside = tree.by_kind("transmission")[0]
    assert inside.parent == 0 and inside.inside and (inside.n1, inside.n2) == (1.5, 1.0)
    np.testing.assert_allclose(tree.color, image[GLASS_PIXEL[1], GLASS_PIXEL[0]], rtol=1e-12)
    for node in tree.nodes:
        for child in node.children:
            assert tree.nodes[child].parent == node.index


def test_trace_pixel_with_supersampling_matches_the_render():
    scene = demo_scene(sampler="jittered", spp=4)
    image = rtref.render(scene).image
    tree = rtref.trace_pixel(scene, *GLASS_PIXEL)
    assert len(tree.by_kind("eye")) == 4
    np.testing.assert_allclose(tree.color, image[GLASS_PIXEL[1], GLASS_PIXEL[0]], rtol=1e-12)


def test_float32_stays_float32_and_agrees_with_float64():
    r64 = rtref.render(demo_scene(), dtype="float64")
    r32 = rtref.render(demo_scene(), dtype="float32")
    assert r32.image.dtype == np.float32 and r64.image.dtype == np.float64
    # Edges (checker, silhouettes) may flip a few pixels; the bulk agrees closely.
    close = np.abs(r32.image - r64.image).max(axis=2) < 1e-3
    assert close.mean() > 0.97


class DtypeRecorder(Recorder):
    """Keeps the dtypes of the rays, the hits and the contributions the tracer tells it of."""

    def __init__(self):
        self.seen = []

    def hits(self, rays, hits):
        self.seen.append((rays.origin.dtype, rays.direction.dtype, rays.weight.dtype, hits.point.dtype,
                          hits.normal.dtype))

    def contributions(self, rays, contribution):
        self.seen.append((contribution.dtype,))


def test_float32_tracer_arrays_stay_float32():
    context = render_context(demo_scene(), dtype="float32")
    log = DtypeRecorder()
    context.render_rows(context.tracer(log), (0, context.settings.height))
    assert log.seen and all(dt == np.float32 for row in log.seen for dt in row)


def test_same_seed_same_image_and_chunking_does_not_matter():
    scene = demo_scene(sampler="jittered", spp=4)
    a = rtref.render(scene, seed=3).image
    b = rtref.render(scene, seed=3).image
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, rtref.render(scene, seed=4).image)
    c = rtref.render(rtref.load_scene(rtref.scene.scene_to_dict(scene)), seed=3, chunk_samples=64).image
    np.testing.assert_allclose(c, a, rtol=1e-12)


def test_weight_cutoff_trades_rays_for_accuracy():
    scene = demo_scene(max_depth=8)
    exact = rtref.render(scene, weight_cutoff=0.0)
    cut = rtref.render(scene, weight_cutoff=0.05)
    assert cut.stats["rays_total"] < exact.stats["rays_total"]
    error = np.abs(cut.image - exact.image).max()
    assert 0 < error < 0.05 * 1.5


def test_memory_stays_bounded_by_chunking():
    scene = demo_scene()
    peaks = []
    for size in (192, 384):
        tracemalloc.start()
        rtref.render(scene, width=size, height=size, chunk_samples=1 << 14)   # both sizes several chunks
        peaks.append(tracemalloc.get_traced_memory()[1])
        tracemalloc.stop()
    # 4 times the pixels, both above one chunk: only the image-sized arrays grow, so the
    # peak grows far less than 4 times (without chunks every per-ray array would).
    assert peaks[1] < 2.5 * peaks[0]


def test_render_arguments_are_checked():
    scene = demo_scene()
    with pytest.raises(ValueError, match="width"):
        rtref.render(scene, width=0)
    with pytest.raises(ValueError, match="max_depth"):
        rtref.render(scene, max_depth=-1)
    with pytest.raises(ValueError, match="dtype"):
        rtref.render(scene, dtype="int8")


def test_import_is_light_and_fast():
    code = ("import sys, time; t = time.perf_counter(); import rtref; dt = time.perf_counter() - t; "
            "heavy = [m for m in ('pyvista', 'colour', 'skimage', 'matplotlib', 'vtk') if m in sys.modules]; "
            "print(dt, heavy)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    seconds, heavy = out.split(" ", 1)
    assert heavy.strip() == "[]"
    assert float(seconds) < 0.5
