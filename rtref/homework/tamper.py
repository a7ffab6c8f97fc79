"""The grader's own files, kept as they were: what a student's code deletes or rewrites is put back.

The student's code runs with the grader's permissions (see ``docs/homework.md``, Limits), so
it could delete or rewrite rtref's own modules (the next worker would then import the
changed grader), the instructor's hidden tests, or add a ``sitecustomize.py`` or ``.pth``
file that every new Python process runs. :class:`Protected` reads those files once, before
any student code runs; :meth:`Protected.restore`, called after each check, puts back every
file that was changed or deleted, removes every file that was added, and names them, so that
the check that did it fails and the next check runs against the grader as it was.
"""

from __future__ import annotations

import os
import site
import sys
from pathlib import Path

__all__ = ["Protected", "grader_roots"]

SITE_HOOKS = ("sitecustomize.py", "usercustomize.py")


def grader_roots(*extra) -> list[Path]:
    """The folders whose files are the grader's: rtref's package, and ``extra`` (hidden tests, ...)."""
    import rtref

    return [Path(rtref.__file__).resolve().parent, *(Path(p).resolve() for p in extra if p is not None)]


def _site_dirs() -> list[Path]:
    dirs = list(site.getsitepackages()) + [site.getusersitepackages()] + [p for p in sys.path if p]
    out = []
    for d in dirs:
        path = Path(d)
        if path.is_dir() and path not in out:
            out.append(path)
    return out


def _is_hook(path: Path) -> bool:
    return path.suffix == ".pth" or path.name in SITE_HOOKS


class Protected:
    """The content of the grader's files, read once; :meth:`restore` puts them back."""

    def __init__(self, roots):
        self.roots = [Path(r) for r in roots]
        self.files: dict[Path, tuple] = {}
        for root in self.roots:
            for path in self._walk(root):
                self._keep(path)
        self.hook_dirs = _site_dirs()
        for folder in self.hook_dirs:
            for path in self._hooks(folder):
                self._keep(path)

    def _keep(self, path: Path) -> None:
        st = path.stat()
        self.files[path] = ((st.st_size, st.st_mtime_ns), path.read_bytes(), st.st_mode & 0o7777)

    @staticmethod
    def _walk(root: Path):
        if root.is_file():
            yield root
            return
        for folder, dirs, names in os.walk(root):
            dirs[:] = [d for d in dirs if d != "__pycache__"]  # the worker reads no bytecode from there
            for name in names:
                yield Path(folder) / name

    @staticmethod
    def _hooks(folder: Path):
        try:
            return [p for p in folder.iterdir() if p.is_file() and _is_hook(p)]
        except OSError:
            return []

    def restore(self) -> list[str]:
        """Put back what changed; the names of the files that were changed, deleted or added."""
        touched = []
        for path, (key, data, mode) in self.files.items():
            try:
                st = path.stat()
                same = (st.st_size, st.st_mtime_ns) == key and path.read_bytes() == data
            except OSError:
                same = False
            if not same:
                touched.append(path)
                self._put_back(path, data, mode)
        added = [p for root in self.roots for p in self._walk(root) if p not in self.files]
        added += [p for folder in self.hook_dirs for p in self._hooks(folder) if p not in self.files]
        for path in added:
            touched.append(path)
            try:
                path.unlink()
            except OSError:
                pass
        return [self._name(p) for p in touched]

    def _put_back(self, path: Path, data: bytes, mode: int) -> None:
        try:
            if path.is_dir() and not path.is_symlink():
                import shutil

                shutil.rmtree(path)
            elif path.is_symlink():
                path.unlink()
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(data)
            os.chmod(path, mode)
            st = path.stat()
            self.files[path] = ((st.st_size, st.st_mtime_ns), data, mode)
        except OSError:
            pass

    def _name(self, path: Path) -> str:
        for root in self.roots:
            if path == root or root in path.parents:
                return (Path(root.name) / path.relative_to(root)).as_posix() if root.is_dir() else root.name
        return path.name
