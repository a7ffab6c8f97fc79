"""Regenerate the golden images of the bundled scenes: ``make golden`` (or ``python -m tests.make_golden``).

Each bundled scene (but the benchmark) is rendered at ``GOLDEN_SIZE`` with its own settings
and written to ``tests/golden/NAME.png``. Look at every image before committing new ones:
the golden test only checks that renders stay the same, not that they are right.
"""

from pathlib import Path

import rtref
from rtref.cli import SCENES_DIR

GOLDEN_DIR = Path(__file__).resolve().parent / "golden"
GOLDEN_SIZE = (96, 72)
GOLDEN_SCENES = ("whitted", "bounces", "refraction_dense", "refraction_rare")


def render_golden(name: str):
    width, height = GOLDEN_SIZE
    return rtref.render(rtref.load_scene(SCENES_DIR / f"{name}.toml"), width=width, height=height)


def main() -> None:
    GOLDEN_DIR.mkdir(exist_ok=True)
    for name in GOLDEN_SCENES:
        path = render_golden(name).save(GOLDEN_DIR / f"{name}.png")
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
