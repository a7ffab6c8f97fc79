"""Triangle meshes: the watertight intersection, the BVH against brute force, the scene format's errors, renders."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings, strategies as st

import rtref
from rtref.integrator.kernels import Kernels
from rtref.scene.load import SceneWarning
from rtref.shapes.bvh import BVH
from rtref.shapes.triangle import Shear, intersect_triangle, intersect_watertight, watertight_pairs

FEW = settings(max_examples=max(5, settings().max_examples // 10))


def brute_force(origin, direction, v0, v1, v2):
    """Every ray against every triangle with the watertight test: ``t`` (N, F)."""
    n, f = len(origin), len(v0)
    ray, tri = np.repeat(np.arange(n), f), np.tile(np.arange(f), n)
    t, _, _ = watertight_pairs(origin, Shear(direction), ray, v0[tri], v1[tri], v2[tri])
    return t.reshape(n, f)


def unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def icosphere(level):
    m = trimesh.creation.icosphere(subdivisions=level)
    return m, m.triangles[:, 0], m.triangles[:, 1], m.triangles[:, 2]


# --------------------------------------------------------------------------- the intersection


def test_moller_trumbore_and_watertight_agree_on_random_triangles():
    rng = np.random.default_rng(3)
    v0, v1, v2 = rng.normal(size=(3, 5000, 3))
    o = 3 * rng.normal(size=(5000, 3))
    d = unit((v0 + v1 + v2) / 3 + rng.normal(size=(5000, 3)) - o)
    a, b = intersect_triangle(o, d, v0, v1, v2), intersect_watertight(o, d, v0, v1, v2)
    hit = np.isfinite(a[0])
    assert 100 < hit.sum() < 4900
    # a ray so close to an edge that the two tests differ is vanishingly rare here
    np.testing.assert_array_equal(np.isfinite(b[0]), hit)
    for x, y in zip(a, b):
        np.testing.assert_allclose(x[hit], y[hit], rtol=1e-9, atol=1e-12)


def test_parallel_rays_and_rays_behind_miss():
    v0, v1, v2 = np.array([[0.0, 0, 0]]), np.array([[1.0, 0, 0]]), np.array([[0.0, 1, 0]])
    for f in (intersect_triangle, intersect_watertight):
        t, _, _ = f(np.array([[0.2, 0.2, 1.0]]), np.array([[1.0, 0, 0]]), v0, v1, v2)   # parallel
        assert np.isinf(t).all()
        t, _, _ = f(np.array([[0.2, 0.2, 1.0]]), np.array([[0.0, 0, 1]]), v0, v1, v2)   # behind
        assert np.isinf(t).all()
        t, u, v = f(np.array([[0.2, 0.3, 1.0]]), np.array([[0.0, 0, -1]]), v0, v1, v2)
        np.testing.assert_allclose([t[0], u[0], v[0]], [1.0, 0.2, 0.3])


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
@pytest.mark.parametrize("level", [1, 3])
def test_rays_from_inside_at_edges_and_vertices_all_hit(level, dtype):
    """Rays from inside a closed mesh aimed exactly at its vertices and edge midpoints never slip through."""
    m, v0, v1, v2 = icosphere(level)
    bvh = BVH(v0, v1, v2)
    edges = m.vertices[m.edges_unique].mean(axis=1)
    targets = np.concatenate([m.vertices, edges, np.einsum("eij,i->ej", m.vertices[m.edges_unique], [0.3, 0.7])])
    rng = np.random.default_rng(level)
    for origin in [np.zeros(3), *(0.4 * rng.uniform(-1, 1, (4, 3)))]:
        o = np.broadcast_to(origin, targets.shape).astype(dtype)
        d = unit(targets - origin).astype(dtype)
        t, tri = bvh.traverse(o, d)
        assert np.isfinite(t).all() and (tri >= 0).all(), f"{np.isinf(t).sum()} rays slipped through"


def test_hit_counts_along_lines_through_the_mesh_are_even():
    """A line through a closed mesh crosses it an even number of times, also through its vertices and edges.

    Each line passes through a point inside (so it is not a tangent touching one vertex) and
    through a vertex or an edge's midpoint; the ray starts outside, on the line.
    """
    m, v0, v1, v2 = icosphere(2)
    edges = m.vertices[m.edges_unique].mean(axis=1)
    rng = np.random.default_rng(0)
    targets = np.concatenate([m.vertices, edges])
    inside = 0.5 * rng.uniform(-1, 1, (len(targets), 3))
    d = unit(targets - inside)
    start = inside - 4 * d
    t = brute_force(start, d, v0, v1, v2)
    for row in t:
        hits = np.sort(row[np.isfinite(row)])
        crossings = 1 + np.count_nonzero(np.diff(hits) > 1e-9) if len(hits) else 0   # triangles met at one point count once
        assert crossings % 2 == 0 and crossings > 0


# --------------------------------------------------------------------------- the BVH


@st.composite
def soups(draw):
    """A triangle soup of 1 to 120 triangles and a batch of rays."""
    seed = draw(st.integers(0, 2**32 - 1))
    n = draw(st.integers(1, 120))
    rng = np.random.default_rng(seed)
    centres = rng.uniform(-2, 2, (n, 1, 3))
    tri = centres + draw(st.sampled_from([0.05, 0.5, 2.0])) * rng.normal(size=(n, 3, 3))
    o = rng.uniform(-4, 4, (64, 3))
    d = unit(rng.uniform(-2, 2, (64, 3)) - o)
    d[:8, 0] = 0.0                   # rays in the planes of the boxes' faces, and -0.0 components
    d[8:16, 1] = -0.0
    return tri[:, 0], tri[:, 1], tri[:, 2], o, unit(d), draw(st.integers(1, 8)), draw(st.sampled_from([2, 4]))


@FEW
@given(soups())
def test_bvh_structure_and_traversal_match_brute_force(soup):
    v0, v1, v2, o, d, leaf, width = soup
    bvh = BVH(v0, v1, v2, leaf_size=leaf, width=width)
    leaves = np.flatnonzero(bvh.first < 0)
    held = np.concatenate([bvh.triangles(k) for k in leaves])
    assert np.array_equal(np.sort(held), np.arange(len(v0)))                    # each in exactly one leaf
    inner = np.flatnonzero(bvh.first >= 0)
    for k in range(bvh.width):
        child = bvh.first[inner] + k
        assert (bvh.lower[child] >= bvh.lower[inner]).all() and (bvh.upper[child] <= bvh.upper[inner]).all()
        assert (bvh.depth[child] == bvh.depth[inner] + 1).all()
    for k in leaves:
        tri = bvh.triangles(k)
        for v in (v0, v1, v2):
            assert (v[tri] >= bvh.lower[k]).all() and (v[tri] <= bvh.upper[k]).all()
    expected = brute_force(o, d, v0, v1, v2)
    t, tri = bvh.traverse(o, d)
    np.testing.assert_array_equal(t, expected.min(axis=1))                      # bit for bit
    hit = np.isfinite(t)
    np.testing.assert_array_equal(expected[np.flatnonzero(hit), tri[hit]], t[hit])
    assert (tri[~hit] == -1).all()
    tmax = np.random.default_rng(0).uniform(0, 6, len(o))
    s, _ = bvh.traverse(o, d, tmax=tmax, any_hit=True)
    np.testing.assert_array_equal(np.isfinite(s), (expected < tmax[:, None]).any(axis=1))


def test_chunks_of_rays_and_the_first_descent_change_no_hit(monkeypatch):
    """Rays of every direction, in chunks of 7 or all at once, with the first descent or without, hit alike."""
    import rtref.shapes.bvh as bvh_module

    _, v0, v1, v2 = icosphere(3)
    rng = np.random.default_rng(5)
    o = 3 * unit(rng.normal(size=(300, 3)))
    d = unit(1.2 * unit(rng.normal(size=(300, 3))) * rng.uniform(0, 1, (300, 1)) - o)   # all enter the root box
    bvh = BVH(v0, v1, v2)
    t, tri = bvh.traverse(o, d)
    np.testing.assert_array_equal(t, brute_force(o, d, v0, v1, v2).min(axis=1))
    assert 100 < np.isfinite(t).sum() < 300
    assert bvh_module.enters_box(o, d, np.full(len(o), np.inf), bvh.lower[0], bvh.upper[0]).all()
    plain = bvh_module.Wavefront(bvh, o, d, np.full(len(o), np.inf))
    plain.run(record=[])                                          # recording: no first descent
    np.testing.assert_array_equal(np.where(plain.slot < len(v0), plain.t_best, np.inf), t)
    o32, d32 = o.astype(np.float32), d.astype(np.float32)
    t32, _ = bvh.traverse(o32, d32)
    monkeypatch.setattr(bvh_module, "CHUNK", 7)
    t7, _ = bvh.traverse(o32, d32)
    np.testing.assert_array_equal(t7, t32)
    np.testing.assert_array_equal(np.isfinite(t32), np.isfinite(t))


def test_visits_are_levels_from_the_root():
    _, v0, v1, v2 = icosphere(3)
    bvh = BVH(v0, v1, v2)
    levels = bvh.visits([0.0, 0.0, 3.0], [0.0, 0.01, -1.0])
    assert levels[0].tolist() == [0]
    for depth, nodes in enumerate(levels):
        assert (bvh.depth[nodes] == depth).all()
    assert bvh.visits([0.0, 0.0, 3.0], [0.0, 0.0, 1.0]) == []              # away from the mesh


def test_a_kernel_replaced_renders_the_mesh():
    """A student's intersect_triangle reaches the mesh: the render agrees with rtref's own to rounding."""
    calls = []

    def mine(o, d, v0, v1, v2):
        calls.append(len(o))
        return intersect_triangle(o, d, v0, v1, v2)

    scene = mesh_scene(level=2)
    own = rtref.render(scene, width=32, height=24)
    theirs = rtref.render(scene, width=32, height=24, kernels=Kernels(intersect_triangle=mine))
    assert calls and theirs.stats["kernels_replaced"] == ["intersect_triangle"]
    assert np.abs(own.image - theirs.image).max() < 1e-6


# --------------------------------------------------------------------------- scenes


def mesh_scene(level=2, material="red", **mesh):
    m = trimesh.creation.icosphere(subdivisions=level)
    return {
        "render": {"width": 48, "height": 36},
        "camera": {"position": [0, 0.5, 5], "look_at": [0, 0, 0]},
        "materials": {"red": {"color": [0.8, 0.2, 0.2]},
                      "glass": {"transmission": 0.9, "ior": 1.5, "reflection": 0.1},
                      "floor": {"color": [0.7, 0.7, 0.7]}},
        "lights": [{"type": "point", "position": [3, 5, 5]}],
        "objects": [{"type": "mesh", "vertices": m.vertices, "faces": m.faces, "material": material} | mesh,
                    {"type": "plane", "point": [0, -1, 0], "normal": [0, 1, 0], "material": "floor"}],
    }


def test_tiles_and_chunks_give_the_same_image():
    scene = mesh_scene(material="glass", smooth=True)
    whole = rtref.render(scene)
    tiled = rtref.render(scene, tile_rows=5)
    np.testing.assert_array_equal(whole.image, tiled.image)
    assert whole.stats["meshes"]["triangles"] == 320 and whole.stats["meshes"]["bvh_build_seconds"] > 0
    assert "transmission" in whole.stats["effects"] and whole.image.max() > 0


def test_no_bvh_for_a_scene_without_meshes():
    r = rtref.render({"materials": {"m": {}}, "objects": [{"type": "sphere", "center": [0, 1, 0], "radius": 1,
                                                             "material": "m"}]}, width=8, height=6)
    assert "meshes" not in r.stats


def test_a_mesh_far_from_the_origin_renders_as_near_it_in_float32():
    near = mesh_scene(position=[0, 0, 0])
    far = mesh_scene(position=[0, 0, 0])
    shift = [3000.0, 0, 0]
    far["objects"][0]["position"] = shift
    far["camera"] = {"position": [3000, 0.5, 5], "look_at": [3000, 0, 0]}
    far["lights"] = [{"type": "point", "position": [3003, 5, 5]}]
    far["objects"][1]["point"] = [3000, -1, 0]
    a = rtref.render(near, dtype="float32").image
    b = rtref.render(far, dtype="float32").image
    assert np.mean(np.abs(a - b) > 1e-2) < 0.01


def test_a_moving_mesh_blurs():
    scene = mesh_scene(velocity=[1.0, 0, 0])
    scene["camera"]["shutter"] = [0.0, 1.0]
    still = rtref.render(mesh_scene(), sampler="jittered", spp=4)
    moving = rtref.render(scene, sampler="jittered", spp=4)
    assert "motion_blur" in moving.stats["effects"]
    assert np.abs(still.image - moving.image).mean() > 1e-3


# --------------------------------------------------------------------------- the scene format's errors


def load_mesh(**mesh):
    return rtref.load_scene({"materials": {"m": {}}, "objects": [{"type": "mesh", "material": "m"} | mesh]},
                            name="x.toml")


def test_errors_are_one_line(tmp_path):
    cube = trimesh.creation.box()
    with pytest.raises(rtref.SceneError, match=r"^x.toml: objects\[0\]: face 0 .* but there are 2 vertices"):
        load_mesh(vertices=[[0, 0, 0], [1, 0, 0]], faces=[[0, 1, 2]])
    with pytest.raises(rtref.SceneError, match=r"objects\[0\]: expected either 'file' or 'vertices'"):
        load_mesh()
    with pytest.raises(rtref.SceneError, match=r"no triangle of non-zero area \(1 degenerate\)"):
        load_mesh(vertices=[[0, 0, 0], [1, 0, 0], [2, 0, 0]], faces=[[0, 1, 2]])
    for far in (1e300, -2e6):   # beyond the coordinates of the format: never an overflow in a render
        with pytest.raises(rtref.SceneError, match=r"objects\[0\]: vertex 1 of the arrays given: expected "
                                                   r"coordinates in \[-1e\+06, 1e\+06\], got"):
            load_mesh(vertices=[[0, 0, 0], [far, 0, 0], [0, 1, 0]], faces=[[0, 1, 2]])
    with pytest.raises(rtref.SceneError, match=r"objects\[0\].faces: expected an array of rows of 3 integers"):
        load_mesh(vertices=cube.vertices, faces=[[0, 1, 2, 3]])
    scene_file = tmp_path / "s.toml"
    scene_file.write_text('[materials.m]\n[[objects]]\ntype = "mesh"\nfile = "no.ply"\nmaterial = "m"\n')
    with pytest.raises(rtref.SceneError, match=r"objects\[0\].file: mesh file not found: .*no.ply"):
        rtref.load_scene(scene_file)
    (tmp_path / "no.ply").write_bytes(b"ply\nformat nonsense\n")
    with pytest.raises(rtref.SceneError, match=r"objects\[0\].file: cannot read the mesh file"):
        rtref.load_scene(scene_file)


def test_degenerate_triangles_are_dropped_and_counted(tmp_path):
    cube = trimesh.creation.box()
    faces = np.concatenate([cube.faces, [[0, 0, 1]]])
    scene = load_mesh(vertices=cube.vertices, faces=faces)
    assert scene.objects[0].data.degenerate == 1 and len(scene.objects[0].data.faces) == 12
    cube.export(tmp_path / "cube.ply")
    (tmp_path / "s.toml").write_text('[materials.m]\n[[objects]]\ntype = "mesh"\nfile = "cube.ply"\nmaterial = "m"\n')
    assert len(rtref.load_scene(tmp_path / "s.toml").objects[0].data.faces) == 12     # relative to the scene


def test_open_glass_is_warned_about():
    m = trimesh.creation.icosphere(subdivisions=1)
    with pytest.warns(SceneWarning, match="not closed"):
        rtref.load_scene({"materials": {"g": {"transmission": 0.9, "ior": 1.5}},
                          "objects": [{"type": "mesh", "vertices": m.vertices, "faces": m.faces[1:],
                                       "material": "g"}]})
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load_mesh(vertices=m.vertices, faces=m.faces[1:])        # open, but opaque: no warning


# --------------------------------------------------------------------------- against trimesh and the sphere


def test_nearest_hits_agree_with_trimesh():
    """Same triangle and distance (1e-9 relative) as trimesh's own intersector, on random rays and rays at edges."""
    pytest.importorskip("rtree")          # trimesh's intersector needs its r-tree
    from trimesh.ray.ray_triangle import RayMeshIntersector

    m, v0, v1, v2 = icosphere(3)
    rng = np.random.default_rng(5)
    o = 3 * unit(rng.normal(size=(400, 3)))
    d = unit(rng.uniform(-1.2, 1.2, (400, 3)) - o)
    edge_at = np.einsum("eij,i->ej", m.vertices[m.edges_unique[:200]], [0.4, 0.6])
    edge_o = edge_at + 2 * unit(unit(edge_at) + 0.5 * rng.uniform(-1, 1, (200, 3)))   # in front of the edge
    edge_d = unit(edge_at - edge_o)
    origin, direction = np.concatenate([o, edge_o]), np.concatenate([d, edge_d])
    t, tri = BVH(v0, v1, v2).traverse(origin, direction)
    points, ray, theirs = RayMeshIntersector(m).intersects_location(origin, direction, multiple_hits=False)
    random = ray < 400
    assert np.array_equal(np.sort(ray[random]), np.flatnonzero(np.isfinite(t[:400])))   # the same rays hit
    assert np.array_equal(tri[ray[random]], theirs[random])                           # the same triangle
    np.testing.assert_allclose(t[ray], np.linalg.norm(points - origin[ray], axis=1), rtol=1e-9)
    # every ray aimed at an edge hits (trimesh's own test, not watertight, lets a few through)
    assert np.isfinite(t[400:]).all()
    edge_faces = [set(np.flatnonzero((np.sort(m.faces, axis=1)[:, :, None] == e).any(1).all(1)))
                  for e in np.sort(m.edges_unique[:200], axis=1)]
    assert all(tri[400 + i] in faces for i, faces in enumerate(edge_faces))          # one of the edge's two faces


