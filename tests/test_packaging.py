"""The wheel: what it holds, and that rtref works from it outside the checkout.

The wheel is built from the checkout (``pip wheel --no-build-isolation``, with the
setuptools of the test environment, ``rtref[test]``), then installed into a throwaway
folder and run from an empty folder, where neither the checkout nor an editable install
of rtref can stand in for it: the test checks which ``rtref`` was imported.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

# rtref's wheel is built from the source tree (its build/ folder): on one worker at a time
pytestmark = pytest.mark.xdist_group("wheel")

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    # built from a clean copy: a build/ folder left in the checkout would add stale modules
    source = tmp_path_factory.mktemp("source") / "rtref"
    shutil.copytree(ROOT, source, ignore=shutil.ignore_patterns(
        ".git", ".venv", "build", "*.egg-info", "__pycache__", ".hypothesis", ".rtref-cache", "out"))
    out = tmp_path_factory.mktemp("wheel")
    r = subprocess.run([sys.executable, "-m", "pip", "wheel", str(source), "--no-deps",
                        "--no-build-isolation", "--disable-pip-version-check", "-q", "-w", str(out)],
                       cwd=out, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-2000:]
    wheels = list(out.glob("rtref-*.whl"))
    assert len(wheels) == 1, wheels
    return wheels[0]


@pytest.fixture(scope="module")
def names(wheel) -> set[str]:
    with zipfile.ZipFile(wheel) as z:
        return set(z.namelist())


def test_the_wheel_holds_every_bundled_scene(names):
    scenes = sorted(p.name for p in (ROOT / "scenes").glob("*.toml"))
    assert scenes
    assert {f"rtref/scenes/{s}" for s in scenes} <= names


def test_the_wheel_holds_the_mesh_models(names):
    models = sorted(p.name for p in (ROOT / "scenes" / "models").glob("*.ply"))
    assert len(models) >= 2
    assert {f"rtref/scenes/models/{m}" for m in models} <= names


def test_the_wheel_holds_the_homework_templates(names):
    templates = ROOT / "rtref" / "homework" / "templates"
    files = [p.relative_to(ROOT).as_posix() for p in templates.rglob("*")
             if p.is_file() and "__pycache__" not in p.parts]
    assert len(files) > 10
    assert set(files) <= names


def test_the_wheel_holds_the_viewer_as_rtref_viewer(names):
    modules = [p.relative_to(ROOT / "viewer").as_posix() for p in (ROOT / "viewer").rglob("*.py")]
    assert "app.py" in modules and "state.py" in modules
    assert {f"rtref/viewer/{m}" for m in modules} <= names


def test_the_wheel_holds_every_package_of_rtref(names):
    packages = [p.parent.relative_to(ROOT).as_posix() for p in (ROOT / "rtref").rglob("__init__.py")
                if "templates" not in p.parts]
    assert {f"{p}/__init__.py" for p in packages} <= names


def test_the_wheel_installs_rtref_only(names, wheel):
    tops = {n.split("/")[0] for n in names}
    assert tops == {"rtref", wheel.name.split("-py")[0] + ".dist-info"}, tops
    assert not any(n.startswith("viewer/") for n in names)
    with zipfile.ZipFile(wheel) as z:
        meta = z.read(next(n for n in names if n.endswith(".dist-info/METADATA"))).decode()
    assert "License-Expression: MIT" in meta


@pytest.fixture(scope="module")
def installed(wheel, tmp_path_factory) -> Path:
    target = tmp_path_factory.mktemp("site")
    r = subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "--no-compile",
                        "--disable-pip-version-check", "-q", "--target", str(target), str(wheel)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-2000:]
    return target


def _run(installed: Path, cwd: Path, *args: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(installed), "PYTHONNOUSERSITE": "1"}
    return subprocess.run([sys.executable, *args], cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=120)


def test_the_installed_wheel_is_what_runs(installed, tmp_path):
    code = ("import rtref, rtref.viewer, rtref.resources as r\n"
            "print(rtref.__file__); print(rtref.viewer.__file__); print(r.SCENES_DIR)\n")
    r = _run(installed, tmp_path, "-c", code)
    assert r.returncode == 0, r.stderr
    for line in r.stdout.split():
        assert Path(line).resolve().is_relative_to(installed.resolve()), (line, installed)


def test_rtref_scenes_and_render_work_from_an_empty_folder(installed, tmp_path):
    r = _run(installed, tmp_path, "-m", "rtref", "scenes")
    assert r.returncode == 0, r.stderr
    listed = [line.split()[0] for line in r.stdout.splitlines()]
    assert listed == sorted(p.stem for p in (ROOT / "scenes").glob("*.toml"))
    r = _run(installed, tmp_path, "-m", "rtref", "render", "whitted", "--size", "8x6", "--quiet")
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("wrote whitted.png (8x6") and (tmp_path / "whitted.png").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["whitted.png"]
    r = _run(installed, tmp_path, "-m", "rtref", "render", "mesh_knot", "--size", "8x6", "--quiet")
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "mesh_knot.png").exists()
