"""The lectures: each runs top to bottom in quick mode and writes every figure it declares.

Each lecture is run as a script with the test's Python, in a fresh working directory, with
the non-interactive Agg backend and its output folder in the test's temporary directory.
The figures a lecture promises are read from its module-level ``FIGURES`` list without
running it (``lectures/_common.py:declared``).
"""

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import pytest

LECTURES = Path(__file__).resolve().parent.parent / "lectures"
FILES = sorted(LECTURES.glob("[0-9][0-9]_*.py"))


def _common():
    spec = importlib.util.spec_from_file_location("lectures_common", LECTURES / "_common.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


common = _common()


def test_there_are_lectures_in_teaching_order():
    numbers = [int(p.name[:2]) for p in FILES]
    assert numbers[:5] == [1, 2, 3, 4, 5]
    assert numbers == sorted(set(numbers)), "two lectures share a number"


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.stem)
def test_lecture_declares_its_figures(path):
    figures = common.declared(path, "FIGURES")
    main = common.declared(path, "MAIN_FIGURES")
    assert figures and len(set(figures)) == len(figures)
    assert set(main) <= set(figures) and main
    assert all(name.startswith(path.name[:3]) and name.endswith(".png") for name in figures)
    assert common.title(path).startswith(f"Lecture {int(path.name[:2])}:")


@pytest.mark.slow
@pytest.mark.parametrize("path", FILES, ids=lambda p: p.stem)
def test_lecture_runs_in_quick_mode_and_writes_its_figures(path, tmp_path):
    from PIL import Image

    work, out = tmp_path / "work", tmp_path / "out"
    work.mkdir()
    env = {**os.environ, "MPLBACKEND": "Agg", "RTREF_QUICK": "1", "RTREF_LECTURE_OUT": str(out)}
    proc = subprocess.run([sys.executable, str(path), "--quick", "--out", str(out)], cwd=work, env=env,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, f"{path.name} failed:\n{proc.stdout[-2000:]}\n{proc.stderr[-4000:]}"
    assert "[quick mode" in proc.stdout
    for name in common.declared(path, "FIGURES"):
        figure = out / name
        assert figure.is_file(), f"{path.name} did not write {name}"
        with Image.open(figure) as im:
            assert im.format == "PNG" and im.width > 100 and im.height > 50
    assert not any(work.iterdir()), "a lecture should write only into its output folder"


def test_readme_shows_every_lecture_with_its_thumbnails():
    readme = (LECTURES / "README.md").read_text(encoding="utf-8")
    for path in FILES:
        assert f"]({path.name})" in readme, f"lectures/README.md does not list {path.name}"
        for name in common.declared(path, "MAIN_FIGURES"):
            assert f"thumbnails/{name}" in readme
            assert (LECTURES / "thumbnails" / name).is_file(), f"missing thumbnail {name}"
