"""The ``rtref study`` command: :func:`add_study_parser` adds it to the ``rtref`` command line.

Building the parser reads the registries it offers choices from: the pixel samplers
(:data:`rtref.samplers.SAMPLERS`) and the study's patterns (:data:`rtref.study.targets.EXACT_PATTERNS`).
"""

from __future__ import annotations

import math
from pathlib import Path

from rtref.samplers import SAMPLERS
from rtref.study.analysis import CLOCKS
from rtref.study.targets import EXACT_PATTERNS

__all__ = ["add_study_parser"]


def _size(text: str) -> tuple[int, int]:
    import argparse

    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT such as 160x120, got {text!r}")
    if w < 1 or h < 1:
        raise argparse.ArgumentTypeError(f"expected positive sizes, got {text!r}")
    return w, h


def add_study_parser(subparsers):
    """Add the ``study`` command to the ``rtref`` command line (``subparsers`` of argparse).

    Returns
    -------
    argparse.ArgumentParser
        The new subparser; its ``func`` is :func:`cmd_study`.
    """
    p = subparsers.add_parser(
        "study", help="what accuracy costs in time: sweep samplers, samples, depth, cutoff, dtype",
        description="Sweep the settings that trade accuracy for time and measure each: time, rays, "
                    "memory, error against a reference. Writes study.csv, study.md and two plots; "
                    "an interrupted study resumes from the rows it finished.")
    p.add_argument("scene", nargs="?", help="a scene file (TOML) or the name of a bundled scene")
    p.add_argument("--pattern", choices=sorted(EXACT_PATTERNS),
                   help="study a 2D pattern with an exact reference instead of a scene")
    p.add_argument("--size", type=_size, metavar="WxH",
                   help="image size (default: the scene's own; 64x64 for a pattern)")
    p.add_argument("--max-spp", type=int, default=None, metavar="N",
                   help="the largest samples per pixel swept (default 64; 256 for a pattern)")
    p.add_argument("--samplers", metavar="LIST",
                   help=f"comma-separated samplers (default: every one, {','.join(SAMPLERS)})")
    p.add_argument("--repeat", type=int, default=3, metavar="N", help="timed renders per setting (median)")
    p.add_argument("--reference-spp", type=int, metavar="N",
                   help="samples per pixel of a scene's reference (default 16 x max-spp)")
    p.add_argument("--budget", type=float, metavar="SECONDS",
                   help="which setting gives the least error in this time; lines of settings stop "
                        "at the first setting slower than this")
    p.add_argument("--clock", choices=tuple(CLOCKS), default="wall",
                   help="the time of the budget, the Pareto front and the plots: median wall time "
                        "(default) or median CPU time, steadier on a busy machine")
    p.add_argument("--seed", type=int, metavar="K")
    p.add_argument("-o", "--out", metavar="DIR", help="output folder (default out/study/NAME)")
    p.add_argument("--cache", default=".rtref-cache/study", metavar="DIR",
                   help="where references are cached (default .rtref-cache/study)")
    p.add_argument("--workers", type=int, metavar="N",
                   help="processes rendering the reference's tiles (default: the cores); the rows "
                        "are measured one at a time")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="measure the rows (and render the reference) on a Dask distributed cluster "
                        "(tcp://host:8786)")
    p.add_argument("--no-memory", action="store_true", help="skip the peak-memory runs")
    p.add_argument("--fresh", action="store_true", help="ignore the rows of an earlier run")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_study)
    return p


def cmd_study(args) -> int:
    """Run ``rtref study``; bad arguments raise ``ValueError`` with a one-line message."""
    from rtref.study.run import budget_text, pattern_study, scene_study

    if (args.scene is None) == (args.pattern is None):
        raise ValueError("study: give either a SCENE or --pattern NAME")
    samplers = None if args.samplers is None else tuple(s.strip() for s in args.samplers.split(",") if s.strip())
    for name, value in (("--max-spp", args.max_spp), ("--repeat", args.repeat),
                        ("--reference-spp", args.reference_spp), ("--workers", args.workers)):
        if value is not None and value < 1:
            raise ValueError(f"study: {name}: expected a positive number, got {value}")
    from rtref.parallel import default_workers

    common = dict(samplers=samplers, repeat=args.repeat, memory=not args.no_memory, budget=args.budget,
                  clock=args.clock, progress=not args.quiet, fresh=args.fresh,
                  workers=args.workers or default_workers(), scheduler=args.scheduler)
    if args.pattern:
        width, height = args.size or (64, 64)
        out = Path(args.out or f"out/study/pattern-{args.pattern}")
        result = pattern_study(args.pattern, out, width=width, height=height, max_spp=args.max_spp or 256,
                               seed=args.seed or 0, **common)
    else:
        from rtref.resources import resolve_scene_path

        path = resolve_scene_path(args.scene)
        width, height = args.size or (None, None)
        out = Path(args.out or f"out/study/{path.stem}")
        result = scene_study(path, out, width=width, height=height, max_spp=args.max_spp or 64,
                             reference_spp=args.reference_spp, cache_dir=args.cache, seed=args.seed,
                             **common)
    print(f"{len(result.rows)} settings ({result.computed} measured now) -> {result.paths['markdown']}")
    for sampler, slope in result.slopes["mean_spp"].items():
        if math.isnan(slope):
            continue  # a single point (center): no line to fit
        print(f"  {sampler:<9} slope {slope:+.3f} vs samples per pixel, "
              f"{result.slopes['time'][sampler]:+.3f} vs {args.clock} time")
    if result.budget is not None:
        text = budget_text(result.rows, result.budget, result.best, result.skipped, CLOCKS[args.clock])
        print(text.replace("**", ""))
    return 0
