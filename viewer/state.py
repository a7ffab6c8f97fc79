"""What the viewer shows, without drawing it: the tree, the step, the mode, the selected ray.

Pure NumPy, no display. :class:`ViewerState` holds the ray tree of one pixel, how it is
revealed (by recursion level or ray by ray, :mod:`rtref.viewer.steps`), the current step
and the ray whose numbers the panel shows. Every front end (the pyvista window of
:mod:`rtref.viewer.app`, a notebook, a test) drives the same methods and then draws what
the state says: :meth:`ViewerState.visible` rays, the :meth:`ViewerState.highlighted` ones
in bold, and :meth:`ViewerState.panel_text`.

With :meth:`ViewerState.set_bvh` the steps become those of one ray's traversal of the
meshes' bounding volume hierarchies (:mod:`rtref.viewer.bvh_steps`): step ``k`` shows the
boxes that ray visited at depth levels ``0 .. k`` (:meth:`ViewerState.boxes_shown`), the
tree stays drawn up to that ray, and :meth:`ViewerState.clear_bvh` returns to the tree's
own steps where they were.
"""

from __future__ import annotations

import numpy as np

from rtref.viewer.panel import bvh_text, carried_light, node_text, summary_text
from rtref.viewer.steps import MODES, Stepping, step_plan

__all__ = ["ViewerState"]


