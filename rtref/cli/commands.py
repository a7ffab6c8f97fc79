"""The commands ``rtref render``, ``rtref scenes``, ``rtref optics`` and ``rtref bench``.

Each has an ``add_NAME_parser(subparsers)`` that declares its flags and a ``cmd_NAME(args)``
that runs it and returns the exit status.
"""

from __future__ import annotations

import json
import os
import sys

from rtref.cli.flags import add_render_flags, default_workers, format_stats, render_overrides
from rtref.resources import resolve_scene_path, scene_names, scene_summary

__all__ = ["add_render_parser", "add_scenes_parser", "add_optics_parser", "add_bench_parser",
           "cmd_render", "cmd_scenes", "cmd_optics", "cmd_bench", "save_samples_image"]


def add_render_parser(sub) -> None:
    p = sub.add_parser("render", help="render a scene to an image")
    add_render_flags(p)
    p.add_argument("-o", "--output", metavar="OUT",
                   help="image file (.png; .npy or .tiff for linear floats); default SCENE.png")
    p.add_argument("--stats", action="store_true", help="print rays by kind and the effects that ran")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--workers", type=int, metavar="N",
                   help=f"processes rendering tiles in parallel (default: the {default_workers()} cores)")
    p.add_argument("--tile-rows", type=int, metavar="R", help="rows per tile (default: one chunk)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="send the tiles to a Dask distributed scheduler (tcp://host:8786)")
    p.add_argument("--samples-image", metavar="OUT",
                   help="also write the samples spent per pixel as an image (white: the most)")
    p.add_argument("--use", metavar="DIR",
                   help="render with the functions of a homework folder (docs/homework.md)")
    p.set_defaults(func=cmd_render)


def add_scenes_parser(sub) -> None:
    p = sub.add_parser("scenes", help="list the bundled scenes")
    p.set_defaults(func=cmd_scenes)


def add_optics_parser(sub) -> None:
    from rtref.cli.optics_table import add_arguments

    p = sub.add_parser("optics", help="print reflection, refraction and Fresnel numbers for a few angles",
                       description="Print reflection, refraction and Fresnel reflectance for a few "
                                   "angles of incidence.")
    add_arguments(p)
    p.set_defaults(func=cmd_optics)


def add_bench_parser(sub) -> None:
    p = sub.add_parser("bench", help="benchmark the tracer: seconds, rays per second, peak memory")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.add_argument("--repeat", type=int, default=3, metavar="N", help="timed runs per case (median)")
    p.add_argument("--quick", action="store_true", help="small sizes, for a smoke test")
    p.add_argument("--profile", action="store_true", help="also print the time per tracer stage")
    p.add_argument("--only", metavar="NAME", help="run only the cases whose name contains NAME")
    p.add_argument("--meshes", action="store_true", help=(
        "instead: ray-mesh intersection, cost against triangle count (1k to 1M) and rtref's BVH "
        "beside trimesh and VTK on 100k triangles"))
    p.add_argument("--compare", metavar="CMD", default=os.environ.get("RTREF_BENCH_COMPARE"),
                   help="a command to time beside the tinyraytracer cases, in alternation (the compiled "
                        "tinyraytracer; run with OMP_NUM_THREADS = the case's workers); default: "
                        "$RTREF_BENCH_COMPARE")
    p.set_defaults(func=cmd_bench)


def cmd_render(args) -> int:
    import rtref
    from rtref.integrator.kernels import Kernels
    from rtref.film import check_image_path

    path = resolve_scene_path(args.scene)
    scene = rtref.load_scene(path)
    output = check_image_path(args.output if args.output else f"{path.stem}.png")
    samples_image = check_image_path(args.samples_image) if args.samples_image else None
    workers = args.workers if args.workers is not None else default_workers()
    kernels = Kernels()                  # rtref's own, unless --use DIR gives the student's functions
    if args.use:
        from rtref.homework.kernels import student_kernels  # imported only then: it costs start-up time

        kernels = student_kernels(args.use)
    if kernels.replaced() and (workers > 1 or args.scheduler):
        print("homework: rendering in this process (a student's functions are not sent to other "
              "processes or to a cluster)", file=sys.stderr)
    result = rtref.render(scene, progress=not args.quiet, workers=workers,
                          tile_rows=args.tile_rows, scheduler=args.scheduler, kernels=kernels,
                          **render_overrides(args))
    result.save(output)
    if samples_image:
        save_samples_image(samples_image, result.samples_per_pixel)
    s = result.stats
    print(f"wrote {output} ({s['width']}x{s['height']}, {s['mean_spp']:.3g} spp, {s['seconds']:.2f} s)")
    if args.stats:
        print(format_stats(s))
    return 0


def save_samples_image(path, samples_per_pixel) -> None:
    """The samples spent on each pixel as a grey image: black none, white the most.

    ``.npy`` keeps the counts themselves. Displayed images are encoded as linear grey
    ``samples / max``, so a mid grey means about a fifth of the most (sRGB encoding).
    """
    import numpy as np

    from rtref.film import save_image

    counts = np.asarray(samples_per_pixel, dtype=float)
    if str(path).lower().endswith(".npy"):
        save_image(path, counts[..., None].repeat(3, axis=2))
        return
    save_image(path, np.repeat((counts / max(counts.max(), 1))[..., None], 3, axis=2))


def cmd_scenes(args) -> int:
    for name in scene_names():
        print(f"{name:<22}{scene_summary(name)}")
    return 0


def cmd_optics(args) -> int:
    from rtref.cli.optics_table import run

    return run(args)


def cmd_bench(args) -> int:
    from rtref.bench import run_bench

    if args.meshes:
        from rtref.bench.meshes import run_mesh_bench

        report = run_mesh_bench(quick=args.quick, echo=not args.json)
        if args.json:
            print(json.dumps(report, indent=2))
        return 0
    report = run_bench(repeat=args.repeat, quick=args.quick, profile=args.profile, only=args.only,
                       echo=not args.json, compare=args.compare)
    if args.json:
        print(json.dumps(report, indent=2))
    return 0
