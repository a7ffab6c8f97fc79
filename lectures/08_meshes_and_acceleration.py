# %% [markdown]
# # Lecture 8: Triangle meshes and acceleration
#
# **What it teaches.** A model from a file is thousands to millions of triangles, and a ray
# tracer that tests every ray against every triangle spends its time on the ones the ray
# misses. This lecture intersects a ray with one triangle (Moller and Trumbore's method, and
# the barycentric coordinates it gives for free), then measures what testing every triangle
# costs as meshes grow, against a bounding volume hierarchy (BVH) that lets each ray test a
# few boxes and a handful of triangles; it draws the BVH's levels and, for every pixel, how
# many boxes and triangles its eye ray really tested.
#
# **Formulas.**
#
# - A ray `O + t D` meets the triangle `V0 V1 V2` where `O + t D = V0 + u E1 + v E2`, with
#   `E1 = V1 - V0`, `E2 = V2 - V0`. Moller-Trumbore solves the 3 x 3 system by Cramer's rule:
#   `P = D x E2`, `det = E1 . P`, `S = O - V0`, `Q = S x E1`, then `u = (S . P) / det`,
#   `v = (D . Q) / det`, `t = (E2 . Q) / det`. The ray hits when `det != 0`, `u >= 0`,
#   `v >= 0`, `u + v <= 1` and `t > 0`.
# - Barycentric coordinates: the hit point is `(1 - u - v) V0 + u V1 + v V2`; the same
#   weights interpolate anything given at the corners, such as the vertex normals of a smooth
#   mesh, `N = normalize((1 - u - v) N0 + u N1 + v N2)`.
# - The slab test of a box `[lo, hi]`: per axis `t = (lo - O) / D` and `(hi - O) / D`; the
#   ray is in the box for `max_k min(t_k) <= t <= min_k max(t_k)`.
# - Cost: brute force tests `F` triangles per ray, `time ~ F`; a BVH of depth `log4(F / 4)`
#   tests `O(log F)` boxes, `time ~ log F`: on log-log axes a slope of 1 against a slope
#   that tends to 0.
# - The object median that builds the BVH: a node's triangles are sorted along the axis on
#   which their centroids spread the most and cut into halves, each half cut again: four
#   children per node, every node of a level at once. (The surface-area heuristic weighs a
#   split into `L` and `R` by `A(L) n_L + A(R) n_R` triangle tests, since a ray that meets a
#   box `B` meets a box `b` inside it with probability `A(b) / A(B)`; here it built slower
#   trees that traversed no faster.)
#
# **rtref functions introduced.** `rtref.shapes.triangle.intersect_triangle` (the kernel of
# homework 6, `rtref homework new triangle`), the scene's `type = "mesh"` objects, the
# mesh's `bvh` (`rtref.shapes.bvh.BVH`: `lower`, `upper`, `depth`, `size`, `traverse`,
# `visits`), and `rtref view SCENE --pixel X,Y --bvh` to step through one ray's boxes. The
# same cost curve, up to a million triangles and beside other libraries' intersectors, is
# `rtref bench --meshes`; the bundled scenes `mesh_knot` and `mesh_glass` are meshes of about
# 80,000 triangles.

# %%
FIGURES = [
    "08_barycentrics.png",
    "08_smooth_normals.png",
    "08_cost.png",
    "08_bvh_levels.png",
    "08_traversal.png",
]
MAIN_FIGURES = ["08_barycentrics.png", "08_cost.png", "08_bvh_levels.png", "08_traversal.png"]

# %%
import time

import numpy as np

import rtref
from rtref.camera import eye_rays
from rtref.shapes import SHAPES
from rtref.shapes.triangle import intersect_triangle
from _common import Lecture, montage, show

lec = Lecture(FIGURES)
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.colors import LogNorm  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection  # noqa: E402


