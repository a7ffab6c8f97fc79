"""The reference of a scene: a high-sample render, made once and cached on disk.

The cache key is a hash of the whole scene with the reference's render settings
(:func:`scene_hash`, over :func:`rtref.scene.scene_to_dict`): change the scene, the
study's size or seed, or the reference's samples, and the key changes, so a stale
reference is never read.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import TYPE_CHECKING

from rtref.bench.timing import timed

if TYPE_CHECKING:
    import numpy as np

__all__ = ["REFERENCE_SEED_OFFSET", "digest", "scene_hash", "reference_image", "render_reference_image"]

REFERENCE_SEED_OFFSET = 7919
"""Added to the study's seed for the reference render, so that its samples are not those of a row."""


def digest(data) -> str:
    """A short SHA-256 hash of JSON-able ``data`` (keys sorted)."""
    text = json.dumps(data, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def scene_hash(scene) -> str:
    """A short hash of the whole scene, its render settings included (:func:`rtref.scene.scene_to_dict`).

    Two scenes have the same hash exactly when they render the same image; the package
    version is part of it, so that a new tracer does not reuse old references.
    """
    import rtref
    from rtref.scene import scene_to_dict

    return digest({"scene": scene_to_dict(scene), "rtref": rtref.__version__})


def render_reference_image(scene, workers: int = 1, scheduler: str | None = None) -> np.ndarray:
    """Render the reference of a scene (its own settings), with a progress bar on a terminal.

    ``workers`` and ``scheduler`` are those of :func:`rtref.render`: the image is the same.
    """
    import numpy as np

    from rtref.renderer import render

    result = render(scene, progress=True, workers=workers, scheduler=scheduler)
    return np.asarray(result.image, dtype=np.float64)


def reference_image(scene, cache_dir, workers: int = 1, scheduler: str | None = None) -> np.ndarray:
    """The image of ``scene`` rendered with its own settings, made once and cached on disk.

    Parameters
    ----------
    scene : Scene
        Its render settings are those of the reference (many samples per pixel).
    cache_dir : str or Path
    workers, scheduler
        Where a reference not yet cached is rendered (:func:`rtref.render`).

    Returns
    -------
    ndarray, shape (H, W, 3), float64

    Notes
    -----
    The file is ``cache_dir/HASH.npy`` with ``HASH`` = :func:`scene_hash`, which covers the
    whole scene and every render setting: any change to either (or a new version of the
    package) looks for another file, so a stale reference is never used. Beside it
    ``HASH.json`` records the scene and the render time. Files are written atomically.
    """
    import numpy as np

    from rtref.scene import scene_to_dict

    cache_dir = Path(cache_dir)
    key = scene_hash(scene)
    path = cache_dir / f"{key}.npy"
    if path.exists():
        return np.load(path)
    cache_dir.mkdir(parents=True, exist_ok=True)
    seconds, _, image = timed(lambda: render_reference_image(scene, workers, scheduler))
    tmp = path.with_name(f"{key}.npy.tmp")
    with open(tmp, "wb") as f:
        np.save(f, image)
    os.replace(tmp, path)
    about = {"hash": key, "seconds": seconds, "scene": scene_to_dict(scene)}
    (cache_dir / f"{key}.json").write_text(json.dumps(about, indent=1, default=str))
    return image
