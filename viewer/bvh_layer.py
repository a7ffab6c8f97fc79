"""The BVH boxes of one ray on a plotter: wireframes coloured by depth level, the current level bold.

Two actors: the boxes of every level shown so far, thin, and those of the current level,
thick; both coloured by their level on one colour map (``viridis``: the root dark blue,
the leaves yellow), with a colour bar. A new step replaces their meshes (a few hundred
boxes at most for one ray).
"""

from __future__ import annotations

from rtref.viewer.scene_meshes import box_wireframes

__all__ = ["BVHBoxes", "CMAP"]

CMAP = "viridis"


class BVHBoxes:
    """The boxes layer of a plotter (see the module notes)."""

    def __init__(self, plotter):
        self.plotter = plotter
        self.shown = 0          # boxes drawn (all levels so far)
        self.bold = 0           # boxes drawn in bold (the current level)
        self._names = ("bvh:levels", "bvh:current")
        self._drawn = False

    def show(self, boxes, shown, bold) -> None:
        """Draw the boxes ``boxes`` (a :class:`rtref.viewer.bvh_steps.BoxLevels`) where ``shown``,
        those where ``bold`` in bold."""
        self.clear()
        clim = [0, max(boxes.n_levels - 1, 1)]
        style = dict(scalars="level", cmap=CMAP, clim=clim, lighting=False, pickable=False, reset_camera=False)
        if shown.any():
            self.plotter.add_mesh(box_wireframes(boxes.lower[shown], boxes.upper[shown], boxes.level[shown]),
                                  line_width=1.5, opacity=0.6, name=self._names[0],
                                  scalar_bar_args={"title": "BVH level", "vertical": True,
                                                   "position_x": 0.9, "position_y": 0.3, "height": 0.4,
                                                   "width": 0.05, "n_labels": min(boxes.n_levels, 6), "fmt": "%.0f"},
                                  **style)
        if bold.any():
            self.plotter.add_mesh(box_wireframes(boxes.lower[bold], boxes.upper[bold], boxes.level[bold]),
                                  line_width=4, name=self._names[1], show_scalar_bar=False, **style)
        self.shown, self.bold = int(shown.sum()), int(bold.sum())
        self._drawn = True

    def clear(self) -> None:
        """Remove the boxes (and the colour bar); nothing to do when none are drawn."""
        if not self._drawn:
            return
        self._drawn = False
        for name in self._names:
            self.plotter.remove_actor(name, render=False)
        if "BVH level" in getattr(self.plotter, "scalar_bars", {}):
            self.plotter.remove_scalar_bar("BVH level", render=False)
        self.shown = self.bold = 0