class ViewerState(Stepping):
    """The ray tree shown, its step plan, the step and the selected ray.

    Parameters
    ----------
    mode : {"level", "node"}
        Step by recursion level or by single ray.

    Attributes
    ----------
    tree : rtref.integrator.raytree.RayTree or None
    plan : rtref.viewer.steps.StepPlan or None
        When each node of ``tree`` appears, in ``mode``.
    mode : str
    step : int
        The current step, ``0 .. n_steps - 1``.
    current : int or None
        The node whose numbers the panel shows. A step selects its ray that brings the most
        light to the pixel (:func:`rtref.viewer.panel.carried_light`): at step 0 the eye ray,
        later the reflection or refraction that matters most, not a shadow ray whose light
        is already counted in its parent's contribution. :meth:`select_node` (a click on a
        ray) chooses another.

    Examples
    --------
    >>> import numpy as np
    >>> from rtref.integrator.raytree import RayNode, RayTree
    >>> z = np.zeros(3)
    >>> tree = RayTree(0, 0, [RayNode(0, -1, "eye", 0, 0, z, z, 1.0, True),
    ...                       RayNode(1, 0, "reflection", 1, 0, z, z, 1.0, True)], z)
    >>> state = ViewerState()
    >>> state.set_tree(tree)
    1
    >>> state.prev_step(), state.visible().tolist()
    (0, [True, False])
    """

    def __init__(self, mode: str = "level"):
        _check_mode(mode)
        self.mode = mode
        self.tree = None
        self.plan = None
        self.carried = None      # the light each node brings to the pixel, summed over its channels
        self.step = 0
        self.current: int | None = None
        self.bvh = None          # the BoxLevels of one ray, while its traversal is stepped through
        self.bvh_node: int | None = None
        self._tree_step = 0      # the tree's step, kept while the BVH's levels are shown

    @property
    def n_steps(self) -> int:
        """Number of steps: the tree's in the current mode, or the BVH's levels (0 without either)."""
        if self.bvh is not None:
            return self.bvh.n_levels
        return self.plan.n_steps if self.plan is not None else 0

    # -- the tree and the mode ----------------------------------------------------

    def set_tree(self, tree, step: int | None = None) -> int:
        """Show ``tree`` at ``step`` (default: the last, the whole tree); returns the step."""
        self.bvh, self.bvh_node = None, None
        self.tree = tree
        self.plan = step_plan(tree, self.mode)
        self.carried = carried_light(tree).sum(axis=1) if len(tree.nodes) else np.zeros(0)
        return self.set_step(self.n_steps - 1 if step is None else step)

    def set_mode(self, mode: str) -> int:
        """Step by ``"level"`` or by ``"node"``, at the step that shows the current ray."""
        _check_mode(mode)
        self.clear_bvh()
        self.mode = mode
        if self.tree is None:
            return 0
        current = self.current
        self.plan = step_plan(self.tree, mode)
        return self.set_step(int(self.plan.step_of_node[current]) if current is not None else 0)

    def toggle_mode(self) -> int:
        """Switch between the level and the node mode."""
        return self.set_mode(MODES[(MODES.index(self.mode) + 1) % len(MODES)])

    # -- stepping ----------------------------------------------------------------

    def set_step(self, k: int) -> int:
        """Go to step ``k`` (clamped); the panel's ray becomes the step's ray that brings the most
        light (the first of equals). Returns the step.

        While a BVH is shown, step ``k`` is its depth level ``k`` and the panel keeps its ray.
        """
        if self.bvh is not None:
            self.step = int(min(max(int(k), 0), max(self.bvh.n_levels - 1, 0)))
            return self.step
        if self.plan is None:
            return 0
        self.step = self.plan.clamp(k)
        at = self.plan.nodes_at(self.step)
        self.current = int(at[np.argmax(self.carried[at])]) if len(at) else None
        return self.step

    # -- one ray's BVH traversal ----------------------------------------------------

    def set_bvh(self, boxes, node: int, step: int | None = None) -> int:
        """Step through the BVH boxes ``boxes`` (a :class:`rtref.viewer.bvh_steps.BoxLevels`)
        that node ``node`` of the tree visited, at level ``step`` (default: the last). Returns the step."""
        if self.tree is None or not 0 <= node < len(self.tree.nodes):
            raise ValueError(f"node: expected a ray of the tree, got {node}")
        if self.bvh is None:
            self._tree_step = self.step
        self.bvh, self.bvh_node, self.current = boxes, int(node), int(node)
        return self.set_step(self.bvh.n_levels - 1 if step is None else step)

    def clear_bvh(self) -> int:
        """Back to the tree's own steps, at the step it was at. Returns the step."""
        if self.bvh is None:
            return self.step
        self.bvh, self.bvh_node = None, None
        return self.set_step(self._tree_step)

    def tree_step(self) -> int:
        """The step of the tree to draw: the current one, or while a BVH is shown the step of its ray."""
        if self.bvh is not None and self.plan is not None:
            return int(self.plan.step_of_node[self.bvh_node])
        return self.step

    def boxes_shown(self) -> np.ndarray:
        """Boolean mask over the BVH's boxes: those of levels ``<= step`` (empty without a BVH)."""
        return self.bvh.shown(self.step) if self.bvh is not None else np.zeros(0, dtype=bool)

    def boxes_highlighted(self) -> np.ndarray:
        """Boolean mask over the BVH's boxes: those of the current level (drawn in bold)."""
        return self.bvh.at(self.step) if self.bvh is not None else np.zeros(0, dtype=bool)

    # -- the selected ray -------------------------------------------------------

    def select_node(self, index: int) -> None:
        """Show node ``index``'s numbers in the panel (it need not be in the current step)."""
        if self.tree is None or not 0 <= index < len(self.tree.nodes):
            raise ValueError(f"index: expected a node of the tree, got {index}")
        self.current = int(index)

    def cycle_node(self, delta: int) -> bool:
        """Select the ray ``delta`` places on among the current step's; False if there is none
        (or while a BVH is shown: its ray stays selected)."""
        if self.plan is None or self.bvh is not None:
            return False
        at = [int(i) for i in self.plan.nodes_at(self.step)]
        if not at:
            return False
        i = at.index(self.current) if self.current in at else -delta
        self.select_node(at[(i + delta) % len(at)])
        return True

    # -- what to draw -------------------------------------------------------------

    def visible(self) -> np.ndarray:
        """Boolean mask, shape (N,): the nodes shown at the current step (empty without a tree)."""
        if self.plan is None:
            return np.zeros(0, dtype=bool)
        return self.plan.visible(self.tree_step())

    def highlighted(self) -> np.ndarray:
        """The nodes that appear at the current step (drawn in bold), in order."""
        if self.plan is None:
            return np.zeros(0, dtype=np.int64)
        return self.plan.nodes_at(self.tree_step())

    def panel_text(self, scene=None) -> str:
        """The panel: the pixel, the step and mode, and the selected ray's numbers."""
        if self.tree is None:
            return "no pixel traced yet"
        if self.bvh is not None:
            return bvh_text(self.tree, self.bvh_node, self.bvh, self.step)
        text = summary_text(self.tree, self.mode, self.step, self.n_steps, self.current,
                            len(self.highlighted()))
        if self.current is not None:
            text += "\n\n" + node_text(self.tree, self.current, scene)
        return text


def _check_mode(mode: str) -> None:
    if mode not in MODES:
        raise ValueError(f"mode: expected one of {MODES}, got {mode!r}")
