"""The text panel: one node's numbers, laid out to check a hand calculation.

Pure Python and NumPy, no display. The angles are recomputed here from the
node's vectors, with the lecture's formulas, so that the panel shows both what
the tracer stored and what the optics says about it:

- angle of incidence at the node's hit, ``theta_i = acos(|d . n|)``;
- angle of refraction by Snell's law, ``n1 sin(theta_i) = n2 sin(theta_t)``,
  or total internal reflection when ``n1 sin(theta_i) > n2``;
- for a reflection or transmission ray, the angle it leaves its spawning hit at,
  measured from that hit's normal: it equals ``theta_i`` (reflection) or
  ``theta_t`` (transmission) of the parent.
"""

from __future__ import annotations

import math

import numpy as np

from rtref.viewer.ray_layers import is_shadow_kind, shadow_state
from rtref.viewer.steps import generations

__all__ = ["fmt_vec", "incidence_angles", "carried_light", "node_text", "summary_text", "HELP"]

HELP = ("n / Right: next step\np / Left: previous step\nHome / End: first / last step\n"
        "m: level / node mode\n] / [: next / previous ray of the step\n"
        "o: overview   z: frame the rays\ni: through the pinhole\n"
        "b: a mesh's BVH boxes, by level\n"
        "click a ray: its numbers\n"
        "right-click the image plane:\ntrace that pixel")


def fmt_vec(v, digits: int = 4) -> str:
    """``(+0.1234, -1.0000, +0.0000)``; ``None`` for a missing vector."""
    if v is None:
        return "None"
    return "(" + ", ".join(f"{float(c):+.{digits}f}" for c in np.asarray(v).ravel()) + ")"


def incidence_angles(direction, normal, n1: float, n2: float) -> tuple[float, float | None]:
    """Angles of incidence and refraction, in degrees.

    Parameters
    ----------
    direction : array_like, shape (3,)
        The incoming ray's unit direction.
    normal : array_like, shape (3,)
        The unit normal at the hit, either side.
    n1, n2 : float
        Refractive indices on the incoming side and the far side.

    Returns
    -------
    theta_i : float
    theta_t : float or None
        None under total internal reflection.

    Examples
    --------
    >>> d = [np.sin(np.radians(45)), -np.cos(np.radians(45)), 0.0]
    >>> ti, tt = incidence_angles(d, [0, 1, 0], 1.0, 1.5)
    >>> round(ti, 4), round(tt, 4)
    (45.0, 28.1255)
    """
    cos_i = min(abs(float(np.dot(direction, normal))), 1.0)
    sin_i = math.sqrt(max(0.0, 1.0 - cos_i * cos_i))
    theta_i = math.degrees(math.acos(cos_i))
    sin_t = n1 / n2 * sin_i
    if sin_t > 1.0:
        return theta_i, None
    return theta_i, math.degrees(math.asin(sin_t))


def carried_light(tree) -> np.ndarray:
    """The light each ray of ``tree`` brings to the pixel.

    A ray that hits or misses brings its own ``contribution`` and those of all the rays it
    spawns, down the tree (the sum over its subtree; the eye rays' sum is the pixel's value).
    A shadow ray brings its ``light``, the share of its parent's contribution that passed
    through it.

    Returns
    -------
    ndarray, shape (N, C)
        One row per node, the channels of ``contribution``.
    """
    nodes = tree.nodes
    carried = np.array([np.asarray(n.contribution, dtype=np.float64) for n in nodes]).reshape(len(nodes), -1)
    for i in np.argsort(-generations(tree), kind="stable"):     # the leaves first, up to the eye rays
        parent = nodes[i].parent
        if parent >= 0 and not is_shadow_kind(nodes[i].kind):
            carried[parent] += carried[i]
    for i, node in enumerate(nodes):
        if is_shadow_kind(node.kind) and node.light is not None:
            carried[i] = np.asarray(node.light, dtype=np.float64)
    return carried


def _rgb(v) -> str:
    return fmt_vec(v, 4) if v is not None else "None"


