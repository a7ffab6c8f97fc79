"""The command ``rtref view``: a scene in 3D and the ray tree of one pixel (pyvista).

The flags are parsed here, like every command's; the viewer (``rtref.viewer``, which
needs pyvista) is imported only when the command runs, so that ``rtref view -h`` and the
other commands work without it, and a missing pyvista is one line that says how to
install it.
"""

from __future__ import annotations

import os
import sys

from rtref.cli.flags import UsageError, add_scene_argument, pixel, size
from rtref.resources import resolve_scene_path

__all__ = ["add_view_parser", "cmd_view", "STEP_MODES", "VIEWS"]

#: How the tree is revealed (``rtref.viewer.steps.MODES``) and where the view looks from
#: (``rtref.viewer.app.VIEWS``); written out here so that building the parser imports no viewer.
STEP_MODES = ("level", "node")
VIEWS = ("overview", "rays", "camera")


def add_view_parser(sub) -> None:
    p = sub.add_parser("view", help="show a scene and a pixel's ray tree in 3D (pyvista)",
                       description="Show a scene in 3D and step through the ray tree of one pixel.")
    add_scene_argument(p)
    p.add_argument("--pixel", type=pixel, metavar="X,Y",
                   help="trace this pixel (column X, row Y; row 0 at the top)")
    p.add_argument("--screenshot", metavar="OUT.png",
                   help="render off screen to this PNG instead of opening a window")
    p.add_argument("--step", type=int, metavar="K",
                   help="show the tree up to step K (default: the whole tree)")
    p.add_argument("--size", type=size, default=(160, 120), metavar="WxH",
                   help="size of the render on the image plane (default 160x120)")
    p.add_argument("--mode", choices=STEP_MODES, default="level",
                   help="step by recursion level or by single ray (default level)")
    p.add_argument("--view", choices=VIEWS, default="overview",
                   help="where to look from: the whole scene, close to the rays, or"
                        " through the camera's pinhole (default overview)")
    p.add_argument("--bvh", type=int, nargs="?", const=-1, metavar="RAY",
                   help="step through the BVH boxes that ray RAY of the pixel's tree visited, level by"
                        " level (default: the first ray that hits a mesh); --step K is then level K")
    p.add_argument("--window", type=size, default=(1024, 768), metavar="WxH",
                   help="window or screenshot size in screen pixels (default 1024x768)")
    p.set_defaults(func=cmd_view)


def _error(message: str) -> UsageError:
    return UsageError(f"rtref view: error: {message}")


def cmd_view(args) -> int:
    """Check the flags, then render the scene at ``--size`` and open the viewer (or write
    ``--screenshot``). Pixels are traced at that size."""
    try:
        from rtref.viewer.app import INSTALL_HINT, import_pyvista, open_view
    except ImportError as exc:          # pragma: no cover - the viewer is part of the wheel
        raise _error(f"the viewer cannot be imported: {exc}") from None
    try:
        import_pyvista()
    except ImportError:
        raise UsageError(INSTALL_HINT) from None
    if args.bvh is not None and args.pixel is None:
        raise _error("--bvh: expected --pixel X,Y too (the BVH boxes are those of a ray of that pixel's tree)")
    if args.bvh is not None and args.bvh < -1:
        raise _error(f"--bvh: expected a ray index >= 0, got {args.bvh}")
    if args.step is not None and args.step < 0:
        raise _error(f"--step: expected K >= 0, got {args.step}")
    width, height = args.size
    if args.pixel is not None and not (0 <= args.pixel[0] < width and 0 <= args.pixel[1] < height):
        raise _error(f"--pixel: expected 0 <= X < {width} and 0 <= Y < {height},"
                     f" got {args.pixel[0]},{args.pixel[1]}")
    if args.screenshot is None and sys.platform.startswith("linux") and not (
            os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise _error("no display; use --screenshot OUT.png to render off screen")

    import rtref
    try:
        scene = rtref.load_scene(resolve_scene_path(args.scene))
    except (OSError, ValueError) as exc:
        raise _error(str(exc)) from None
    bvh = None if args.bvh is None else (args.bvh if args.bvh >= 0 else "auto")
    try:
        open_view(scene, size=args.size, pixel=args.pixel, step=args.step, mode=args.mode,
                  view=args.view, window=args.window, screenshot=args.screenshot, bvh=bvh)
    except ValueError as exc:       # a --bvh ray that the pixel's tree does not have
        raise _error(str(exc)) from None
    return 0
