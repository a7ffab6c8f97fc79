"""The timing harness: what it runs, in which order, and what it records."""

import time

import numpy as np

from rtref.bench.timing import Runs, alternate, peak_memory_mib, repeat_timed, timed


def test_repeat_timed_runs_each_time_and_keeps_the_last_result():
    calls = []
    runs = repeat_timed(lambda: calls.append(len(calls)) or len(calls), 4)
    assert calls == [0, 1, 2, 3] and runs.result == 4
    assert len(runs.wall) == len(runs.cpu) == 4
    assert repeat_timed(lambda: 1, 0).wall.__len__() == 1          # at least once


def test_alternate_times_the_two_variants_pair_by_pair():
    order = []
    first, second = alternate(lambda: order.append("a"), lambda: order.append("b"), 3)
    assert order == ["a", "b"] * 3
    assert len(first.wall) == len(second.wall) == 3


def test_runs_statistics():
    runs = Runs(wall=[3.0, 1.0, 2.0, 10.0], cpu=[2.0, 0.5, 1.0, 1.5])
    assert runs.median == 2.5 and runs.min == 1.0
    assert runs.median_cpu == 1.25 and runs.min_cpu == 0.5


def test_timed_counts_wall_time_and_not_sleep_as_cpu():
    wall, cpu, result = timed(lambda: time.sleep(0.02) or "done")
    assert result == "done" and wall >= 0.02 and cpu < wall


def test_peak_memory_of_an_allocation():
    def allocate():
        return np.ones(2**20)                       # 8 MiB

    assert 8.0 <= peak_memory_mib(allocate) < 9.0
    import tracemalloc

    tracemalloc.start()
    try:
        kept = np.ones(2**20)                       # allocated before: not counted
        assert 8.0 <= peak_memory_mib(allocate) < 9.0
        assert tracemalloc.is_tracing()             # a caller's tracing stays on
        del kept
    finally:
        tracemalloc.stop()
