"""The local pool of worker processes, and the shared film its tiles are written into.

The pool is kept between renders (:func:`local_pool`), so that a render pays for starting
the workers once, not every time: a freshly forked worker also pays for the pages it writes
to (copy-on-write), which made a two-worker render of the benchmark scene 6-15 % slower.
Its workers keep the memory they free (:mod:`rtref.parallel.heap`), or they would fault ~30 000
pages back in every render. They are forked where that is safe, and started by a fork server
where it is not (:func:`start_method`); when Python exits they are stopped, not waited for.

The workers write the pixels of their tiles into memory-mapped arrays (:class:`SharedFilm`)
rather than sending them back through a pipe: receiving 24 MB of float64 tiles cost the main
process about 35 ms of CPU a render, taken from the two cores the workers were using.
"""

from __future__ import annotations

import atexit
import functools
import os
import sys
import tempfile
import threading
from typing import TYPE_CHECKING

import numpy as np

from rtref.parallel.heap import keep_freed_memory

if TYPE_CHECKING:
    from concurrent.futures import ProcessPoolExecutor

__all__ = ["local_pool", "start_method", "start_worker", "shutdown_pool", "SharedFilm"]

_pool = {"workers": 0, "executor": None, "owner": None}   # owner: the pid of the process that started it


def local_pool(workers: int) -> ProcessPoolExecutor:
    """The kept pool of ``workers`` processes, started on first use (how: :func:`start_method`)."""
    if _pool["workers"] != workers or _pool["executor"] is None:
        import multiprocessing   # here, not at the top: a render in one process never needs them
        from concurrent.futures import ProcessPoolExecutor

        shutdown_pool()
        _register_stop_at_exit()
        context = multiprocessing.get_context(start_method())
        _pool["executor"] = ProcessPoolExecutor(max_workers=workers, mp_context=context,
                                                initializer=start_worker,
                                                initargs=(context.Value("i", 0), workers))
        _pool["workers"], _pool["owner"] = workers, os.getpid()
    return _pool["executor"]


def start_method() -> str:
    """How the pool starts its workers: ``"fork"`` where that is safe, else a fork server.

    A forked child is a copy of the thread that forked, and of every lock as it was at that
    instant: a lock that another thread held then (the import lock, the lock of ``stdout``
    or of a logger, one of a Dask or Jupyter thread's) stays held forever in the child,
    which may then hang before its first tile or when it should exit, and Python waits for
    it at exit. So ``fork`` (Linux) is used only while this process runs no other thread: a
    forked worker starts at once, with rtref imported. Otherwise ``"forkserver"``: a server
    process with one thread, started once, forks the workers (Python 3.14's default), and
    the workers import what their tasks need. Elsewhere than Linux, ``"spawn"``.
    """
    if not sys.platform.startswith("linux"):
        return "spawn"
    return "fork" if threading.active_count() == 1 else "forkserver"


def start_worker(counter, workers: int) -> None:
    """What a worker does first: keep the memory it frees, and take a core of its own.

    When the pool has one worker per core this process may use (Linux), worker ``k``
    (``counter`` hands out 0, 1, ...) is pinned to the ``k``-th core, so that two workers do
    not meet on one core while another idles: on the benchmark scene that made a 2-worker
    render 3-5 % faster. With fewer workers than cores (a CPU quota) or more, the system
    places them. A pinned worker on a core that other work keeps busy takes fewer tiles;
    the others take the rest.
    """
    keep_freed_memory()
    with counter.get_lock():
        k = counter.value
        counter.value += 1
    cores = sorted(os.sched_getaffinity(0)) if hasattr(os, "sched_setaffinity") else []
    if len(cores) == workers:
        os.sched_setaffinity(0, {cores[k % workers]})


def shutdown_pool(wait: bool = True) -> None:
    """Stop the kept worker processes (they are also stopped when Python exits).

    Parameters
    ----------
    wait : bool
        True: let the workers finish their current tile. False: terminate them now (a failed
        tile or Ctrl-C), cancelling the tiles not yet started.
    """
    executor, owner = _pool["executor"], _pool["owner"]
    _pool.update(executor=None, workers=0, owner=None)
    if executor is None or owner != os.getpid():   # a forked worker's copy of its parent's pool:
        return                                     # forget it (its locks were copied held)
    processes = list((getattr(executor, "_processes", None) or {}).values())
    executor.shutdown(wait=wait, cancel_futures=True)
    if not wait:
        for process in processes:   # stop the workers now, not after their current tile
            process.terminate()


def _stop_at_exit() -> None:
    """At exit no render is left to finish: stop the workers rather than wait for them.

    Registered to run before Python joins its threads, and so before
    :mod:`concurrent.futures` waits for the pool's processes: a worker that cannot exit
    would otherwise keep Python from exiting.
    """
    shutdown_pool(wait=False)


@functools.cache   # once
def _register_stop_at_exit() -> None:
    """Register :func:`_stop_at_exit`, after :mod:`concurrent.futures` registered its own wait.

    CPython calls the functions registered to run before it joins the threads in reverse
    order, so this one runs first.
    """
    if hasattr(threading, "_register_atexit"):   # CPython: before the threads are joined
        threading._register_atexit(_stop_at_exit)
    else:
        atexit.register(_stop_at_exit)


def _film_folder(nbytes: int) -> str | None:
    """``/dev/shm`` (memory) if it has room for twice ``nbytes``, else the temporary folder.

    A full ``/dev/shm`` (64 MiB in a default container) would kill a worker with SIGBUS
    when it writes; a file in the temporary folder is as fast while it stays in the page cache.
    """
    try:
        shm = os.statvfs("/dev/shm")
    except OSError:
        return None
    return "/dev/shm" if shm.f_bavail * shm.f_frsize >= 2 * nbytes else None


class SharedFilm:
    """Zero-filled arrays shaped like ``like``, in files every worker can map (``np.memmap``).

    In RAM where ``/dev/shm`` has room (:func:`_film_folder`); the files are removed by
    :meth:`close`.
    """

    def __init__(self, like):
        folder = _film_folder(sum(array.nbytes for array in like))
        self.specs, self._maps = [], []
        for array in like:
            fd, path = tempfile.mkstemp(prefix="rtref-film-", suffix=".bin", dir=folder)
            os.ftruncate(fd, max(1, array.nbytes))   # a sparse file of zeros
            os.close(fd)
            self.specs.append((path, array.shape, array.dtype.str))
            self._maps.append(np.memmap(path, dtype=array.dtype, mode="r", shape=array.shape))

    def copy_rows(self, out, band) -> None:
        """Copy the rows ``band = (r0, r1)`` of the arrays into ``out`` (arrays of the same shapes).

        Called as each tile arrives, so that the copying overlaps the workers' rendering.
        """
        r0, r1 = band
        for film, array in zip(self._maps, out):
            array[r0:r1] = film[r0:r1]

    def close(self) -> None:
        self._maps.clear()   # unmaps
        for path, _, _ in self.specs:
            os.unlink(path)


def write_tile(specs, band, parts) -> None:
    """Write the arrays ``parts`` of the rows ``band`` into the shared film of ``specs``."""
    r0, r1 = band
    for (path, shape, dtype), part in zip(specs, parts):
        film = np.memmap(path, dtype=dtype, mode="r+", shape=shape)
        film[r0:r1] = part
        del film   # unmaps; the pages stay in the file
