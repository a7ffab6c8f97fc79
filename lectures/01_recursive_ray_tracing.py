# %% [markdown]
# # Lecture 1: Recursive ray tracing
#
# **What it teaches.** A ray tracer works backwards from the eye: for each pixel it follows
# a ray into the scene, and at the surface that ray reaches it asks where the light arriving
# there comes from. Part comes straight from the lights (checked with *illumination* or
# *shadow* rays), part is mirrored in from other surfaces (*reflection* rays), part passes
# through the surface (*transmission* rays). Those secondary rays meet surfaces of their own,
# which ask the same question again: the algorithm is recursive, and the depth of the
# recursion decides how many mirror images of mirror images the picture holds.
#
# **Formulas.**
#
# - A ray is `P(t) = O + t D`, with `|D| = 1`; the surface it sees is its smallest hit `t > 0`.
# - Eye ray through the image-plane point `(s, t)` of a camera at `E` with frame
#   `u` (right), `v` (up), `w` (backwards):
#   perspective `O = E`, `D = normalize(s u + t v - w)`;
#   orthographic `O = E + s u + t v`, `D = -w` for every pixel.
# - The light leaving a hit point, in the Whitted model:
#   `I = ka Ia C + sum_lights S_j I_j (kd C (N.L_j) + ks (R.V)^n) + kr I_reflected + kt I_transmitted`,
#   where `S_j` is what the shadow ray towards light `j` lets through (1 free, 0 blocked,
#   the product of the occluders' `kt` behind transparent ones).
#
# **rtref functions introduced.** `rtref.load_scene`, `rtref.render` (and its
# `max_depth`, `.image`, `.stats["rays"]`), `rtref.trace_pixel` (the `RayTree` of one
# pixel: nodes with `kind`, `origin`, `direction`, `t`, `point`, `normal`, `weight`,
# `contribution`), `rtref.camera.eye_rays`, `rtref.camera.camera_frame`,
# `rtref.film.encode_srgb`.

# %%
FIGURES = [
    "01_eye_rays.png",
    "01_ray_types.png",
    "01_ray_tree.png",
    "01_bounces.png",
]
MAIN_FIGURES = ["01_ray_types.png", "01_bounces.png"]

# %%
import numpy as np

import rtref
from rtref.camera import camera_frame, eye_rays, image_plane_half_size
from _common import SCENES, Lecture, montage, rays_text, show

lec = Lecture(FIGURES)
import matplotlib.pyplot as plt  # noqa: E402  (after Lecture has chosen the backend)

# %% [markdown]
# ## A scene that can be drawn in cross-section
#
# To draw rays on paper we need them to stay in one plane. Put every sphere centre, the
# light and the eye in the plane `x = 0` and trace only the centre column of the image:
# every normal at a hit point in that plane lies in the plane, so the reflected, transmitted
# and shadow rays stay in it too. The figures below are then exact side views (`z` across,
# `y` up) of what the tracer computed, not sketches.

# %%
SECTION = {
    "render": {"width": 1, "height": 61, "max_depth": 4,
               "background": [0.35, 0.55, 0.9], "ambient": [0.1, 0.1, 0.1]},
    "camera": {"position": [0.0, 3.2, 7.5], "look_at": [0.0, 0.9, 0.0], "fov": 45.0},
    "materials": {
        "red": {"color": [0.8, 0.15, 0.1], "diffuse": 0.8, "specular": 0.3, "shininess": 40.0},
        "mirror": {"color": [0.2, 0.2, 0.2], "diffuse": 0.2, "specular": 0.6, "shininess": 100.0,
                   "reflection": 0.7},
        "glass": {"color": [1.0, 1.0, 1.0], "ambient": 0.0, "diffuse": 0.0, "specular": 0.6,
                  "shininess": 200.0, "reflection": 0.1, "transmission": 0.9, "ior": 1.5},
        "floor": {"color": [0.8, 0.8, 0.8], "diffuse": 0.8, "specular": 0.0,
                  "checker": {"color": [0.25, 0.25, 0.25], "size": 1.0}},
    },
    "lights": [{"type": "point", "position": [0.0, 7.0, 1.0]}],
    "objects": [
        {"type": "sphere", "center": [0.0, 0.6, 3.0], "radius": 0.6, "material": "glass"},
        {"type": "sphere", "center": [0.0, 1.0, -1.2], "radius": 1.0, "material": "mirror"},
        {"type": "sphere", "center": [0.0, 2.4, -3.5], "radius": 0.7, "material": "red"},
        {"type": "plane", "point": [0.0, 0.0, 0.0], "normal": [0.0, 1.0, 0.0], "material": "floor"},
    ],
}
scene = rtref.load_scene(SECTION)
ROWS = SECTION["render"]["height"]

