"""What goes wrong in a student's folder or function, and where in the student's file.

:class:`HomeworkError` is the one exception of a student folder or function that cannot be
used; its message says why, and :func:`describe_exception` names the student's file and
line (``ZeroDivisionError: float division by zero (optics.py, line 42)``).
"""

from __future__ import annotations

import traceback
from pathlib import Path

__all__ = ["HomeworkError", "describe_exception", "student_location"]


class HomeworkError(ValueError):
    """A student folder or function that cannot be used; the message says why and where."""


def student_location(exc: BaseException, path: Path | None) -> str:
    """``file, line N`` of the deepest frame of ``exc`` in the student's file (or the last frame)."""
    frames = traceback.extract_tb(exc.__traceback__)
    if isinstance(exc, SyntaxError) and exc.lineno:
        return f"{Path(exc.filename or '?').name}, line {exc.lineno}"
    if path is not None:
        mine = [f for f in frames if Path(f.filename).resolve() == Path(path).resolve()]
        frames = mine or frames
    if not frames:
        return ""
    return f"{Path(frames[-1].filename).name}, line {frames[-1].lineno}"


def describe_exception(exc: BaseException, path: Path | None = None) -> str:
    """``ZeroDivisionError: float division by zero (optics.py, line 42)``."""
    describe = getattr(exc, "describe", None)  # raised in the student's process (rtref.homework.remote)
    if callable(describe):
        return describe()
    where = student_location(exc, path)
    text = f"{type(exc).__name__}: {exc}".rstrip(": ")
    return f"{text} ({where})" if where else text
