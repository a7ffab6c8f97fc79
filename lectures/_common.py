"""Helpers shared by the lecture scripts: options, the output folder, figures, images.

Every lecture starts with::

    lec = Lecture(FIGURES)          # reads --out / --quick and RTREF_LECTURE_OUT / RTREF_QUICK
    size = lec.pick(full=640, quick=96)
    ...
    lec.save(fig, "01_bounces.png")
    lec.save_with("07_study.png", lambda path: plot(rows, path))  # for functions that save themselves
    lec.finish()                    # checks that every promised figure was written

Options (command line first, then the environment, then the default):

- ``--out DIR`` or ``RTREF_LECTURE_OUT=DIR``: where the figures go (default ``lectures/out``);
- ``--quick`` or ``RTREF_QUICK=1``: small sizes, a few seconds per lecture.

A lecture module declares its figures as literal lists, ``FIGURES`` (every file it writes)
and ``MAIN_FIGURES`` (the ones shown as thumbnails in ``lectures/README.md``), so that tools
can read them without running it (:func:`declared`).
"""

from __future__ import annotations

import argparse
import ast
import os
import sys
import time
from pathlib import Path

LECTURES = Path(__file__).resolve().parent
ROOT = LECTURES.parent
SCENES = ROOT / "scenes"
"""The project's bundled scenes."""
LECTURE_SCENES = LECTURES / "scenes"
"""Scenes made for a lecture (data only, like ``scenes/``)."""


def _interactive() -> bool:
    """True inside IPython or Jupyter, where figures should also be shown inline."""
    return "IPython" in sys.modules and hasattr(sys.modules["IPython"], "get_ipython") and \
        sys.modules["IPython"].get_ipython() is not None


def _flag(name: str) -> bool:
    return os.environ.get(name, "").strip().lower() in {"1", "true", "yes", "on"}


class Lecture:
    """The run of one lecture: its options, its output folder and the figures it has written.

    Parameters
    ----------
    figures : list of str
        The file names the lecture promises (its ``FIGURES``).
    argv : list of str, optional
        Command-line arguments; default ``sys.argv[1:]`` (unknown ones, such as a notebook
        kernel's, are ignored).
    """

    def __init__(self, figures, argv=None):
        parser = argparse.ArgumentParser(description="Run the lecture and write its figures.")
        parser.add_argument("--out", help="output folder (default: $RTREF_LECTURE_OUT or lectures/out)")
        parser.add_argument("--quick", action="store_true", help="small sizes (also: RTREF_QUICK=1)")
        args, _ = parser.parse_known_args(sys.argv[1:] if argv is None else argv)
        self.quick = args.quick or _flag("RTREF_QUICK")
        self.out = Path(args.out or os.environ.get("RTREF_LECTURE_OUT") or LECTURES / "out")
        self.out.mkdir(parents=True, exist_ok=True)
        self.figures = list(figures)
        self.written: list[str] = []
        self.started = time.perf_counter()
        if not _interactive() and "MPLBACKEND" not in os.environ:
            import matplotlib

            matplotlib.use("Agg")
        mode = "quick" if self.quick else "full"
        print(f"[{mode} mode; figures go to {self.out}]")

    def pick(self, full, quick):
        """``quick`` in quick mode, else ``full``."""
        return quick if self.quick else full

    def save(self, fig, name: str, dpi: int = 100) -> None:
        """Write ``fig`` as ``name`` (one of the promised figures) into the output folder.

        Quick mode writes at most 60 dots per inch: smaller files, the same content. It
        returns nothing, so that a notebook cell ending in it shows no ``PosixPath(...)``.
        """
        if name not in self.figures:
            raise ValueError(f"figure {name!r} is not in this lecture's FIGURES {self.figures}")
        path = self.out / name
        fig.savefig(path, dpi=min(dpi, 60) if self.quick else dpi)
        self.written.append(name)
        print(f"  wrote {path.name}")
        if not _interactive():
            import matplotlib.pyplot as plt

            plt.close(fig)

    def save_with(self, name: str, write) -> None:
        """Let ``write(path)`` write the promised figure ``name``, for functions that save their own figures.

        (Such as :func:`rtref.study.plot_error_vs_time`, which writes at its own resolution.)
        In a notebook the written file is shown inline.
        """
        if name not in self.figures:
            raise ValueError(f"figure {name!r} is not in this lecture's FIGURES {self.figures}")
        path = self.out / name
        write(path)
        if not path.is_file():
            raise RuntimeError(f"{write!r} did not write {path}")
        self.written.append(name)
        print(f"  wrote {path.name}")
        if _interactive():
            from IPython.display import Image, display

            display(Image(filename=str(path)))

    def finish(self) -> None:
        """Check that every promised figure was written, and print the run time."""
        missing = [f for f in self.figures if f not in self.written]
        if missing:
            raise RuntimeError(f"the lecture promised figures it did not write: {missing}")
        print(f"[{len(self.written)} figures in {time.perf_counter() - self.started:.1f} s]")


