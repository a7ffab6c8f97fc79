"""Tile-parallel rendering: bands of rows on a process pool, or on a Dask cluster.

The image is split into tiles (bands of whole rows). Every random number a tile uses is a
function of the seed and of the row it belongs to (:func:`rtref.samplers.chunk_rng`), never
of the tile, the worker or the order, so the image is bit-for-bit the same for 1 worker or
N, for any tile size, locally or on a cluster.

NumPy runs one core per process, so tiles go to separate processes (the kept pool of
:mod:`rtref.parallel.workers`), or, with ``scheduler``, to the workers of a Dask distributed cluster
(``pip install 'rtref[dask]'``).
"""

from __future__ import annotations

import math
import os

from rtref.parallel.workers import SharedFilm, local_pool, shutdown_pool, write_tile

__all__ = ["TileError", "default_workers", "tile_bands", "guided_bands", "run_tiles", "connect"]


class TileError(RuntimeError):
    """A tile failed to render; the message names the tile and the original error."""


def default_workers(cgroup: str = "/sys/fs/cgroup") -> int:
    """The number of cores this process may use: those it may run on, within its CPU quota.

    A container limited to 2 CPUs (``docker run --cpus 2``) on a 64-core host may run on
    all 64 but gets the time of 2; its quota is read from the cgroup (v2 ``cpu.max``, or
    v1 ``cpu/cpu.cfs_quota_us`` over ``cpu.cfs_period_us``) and rounded up.
    """
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        cores = os.cpu_count() or 1
    quota = _cpu_quota(cgroup)
    return max(1, min(cores, math.ceil(quota))) if quota else cores


def _cpu_quota(cgroup: str) -> float | None:
    """CPUs' worth of time the cgroup allows, or None without a limit (or a cgroup to read)."""
    for quota_file, period_file in (("cpu.max", None),
                                    ("cpu/cpu.cfs_quota_us", "cpu/cpu.cfs_period_us")):
        try:
            fields = open(os.path.join(cgroup, quota_file)).read().split()
            if period_file:
                fields += open(os.path.join(cgroup, period_file)).read().split()
            quota, period = fields[0], float(fields[1])
        except (OSError, ValueError, IndexError):
            continue
        return None if quota in ("max", "-1") else float(quota) / period
    return None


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