def psnr(a, b) -> float:
    return float(10 * np.log10(1.0 / np.mean((np.clip(a, 0, 1) - np.clip(b, 0, 1)) ** 2)))


@pytest.mark.parametrize("material", ["red", "glass"])
def test_an_icosphere_converges_to_the_sphere(material):
    """Silhouette, Lambert shading and the refracted image converge to the analytic sphere's as subdivision grows."""
    sphere = mesh_scene(material=material)
    sphere["objects"][0] = {"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": material}
    reference = rtref.render(sphere, width=64, height=48).image
    scores = [psnr(rtref.render(mesh_scene(level, material=material, smooth=True), width=64, height=48).image,
                   reference) for level in (1, 2, 3, 4)]
    print(material, "PSNR per subdivision level 1-4:", [round(s, 1) for s in scores])
    # measured: opaque 31.8, 39.2, 44.7, 44.7 dB; glass 24.2, 29.0, 53.1, 62.7 dB (the opaque
    # one levels off at the shadow terminator of the facets, which a mesh casts on itself)
    assert all(b > a - 0.5 for a, b in zip(scores, scores[1:])), scores
    assert scores[-1] > max(30, scores[0] + 10), scores


def test_workers_and_the_ray_tree_see_the_mesh():
    """Two worker processes render the image of one, bit for bit; trace_pixel records the mesh's hits."""
    scene = rtref.load_scene(mesh_scene(material="glass", smooth=True))
    one = rtref.render(scene, width=24, height=18)
    two = rtref.render(scene, width=24, height=18, workers=2, tile_rows=3)
    np.testing.assert_array_equal(one.image, two.image)
    tree = rtref.trace_pixel(scene, 24, 18)
    hits = [ray for ray in tree.nodes if ray.hit and ray.object_index == 0]
    assert hits and any(ray.kind == "transmission" for ray in hits)
    np.testing.assert_allclose(tree.color, rtref.render(scene).image[18, 24], rtol=1e-9)


