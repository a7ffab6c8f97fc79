"""Tests of the viewer's meshes and of its BVH view (one ray's boxes, level by level).

The state part (stepping through the levels, the panel) runs without pyvista on boxes made
by hand; the boxes of a real mesh come from the engine's BVH and are checked against the
ray (every box entered holds a stretch of it, each level's boxes are children of the level
before); the drawing is tested off screen, as in ``tests/test_viewer.py``.
"""

from __future__ import annotations

import numpy as np
import pytest

from rtref.integrator.raytree import RayNode, RayTree
from rtref.viewer.bvh_steps import BoxLevels, first_mesh_ray, mesh_bvhs, visited_boxes

from test_viewer import offscreen  # noqa: E402  (the same off-screen probe)


def hand_boxes() -> BoxLevels:
    """Three levels: the root, two children, and one leaf of 4 triangles below each child."""
    lower = np.array([[0, 0, 0], [0, 0, 0], [1, 0, 0], [0, 0, 0], [1, 0, 0]], float)
    upper = np.array([[2, 1, 1], [1, 1, 1], [2, 1, 1], [0.5, 1, 1], [1.5, 1, 1]], float)
    return BoxLevels(lower, upper, np.array([0, 1, 1, 2, 2]), np.zeros(5, np.int64), np.arange(5),
                     np.array([0, 0, 0, 4, 3]))


def two_ray_tree() -> RayTree:
    z = np.zeros(3)
    nodes = [RayNode(0, -1, "eye", 0, 0, z, np.array([0.0, 0, -1]), 2.0, True, point=z, normal=z, object_index=0),
             RayNode(1, 0, "reflection", 1, 0, z, np.array([0.0, 1, 0]), 1.0, True, point=z, normal=z,
                     object_index=1)]
    nodes[0].children.append(1)
    return RayTree(3, 2, nodes, z)


def test_the_state_steps_through_a_rays_bvh_levels_without_pyvista():
    from rtref.viewer.state import ViewerState
    state = ViewerState()
    state.set_tree(two_ray_tree())
    assert state.set_step(0) == 0 and state.n_steps == 2
    boxes = hand_boxes()
    assert state.set_bvh(boxes, 1) == 2 and state.n_steps == 3     # at the last level, as a tree is
    assert state.boxes_shown().all() and state.boxes_highlighted().tolist() == [False] * 3 + [True] * 2
    assert state.set_step(1) == 1 and state.boxes_shown().tolist() == [True] * 3 + [False] * 2
    assert state.set_step(9) == 2 and state.prev_step() == 1 and state.current == 1   # its ray stays selected
    assert state.highlighted().tolist() == [1] and state.visible().all()   # the tree drawn up to that ray
    assert not state.cycle_node(+1)
    text = state.panel_text()
    assert "BVH of ray 1 (reflection)" in text and "level 1 of 2" in text
    assert "2 boxes entered, 0 triangles tested" in text and "levels 0..1: 3 boxes, 0 triangles" in text
    state.last_step()
    assert "2 boxes entered, 7 triangles tested" in state.panel_text()
    assert state.clear_bvh() == 0 and state.n_steps == 2 and state.bvh is None   # back where the tree was
    state.set_bvh(boxes, 0)
    state.set_tree(two_ray_tree())
    assert state.bvh is None                                          # a new tree: no boxes of an old ray
    with pytest.raises(ValueError, match="node"):
        state.set_bvh(boxes, 5)
    empty = BoxLevels(*(np.zeros((0, 3)),) * 2, *(np.zeros(0, np.int64),) * 4)
    assert state.set_bvh(empty, 0) == 0 and "misses the root box" in state.panel_text()


def test_the_bvh_steps_need_no_pyvista():
    import subprocess
    import sys
    code = "import sys; sys.modules['pyvista'] = None\nimport rtref.viewer.bvh_steps, rtref.viewer.state\n"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