def guided_bands(height: int, max_rows: int, workers: int) -> list[tuple[int, int]]:
    r"""Bands for ``workers`` in parallel: ``max_rows`` rows while many remain, fewer at the end.

    Each band has :math:`\lceil R / 2P \rceil` rows, ``R`` the rows remaining and ``P`` the
    workers, clipped to ``[max_rows / 4, max_rows]`` (guided self-scheduling, Polychronopoulos
    and Kuck 1987). The last tiles are small, so the workers finish together even where the
    last rows cost most (on the benchmark scene a band of the floor costs 7x one of the sky).
    """
    if max_rows < 1 or workers < 1:
        raise ValueError(f"guided_bands: expected max_rows and workers >= 1, got {max_rows}, {workers}")
    min_rows = max(1, max_rows // 4)
    bands, r0 = [], 0
    while r0 < height:
        rows = min(max_rows, max(min_rows, -(-(height - r0) // (2 * workers))))
        bands.append((r0, min(height, r0 + rows)))
        r0 += rows
    return bands


def run_tiles(task, bands, out, workers: int = 1, scheduler: str | None = None, progress=None):
    """Run ``task(band)`` for every band, write its pixels into ``out``; yield what else it returns.

    Parameters
    ----------
    task : callable
        A picklable function of one band ``(r0, r1)`` (e.g. a :func:`functools.partial`
        of a module-level function) returning ``(parts, extra)``: ``parts`` a tuple of arrays
        of the band's rows, one for each array of ``out``. The kept pool's workers know the
        functions of the modules they can import, and those of ``__main__`` defined before
        the pool started.
    bands : list of (int, int)
    out : tuple of ndarray
        The whole film: ``parts[i]`` goes to ``out[i][r0:r1]``.
    workers : int
        Processes of the local pool (kept for the next call, see
        :func:`rtref.parallel.workers.shutdown_pool`); 1 runs the tiles in this process, in order.
    scheduler : str, optional
        The address of a Dask distributed scheduler (``tcp://host:8786``); the tiles go to
        its workers instead of a local pool.
    progress : callable, optional
        Called once per finished tile (e.g. a progress bar's ``update``).

    Yields
    ------
    band, extra
        As the tiles complete, in any order.

    Raises
    ------
    TileError
        When a tile raises: it names the tile; the remaining tiles are cancelled.
    KeyboardInterrupt
        Ctrl-C stops the pool's workers before it propagates.
    """
    if scheduler:
        tiles = _run_dask(task, bands, scheduler)
    elif workers <= 1 or len(bands) <= 1:
        tiles = ((band, _call(task, band)) for band in bands)
    else:
        yield from _run_local(task, bands, out, workers, progress)
        return
    for band, (parts, extra) in tiles:
        for array, part in zip(out, parts):
            array[band[0]:band[1]] = part
        if progress:
            progress()
        yield band, extra


def _run_local(task, bands, out, workers, progress):
    from concurrent.futures import as_completed
    from concurrent.futures.process import BrokenProcessPool

    film = SharedFilm(out)
    try:
        futures = {local_pool(workers).submit(_call_into, film.specs, task, band): band
                   for band in bands}
        for future in as_completed(futures):
            band = futures[future]
            try:
                extra = future.result()
            except BrokenProcessPool:
                raise TileError(f"tile rows {band[0]}..{band[1] - 1}: not rendered, a worker "
                                f"process died (killed, out of memory, or it could not load the "
                                f"task: a function defined after the pool started)") from None
            film.copy_rows(out, band)
            if progress:
                progress()
            yield band, extra
    except BaseException:   # a failed tile, Ctrl-C, or the caller stopped early
        shutdown_pool(wait=False)
        raise
    finally:
        film.close()


def _call_into(specs, task, band):
    parts, extra = _call(task, band)
    write_tile(specs, band, parts)
    return extra


def _run_dask(task, bands, scheduler: str):
    from distributed import as_completed as dask_completed

    with connect(scheduler) as client:
        futures = client.map(_call, [task] * len(bands), bands, pure=False)
        band_of = {f.key: band for f, band in zip(futures, bands)}
        try:
            for future in dask_completed(futures):
                band = band_of[future.key]
                try:
                    result = client.gather(future)
                except TileError:
                    raise
                except Exception as exc:   # the cluster lost the tile (KilledWorker, ...)
                    raise TileError(f"tile rows {band[0]}..{band[1] - 1}: not rendered by the "
                                    f"cluster: {type(exc).__name__}: {exc}") from None
                yield band, result
        except BaseException:
            client.cancel(futures)
            raise


def connect(scheduler: str, timeout: float = 10.0):
    """A Dask ``distributed.Client`` of the scheduler at ``scheduler`` (``tcp://host:8786``).

    The cluster must have workers, and they must run this version of rtref: a worker with
    another version could render another image.

    Raises
    ------
    ValueError
        One line, naming the address: Dask is not installed, no scheduler answered within
        ``timeout`` seconds, it has no workers, or they run another rtref (or none).
    """
    try:
        from distributed import Client
    except ImportError:
        raise ValueError("scheduler: sending work to a cluster needs Dask "
                         "(pip install 'rtref[dask]')") from None
    try:
        client = Client(scheduler, timeout=timeout)
    except (OSError, TimeoutError) as exc:
        raise ValueError(f"scheduler: no Dask scheduler answered at {scheduler!r} within "
                         f"{timeout:g} s ({type(exc).__name__})") from None
    try:
        _check_workers(client, scheduler)
    except BaseException:
        client.close()
        raise
    return client


def _check_workers(client, scheduler: str) -> None:
    from rtref import __version__

    if not client.nthreads():
        raise ValueError(f"scheduler: the Dask scheduler at {scheduler!r} has no workers")
    try:
        versions = client.run(rtref_version)
    except Exception as exc:   # the workers cannot even unpickle a function of rtref
        raise ValueError(f"scheduler: the workers of {scheduler!r} cannot run rtref "
                         f"({type(exc).__name__}: {exc})") from None
    other = sorted({v for v in versions.values() if v != __version__})
    if other:
        raise ValueError(f"scheduler: the workers of {scheduler!r} run rtref {', '.join(other)}; "
                         f"this is rtref {__version__}")


def rtref_version() -> str:
    """The version of rtref in this process (what :func:`connect` asks every worker)."""
    from rtref import __version__

    return __version__