KIND_STYLE = {  # colour, line style, width
    "eye": ("black", "-", 1.3),
    "reflection": ("tab:blue", "-", 1.3),
    "transmission": ("tab:green", "-", 1.3),
    "shadow": ("orange", "--", 1.0),
}
SHADOW_ATTENUATED, SHADOW_BLOCKED = "saddlebrown", "tab:red"
FAR = 14.0  # how far a ray that hits nothing is drawn


def draw_scene(ax, scene):
    """The floor, the spheres (great circles: their centres lie in the plane x = 0), the light."""
    ax.axhline(0.0, color="0.35", lw=1.5)
    ax.fill_between([-12, 12], -1, 0, color="0.88", zorder=0)
    face = {"glass": "#d8ecff", "mirror": "#c9c9c9", "red": "#f2b3a8"}
    for obj in scene.objects:
        if obj.type == "sphere":
            ax.add_patch(plt.Circle((obj.center[2], obj.center[1]), obj.radius,
                                    fc=face.get(obj.material, "0.9"), ec="0.3", lw=1.0, zorder=1))
            ax.text(obj.center[2], obj.center[1], obj.material, ha="center", va="center", fontsize=7,
                    clip_on=True)
    for light in scene.lights:
        ax.plot(light.position[2], light.position[1], "*", ms=14, color="gold", mec="k", zorder=5)
    ax.set_aspect("equal")
    ax.set_xlim(8.2, -4.6)  # the eye on the left, looking to the right (towards -z)
    ax.set_ylim(-0.6, 7.6)
    ax.set_xlabel("z")
    ax.set_ylabel("y")


def draw_ray(ax, node, **style):
    """One ray of a RayTree as the segment it travelled (projected on the plane x = 0)."""
    color, ls, lw = KIND_STYLE[node.kind]
    if node.kind == "shadow" and node.hit:  # blocked or attenuated on its way to the light
        color = SHADOW_BLOCKED if node.transmittance[0] == 0 else SHADOW_ATTENUATED
    length = node.t if np.isfinite(node.t) else FAR
    end = node.origin + length * node.direction
    ax.plot([node.origin[2], end[2]], [node.origin[1], end[1]], color=color, ls=ls, lw=lw, zorder=3, **style)
    if node.kind != "shadow" and node.hit:
        ax.plot(end[2], end[1], "o", ms=2.5, color=color, zorder=4)


# %% [markdown]
# ## Eye rays: perspective and orthographic
#
# The image plane is divided into pixels; an eye ray goes through each pixel centre. A
# perspective camera sends all of them out of one point, the eye, so nearer things look
# larger. An orthographic camera sends parallel rays along the viewing direction, starting
# on the image plane itself: sizes do not change with distance. Either way the ray stops at
# the nearest surface it meets, which is all that ray casting (visible-surface
# determination) needs; ray tracing then continues from there.

# %%
EYE_ROWS = 11


def eye_ray_panel(ax, camera_table, title):
    s = rtref.load_scene({**SECTION, "camera": camera_table,
                          "render": {**SECTION["render"], "height": EYE_ROWS}})
    cam = s.camera
    u, v, w = camera_frame(cam)
    half_w, half_h = image_plane_half_size(cam, 1, EYE_ROWS)
    xy = np.stack([np.full(EYE_ROWS, 0.5), np.arange(EYE_ROWS) + 0.5], axis=-1)
    origin, direction = eye_rays(cam, xy, 1, EYE_ROWS)
    eye = np.asarray(cam.position)
    # the image plane: distance 1 in front of the eye (perspective), through the eye (orthographic)
    centre = eye - w if cam.type == "perspective" else eye
    edge = np.array([centre + half_h * v, centre - half_h * v])
    draw_scene(ax, s)
    ax.plot(edge[:, 2], edge[:, 1], color="purple", lw=3, solid_capstyle="butt", zorder=4)
    misses = 0
    for row in range(EYE_ROWS):
        node = rtref.trace_pixel(s, 0, row).nodes[0]  # the eye ray of that pixel
        assert np.allclose(node.origin, origin[row]) and np.allclose(node.direction, direction[row])
        draw_ray(ax, node)
        misses += not node.hit
    ax.plot(origin[:, 2], origin[:, 1], ".", color="purple", ms=4, zorder=5)
    if cam.type == "perspective":
        ax.plot(eye[2], eye[1], "o", color="k", ms=5, zorder=5)
        ax.annotate("eye", (eye[2], eye[1]), (eye[2] + 0.3, eye[1] + 0.5), fontsize=8)
    ax.set_title(title, fontsize=9)
    return misses


fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained")
camera = SECTION["camera"]
m_persp = eye_ray_panel(axes[0], {**camera, "type": "perspective"},
                        f"perspective: {EYE_ROWS} rays from the eye through the pixel centres")
m_ortho = eye_ray_panel(axes[1], {**camera, "type": "orthographic", "view_height": 4.5},
                        f"orthographic: {EYE_ROWS} parallel rays from the image plane")
fig.suptitle("Eye rays of the centre column (purple: the image plane and its pixel centres)", fontsize=10)
lec.save(fig, "01_eye_rays.png")
print(f"eye rays that hit nothing: perspective {m_persp} of {EYE_ROWS}, orthographic {m_ortho} of {EYE_ROWS}")

# %% [markdown]
# ## Illumination, reflection and transmission rays
#
# Trace every pixel of the centre column and keep its ray tree. The rows shown below are
# chosen from what the tracer found, by the surface the eye ray reached:
#
# - **Illumination (shadow) rays** go from the hit point towards each light. A free path
#   lets the light's Phong terms count; an opaque object on the way removes them (red), a
#   transparent one only dims them by its `kt` (dark orange): the floor under the glass
#   sphere is lit, only less.
# - **Reflection rays** leave in the mirror direction and bring back what that direction sees,
#   weighted by the surface's `kr`.
# - **Transmission rays** bend by Snell's law into the glass, and again on the way out,
#   weighted by `kt`; the glass reflects a little too (`kr = 0.1`), so each interface spawns
#   both kinds.

# %%
trees = [rtref.trace_pixel(scene, 0, row) for row in range(ROWS)]
names = [o.material for o in scene.objects]


def first_material(tree):
    eye = tree.nodes[0]
    return names[eye.object_index] if eye.hit else None


def shadow_of(tree):
    """Transmittance of the eye hit's shadow ray (None if none was cast)."""
    shadows = [tree.nodes[c] for c in tree.nodes[0].children if tree.nodes[c].kind == "shadow"]
    return float(shadows[0].transmittance[0]) if shadows else None


def near(tree, limit=15.0):
    return tree.nodes[0].t < limit