def test_box_wireframes_have_the_twelve_edges_of_each_box():
    pytest.importorskip("pyvista")
    from rtref.viewer.scene_meshes import box_wireframes
    lower, upper = np.array([[0, 0, 0], [1, 2, 3]], float), np.array([[1, 2, 3], [2, 2.5, 4]], float)
    mesh = box_wireframes(lower, upper, [0, 3])
    assert mesh.n_points == 16 and mesh.n_lines == 24
    assert mesh.cell_data["level"].tolist() == [0] * 12 + [3] * 12
    ends = mesh.lines.reshape(-1, 3)[:, 1:]
    step = mesh.points[ends[:, 1]] - mesh.points[ends[:, 0]]
    assert (np.count_nonzero(step, axis=1) == 1).all()               # each edge along one axis
    for b in range(2):                                                # 4 edges along each axis, the box's size
        lengths = np.sort(np.abs(step[12 * b:12 * (b + 1)]).max(axis=1))
        assert np.allclose(lengths, np.repeat(np.sort(upper[b] - lower[b]), 4))


# -- a real mesh ----------------------------------------------------------------------------

def mesh_scene(width=32, height=24):
    import rtref
    v = np.array([[-1, 0, -1], [1, 0, -1], [1, 0, 1], [-1, 0, 1], [0, 1.5, 0]], float)
    f = np.array([[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4], [0, 2, 1], [0, 3, 2]])
    return rtref.load_scene({
        "render": {"width": width, "height": height, "max_depth": 2},
        "camera": {"position": [0.0, 1.0, 4.0], "look_at": [0.0, 0.6, 0.0], "fov": 45.0},
        "materials": {"clay": {"color": [0.8, 0.4, 0.2]}, "floor": {"color": [0.8, 0.8, 0.8]}},
        "lights": [{"type": "point", "position": [2.0, 5.0, 3.0]}],
        "objects": [{"type": "mesh", "vertices": v, "faces": f, "material": "clay", "position": [0.0, 0.2, 0.0],
                     "smooth": False},
                    {"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "floor"}],
    })


def _bundled(name):
    from rtref.resources import resolve_scene_path
    return resolve_scene_path(name)


def slab(o, d, lo, hi):
    """The stretch ``(near, far)`` of the ray ``o + t d`` inside the box (near > far: outside)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        t0, t1 = (lo - o) / d, (hi - o) / d
    return max(np.nanmax(np.minimum(t0, t1)), 0.0), np.nanmin(np.maximum(t0, t1))


def test_the_boxes_a_ray_visits_hold_it_and_go_down_the_tree():
    import rtref
    scene = mesh_scene()
    bvhs = mesh_bvhs(scene)
    assert list(bvhs) == [0]                                          # the mesh, not the plane
    mesh = bvhs[0]
    bvh, (lower, _) = mesh.bvh, mesh.boxes(0)
    tree = rtref.trace_pixel(scene, 16, 10)
    node = first_mesh_ray(tree, bvhs)
    assert node == 0 and tree.nodes[0].object_index == 0              # the eye ray hits the pyramid
    ray = tree.nodes[node]
    boxes = visited_boxes(scene, ray.origin, ray.direction, bvhs)
    assert boxes.n_levels >= 2 and boxes.node[boxes.level == 0].tolist() == [0]   # the root first
    for k in range(len(boxes)):
        near, far = slab(ray.origin, ray.direction, boxes.lower[k], boxes.upper[k])
        assert near <= far + 1e-12                                     # the ray passes through the box
        assert np.allclose(boxes.lower[k], lower[boxes.node[k]])     # in scene coordinates
        if boxes.level[k] > 0:                                         # its parent was entered one level up
            parents = boxes.node[boxes.level == boxes.level[k] - 1]
            assert any(boxes.node[k] in bvh.children(p) for p in parents)
    assert boxes.triangles.sum() == sum(len(bvh.triangles(n)) for n in boxes.node)
    assert boxes.triangles.sum() >= 1                                  # it reached a leaf and tested its triangles
    miss = visited_boxes(scene, np.array([0.0, 5.0, 4.0]), np.array([0.0, 1.0, 0.0]), bvhs)
    assert len(miss) == 0 and miss.n_levels == 0                       # a ray away from the mesh enters nothing


@offscreen
def test_a_mesh_is_drawn_as_its_triangles():
    from rtref.viewer.scene_kinds import shape_triangles
    from rtref.viewer.scene_meshes import scene_extent, shape_item
    scene = mesh_scene()
    v0, v1, v2 = shape_triangles(scene.objects[0])
    mesh, style = shape_item(scene.objects[0], scene.materials["clay"], scene_extent(scene))
    assert mesh.n_cells == len(v0) == 6 and mesh.n_points == 5         # shared corners merged
    assert style["smooth_shading"] is False
    assert np.allclose(np.sort(mesh.points, axis=0), np.sort(np.unique(np.vstack([v0, v1, v2]), axis=0), axis=0))
    assert shape_triangles(scene.objects[1]) is None                   # a plane is not made of triangles
    import rtref
    from rtref.viewer.scene_kinds import is_smooth
    knot = rtref.load_scene(_bundled("mesh_knot")).objects
    assert [is_smooth(o) for o in knot if shape_triangles(o) is not None] == [True]   # normals from its file


@offscreen
def test_the_viewer_steps_through_the_boxes_of_one_ray(tmp_path):
    import rtref
    from rtref.viewer import RayTreeViewer
    scene = mesh_scene()
    v = RayTreeViewer(scene, image=rtref.render(scene).image, pixel=(16, 10), off_screen=True, window_size=(480, 360))
    tree_steps = v.n_steps
    shot_tree = v.plotter.screenshot(None, return_img=True)
    levels = v.show_bvh()
    assert levels >= 2 and v.n_steps == levels and v.state.bvh_node == 0
    boxes = v.state.bvh
    for k in range(levels):
        v.set_step(k)
        assert v.visible_boxes() == (int((boxes.level <= k).sum()), int((boxes.level == k).sum()))
    v.screenshot(tmp_path / "level0.png", step=0)
    assert (tmp_path / "level0.png").stat().st_size > 1000
    v.set_step(levels - 1)
    last = v.plotter.screenshot(None, return_img=True)
    assert np.abs(last.astype(int) - shot_tree.astype(int)).sum() > 0   # the boxes are drawn
    v.toggle_bvh()                                                       # the key b: back to the tree
    assert v.state.bvh is None and v.n_steps == tree_steps and v.visible_boxes() == (0, 0)
    v.close()


@offscreen
def test_view_command_shows_the_boxes_of_a_pixels_ray(tmp_path, capsys):
    from rtref.cli import main
    scene_file = tmp_path / "pyramid.toml"
    scene_file.write_text(PYRAMID_TOML)
    out = tmp_path / "bvh.png"
    assert main(["view", str(scene_file), "--pixel", "16,10", "--size", "32x24", "--bvh", "--step", "1",
                 "--screenshot", str(out)]) == 0
    assert out.stat().st_size > 1000
    assert main(["view", str(scene_file), "--size", "32x24", "--bvh", "--screenshot", str(out)]) == 2
    assert "--bvh: expected --pixel" in capsys.readouterr().err
    assert main(["view", str(scene_file), "--pixel", "16,10", "--size", "32x24", "--bvh", "99",
                 "--screenshot", str(out)]) == 2
    assert "bvh: expected a ray of the pixel's tree" in capsys.readouterr().err


PYRAMID_TOML = """
[render]
width = 32
height = 24
max_depth = 2

[camera]
position = [0.0, 1.0, 4.0]
look_at = [0.0, 0.6, 0.0]
fov = 45.0

[materials.clay]
color = [0.8, 0.4, 0.2]

[[lights]]
type = "point"
position = [2.0, 5.0, 3.0]

[[objects]]
type = "mesh"
material = "clay"
position = [0.0, 0.2, 0.0]
vertices = [[-1, 0, -1], [1, 0, -1], [1, 0, 1], [-1, 0, 1], [0, 1.5, 0]]
faces = [[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4], [0, 2, 1], [0, 3, 2]]
"""
