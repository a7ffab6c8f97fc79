"""What the viewer shows, without drawing it: the tree, the step, the mode, the selected ray.

Pure NumPy, no display. :class:`ViewerState` holds the ray tree of one pixel, how it is
revealed (by recursion level or ray by ray, :mod:`rtref.viewer.steps`), the current step
and the ray whose numbers the panel shows. Every front end (the pyvista window of
:mod:`rtref.viewer.app`, a notebook, a test) drives the same methods and then draws what
the state says: :meth:`ViewerState.visible` rays, the :meth:`ViewerState.highlighted` ones
in bold, and :meth:`ViewerState.panel_text`.
"""

from __future__ import annotations

import numpy as np

from rtref.viewer.panel import node_text, summary_text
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
        The node whose numbers the panel shows.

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
        self.step = 0
        self.current: int | None = None

    @property
    def n_steps(self) -> int:
        """Number of steps of the current tree in the current mode (0 without a tree)."""
        return self.plan.n_steps if self.plan is not None else 0

    # -- the tree and the mode ----------------------------------------------------

    def set_tree(self, tree, step: int | None = None) -> int:
        """Show ``tree`` at ``step`` (default: the last, the whole tree); returns the step."""
        self.tree = tree
        self.plan = step_plan(tree, self.mode)
        return self.set_step(self.n_steps - 1 if step is None else step)

    def set_mode(self, mode: str) -> int:
        """Step by ``"level"`` or by ``"node"``, at the step that shows the current ray."""
        _check_mode(mode)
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
        """Go to step ``k`` (clamped); the panel's ray becomes the step's first. Returns the step."""
        if self.plan is None:
            return 0
        self.step = self.plan.clamp(k)
        at = self.plan.nodes_at(self.step)
        self.current = int(at[0]) if len(at) else None
        return self.step

    # -- the selected ray -------------------------------------------------------

    def select_node(self, index: int) -> None:
        """Show node ``index``'s numbers in the panel (it need not be in the current step)."""
        if self.tree is None or not 0 <= index < len(self.tree.nodes):
            raise ValueError(f"index: expected a node of the tree, got {index}")
        self.current = int(index)

    def cycle_node(self, delta: int) -> bool:
        """Select the ray ``delta`` places on among the current step's; False if there is none."""
        if self.plan is None:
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
        return self.plan.visible(self.step)

    def highlighted(self) -> np.ndarray:
        """The nodes that appear at the current step (drawn in bold), in order."""
        if self.plan is None:
            return np.zeros(0, dtype=np.int64)
        return self.plan.nodes_at(self.step)

    def panel_text(self, scene=None) -> str:
        """The panel: the pixel, the step and mode, and the selected ray's numbers."""
        if self.tree is None:
            return "no pixel traced yet"
        text = summary_text(self.tree, self.mode, self.step, self.n_steps, self.current,
                            len(self.highlighted()))
        if self.current is not None:
            text += "\n\n" + node_text(self.tree, self.current, scene)
        return text


def _check_mode(mode: str) -> None:
    if mode not in MODES:
        raise ValueError(f"mode: expected one of {MODES}, got {mode!r}")
