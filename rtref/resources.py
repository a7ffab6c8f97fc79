"""The files that ship with rtref: the bundled scenes, by name.

The scenes are written in one place, the ``scenes/`` folder of the checkout. The wheel
installs that folder as the package ``rtref.scenes`` (data only: TOML files), so an
installed rtref finds them with :mod:`importlib.resources`, wherever it is run from. In a
checkout whose ``scenes/`` folder is not importable as ``rtref.scenes`` (an editable
install, where setuptools maps only folders with an ``__init__.py``, or ``PYTHONPATH=.``),
the folder is read where it lies, beside ``rtref/``.

Every command that takes a scene file also takes the name of a bundled scene
(``whitted`` for ``scenes/whitted.toml``), and so does :func:`rtref.load_scene` (and with it
``rtref.render``, ``rtref.trace_pixel`` and ``rtref.view``): :func:`resolve_scene_path` is
the one function that turns the one into the other.
"""

from __future__ import annotations

import importlib.resources
from pathlib import Path

__all__ = ["SCENES_PACKAGE", "SCENES_DIR", "scenes_dir", "scene_names", "scene_summary",
           "bundled_scene", "resolve_scene_path"]

SCENES_PACKAGE = "rtref.scenes"


def scenes_dir() -> Path:
    """The folder of the bundled scenes.

    Returns
    -------
    pathlib.Path
        The installed package ``rtref.scenes``, or the checkout's ``scenes/`` folder.
    """
    try:
        folder = importlib.resources.files(SCENES_PACKAGE)
    except ModuleNotFoundError:
        return Path(__file__).resolve().parent.parent / "scenes"
    # ``rtref.scenes`` is a namespace package (data, no __init__.py), whose files() is a
    # reader over its folder; an installed wheel is unpacked, so its entries are plain files
    scene = next(entry for entry in folder.iterdir() if entry.name.endswith(".toml"))
    return Path(scene).parent


SCENES_DIR = scenes_dir()


def scene_names() -> list[str]:
    """The names of the bundled scenes, sorted (``["bench_spheres", ..., "whitted"]``)."""
    return sorted(path.stem for path in SCENES_DIR.glob("*.toml"))


def bundled_scene(name: str) -> Path | None:
    """The file of bundled scene ``name`` (``"whitted"`` or ``"whitted.toml"``), or None."""
    stem = name[:-5] if name.endswith(".toml") else name
    if "/" in stem or "\\" in stem or stem not in scene_names():
        return None
    return SCENES_DIR / f"{stem}.toml"


def scene_summary(name: str) -> str:
    """The first comment line of bundled scene ``name``, without its ``#`` ('' if none)."""
    first = (SCENES_DIR / f"{name}.toml").read_text().splitlines()[:1]
    return first[0].lstrip("# ").strip() if first and first[0].startswith("#") else ""


def resolve_scene_path(text: str) -> Path:
    """A scene file, or the name of a bundled scene.

    A file that exists wins; otherwise a bundled scene of that name; otherwise the path as
    given, so that loading it reports the missing file by the name the user typed.

    Examples
    --------
    >>> resolve_scene_path("whitted").name
    'whitted.toml'
    """
    path = Path(text)
    if path.exists():
        return path
    bundled = bundled_scene(text)
    return bundled if bundled is not None else path