def test_a_mesh_scene_written_back_loads_again_from_anywhere(tmp_path, monkeypatch):
    from rtref.resources import SCENES_DIR
    from rtref.scene import scene_to_dict

    scene = rtref.load_scene(SCENES_DIR / "mesh_knot.toml")
    monkeypatch.chdir(tmp_path)
    again = rtref.load_scene(scene_to_dict(scene))
    assert again.objects[0].file == scene.objects[0].file
    assert np.array_equal(again.objects[0].data.faces, scene.objects[0].data.faces)
    m = trimesh.creation.icosphere(subdivisions=1)
    arrays = rtref.load_scene(scene_to_dict(load_mesh(vertices=m.vertices, faces=m.faces)))
    assert np.array_equal(arrays.objects[0].data.vertices, m.vertices)


def test_the_mesh_speaks_scene_coordinates():
    from rtref.shapes.mesh import Mesh

    scene = rtref.load_scene(mesh_scene(level=2, position=[5.0, 1.0, 0.0], scale=2.0))
    mesh = Mesh([scene.objects[0]], np.float64)
    v0, v1, v2 = mesh.triangles()
    np.testing.assert_allclose(np.linalg.norm(v0 - [5, 1, 0], axis=1), 2.0)
    lower, upper = mesh.boxes()
    np.testing.assert_allclose([lower[0], upper[0]], [[3, -1, -2], [7, 3, 2]], atol=1e-12)
    levels = mesh.visits([5.0, 1.0, 10.0], [0.0, 0.0, -1.0])
    assert levels and levels[0].tolist() == [0]
    assert mesh.visits([5.0, 10.0, 10.0], [0.0, 0.0, -1.0]) == []