floor_rows = [r for r in range(ROWS) if first_material(trees[r]) == "floor" and near(trees[r])]
lit = [r for r in floor_rows if shadow_of(trees[r]) == 1.0]
dimmed = [r for r in floor_rows if 0 < (shadow_of(trees[r]) or 0) < 1]
blocked = [r for r in floor_rows if shadow_of(trees[r]) == 0.0]
illumination_rows = [rows[len(rows) // 2] for rows in (lit, dimmed, blocked) if rows]


def reflected_onto(tree):
    """What the first reflection ray of the eye hit sees (None: nothing)."""
    child = next((tree.nodes[c] for c in tree.nodes[0].children if tree.nodes[c].kind == "reflection"), None)
    return names[child.object_index] if child is not None and child.hit else None


seen_in_mirror = {}  # material seen in the mirror -> the mirror rows that see it
for r in range(ROWS):
    if first_material(trees[r]) == "mirror" and reflected_onto(trees[r]):
        seen_in_mirror.setdefault(reflected_onto(trees[r]), []).append(r)
mirror_rows = [rows[len(rows) // 2] for rows in seen_in_mirror.values()][:2]
glass_rows = [r for r in range(ROWS) if first_material(trees[r]) == "glass"]
picked = {
    "illumination": illumination_rows,
    "reflection": mirror_rows,
    "transmission": [glass_rows[len(glass_rows) // 2]],
}

image = rtref.render(SECTION, width=lec.pick(240, 120), height=lec.pick(180, 90)).image
fig, axes = plt.subplots(2, 2, figsize=(11, 8), layout="constrained")
ax = axes[0, 0]
show(ax, image, "the scene (centre column dashed, the traced pixels marked)")
H, W = image.shape[:2]
ax.axvline(W / 2 - 0.5, color="w", ls="--", lw=0.8)
colors = {"illumination": "orange", "reflection": "tab:blue", "transmission": "tab:green"}
for what, rows in picked.items():
    for r in rows:
        ax.plot(W / 2 - 0.5, (r + 0.5) / ROWS * H - 0.5, "o", ms=6, mfc=colors[what], mec="k")
for ax, (what, rows) in zip(axes.ravel()[1:], picked.items()):
    draw_scene(ax, scene)
    for r in rows:
        for node in trees[r].nodes:
            if what == "illumination" and node.depth > 0:
                continue
            draw_ray(ax, node)
    ax.set_title(f"{what} rays (image row{'s' if len(rows) > 1 else ''} "
                 f"{', '.join(str(r) for r in rows)} of {ROWS})", fontsize=9)
zoom = axes[1, 1]  # the glass sphere close up: the rays bend at both interfaces
glass = scene.objects[names.index("glass")]
zoom.set_xlim(glass.center[2] + 2.2, glass.center[2] - 2.2)
zoom.set_ylim(-0.4, 2.6)
zoom.set_title(zoom.get_title() + ", close up", fontsize=9)
handles = [plt.Line2D([], [], color=c, ls=ls, lw=lw, label=k) for k, (c, ls, lw) in KIND_STYLE.items()]
handles += [plt.Line2D([], [], color=SHADOW_ATTENUATED, ls="--", label="shadow, dimmed by the glass"),
            plt.Line2D([], [], color=SHADOW_BLOCKED, ls="--", label="shadow, blocked")]
fig.legend(handles=handles, fontsize=8, loc="outside lower center", ncols=6)
lec.save(fig, "01_ray_types.png")
for what, rows in picked.items():
    for r in rows:
        counts = {}
        for n in trees[r].nodes:
            counts[n.kind] = counts.get(n.kind, 0) + 1
        shadow = shadow_of(trees[r])
        lets = "casts no shadow ray (faces away from the light)" if shadow is None else \
            f"its shadow ray lets through {shadow:.2f}"
        print(f"{what:>12} row {r:2d}: first hit {first_material(trees[r]):6s} {lets}; rays in the tree {counts}")

# %% [markdown]
# ## The trace algorithm, and the tree it builds
#
# Written one ray at a time, the algorithm is a short recursive function:
#
# ```text
# trace(ray, depth):
#     hit = nearest intersection of ray with all objects
#     if there is none: return the background colour
#     colour = ambient term
#     for each light:
#         cast a shadow ray from the hit towards the light
#         colour += (what the shadow ray lets through) * (diffuse + specular terms)
#     if depth < max_depth:
#         colour += kr * trace(reflection ray, depth + 1)
#         colour += kt * trace(transmission ray, depth + 1)
#     return colour
# ```
#
# Each call adds its local shading, multiplied by the product of the `kr` and `kt` factors on
# the path from the eye (the ray's *weight*), to the pixel. rtref runs exactly this sum, but
# breadth first: all eye rays of the image at once, then all their reflection and
# transmission rays at once, and so on (a *wavefront*), which suits NumPy. `trace_pixel`
# records the tree of one pixel; the sum of its nodes' contributions is the pixel's value.

# %%
glass_row = picked["transmission"][0]
tree = trees[glass_row]
print(f"ray tree of column 0, row {glass_row} ({len(tree.nodes)} rays, max_depth {scene.render.max_depth}):")


def rgb(v):
    return "(" + ", ".join(f"{x:.4f}" for x in v) + ")"


def describe(node):
    if node.kind == "shadow":
        return f"towards the light: lets through {node.transmittance[0]:.2f}"
    if not node.hit:
        return f"hits nothing (background)      weight {node.weight[0]:.3f} adds {rgb(node.contribution)}"
    n = f" n {node.n1:.2f}->{node.n2:.2f}" if node.n1 != node.n2 else ""
    return (f"t={node.t:5.2f} hits {names[node.object_index]:6s}{n:13s} weight {node.weight[0]:.3f} "
            f"adds {rgb(node.contribution)}")


def print_tree(tree, i=0, indent=0):
    """Depth first, the order in which the recursive algorithm would visit the rays."""
    node = tree.nodes[i]
    print(f"  {'   ' * indent}{node.kind:<12} {describe(node)}")
    for child in node.children:
        print_tree(tree, child, indent + 1)


print_tree(tree)
total = sum(n.contribution for n in tree.nodes)
pixel = rtref.render(SECTION).image[glass_row, 0]
print(f"sum of contributions {rgb(total)} = tree.color {rgb(tree.color)} = rendered pixel {rgb(pixel)}")
assert np.allclose(total, pixel) and np.allclose(tree.color, pixel)


def layout(tree):
    """x position of every node: leaves side by side, a parent above the middle of its children."""
    x, next_leaf = {}, [0.0]

    def place(i):
        kids = tree.nodes[i].children
        if not kids:
            x[i] = next_leaf[0]
            next_leaf[0] += 1
        else:
            for k in kids:
                place(k)
            x[i] = np.mean([x[k] for k in kids])

    for root in (n.index for n in tree.nodes if n.parent < 0):
        place(root)
    return x


x = layout(tree)
fig, ax = plt.subplots(figsize=(11, 4.6), layout="constrained")
for node in tree.nodes:
    y = -(node.depth + 0.5 * (node.kind == "shadow"))
    color = KIND_STYLE[node.kind][0]
    if node.parent >= 0:
        parent = tree.nodes[node.parent]
        ax.plot([x[node.parent], x[node.index]], [-parent.depth, y], color=color,
                ls=KIND_STYLE[node.kind][1], lw=1.2, zorder=1)
    if node.kind == "shadow":  # filled: the light reaches the point, fully or dimmed
        free = node.transmittance[0]
        face = color if free == 1 else (SHADOW_ATTENUATED if free > 0 else "white")
        edge = color if free > 0 else SHADOW_BLOCKED
    else:  # filled: the ray hit a surface; hollow: it left the scene
        face, edge = (color if node.hit else "white"), color
    ax.scatter(x[node.index], y, s=240, color=face, edgecolor=edge, zorder=2)
    ax.text(x[node.index], y, node.kind[0].upper(), ha="center", va="center", fontsize=7, zorder=3,
            color="white" if face not in ("white", "orange") else "black")
    if node.kind != "shadow":
        share = float(np.mean(node.contribution) / max(np.mean(tree.color), 1e-12))
        ax.text(x[node.index] + 0.18, y, f"{100 * share:.0f}%", ha="left", va="center", fontsize=7)
ax.set_yticks(-np.arange(tree.max_depth() + 1), [f"depth {d}" for d in range(tree.max_depth() + 1)])
ax.set_xticks([])
ax.set_ylim(-tree.max_depth() - 0.9, 0.5)
ax.set_title(f"Ray tree of image row {glass_row}: E eye, R reflection, T transmission, S shadow "
             "(hollow: left the scene, or shadow blocked; brown: dimmed);\n"
             "beside each ray, the share of the pixel's value it adds", fontsize=9)
lec.save(fig, "01_ray_tree.png")

# %% [markdown]
# ## The same tree in 3D
#
# Run as a notebook, the next cell shows this tree where the tracer computed it: the
# camera, the image plane (the section rendered 61 columns wide, so that its centre
# column is the one traced above), the spheres and every ray of the pixel. *next step*
# reveals the tree one level at a time, as the wavefront tracer computes it: step 0 the eye
# ray, step 1 what its hit on the glass spawns (the shadow ray, the reflection and the
# transmission ray), and so on; the table beside the view gives the numbers of each ray.
# Drag to turn the view. (Run as a script the cell only checks the tree;
# `rtref view` opens the same viewer in a window.)

# %%
from rtref.display import in_notebook  # noqa: E402

wide = {"width": ROWS, "height": ROWS}
same = rtref.trace_pixel(scene, ROWS // 2, glass_row, **wide)
assert len(same.nodes) == len(tree.nodes) and np.allclose(same.color, tree.color)
if in_notebook():
    tree_view = rtref.view(scene, pixel=(ROWS // 2, glass_row), step=1, size=(ROWS, ROWS))

# %% [markdown]
# ## No recursion, one bounce, two bounces
#
# `max_depth` cuts the tree. At depth 0 only eye rays and their shadow rays are traced: each
# sphere shows its own dull colour and highlight. At depth 1 every mirror shows the others
# and the floor once; at depth 2 those reflected spheres show reflections in turn. Each level
# adds less (the weights multiply, `kr = 0.6` here), so the image converges: the printed
# change per extra level shrinks geometrically, while the ray count grows.

# %%
size = dict(width=lec.pick(480, 120), height=lec.pick(360, 90))
bounces = rtref.load_scene(SCENES / "bounces.toml")
renders = {d: rtref.render(bounces, max_depth=d, **size) for d in range(lec.pick(6, 4))}
labels = {0: "no recursion (max_depth 0)", 1: "1 bounce (max_depth 1)", 2: "2 bounces (max_depth 2)"}
gain = 10
added = np.clip(gain * np.abs(renders[2].image - renders[1].image), 0, 1)
fig, axes = montage([renders[d].image for d in (0, 1, 2)] + [added],
                    [f"{labels[d]}\n{rays_text(renders[d].stats['rays'])}" for d in (0, 1, 2)]
                    + [f"what the 2nd bounce changes\n|depth 2 - depth 1| x {gain}"], width=3.6, ncols=4)
lec.save(fig, "01_bounces.png")

print("max_depth  rays by kind                                              mean |change| from depth-1")
for d, r in renders.items():
    change = "" if d == 0 else f"{np.abs(r.image - renders[d - 1].image).mean():.5f}"
    print(f"{d:9d}  {rays_text(r.stats['rays']):56s}  {change}")

# %%
lec.finish()