# --------------------------------------------------------------------------- images


def srgb(image):
    """A linear ``(H, W, 3)`` image as 8-bit sRGB for display (:func:`rtref.film.encode_srgb`)."""
    from rtref.film import encode_srgb

    return encode_srgb(image)


def show(ax, image, title=None, linear=True, **imshow):
    """Draw an image on ``ax`` without axes; linear RGB is encoded to sRGB first.

    Pixels are drawn as squares (``interpolation="nearest"``), so that what is seen is
    what was sampled.
    """
    imshow.setdefault("interpolation", "nearest")
    im = ax.imshow(srgb(image) if linear and getattr(image, "ndim", 0) == 3 else image, **imshow)
    ax.set_xticks([])
    ax.set_yticks([])
    if title:
        ax.set_title(title, fontsize=9)
    return im


def montage(images, titles=None, ncols=None, width=3.2, linear=True, suptitle=None):
    """A figure of images side by side (``ncols`` per row), each with its title.

    Returns
    -------
    fig, axes
        ``axes`` flat, one per image.
    """
    import matplotlib.pyplot as plt

    n = len(images)
    ncols = ncols or n
    nrows = -(-n // ncols)
    h, w = images[0].shape[:2]
    fig, axes = plt.subplots(nrows, ncols, figsize=(width * ncols, width * h / w * nrows + 0.45 * nrows + 0.2),
                             squeeze=False, layout="constrained")
    axes = axes.ravel()
    for k, ax in enumerate(axes):
        if k < n:
            show(ax, images[k], titles[k] if titles else None, linear=linear)
        else:
            ax.axis("off")
    if suptitle:
        fig.suptitle(suptitle, fontsize=10)
    return fig, axes[:n]


def rays_text(rays: dict) -> str:
    """Ray counts by kind as one short line: ``eye 19,200 · shadow 25,011 · ...``."""
    order = ["eye", "shadow", "reflection", "transmission"]
    kinds = [k for k in order if k in rays] + sorted(k for k in rays if k not in order)
    return " · ".join(f"{k} {rays[k]:,}" for k in kinds)


# --------------------------------------------------------------------------- lecture files


def declared(path, name: str = "FIGURES") -> list[str]:
    """The literal list ``name`` (``FIGURES``, ``MAIN_FIGURES``) of a lecture file, read without running it."""
    tree = ast.parse(Path(path).read_text(encoding="utf-8"))
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(isinstance(t, ast.Name) and t.id == name for t in node.targets):
            return list(ast.literal_eval(node.value))
    raise ValueError(f"{path}: no module-level literal {name} = [...]")


def title(path) -> str:
    """The lecture's title: its first markdown heading (``# # Lecture 1: ...``) without the ``#``s."""
    for line in Path(path).read_text(encoding="utf-8").splitlines():
        if line.startswith("# # "):
            return line[4:].strip()
    return Path(path).stem


def lecture_files() -> list[Path]:
    """The lecture scripts in teaching order: ``lectures/NN_*.py``."""
    return sorted(p for p in LECTURES.glob("[0-9][0-9]_*.py"))