def icosphere(level: int):
    """A unit sphere of ``20 * 4^level`` triangles: an icosahedron, each triangle split in four
    ``level`` times and the new corners pushed out onto the sphere.

    Returns
    -------
    vertices : ndarray, shape (V, 3)
    faces : ndarray of int, shape (F, 3), counter-clockwise seen from outside
    """
    g = (1 + 5 ** 0.5) / 2
    v = np.array([[-1, g, 0], [1, g, 0], [-1, -g, 0], [1, -g, 0], [0, -1, g], [0, 1, g], [0, -1, -g], [0, 1, -g],
                  [g, 0, -1], [g, 0, 1], [-g, 0, -1], [-g, 0, 1]], float)
    f = np.array([[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4], [11, 10, 2],
                  [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9], [4, 9, 5],
                  [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]])
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    for _ in range(level):
        edges = np.sort(f[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)     # (a, b), (b, c), (c, a)
        unique, which = np.unique(edges, axis=0, return_inverse=True)
        middle = v[unique[:, 0]] + v[unique[:, 1]]
        ab, bc, ca = (len(v) + which.reshape(-1, 3)).T
        v = np.vstack([v, middle / np.linalg.norm(middle, axis=1, keepdims=True)])
        a, b, c = f.T
        f = np.stack([np.stack(x, axis=1) for x in ((a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca))],
                     axis=1).reshape(-1, 3)
    return v, f


def torus(major: float, minor: float, n: int, m: int):
    """A torus around the y axis: ``n x m`` quads, each two triangles."""
    i, j = np.meshgrid(np.arange(n), np.arange(m), indexing="ij")
    a, b = 2 * np.pi * i.ravel() / n, 2 * np.pi * j.ravel() / m
    ring = major + minor * np.cos(b)
    v = np.column_stack([ring * np.cos(a), minor * np.sin(b), ring * np.sin(a)])
    k = lambda di, dj: ((i + di) % n * m + (j + dj) % m).ravel()  # noqa: E731
    f = np.concatenate([np.column_stack([k(0, 0), k(0, 1), k(1, 0)]), np.column_stack([k(1, 0), k(0, 1), k(1, 1)])])
    return v, f


def mesh_object(vertices, faces, material, **keys):
    return {"type": "mesh", "vertices": vertices, "faces": faces, "material": material, **keys}


def mesh_scene(objects, width, height, camera=None):
    """Meshes over a grey floor, one point light."""
    return rtref.load_scene({
        "render": {"width": width, "height": height, "max_depth": 3, "background": [0.35, 0.5, 0.75],
                   "ambient": [0.15, 0.15, 0.15]},
        "camera": camera or {"position": [0.0, 1.4, 4.2], "look_at": [0.0, 0.6, 0.0], "fov": 40.0},
        "materials": {"clay": {"color": [0.85, 0.45, 0.2], "diffuse": 0.8, "specular": 0.3, "shininess": 40.0},
                      "blue": {"color": [0.25, 0.45, 0.85], "diffuse": 0.8, "specular": 0.4, "shininess": 60.0},
                      "floor": {"color": [0.8, 0.8, 0.8], "diffuse": 0.8, "specular": 0.0}},
        "lights": [{"type": "point", "position": [-3.0, 5.0, 4.0]}],
        "objects": objects + [{"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "floor"}],
    })


def bvh_of(scene, index: int):
    """The BVH of mesh object ``index`` of a loaded scene (the engine's own, built as the renderer builds
    it), and the offset (3,) of the mesh's frame: the BVH holds the triangles at ``P - offset``."""
    record = scene.objects[index]
    mesh = SHAPES[record.type]([record], np.float64)
    return mesh.bvh, mesh.offset[0]


def pixel_rays(scene, width, height):
    """The eye rays through the pixel centres, row by row: origins and directions (W H, 3)."""
    y, x = np.mgrid[0:height, 0:width] + 0.5
    return eye_rays(scene.camera, np.column_stack([x.ravel(), y.ravel()]), width, height)


def cpu_seconds(run, repeat):
    """The smallest CPU time of ``repeat`` calls of ``run()`` (the least disturbed), and its result."""
    best, result = np.inf, None
    for _ in range(max(1, repeat)):
        start = time.process_time()
        result = run()
        best = min(best, time.process_time() - start)
    return best, result


# %% [markdown]
# ## One ray, one triangle
#
# On the left, a grid of parallel rays falls straight down on a triangle; each ray that hits
# is coloured by its barycentric coordinates `(1 - u - v, u, v)` as red, green and blue,
# so each corner takes its own colour and the middle is grey. The barycentrics are defined
# for every point of the triangle's plane: on the right, their signs. Inside the triangle all
# three are positive; each edge is where one of them is zero, and a ray on an edge belongs to
# both triangles that share it, which is why the tests are `u >= 0`, not `u > 0`.

# %%
V = np.array([[-0.9, -0.7, 0.0], [1.0, -0.4, 0.0], [-0.2, 0.9, 0.0]])
n_grid = lec.pick(400, 100)
gx, gy = np.meshgrid(np.linspace(-1.4, 1.4, n_grid), np.linspace(-1.2, 1.3, n_grid))
origin = np.column_stack([gx.ravel(), gy.ravel(), np.full(gx.size, 2.0)])
direction = np.tile([0.0, 0.0, -1.0], (gx.size, 1))
t, u, v = intersect_triangle(origin, direction, *(np.tile(c, (gx.size, 1)) for c in V))
hit = np.isfinite(t)
print(f"{n_grid}x{n_grid} rays, {hit.sum():,} hit, all at t = 2: {np.allclose(t[hit], 2.0)}; "
      f"u + v <= 1 at every hit: {bool(np.all(u[hit] + v[hit] <= 1 + 1e-12))}")
colors = np.where(hit[:, None], np.clip(np.column_stack([1 - u - v, u, v]), 0, 1), 0.15).reshape(n_grid, n_grid, 3)

# the barycentrics of every point of the plane (an affine map), for the signs
E = np.column_stack([V[1, :2] - V[0, :2], V[2, :2] - V[0, :2]])
uv = np.linalg.solve(E, np.stack([gx.ravel() - V[0, 0], gy.ravel() - V[0, 1]]))
w = np.stack([1 - uv[0] - uv[1], uv[0], uv[1]]).reshape(3, n_grid, n_grid)
signs = (w > 0).astype(int)
regions = signs[0] * 4 + signs[1] * 2 + signs[2]

fig, axes = plt.subplots(1, 2, figsize=(11, 5), layout="constrained")
extent = [gx.min(), gx.max(), gy.min(), gy.max()]
ax = axes[0]
ax.imshow(colors, origin="lower", extent=extent, interpolation="nearest")
for k, name in enumerate(["V0", "V1", "V2"]):
    ax.annotate(name, V[k, :2], xytext=(6, 6), textcoords="offset points", color="white", fontsize=11)
ax.annotate("", V[1, :2], V[0, :2], arrowprops=dict(arrowstyle="->", color="white"))
ax.annotate("", V[2, :2], V[0, :2], arrowprops=dict(arrowstyle="->", color="white"))
ax.text(*(0.5 * (V[0, :2] + V[1, :2]) + [0, -0.12]), "E1", color="white", ha="center")
ax.text(*(0.5 * (V[0, :2] + V[2, :2]) + [-0.15, 0]), "E2", color="white", ha="center")
ax.set_title("rays hitting the triangle, coloured (1 - u - v, u, v)\n"
             "P = (1 - u - v) V0 + u V1 + v V2", fontsize=9)
ax = axes[1]
ax.imshow(regions, origin="lower", extent=extent, cmap="tab10", vmin=0, vmax=9, alpha=0.55,
          interpolation="nearest")
for k, name in enumerate(["1 - u - v", "u", "v"]):
    ax.contour(gx, gy, w[k], levels=[0.0], colors="k", linewidths=1.2)
    ax.contour(gx, gy, w[k], levels=[0.25, 0.5, 0.75], colors="k", linewidths=0.4, linestyles=":")
for code in np.unique(regions):  # each region at its centre, named by the coordinates that are negative there
    inside = regions == code
    negative = [name for k, name in enumerate(["w", "u", "v"]) if not signs[k][inside].any()]
    ax.text(gx[inside].mean(), gy[inside].mean(), ", ".join(n + " < 0" for n in negative) or "all > 0: a hit",
            fontsize=8 if inside.mean() > 0.03 else 6.5, ha="center", va="center")
ax.set_title("the signs of the barycentrics w = 1 - u - v, u, v in the plane\n"
             "(dotted: 0.25, 0.5, 0.75); a hit needs u >= 0, v >= 0, w >= 0", fontsize=9)
for ax in axes:
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
lec.save(fig, "08_barycentrics.png")

# %% [markdown]
# ## Flat and smooth normals
#
# The same 320 triangles, twice: on the left each triangle is shaded with its own normal
# (flat facets); on the right the normal is interpolated from the corners with the hit's
# barycentrics (the scene's `smooth = true`), and the facets are gone from the shading, though
# not from the silhouette, which is still a polygon. Shadow rays and the side a refracted
# ray leaves by use the geometric normal in both, and that shows where the light grazes the
# sphere: the smooth normal still calls a point there lit, but its shadow ray starts on a
# flat facet and meets the neighbouring facets, which stand above the sphere's true
# surface. That jagged edge of the dark side is the "shadow terminator" of smooth meshes;
# finer triangles make it narrower, not go away.

# %%
SMALL = dict(width=lec.pick(320, 64), height=lec.pick(240, 48))
vs, fs = icosphere(2)
renders = [rtref.render(mesh_scene([mesh_object(vs * 0.6, fs, "blue", position=[0.0, 0.62, 0.0], smooth=smooth)],
                                   **SMALL)).image for smooth in (False, True)]
fig, _ = montage(renders, [f"flat: {len(fs)} triangles, one normal each", "smooth: normals interpolated (u, v)"],
                 width=4.6)
lec.save(fig, "08_smooth_normals.png")

# %% [markdown]
# ## What testing every triangle costs
#
# The eye rays of a small image, against spheres of 20 to 81,920 triangles. Brute force tests
# every ray against every triangle (all the pairs, in chunks) and keeps the nearest hit; the
# BVH's traversal tests the root box, the children of the boxes a ray enters, level by level,
# and the triangles of the leaves it reaches, dropping every box farther than the nearest
# hit found so far. Both find the same hits (checked below). Times are CPU seconds per ray,
# the best of a few runs, with the fitted slope of `log time` against `log F` over the larger
# meshes (where the fixed cost of a call no longer dominates): brute force grows close to in
# proportion to `F` (timings on a shared machine move its fitted slope by a few tenths, and
# it can only afford the smaller meshes), while the BVH's cost grows slowly, about as the
# depth of the tree. The third line is a whole render through the BVH, shading and shadow
# rays included.

# %%
W, H = lec.pick(96, 24), lec.pick(72, 18)
LEVELS = list(range(lec.pick(7, 4)))
BRUTE_LEVELS = LEVELS[:lec.pick(5, 3)]
REPEAT = lec.pick(3, 1)


def brute_force(origin, direction, v0, v1, v2, pairs=1 << 21):
    """The nearest hit of every ray with every triangle: ``N F`` tests, in chunks of triangles."""
    n = len(origin)
    best = np.full(n, np.inf)
    step = max(1, pairs // n)
    for k in range(0, len(v0), step):  # a loop over chunks of triangles, each chunk against all rays
        m = min(step, len(v0) - k)
        ray = np.repeat(np.arange(n), m)           # ray i against triangles k .. k + m - 1, in a row
        tri = np.tile(np.arange(k, k + m), n)
        t, _, _ = intersect_triangle(origin[ray], direction[ray], v0[tri], v1[tri], v2[tri])
        best = np.minimum(best, t.reshape(n, m).min(axis=1))
    return best


rows = []
for level in LEVELS:
    vs, fs = icosphere(level)
    scene = mesh_scene([mesh_object(vs * 0.6, fs, "blue", position=[0.0, 0.62, 0.0])], W, H)
    bvh, offset = bvh_of(scene, 0)
    o, d = pixel_rays(scene, W, H)
    o = o - offset  # into the mesh's frame
    bvh_s, (t_bvh, _) = cpu_seconds(lambda: bvh.traverse(o, d), REPEAT)
    render_s, _ = cpu_seconds(lambda: rtref.render(scene, workers=1), REPEAT)
    row = dict(triangles=len(fs), bvh=bvh_s / len(o), render=render_s / len(o), nodes=len(bvh),
               build=bvh.build_seconds)
    if level in BRUTE_LEVELS:
        brute_s, t_brute = cpu_seconds(lambda: brute_force(o, d, bvh.v0, bvh.v1, bvh.v2), 1)
        agree = np.isfinite(t_bvh) == np.isfinite(t_brute)
        close = np.allclose(t_bvh[np.isfinite(t_bvh)], t_brute[np.isfinite(t_bvh)], rtol=1e-12)
        row.update(brute=brute_s / len(o), same=bool(agree.all() and close))
    rows.append(row)
    print(f"{len(fs):7,} triangles, {len(bvh):6,} BVH nodes (built in {bvh.build_seconds:.3f} s): "
          f"BVH {1e6 * row['bvh']:8.2f} us/ray, render {1e6 * row['render']:8.2f} us/pixel"
          + (f", brute force {1e6 * row['brute']:9.2f} us/ray (same hits: {row['same']})" if "brute" in row else ""))


def slope(xs, ys):
    """The least-squares slope of ``log y`` against ``log x``, and the fitted line's intercept."""
    a, b = np.polyfit(np.log(xs), np.log(ys), 1)
    return float(a), float(b)


fig, ax = plt.subplots(figsize=(8, 5.2), layout="constrained")
fits = {}
for key, label, color in (("brute", "brute force: every triangle", "tab:red"),
                          ("bvh", "BVH traversal, eye rays", "tab:blue"),
                          ("render", "whole render through the BVH (per pixel)", "tab:green")):
    pts = [(r["triangles"], r[key]) for r in rows if key in r]
    xs, ys = np.array(pts).T
    fit_from = xs >= min(320, xs[-2])
    a, b = slope(xs[fit_from], ys[fit_from])
    fits[key] = a
    ax.loglog(xs, ys, "o-", color=color, label=f"{label}: slope {a:+.2f}")
    line_x = xs[fit_from][[0, -1]]
    ax.loglog(line_x, np.exp(b) * line_x ** a, "--", color=color, lw=1)
ax.set_xlabel("triangles F")
ax.set_ylabel("CPU seconds per ray")
ax.set_title(f"nearest hits of {W}x{H} eye rays on spheres of F triangles (fits: dashed)", fontsize=9)
ax.legend(fontsize=8)
ax.grid(True, which="both", alpha=0.3)
lec.save(fig, "08_cost.png")
print("fitted slopes of log time against log F: " + ", ".join(f"{k} {a:+.2f}" for k, a in fits.items()))
if all("brute" in r for r in rows[-2:]) or len(BRUTE_LEVELS) < len(LEVELS):
    last = [r for r in rows if "brute" in r][-1]
    print(f"at {last['triangles']:,} triangles the BVH is {last['brute'] / last['bvh']:.0f} times as fast "
          "as brute force")

# %% [markdown]
# ## The levels of a BVH
#
# The boxes of a torus's BVH, one depth level per panel, seen from above. The root holds the
# whole mesh; each level splits every box in two along the plane the surface-area heuristic
# chose, so the boxes hug the surface more closely with every level, and the hole in the
# middle is soon left out of every box: a ray through it tests a few boxes and no triangle
# at all. The last panel shows the leaves (at most 4 triangles each), which lie on several
# levels, since a branch stops where its triangles run out, not at a fixed depth.

# %%
vt, ft = torus(1.0, 0.35, lec.pick(48, 24), lec.pick(24, 12))
torus_scene = mesh_scene([mesh_object(vt, ft, "clay", position=[0.0, 0.5, 0.0])], 8, 6)
bvh, _ = bvh_of(torus_scene, 0)
print(f"torus: {len(ft):,} triangles, {len(bvh):,} nodes, depth {bvh.depth.max()}, "
      f"{np.count_nonzero(bvh.first < 0):,} leaves")

BITS = (np.arange(8)[:, None] >> np.arange(3)) & 1                              # the 8 corners of a box
EDGES = np.array([(i, i | b) for i in range(8) for b in (1, 2, 4) if not i & b])  # the 12 edges


def box_segments(lower, upper):
    """The 12 edges of each box, as segments (12 M, 2, 3), with the scene's y axis drawn up."""
    corners = np.where(BITS[None] == 1, upper[:, None], lower[:, None])       # (M, 8, 3)
    return corners[:, EDGES][..., [0, 2, 1]].reshape(-1, 2, 3)


def draw_mesh(ax, v0, v1, v2, alpha=0.15):
    tris = np.stack([v0, v1, v2], axis=1)[..., [0, 2, 1]]
    ax.add_collection3d(Poly3DCollection(tris, facecolor="0.5", edgecolor="none", alpha=alpha))


leaf = bvh.first < 0
shown_levels = list(range(min(5, int(bvh.depth[leaf].min()) + 1)))  # the levels above the first leaves
cmap = plt.get_cmap("viridis")
deepest = int(bvh.depth.max())
fig = plt.figure(figsize=(12, 7.4), layout="constrained")
for k, level in enumerate(shown_levels + ["leaves"]):
    ax = fig.add_subplot(2, 3, k + 1, projection="3d")
    draw_mesh(ax, bvh.v0, bvh.v1, bvh.v2)
    at = leaf if level == "leaves" else bvh.depth == level
    colors = cmap(bvh.depth[at] / max(deepest, 1))
    ax.add_collection3d(Line3DCollection(box_segments(bvh.lower[at], bvh.upper[at]),
                                         colors=np.repeat(colors, len(EDGES), axis=0), linewidths=0.7))
    lo, hi = bvh.lower[0] - 0.02 * (bvh.upper[0] - bvh.lower[0]), bvh.upper[0] + 0.02 * (bvh.upper[0] - bvh.lower[0])
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[2], hi[2])
    ax.set_zlim(lo[1], hi[1])
    ax.set_box_aspect(hi[[0, 2, 1]] - lo[[0, 2, 1]])
    ax.view_init(elev=60, azim=-60)
    ax.set_axis_off()
    if level == "leaves":
        ax.set_title(f"the {at.sum()} leaves, on levels {bvh.depth[at].min()} to {deepest}", fontsize=9)
    else:
        ax.set_title(f"level {level}: {at.sum()} box{'es' if at.sum() != 1 else ''}", fontsize=9)
fig.suptitle(f"the BVH of a torus of {len(ft):,} triangles, level by level (colour: the level, as in the viewer)",
             fontsize=10)
lec.save(fig, "08_bvh_levels.png")

# %% [markdown]
# ## What each ray really tested
#
# For every pixel, the boxes its eye ray entered and the triangles it tested (the leaves'
# triangles), from `BVH.visits`, the record of one ray's traversal that the viewer also
# draws (`rtref view ... --bvh`). Rays that miss the root box enter no box at all; rays
# through the hole of the torus enter a few boxes and test no triangle; a ray that hits
# tests a dozen or so triangles where brute force would test them all (the numbers below
# the figure, by the kind of ray).
# The counts are per ray, so they are gathered one ray at a time here: a picture of the
# work, not the way to do it.

# %%
HW, HH = lec.pick(120, 32), lec.pick(90, 24)
heat_scene = mesh_scene([mesh_object(vt, ft, "clay", position=[0.0, 0.55, 0.0], rotate=[35.0, 0.0, 0.0])],
                        HW, HH, camera={"position": [0.0, 1.6, 3.4], "look_at": [0.0, 0.5, 0.0], "fov": 45.0})
bvh, offset = bvh_of(heat_scene, 0)
origins, directions = pixel_rays(heat_scene, HW, HH)
origins = origins - offset
nodes = np.zeros(HW * HH, dtype=np.int64)
tested = np.zeros(HW * HH, dtype=np.int64)
for i in range(len(origins)):  # one ray at a time: each traversal's own record
    visited = bvh.visits(origins[i], directions[i])
    if visited:
        visited = np.concatenate(visited)
        nodes[i], tested[i] = len(visited), int(bvh.size[visited].sum())
image = rtref.render(heat_scene).image
t_hit, _ = bvh.traverse(origins, directions)
groups = {"hit the torus": np.isfinite(t_hit), "miss it, inside its box": ~np.isfinite(t_hit) & (nodes > 0),
          "miss its box": nodes == 0}
print(f"{HW}x{HH} eye rays on {len(ft):,} triangles (brute force: {len(ft):,} tests each):")
for name, rays in groups.items():
    if rays.any():
        print(f"  {rays.sum():5d} rays that {name:24s} boxes entered mean {nodes[rays].mean():5.1f} "
              f"(max {nodes[rays].max():3d}), triangles tested mean {tested[rays].mean():5.1f} "
              f"(max {tested[rays].max():3d})")
heat = plt.get_cmap("magma").copy()
heat.set_bad("black")  # a count of 0 (off the log scale): the ray tested nothing
fig, axes = plt.subplots(1, 3, figsize=(13, 3.8), layout="constrained")
show(axes[0], image, "the render")
for ax, counts, title in ((axes[1], nodes, "boxes entered per eye ray"),
                          (axes[2], tested, "triangles tested per eye ray")):
    im = ax.imshow(counts.reshape(HH, HW), cmap=heat, interpolation="nearest",
                   norm=LogNorm(vmin=1, vmax=max(2, counts.max())))
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(f"{title} (mean {counts.mean():.1f}, max {counts.max()})", fontsize=9)
    fig.colorbar(im, ax=ax, shrink=0.85)
lec.save(fig, "08_traversal.png")

# %%
lec.finish()
