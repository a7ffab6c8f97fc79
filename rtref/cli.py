"""The ``rtref`` command line: ``rtref render``, ``rtref scenes``, ``rtref bench``, ...

Every command is a function ``cmd_NAME(args) -> int``. Bad input (a bad flag, an invalid
scene) prints one line, ``rtref: error: ...``, on stderr and exits with status 2.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

__all__ = ["main", "run_command", "build_parser", "SCENES_DIR"]

SCENES_DIR = Path(__file__).resolve().parent.parent / "scenes"


class UsageError(Exception):
    """A bad command-line argument: printed as one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line instead of argparse's usage block
        raise UsageError(f"{self.prog}: {message}")


def _size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT such as 320x240, got {text!r}")
    if w < 1 or h < 1:
        raise argparse.ArgumentTypeError(f"expected positive sizes, got {text!r}")
    return w, h


def resolve_scene_path(text: str) -> Path:
    """A scene file, or the name of a bundled scene (``whitted`` for ``scenes/whitted.toml``)."""
    path = Path(text)
    if not path.exists() and (SCENES_DIR / f"{text}.toml").exists():
        return SCENES_DIR / f"{text}.toml"
    return path


def _add_render_flags(p: argparse.ArgumentParser) -> None:
    p.add_argument("scene", help="a scene file (TOML) or the name of a bundled scene")
    p.add_argument("--size", type=_size, metavar="WxH", help="image size, e.g. 320x240")
    p.add_argument("--spp", type=int, metavar="N", help="samples per pixel")
    p.add_argument("--sampler", choices=("center", "regular", "random", "jittered", "adaptive"))
    p.add_argument("--depth", type=int, metavar="D", help="max recursion depth (0: eye rays only)")
    p.add_argument("--seed", type=int, metavar="K")
    p.add_argument("--cutoff", type=float, metavar="W",
                   help="weight cutoff: rays of lower weight are not traced (0: off)")
    p.add_argument("--float32", action="store_true", help="trace in float32 instead of float64")


def render_overrides(args) -> dict:
    width, height = args.size if args.size else (None, None)
    return dict(width=width, height=height, spp=args.spp, sampler=args.sampler,
                max_depth=args.depth, seed=args.seed, weight_cutoff=args.cutoff,
                dtype="float32" if args.float32 else None)


def default_workers() -> int:
    from rtref.parallel import default_workers as cores

    return cores()


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="rtref", description="An educational reference ray tracer in pure NumPy.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("render", help="render a scene to an image")
    _add_render_flags(p)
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

    p = sub.add_parser("scenes", help="list the bundled scenes")
    p.set_defaults(func=cmd_scenes)

    p = sub.add_parser("optics", help="print reflection, refraction and Fresnel numbers for a few angles")
    p.set_defaults(func=cmd_optics)

    p = sub.add_parser("bench", help="benchmark the tracer: seconds, rays per second, peak memory")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.add_argument("--repeat", type=int, default=3, metavar="N", help="timed runs per case (median)")
    p.add_argument("--quick", action="store_true", help="small sizes, for a smoke test")
    p.add_argument("--profile", action="store_true", help="also print the time per tracer stage")
    p.add_argument("--only", metavar="NAME", help="run only the cases whose name contains NAME")
    p.set_defaults(func=cmd_bench)

    from rtref.study import add_study_parser

    add_study_parser(sub)

    p = sub.add_parser("view", help="show a scene and a pixel's ray tree in 3D (pyvista)",
                       add_help=False)
    p.add_argument("rest", nargs=argparse.REMAINDER)
    p.set_defaults(func=cmd_view)

    from rtref.homework.cli import add_homework_parser

    add_homework_parser(sub)
    return parser


def main(argv=None) -> int:
    """Run the command line; returns the exit status."""
    from rtref.parallel.heap import keep_freed_memory

    keep_freed_memory()   # this process is ours: spare the tracer its page faults
    return run_command(lambda: build_parser().parse_args(argv))


def run_command(parse) -> int:
    """Parse the arguments with ``parse()`` and run the command they name.

    Bad input of any kind (a flag, a scene, a tile that fails) prints one line on stderr and
    gives exit status 2; Ctrl-C gives 130.
    """
    from rtref.errors import SceneError
    from rtref.parallel import TileError

    try:
        args = parse()
        return args.func(args)
    except (UsageError, SceneError, ValueError, FileNotFoundError, TileError) as exc:
        message = str(exc) if isinstance(exc, UsageError) else f"rtref: error: {exc}"
        print(message.splitlines()[0] if message else "rtref: error", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("rtref: interrupted", file=sys.stderr)
        return 130


def cmd_render(args) -> int:
    import rtref
    from rtref.film import check_image_path

    path = resolve_scene_path(args.scene)
    scene = rtref.load_scene(path)
    output = check_image_path(args.output if args.output else f"{path.stem}.png")
    samples_image = check_image_path(args.samples_image) if args.samples_image else None
    from rtref.homework.kernels import student_kernels

    workers = args.workers if args.workers is not None else default_workers()
    kernels = student_kernels(args.use)  # --use DIR: the student's functions; else rtref's own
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


def format_stats(stats: dict) -> str:
    """The rays by kind, their rate, and the effects that ran, as a few lines of text."""
    rate = stats["rays_total"] / max(stats["seconds"], 1e-9)
    lines = [f"rays: {stats['rays_total']:,} in {stats['seconds']:.3f} s ({rate / 1e6:.2f} M rays/s)"]
    lines += [f"  {kind:<14}{count:>12,}" for kind, count in stats["rays"].items()]
    lines.append("effects: " + (", ".join(stats["effects"]) or "(none)"))
    return "\n".join(lines)


def cmd_scenes(args) -> int:
    for path in sorted(SCENES_DIR.glob("*.toml")):
        first = path.read_text().splitlines()[:1]
        about = first[0].lstrip("# ").strip() if first and first[0].startswith("#") else ""
        print(f"{path.stem:<22}{about}")
    return 0


def cmd_optics(args) -> int:
    from rtref.optics_demo import main as optics_main

    return optics_main([])


def cmd_bench(args) -> int:
    from rtref.bench import run_bench

    report = run_bench(repeat=args.repeat, quick=args.quick, profile=args.profile, only=args.only,
                       echo=not args.json)
    if args.json:
        print(json.dumps(report, indent=2))
    return 0


def cmd_view(args) -> int:
    try:
        from viewer.app import main as view_main
    except ImportError as exc:
        raise UsageError(f"rtref view: the viewer needs pyvista (pip install 'rtref[viewer]'): {exc}")
    return view_main(args.rest)
