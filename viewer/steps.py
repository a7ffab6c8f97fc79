"""The order in which a ray tree is revealed, one step at a time.

Pure NumPy, no display. Two modes:

``"level"``
    Step ``k`` shows every ray of generation ``<= k``: step 0 the eye ray(s) alone,
    step 1 adds what the eye ray's hit spawns (its shadow rays, its reflection and
    transmission rays), and so on. The generation is the number of links up to the
    eye ray, so a shadow ray is one level below the ray whose hit it starts from
    (``RayNode.depth`` gives shadow rays their parent's depth instead).
``"node"``
    Step ``k`` shows the first ``k + 1`` rays in breadth-first order: by generation,
    then in the tree's own order. This is the order of the wavefront tracer, and it
    refines the level mode: every level ends on a node step.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["MODES", "generations", "StepPlan", "step_plan", "Stepping"]

MODES = ("level", "node")


def generations(tree) -> np.ndarray:
    """The generation of each node: 0 for eye rays, the parent's plus one otherwise.

    Parameters
    ----------
    tree : rtref.integrator.raytree.RayTree

    Returns
    -------
    ndarray of int, shape (N,)
    """
    nodes = tree.nodes
    gen = np.full(len(nodes), -1, dtype=np.int64)
    for i in range(len(nodes)):
        # Walk up to an ancestor whose generation is known (or to the root),
        # then fill the path back down: every node is visited O(1) times.
        path = []
        j = i
        while j >= 0 and gen[j] < 0:
            path.append(j)
            j = nodes[j].parent
        g = gen[j] if j >= 0 else -1
        for k in reversed(path):
            g += 1
            gen[k] = g
    return gen


@dataclass(frozen=True)
class StepPlan:
    """When each node of a tree becomes visible.

    Attributes
    ----------
    mode : str
        ``"level"`` or ``"node"``.
    step_of_node : ndarray of int, shape (N,)
        The step at which node ``i`` first appears.
    order : ndarray of int, shape (N,)
        The node indices sorted by step (stable: ties keep breadth-first order).
    n_steps : int
        Number of steps; the last, ``n_steps - 1``, shows the whole tree.
    """

    mode: str
    step_of_node: np.ndarray
    order: np.ndarray
    n_steps: int

    def clamp(self, step: int) -> int:
        """``step`` limited to ``0 .. n_steps - 1``."""
        return int(min(max(int(step), 0), max(self.n_steps - 1, 0)))

    def nodes_at(self, step: int) -> np.ndarray:
        """The nodes that appear at ``step`` (the highlighted ones), in order."""
        return self.order[self.step_of_node[self.order] == step]

    def visible(self, step: int) -> np.ndarray:
        """Boolean mask, shape (N,): the nodes shown at ``step``."""
        return self.step_of_node <= step


def step_plan(tree, mode: str = "level") -> StepPlan:
    """The :class:`StepPlan` of ``tree`` in ``mode`` (``"level"`` or ``"node"``).

    Examples
    --------
    >>> import numpy as np
    >>> from rtref.integrator.raytree import RayNode, RayTree
    >>> z = np.zeros(3)
    >>> nodes = [RayNode(0, -1, "eye", 0, 0, z, z, 1.0, True),
    ...          RayNode(1, 0, "reflection", 1, 0, z, z, 1.0, True),
    ...          RayNode(2, 0, "shadow", 0, 0, z, z, 1.0, False)]
    >>> tree = RayTree(0, 0, nodes, z)
    >>> step_plan(tree, "level").step_of_node.tolist()
    [0, 1, 1]
    >>> step_plan(tree, "node").order.tolist()
    [0, 1, 2]
    """
    if mode not in MODES:
        raise ValueError(f"mode: expected one of {MODES}, got {mode!r}")
    gen = generations(tree)
    bfs = np.lexsort((np.arange(len(gen)), gen))
    if mode == "level":
        step_of_node = gen
        n_steps = int(gen.max()) + 1 if len(gen) else 0
    else:
        step_of_node = np.empty(len(gen), dtype=np.int64)
        step_of_node[bfs] = np.arange(len(gen))
        n_steps = len(gen)
    order = bfs[np.argsort(step_of_node[bfs], kind="stable")]
    return StepPlan(mode=mode, step_of_node=step_of_node, order=order, n_steps=n_steps)


class Stepping:
    """Moving through the steps, for any class with ``step``, ``n_steps`` and ``set_step(k)``."""

    def next_step(self) -> int:
        """One step further (stays at the last)."""
        return self.set_step(self.step + 1)

    def prev_step(self) -> int:
        """One step back (stays at the first)."""
        return self.set_step(self.step - 1)

    def first_step(self) -> int:
        return self.set_step(0)

    def last_step(self) -> int:
        return self.set_step(self.n_steps - 1)