def node_text(tree, index: int, scene=None) -> str:
    """The numbers of node ``index`` of ``tree``, several lines.

    Parameters
    ----------
    tree : rtref.integrator.raytree.RayTree
    index : int
    scene : rtref.scene.Scene, optional
        Names the light of a shadow ray.

    Returns
    -------
    str
    """
    node = tree.nodes[index]
    shadow = is_shadow_kind(node.kind)
    head = f"ray {node.index}: {node.kind}"
    if shadow:
        head += f" ({shadow_state(node)})"
    if node.tir:
        head += "  [total internal reflection]"
    where = "" if shadow else ("   inside a dielectric" if node.inside else "   outside")
    lines = [head,
             f"parent {node.parent}   depth {node.depth}   sample {node.sample}{where}",
             f"origin     {fmt_vec(node.origin)}",
             f"direction  {fmt_vec(node.direction)}",
             f"distance t {node.t:.6g}"]
    if shadow:
        light = f"light {node.light_index}"
        if scene is not None and 0 <= node.light_index < len(scene.lights):
            light += f" ({scene.lights[node.light_index].type})"
        lines.append(f"{light}   transmittance {_rgb(node.transmittance)}")
        if node.point is not None:
            lines.append(f"blocker at {fmt_vec(node.point)}")
        lines.append(f"light brought {_rgb(node.light)}")
    elif node.hit:
        lines.append(f"hit point  {fmt_vec(node.point)}   object {node.object_index}"
                     f" ({node.material})")
        lines.append(f"normal     {fmt_vec(node.normal)}")
        if node.interface:  # a transparent surface: the indices and Snell's angles at it
            lines.append(f"n1 {node.n1:.4f}   n2 {node.n2:.4f}")
        if node.interface and node.normal is not None and np.all(np.isfinite(node.direction)):
            ti, tt = incidence_angles(node.direction, node.normal, node.n1, node.n2)
            if tt is None:
                crit = math.degrees(math.asin(min(node.n2 / node.n1, 1.0)))
                lines.append(f"incidence {ti:.4f} deg   refraction: none (TIR, critical {crit:.4f} deg)")
            else:
                lines.append(f"incidence {ti:.4f} deg   refraction {tt:.4f} deg")
    else:
        lines.append("miss: the background")
    if node.parent >= 0 and node.kind != "eye" and not shadow:
        parent = tree.nodes[node.parent]
        if parent.normal is not None and np.all(np.isfinite(node.direction)):
            a = math.degrees(math.acos(min(abs(float(np.dot(node.direction, parent.normal))), 1.0)))
            lines.append(f"leaves its parent's hit at {a:.4f} deg from the normal")
    lines.append(f"factor {node.factor:.6g} (kr, kt or Fresnel)   weight {_rgb(node.weight)}")
    if shadow:
        lines.append(f"contribution {_rgb(node.contribution)} (its light is in ray {node.parent}'s)")
    else:
        lines.append(f"contribution {_rgb(node.contribution)}")
        lines.append(f"with the rays it spawns {_rgb(carried_light(tree)[index])}")
    return "\n".join(lines)


def summary_text(tree, mode: str, step: int, n_steps: int, current: int | None,
                 n_in_step: int) -> str:
    """The panel's header: pixel, step, mode, and the pixel's value."""
    line = f"pixel ({tree.x}, {tree.y})   step {step} of {n_steps - 1}   mode {mode}"
    if current is not None and n_in_step > 1:
        line += f"   ray {current} ({n_in_step} in this step)"
    return line + f"\npixel value {fmt_vec(tree.color)} = sum of contributions"


def bvh_text(tree, node: int, boxes, step: int) -> str:
    """The panel while one ray's BVH traversal is shown: the ray, the level, boxes and triangles.

    ``boxes`` is a :class:`rtref.viewer.bvh_steps.BoxLevels`; its counts at the levels up to
    ``step`` are the work the ray's traversal has done so far.
    """
    ray = tree.nodes[node]
    line = f"pixel ({tree.x}, {tree.y})   BVH of ray {node} ({ray.kind})"
    if boxes.n_levels == 0:
        return line + "\nthe ray misses the root box of every mesh: no triangle is tested"
    n, tested = boxes.counts(step)
    shown = boxes.shown(step)
    total_boxes, total_tested = int(shown.sum()), int(boxes.triangles[shown].sum())
    return (line + f"   level {step} of {boxes.n_levels - 1}\n"
            f"this level: {n} box{'es' if n != 1 else ''} entered, {tested} triangles tested in its leaves\n"
            f"levels 0..{step}: {total_boxes} boxes, {total_tested} triangles tested"
            f" (of {len(boxes)} boxes and {int(boxes.triangles.sum())} triangles in all)")
