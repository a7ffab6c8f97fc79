"""Write every lecture (``lectures/NN_*.py``) and the viewer notebook as ``.ipynb`` files.

The percent scripts are the source; the notebooks are made from them with jupytext, into
a folder that is not committed (``make notebooks`` writes ``notebooks/``)::

    python lectures/make_notebooks.py notebooks

The notebooks import ``_common.py`` from ``lectures/``: run them with that folder on
``PYTHONPATH`` (``make lab`` does).
"""

from __future__ import annotations

import sys
from pathlib import Path

LECTURES = Path(__file__).resolve().parent


def sources() -> list[Path]:
    """The scripts that become notebooks: the lectures in teaching order, then the viewer's."""
    return sorted(LECTURES.glob("[0-9][0-9]_*.py")) + [LECTURES / "viewer.py"]


def write_notebook(source, out_dir) -> Path:
    """Convert the percent script ``source`` into ``out_dir/NAME.ipynb`` (Python 3 kernel); returns its path."""
    import jupytext

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    notebook = jupytext.read(source, fmt="py:percent")
    notebook.metadata.setdefault("kernelspec", {"name": "python3", "display_name": "Python 3",
                                                "language": "python"})
    path = out / f"{Path(source).stem}.ipynb"
    jupytext.write(notebook, path, fmt="ipynb")
    return path


def write_notebooks(out_dir) -> list[Path]:
    """Convert each of :func:`sources` into ``out_dir/NAME.ipynb``; returns the paths written."""
    return [write_notebook(source, out_dir) for source in sources()]


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: python lectures/make_notebooks.py OUT_DIR")
    paths = write_notebooks(sys.argv[1])
    print(f"{len(paths)} notebooks written to {sys.argv[1]}/")
