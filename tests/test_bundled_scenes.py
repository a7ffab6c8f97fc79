"""Every bundled scene in every tool: it renders, loads by name from any folder, and opens in the viewer.

The scenes are those of the ``scenes/`` folder, found there (``rtref.resources.scene_names``),
so a new scene is covered without editing this file. Each tool sees each scene small:
renders of 8 x 6 pixels, a view of 160 x 120 screen pixels tracing pixel (4, 3):

- ``rtref.render(NAME)`` and ``rtref.load_scene(NAME)``, by name, from another folder;
- ``rtref view NAME --screenshot OUT.png``, off screen;
- ``rtref.view(NAME, ...)`` with the notebook's two back ends, ``static`` (a still frame)
  and ``server`` (pyvista's trame back end; what ``RTREF_VIEW_BACKEND`` chooses between).
"""

from __future__ import annotations

import numpy as np
import pytest

import rtref
from rtref.resources import SCENES_DIR, scene_names

NAMES = scene_names()
SIZE = (8, 6)
PIXEL = (4, 3)
WINDOW = (160, 120)


def test_the_names_are_the_files_of_the_scenes_folder():
    assert NAMES == sorted(path.stem for path in SCENES_DIR.glob("*.toml")) and len(NAMES) >= 10


@pytest.fixture
def elsewhere(tmp_path, monkeypatch):
    """Run from a folder that holds no scene (as a notebook in ``notebooks/`` does)."""
    monkeypatch.chdir(tmp_path)
    return tmp_path


@pytest.mark.parametrize("name", NAMES)
def test_a_bundled_scene_loads_and_renders_by_name_from_any_folder(name, elsewhere):
    scene = rtref.load_scene(name)
    assert scene.source == str(SCENES_DIR / f"{name}.toml")
    result = rtref.render(name, width=SIZE[0], height=SIZE[1], workers=1)
    assert result.image.shape == (SIZE[1], SIZE[0], 3) and np.isfinite(result.image).all()
    np.testing.assert_array_equal(result.image, rtref.render(scene, width=SIZE[0], height=SIZE[1],
                                                             workers=1).image)


def test_a_name_that_is_neither_a_file_nor_a_bundled_scene_lists_the_bundled_names(elsewhere):
    with pytest.raises(rtref.SceneError) as err:
        rtref.render("whited")
    message = str(err.value)
    assert message.startswith("whited: ") and "\n" not in message and ", ".join(NAMES) in message


def _drawn(path) -> np.ndarray:
    """The screenshot at ``path``, checked to be a picture of something (not one flat colour)."""
    from PIL import Image

    image = np.asarray(Image.open(path).convert("RGB"))
    assert image.std() > 5, f"{path}: a blank screenshot"
    return image


@pytest.mark.parametrize("name", NAMES)
def test_a_bundled_scene_opens_in_the_view_command(name, elsewhere):
    pytest.importorskip("pyvista")
    from rtref.cli import main

    out = elsewhere / f"{name}.png"
    assert main(["view", name, "--pixel", f"{PIXEL[0]},{PIXEL[1]}", "--size", f"{SIZE[0]}x{SIZE[1]}",
                 "--window", f"{WINDOW[0]}x{WINDOW[1]}", "--screenshot", str(out)]) == 0
    assert _drawn(out).shape == (WINDOW[1], WINDOW[0], 3)


@pytest.mark.parametrize("backend", ["static", "server"])
@pytest.mark.parametrize("name", NAMES)
def test_a_bundled_scene_opens_in_the_notebook_viewer(name, backend, elsewhere):
    pytest.importorskip("pyvista")
    pytest.importorskip("ipywidgets")
    if backend == "server":
        pytest.importorskip("trame")
    v = rtref.view(name, pixel=PIXEL, size=SIZE, backend=backend, window=WINDOW)
    try:
        assert v.backend == backend and (v.tree.x, v.tree.y) == PIXEL
        assert v.set_step(0) == 0 and v.next_step() == min(1, v.n_steps - 1)
        _drawn(v.screenshot(elsewhere / f"{name}-{backend}.png"))
    finally:
        v.close()
