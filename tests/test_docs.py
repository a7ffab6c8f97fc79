"""The files that the README and ``docs/architecture.md`` name, in their text, tables and
diagrams, exist: a module moved or renamed fails here until the map is updated.

Placeholders written in capitals (``rtref/shapes/NAME.py``) stand for a file to be written.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
MAPS = ["README.md", "docs/architecture.md"]

#: A path of the source tree: under one of these folders, not inside a longer path or a URL.
PATH = re.compile(r"(?<![\w/.-])((?:rtref|viewer|tests|docs)/[\w./-]*)")


def missing(text: str, root: Path = ROOT) -> list[str]:
    """The paths of the source tree that ``text`` names and ``root`` does not hold."""
    out = []
    for match in PATH.finditer(text):
        path = match.group(1).rstrip(".")
        if any(part.isupper() for part in re.split(r"[/.]", path) if part):
            continue
        if not (root / path).exists():
            out.append(path)
    return sorted(set(out))


@pytest.mark.parametrize("name", MAPS)
def test_every_file_the_map_names_exists(name):
    assert missing((ROOT / name).read_text(encoding="utf-8")) == []


def test_a_moved_file_is_found_and_a_placeholder_is_not():
    text = ("`rtref/cli/homework.py` (the homework command), not rtref/homework/cli.py; "
            "a new shape is `rtref/shapes/NAME.py`; see https://example.org/rtref/gone.py.")
    assert missing(text) == ["rtref/homework/cli.py"]
