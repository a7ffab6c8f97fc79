# %% [markdown]
# # The ray-tree viewer: one pixel through Whitted's glass sphere
#
# **What it shows.** Every ray that one pixel of Whitted's picture cost, in 3D: the eye ray
# from the camera, the shadow rays towards the light from each hit, the reflection and
# transmission rays each hit spawns, down to the scene's `max_depth`. The pixel chosen here
# looks through the glass sphere, so its tree holds both branches at every glass surface:
# the reflected ray and the refracted one, bent by Snell's law
# `n1 sin(theta_i) = n2 sin(theta_t)`.
#
# **How to use it.** Run this notebook in JupyterLab (`make lab`). The view below can be
# rotated (drag), zoomed (wheel) and panned (shift-drag). Beside it:
#
# - *previous step* / *next step* and the *step* slider reveal the tree one level at a time
#   (`level` mode: step `k` shows every ray of generation `<= k`) or one ray at a time
#   (`node` mode, breadth first, the order of the wavefront tracer);
# - *x*, *y* and *trace pixel* trace another pixel of the 160 x 120 render;
# - *view* looks from close to the rays (the plane of incidence of the eye ray's hit), from
#   afar (the whole scene, the camera and the image plane), or through the camera's pinhole;
# - the table gives the numbers of the selected ray: origin, direction, distance, hit point,
#   normal, the refractive indices on both sides, the angles of incidence and refraction, its
#   weight, its contribution to the pixel and the light it brings with the rays it spawns.
#   Each step selects its ray that brings the most light (at step 0 the eye ray); click a ray
#   in the view, or choose it in the *ray* menu, to see another.
#
# The same methods drive it from code: `v.set_step(k)`, `v.next_step()`, `v.prev_step()`,
# `v.set_mode("node")`, `v.pick_pixel(x, y)`, `v.select_node(i)`, `v.screenshot(path)`.
#
# **The 3D view.** pyvista's trame back end in *server* mode: VTK draws the scene in the
# kernel, and the browser shows its frames and sends back the mouse. Without trame, or with
# `RTREF_VIEW_BACKEND=static`, the view is a still image redrawn at each step.

# %%
FIGURES = ["viewer_glass.png"]

# %%
import numpy as np

import rtref
from _common import SCENES, Lecture

lec = Lecture(FIGURES)
scene = rtref.load_scene(SCENES / "whitted.toml")
glass = next(i for i, o in enumerate(scene.objects) if o.material == "glass")
SIZE = (160, 120)

# %% [markdown]
# ## A pixel through the glass sphere
#
# The eye ray of pixel `(80, 60)`, the centre of the render, hits the glass sphere first.
# `rtref.trace_pixel` records its whole tree; the sum of the rays' contributions is the
# pixel's value.

# %%
x, y = 80, 60
tree = rtref.trace_pixel(scene, x, y, width=SIZE[0], height=SIZE[1])
assert tree.nodes[0].object_index == glass, "the eye ray should hit the glass sphere first"
kinds = {k: sum(n.kind == k for n in tree.nodes) for k in dict.fromkeys(n.kind for n in tree.nodes)}
print(f"pixel ({x}, {y}): {len(tree.nodes)} rays, {kinds}")
print(f"sum of contributions {np.sum([n.contribution for n in tree.nodes], axis=0).round(4)}"
      f" = pixel value {np.asarray(tree.color).round(4)}")

# %% [markdown]
# ## The viewer
#
# `rtref.view` renders the scene at `size`, traces the pixel and shows its tree, here from
# step 0: the eye ray alone.

# %%
v = rtref.view(scene, pixel=(x, y), step=0, size=SIZE)

# %% [markdown]
# ## Stepping from code
#
# Each call changes the view above, as the buttons do. Step 1 adds what the eye ray's hit on
# the glass spawns: the shadow ray towards the light, the reflected ray, and the refracted
# ray into the sphere.

# %%
v.next_step()
print(v)
print("rays shown:", [tree.nodes[i].kind for i in np.flatnonzero(v.state.visible())])

# %% [markdown]
# ## Snell's law, checked on the refracted ray
#
# In `node` mode each step adds one ray. Select the first transmission ray: its parent's
# hit is where it was bent. The table shows the angle of incidence there and the angle of
# refraction that Snell's law predicts; the angle the ray actually leaves at, measured from
# the same normal, equals it.

# %%
v.set_mode("node")
t_ray = next(n for n in tree.nodes if n.kind == "transmission")
v.set_step(int(v.state.plan.step_of_node[t_ray.index]))
hit = tree.nodes[t_ray.parent]
cos_i = abs(float(np.dot(hit.direction, hit.normal)))
cos_t = abs(float(np.dot(t_ray.direction, hit.normal)))
sin_i, sin_t = np.sqrt(1 - cos_i**2), np.sqrt(1 - cos_t**2)
print(f"n1 sin(theta_i) = {hit.n1:.3f} x {sin_i:.6f} = {hit.n1 * sin_i:.6f}")
print(f"n2 sin(theta_t) = {hit.n2:.3f} x {sin_t:.6f} = {hit.n2 * sin_t:.6f}")
assert abs(hit.n1 * sin_i - hit.n2 * sin_t) < 1e-9

# %% [markdown]
# ## A figure of the whole tree
#
# `v.screenshot(path)` writes the 3D view as a PNG (here the whole tree, from the plane of
# incidence of the eye ray's hit).

# %%
v.set_mode("level")
v.set_step(v.n_steps - 1)
lec.save_with("viewer_glass.png", v.screenshot)
lec.finish()

# %% [markdown]
# Back to the eye ray alone: press *next step* to grow the tree again.

# %%
v.set_step(0)
print(v)
