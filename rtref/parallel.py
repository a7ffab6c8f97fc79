"""Tile-parallel rendering: bands of rows on a process pool, or on a Dask cluster.

The image is split into tiles (bands of whole rows). Every random number a tile uses is a
function of the seed and of the row it belongs to (:func:`rtref.sampling.chunk_rng`), never
of the tile, the worker or the order, so the image is bit-for-bit the same for 1 worker or
N, for any tile size, locally or on a cluster.

NumPy runs one core per process, so tiles go to separate processes
(:class:`concurrent.futures.ProcessPoolExecutor`), or, with ``scheduler``, to the workers of
a Dask distributed cluster (``pip install 'rtref[dask]'``).
"""

from __future__ import annotations

import multiprocessing
import os
import sys
from concurrent.futures import ProcessPoolExecutor, as_completed

__all__ = ["TileError", "default_workers", "tile_bands", "run_tiles"]


class TileError(RuntimeError):
    """A tile failed to render; the message names the tile and the original error."""


def default_workers() -> int:
    """The number of cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def tile_bands(height: int, tile_rows: int) -> list[tuple[int, int]]:
    """Bands of ``tile_rows`` rows ``(r0, r1)`` covering ``0 .. height``."""
    if tile_rows < 1:
        raise ValueError(f"tile_rows: expected an integer >= 1, got {tile_rows!r}")
    return [(r0, min(r0 + tile_rows, height)) for r0 in range(0, height, tile_rows)]


def _call(task, band):
    try:
        return task(band)
    except Exception as exc:
        raise TileError(f"tile rows {band[0]}..{band[1] - 1}: {type(exc).__name__}: {exc}") from None


def run_tiles(task, bands, workers: int = 1, scheduler: str | None = None, progress=None):
    """Run ``task(band)`` for every band; yield ``(band, result)`` as they complete.

    Parameters
    ----------
    task : callable
        A picklable function of one band ``(r0, r1)`` (e.g. a :func:`functools.partial`
        of a module-level function).
    bands : list of (int, int)
    workers : int
        Processes of the local pool; 1 runs the tiles in this process, in order.
    scheduler : str, optional
        The address of a Dask distributed scheduler (``tcp://host:8786``); the tiles go to
        its workers instead of a local pool.
    progress : callable, optional
        Called once per finished tile (e.g. a progress bar's ``update``).

    Raises
    ------
    TileError
        When a tile raises: it names the tile; the remaining tiles are cancelled.
    KeyboardInterrupt
        Ctrl-C stops the pool's workers before it propagates.
    """
    if scheduler:
        yield from _run_dask(task, bands, scheduler, progress)
        return
    if workers <= 1 or len(bands) <= 1:
        for band in bands:
            result = _call(task, band)
            if progress:
                progress()
            yield band, result
        return
    context = multiprocessing.get_context("fork" if sys.platform.startswith("linux") else "spawn")
    pool = ProcessPoolExecutor(max_workers=min(workers, len(bands)), mp_context=context)
    try:
        futures = {pool.submit(_call, task, band): band for band in bands}
        for future in as_completed(futures):
            result = future.result()
            if progress:
                progress()
            yield futures[future], result
    except BaseException:
        processes = list((getattr(pool, "_processes", None) or {}).values())
        pool.shutdown(wait=False, cancel_futures=True)
        for process in processes:   # stop the workers now, not after their current tile
            process.terminate()
        raise
    pool.shutdown()


def _run_dask(task, bands, scheduler: str, progress):
    try:
        from distributed import Client, as_completed as dask_completed
    except ImportError:
        raise ValueError("scheduler: sending tiles to a cluster needs Dask "
                         "(pip install 'rtref[dask]')") from None
    with Client(scheduler) as client:
        futures = client.map(_call, [task] * len(bands), bands, pure=False)
        band_of = {f.key: band for f, band in zip(futures, bands)}
        try:
            for future in dask_completed(futures):
                result = client.gather(future)
                if progress:
                    progress()
                yield band_of[future.key], result
        except BaseException:
            client.cancel(futures)
            raise
