"""Where the rows of a study are measured: one after another here, or on a Dask cluster.

A row needs nothing but the target, the setting and the reference image (a target renders
a setting by itself, :mod:`rtref.study.targets`), so a cluster's workers can measure rows
side by side: the images, and so the errors and the rays, are those of a local run, bit for
bit; the times are those of the worker that measured the row.

Rows measured here are timed one at a time, on purpose: two rows measured side by side on
one machine would slow each other down, and the times are what a study is for.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence

from rtref.study import measure
from rtref.study.model import Setting

__all__ = ["measure_rows_here", "measure_rows_on_cluster"]

Rows = Iterator[tuple[Setting, "dict | None"]]


def measure_rows_here(target, todo: Sequence[Setting], reference, skip: Callable[[Setting], bool],
                      *, repeat: int, memory: bool) -> Rows:
    """Yield ``(setting, row)`` for each setting, measured in this process, in order.

    ``skip(setting)`` is asked just before a setting would be measured (with the rows
    yielded so far known to the caller); a skipped setting is yielded with ``None``.
    """
    for setting in todo:
        if skip(setting):
            yield setting, None
            continue
        # looked up at each row, so that it can be replaced
        yield setting, measure.measure_setting(target, setting, reference, repeat=repeat, memory=memory)


def measure_rows_on_cluster(scheduler: str, target, todo: Sequence[Setting], reference,
                            skip: Callable[[Setting], bool], *, repeat: int, memory: bool) -> Rows:
    """Yield ``(setting, row)`` as the workers of the Dask cluster at ``scheduler`` finish them.

    As many rows are in flight as the cluster has worker threads, taken in the order of
    ``todo``; ``skip`` is asked when a setting's turn comes, so with a budget a cluster may
    measure a few settings that a run here would have skipped, because the slower setting
    that rules them out was still being measured.
    """
    from rtref.parallel import connect

    with connect(scheduler) as client:
        from distributed import as_completed

        slots = max(1, sum(client.nthreads().values()))
        [shared_reference] = client.scatter([reference], broadcast=True)
        queue, running, in_flight = list(todo), as_completed(), {}   # key -> (future, setting)
        try:
            while queue or in_flight:
                while queue and len(in_flight) < slots:
                    setting = queue.pop(0)
                    if skip(setting):
                        yield setting, None
                        continue
                    future = client.submit(measure_on_worker, target, setting, shared_reference,
                                           repeat, memory, pure=False)
                    in_flight[future.key] = future, setting
                    running.add(future)
                if in_flight:
                    future = next(running)
                    yield in_flight.pop(future.key)[1], future.result()
        except BaseException:
            client.cancel([future for future, _ in in_flight.values()])
            raise


_warm_targets: set[str] = set()


def measure_on_worker(target, setting: Setting, reference, repeat: int, memory: bool) -> dict:
    """One row, measured on a cluster's worker; its first row of a target is preceded by a warm-up render.

    As in a local study, imports and first-call costs stay out of the timings.
    """
    if target.hash not in _warm_targets:
        target.runner(setting)()
        _warm_targets.add(target.hash)
    return measure.measure_setting(target, setting, reference, repeat=repeat, memory=memory)
