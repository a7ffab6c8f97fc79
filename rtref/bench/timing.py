"""The timing harness of the benchmark, the effect costs and the study: repeated runs, their medians.

A shared machine's speed drifts by tens of per cent over seconds, so one run says little.
:func:`repeat_timed` runs a function ``repeat`` times and keeps every wall-clock and CPU
time (:class:`Runs`: median, minimum); :func:`alternate` times two variants pair by pair, so
that a drift slows both alike and their ratio stays fair; :func:`peak_memory_mib` measures
the peak allocation of one more, untimed run under :mod:`tracemalloc` (NumPy reports its
buffers to it), so that tracing does not slow the timed runs.
"""

from __future__ import annotations

import statistics
import time
import tracemalloc
from collections.abc import Callable
from dataclasses import dataclass, field

__all__ = ["Runs", "timed", "repeat_timed", "alternate", "peak_memory_mib"]


@dataclass
class Runs:
    """The times of repeated runs of one function, and the result of the last run.

    Attributes
    ----------
    wall, cpu : list of float
        Seconds of each run: wall clock (:func:`time.perf_counter`) and the CPU time of
        this process (:func:`time.process_time`; other programs on the machine disturb it
        less than the wall clock).
    result
        What the last run returned.
    """

    wall: list = field(default_factory=list)
    cpu: list = field(default_factory=list)
    result: object = None

    @property
    def median(self) -> float:
        """The median wall time."""
        return statistics.median(self.wall)

    @property
    def min(self) -> float:
        """The shortest wall time."""
        return min(self.wall)

    @property
    def median_cpu(self) -> float:
        return statistics.median(self.cpu)

    @property
    def min_cpu(self) -> float:
        return min(self.cpu)

    def add(self, run: Callable[[], object]) -> None:
        """Run ``run()`` once and record its times and result."""
        wall, cpu, self.result = timed(run)
        self.wall.append(wall)
        self.cpu.append(cpu)


def timed(run: Callable[[], object]) -> tuple[float, float, object]:
    """``(wall seconds, CPU seconds, result)`` of one call ``run()``."""
    start, start_cpu = time.perf_counter(), time.process_time()
    result = run()
    return time.perf_counter() - start, time.process_time() - start_cpu, result


def repeat_timed(run: Callable[[], object], repeat: int) -> Runs:
    """Call ``run()`` ``repeat`` times (at least once) and record every time.

    Examples
    --------
    >>> runs = repeat_timed(lambda: sum(range(1000)), 5)
    >>> len(runs.wall), len(runs.cpu), runs.result, runs.min <= runs.median
    (5, 5, 499500, True)
    """
    runs = Runs()
    for _ in range(max(1, repeat)):
        runs.add(run)
    return runs


def alternate(first: Callable[[], object], second: Callable[[], object], repeat: int) -> tuple[Runs, Runs]:
    """Time two variants in alternation, ``first`` then ``second``, ``repeat`` pairs.

    Returns
    -------
    (Runs, Runs)
        The runs of ``first`` and of ``second``; ``first.wall[k]`` and ``second.wall[k]``
        are a pair, timed one right after the other.
    """
    a, b = Runs(), Runs()
    for _ in range(max(1, repeat)):
        a.add(first)
        b.add(second)
    return a, b


def peak_memory_mib(run: Callable[[], object]) -> float:
    """Peak bytes that one call ``run()`` allocates, under :mod:`tracemalloc`, in MiB.

    Where tracing is already on (a caller measuring more), the peak is reset first and
    counted from what was allocated before the call.
    """
    if tracemalloc.is_tracing():
        tracemalloc.reset_peak()
        start, _ = tracemalloc.get_traced_memory()
        run()
        return (tracemalloc.get_traced_memory()[1] - start) / 2**20
    tracemalloc.start()
    try:
        run()
        return tracemalloc.get_traced_memory()[1] / 2**20
    finally:
        tracemalloc.stop()
