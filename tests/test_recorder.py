"""The ray-tree recorder: a render records nothing, trace_pixel's tree adds up to the pixel."""

from __future__ import annotations

import sys
from collections import Counter

import numpy as np
import pytest

import rtref
from rtref.integrator.recorder import RayNode, Recorder, TreeLog
from rtref.resources import bundled_scene

SMALL = {"width": 32, "height": 24}
SCENES = {                      # bundled scenes, with few samples per pixel to stay quick
    "whitted": {},
    "bounces": {},
    "refraction_dense": {},
    "penumbra_glossy": {"spp": 4},
    "depth_of_field": {"spp": 4},
    "motion_blur": {"spp": 4},
}
PIXELS = [(16, 12), (5, 20), (27, 3)]


@pytest.fixture(scope="module", params=list(SCENES))
def rendered(request):
    """A bundled scene, its render settings and its image."""
    scene = rtref.load_scene(bundled_scene(request.param))
    settings = {**SMALL, **SCENES[request.param]}
    return scene, settings, rtref.render(scene, **settings).image


@pytest.mark.parametrize("x, y", PIXELS)
def test_the_tree_adds_up_to_the_rendered_pixel(rendered, x, y):
    """The contributions of a pixel's ray tree sum to its colour, which is the rendered pixel;
    shadow rays carry their light inside their parent's contribution."""
    scene, settings, image = rendered
    tree = rtref.trace_pixel(scene, x, y, **settings)
    assert tree.nodes, "an empty tree"
    total = np.sum([n.contribution for n in tree.nodes], axis=0)
    np.testing.assert_allclose(total, tree.color, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(tree.color, image[y, x], rtol=1e-9, atol=1e-9)
    for node in tree.nodes:
        if node.kind in ("shadow", "area_shadow"):
            assert not node.contribution.any() and node.light is not None
        for child in node.children:
            assert tree.nodes[child].parent == node.index
    eye = tree.by_kind("eye")
    assert len(eye) == settings.get("spp", scene.render.spp)
    assert all(n.parent == -1 and n.depth == 0 for n in eye)


def test_the_default_recorder_keeps_nothing():
    """Every hook of the render's Recorder returns None and leaves it without state."""
    r = Recorder()
    assert r.new_rays("eye", 0, child=None) is None
    for hook in ("misses", "hits", "contributions", "interfaces", "shadows"):
        assert getattr(r, hook) is not getattr(TreeLog, hook)
    assert r.misses(None, None, None) is None and r.hits(None, None) is None
    assert r.contributions(None, None) is None and r.interfaces(None, None, None, None, None) is None
    assert r.shadows(None, None, 0, None, None, None, None, None) is None
    assert vars(r) == {}


def calls_during(functions, run) -> Counter:
    """How many times each of ``functions`` is entered while ``run()`` runs (seen by the profiler hook)."""
    names = {f.__code__: f.__qualname__ for f in functions}
    calls = Counter()

    def profile(frame, event, arg):
        if event == "call" and frame.f_code in names:
            calls[names[frame.f_code]] += 1

    sys.setprofile(profile)
    try:
        run()
    finally:
        sys.setprofile(None)
    return calls


def test_a_render_creates_no_nodes():
    """A render uses the Recorder that does nothing: no TreeLog, no RayNode (trace_pixel does make them)."""
    scene = rtref.load_scene(bundled_scene("whitted"))
    made = (RayNode.__init__, TreeLog.__init__)
    result = {}
    assert calls_during(made, lambda: result.update(stats=rtref.render(scene, **SMALL).stats)) == {}
    assert sum(result["stats"]["rays"].values()) > 0
    calls = calls_during(made, lambda: rtref.trace_pixel(scene, 16, 12, **SMALL))   # the counters do count
    assert calls["TreeLog.__init__"] == 1 and calls["RayNode.__init__"] > 0
