"""The film must fit in memory: a render that cannot is refused before it starts.

The film of a ``W x H`` render is the image, ``H x W x 3`` values of the render's dtype
(4 or 8 bytes), and the count of samples spent on each pixel, ``H x W`` float64 values:
``H W (3 itemsize + 8)`` bytes. A render on a pool of worker processes keeps a second copy
that the workers write into (``rtref.parallel.workers.SharedFilm``). The tiles' own working arrays
are bounded by the chunk size (tens of thousands of rays), whatever the film's size, so the
film is what grows without bound.

The memory available is the kernel's estimate of what can be allocated without swapping
(``MemAvailable`` in ``/proc/meminfo``), or else the free physical pages
(``os.sysconf``), and no more than what the cgroup's memory limit leaves
(``/sys/fs/cgroup/memory.max`` less ``memory.current``), where there is one.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from rtref.scene.errors import SceneError

__all__ = ["film_bytes", "available_memory", "check_film_memory"]


def film_bytes(width: int, height: int, dtype) -> int:
    """Bytes of one film: ``H W (3 itemsize + 8)``.

    >>> film_bytes(100_000, 100_000, "float64") / 1e9
    320.0
    """
    return width * height * (3 * np.dtype(dtype).itemsize + 8)


def _meminfo_available() -> int | None:
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError, AttributeError):
        return None


def _cgroup_room() -> int | None:
    """What the cgroup (v2) memory limit leaves, or None without a limit."""
    folder = Path("/sys/fs/cgroup")
    try:
        limit = (folder / "memory.max").read_text().strip()
        if limit == "max":
            return None
        return max(0, int(limit) - int((folder / "memory.current").read_text()))
    except (OSError, ValueError):
        return None


def available_memory() -> int | None:
    """Bytes that can be allocated now, or None where the system does not say."""
    known = [room for room in (_meminfo_available(), _cgroup_room()) if room is not None]
    return min(known) if known else None


def _size(n: float) -> str:
    for unit, scale in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n >= scale:
            return f"{n / scale:.1f} {unit}"
    return f"{int(n)} bytes"


def check_film_memory(settings, workers: int = 1, available: int | None = None) -> None:
    """Refuse a render whose film would not fit in the memory available.

    Parameters
    ----------
    settings : RenderSettings
        The resolved settings (``width``, ``height``, ``dtype``).
    workers : int
        With more than one, the film is kept twice (the workers' shared copy).
    available : int, optional
        Bytes available (default: :func:`available_memory`; no check if unknown).

    Raises
    ------
    SceneError
        One line with the size the film needs, e.g. ``render: a 100000 x 100000 film
        (float64) needs 320.0 GB of memory, more than the 8.0 GB available``.

    Examples
    --------
    >>> from rtref.scene import RenderSettings
    >>> check_film_memory(RenderSettings(width=1000, height=1000), available=10 ** 9)
    >>> check_film_memory(RenderSettings(width=100_000, height=100_000), available=8 * 10 ** 9)
    Traceback (most recent call last):
    ...
    rtref.scene.errors.SceneError: render: a 100000 x 100000 film (float64) needs 320.0 GB of memory, more than the 8.0 GB available
    """
    available = available_memory() if available is None else available
    if available is None:
        return
    copies = 2 if workers > 1 else 1
    needed = copies * film_bytes(settings.width, settings.height, settings.dtype)
    if needed > available:
        twice = f" (twice, with {workers} workers)" if copies > 1 else ""
        raise SceneError(f"render: a {settings.width} x {settings.height} film ({settings.dtype}) "
                         f"needs {_size(needed)} of memory{twice}, more than the "
                         f"{_size(available)} available")
