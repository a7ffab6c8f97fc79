"""Running a study: measure what is not measured yet, append it, then report."""

from __future__ import annotations

import json
import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from rtref.display import progress_bar
from rtref.study.analysis import CLOCKS, best_within_budget, costs_at_least, eligible, fit_slopes, pareto_front
from rtref.study.remote import measure_rows_here, measure_rows_on_cluster
from rtref.study.report import label, markdown_table, plot_costs, plot_error_vs_time, slopes_table
from rtref.study.rows import RowLog, read_rows
from rtref.study.model import Setting
from rtref.study.settings import CUTOFFS, pattern_settings, scene_settings
from rtref.study.targets import PatternTarget, SceneTarget

__all__ = ["StudyResult", "run_study", "scene_study", "pattern_study", "budget_text"]


@dataclass
class StudyResult:
    """What a study produced.

    Attributes
    ----------
    rows : list of dict
        In the order of the sweep (the :data:`COLUMNS`).
    slopes : dict
        ``{"time": {sampler: slope}, "mean_spp": {sampler: slope}}`` (:func:`fit_slopes`),
        against the clock's time and against the samples per pixel.
    pareto : list of str
        The keys of the rows on the Pareto front by time.
    best : dict or None
        With a budget: the row of :func:`best_within_budget`.
    budget : float or None
    computed : int
        How many rows this run measured (the others were resumed from the CSV).
    skipped : list of str
        The keys of the settings the budget left out.
    paths : dict
        ``csv``, ``markdown``, ``summary`` and the plots.
    markdown : str
        The report.
    """

    rows: list
    slopes: dict
    pareto: list
    best: dict | None
    budget: float | None
    computed: int
    skipped: list
    paths: dict
    markdown: str


def run_study(target, settings: Sequence[Setting], out_dir, *, repeat: int = 3, memory: bool = True,
              budget: float | None = None, clock: str = "wall", progress: bool = False,
              plots: bool = True, fresh: bool = False, workers: int = 1,
              scheduler: str | None = None) -> StudyResult:
    """Measure every setting not already measured, then write the report.

    Parameters
    ----------
    target : SceneTarget or PatternTarget
    settings : sequence of Setting
        The sweep (:func:`scene_settings`, :func:`pattern_settings`).
    out_dir : str or Path
        Receives ``study.csv``, ``study.md``, ``summary.json``, ``error_vs_time.png`` and
        ``costs.png``.
    repeat : int
        Timed renders per setting (the median is reported).
    memory : bool
        Also measure the peak memory of each setting (one more render).
    budget : float, optional
        Seconds: run each line of settings only until a setting is slower than this, and
        answer which measured setting within it has the least error.
    clock : {"wall", "cpu"}
        The time the budget, the Pareto front, the slopes and the plots use: the median
        wall time (default), or the median CPU time of the process, which stays steady
        when other work shares the machine (both are in the table and the CSV).
    progress : bool
        A progress bar (:func:`rtref.display.progress_bar`: in a notebook, or on stderr when
        it is a terminal).
    plots : bool
    fresh : bool
        Ignore the rows of an earlier run.
    workers : int
        Processes rendering the tiles of the reference, if it is not cached (the rows are
        measured one at a time, so that they do not slow each other down).
    scheduler : str, optional
        The address of a Dask distributed scheduler: the reference's tiles and the rows are
        measured on its workers (:func:`rtref.study.remote.measure_rows_on_cluster`); the
        images and errors are those of a local run, the times those of the workers.

    Returns
    -------
    StudyResult

    Notes
    -----
    Resuming: the rows of ``study.csv`` with this target's scene and reference hashes and a
    key of the sweep are kept, the others dropped; each new row is appended and flushed as
    soon as it is measured. Interrupting the study (Ctrl-C) loses only the setting being
    measured.
    """
    if budget is not None and not budget > 0:
        raise ValueError(f"budget: expected a positive number of seconds, got {budget!r}")
    if clock not in CLOCKS:
        raise ValueError(f"clock: expected one of {', '.join(CLOCKS)}, got {clock!r}")
    time = CLOCKS[clock]
    out_dir = Path(out_dir)
    csv_path = out_dir / "study.csv"
    wanted = {s.key for s in settings}
    kept = [] if fresh else [r for r in read_rows(csv_path) if r["scene_hash"] == target.hash
                             and r["reference_hash"] == target.reference_hash and r["key"] in wanted]
    done = {r["key"]: r for r in kept}
    dropped = 0 if fresh else len(read_rows(csv_path)) - len(kept)
    if not fresh and not read_rows(csv_path) and csv_path.exists() and csv_path.stat().st_size:
        print(f"study: {csv_path} has other columns (an older version of the study) and is started "
              f"again", file=sys.stderr)
    if dropped:
        print(f"study: {dropped} rows of {csv_path} belong to another scene, reference or sweep "
              f"and are dropped", file=sys.stderr)
    todo = [s for s in settings if s.key not in done]
    log = RowLog(csv_path, list(done.values()))
    skipped, computed = [], 0

    def skip(setting) -> bool:   # a measured setting of its line was slower than the budget
        slow = [s for s in settings if s.key in done and done[s.key][time] > (budget or math.inf)]
        return budget is not None and any(costs_at_least(s, setting) for s in slow)

    try:
        reference = target.reference(workers, scheduler) if todo else None
        bar = progress_bar(len(settings), "study", "setting", progress, initial=len(settings) - len(todo),
                           leave=True, dynamic_ncols=True)
        try:
            for setting, row in _rows(target, todo, reference, skip, repeat=repeat, memory=memory,
                                      scheduler=scheduler):
                if row is None:
                    skipped.append(setting.key)
                else:
                    row["groups"] = "+".join(setting.groups)
                    done[setting.key] = log.append(row)
                    computed += 1
                if bar:
                    bar.set_postfix_str(setting.key, refresh=False)
                    bar.update()
        finally:
            if bar:
                bar.close()
    except KeyboardInterrupt:
        print(f"study: interrupted; {len(done)} of {len(settings)} settings are in {csv_path} "
              f"and a new run resumes from them", file=sys.stderr)
        raise
    finally:
        log.close()

    rows = [dict(done[s.key], groups="+".join(s.groups)) for s in settings if s.key in done]
    return _report(target, rows, out_dir, budget, time, computed, skipped, plots)


def _rows(target, todo, reference, skip, *, repeat, memory, scheduler):
    """The rows of ``todo``: measured here one at a time, or on the cluster at ``scheduler``."""
    if not todo:
        return iter(())
    if scheduler:
        return measure_rows_on_cluster(scheduler, target, todo, reference, skip, repeat=repeat,
                                       memory=memory)
    target.runner(todo[0])()  # warm up: imports and first-call costs stay out of the timings
    return measure_rows_here(target, todo, reference, skip, repeat=repeat, memory=memory)


def _report(target, rows, out_dir: Path, budget, time, computed, skipped, plots) -> StudyResult:
    slopes = {"time": fit_slopes(rows, time), "mean_spp": fit_slopes(rows, "mean_spp")}
    pareto = [rows[i]["key"] for i in pareto_front(rows, x=time)]
    best = best_within_budget(rows, budget, time=time) if budget is not None else None
    paths = {"csv": out_dir / "study.csv", "markdown": out_dir / "study.md", "summary": out_dir / "summary.json"}
    title = f"{target.name} {target.width}x{target.height}, reference: {target.reference_kind}"
    if plots and rows:
        paths["error_plot"] = plot_error_vs_time(rows, out_dir / "error_vs_time.png", title, time)
        paths["cost_plot"] = plot_costs(rows, out_dir / "costs.png", title, time)

    text = [f"# Study: {target.name}", ""]
    if rows:
        text += [f"{target.width}x{target.height}; scene hash `{target.hash}`; reference: "
                 f"{target.reference_kind} (`{target.reference_hash}`). Errors are measured on linear "
                 f"values (white = 1); the aliasing measure is the peak-to-mean ratio of the error's "
                 f"power spectrum (white noise gives about {rows[0]['aliasing_noise']:.1f}); `*` marks "
                 f"the Pareto front by {'wall' if time == 'seconds' else 'CPU'} time.", ""]
    text += [markdown_table(rows, time=time), "", "Fitted slopes of log RMSE:", "",
             slopes_table(slopes["time"], slopes["mean_spp"], time), ""]
    if budget is not None:
        text.append(budget_text(rows, budget, best, skipped, time))
    markdown = "\n".join(text) + "\n"
    paths["markdown"].write_text(markdown)
    summary = {"scene": target.name, "scene_hash": target.hash, "reference": target.reference_kind,
               "clock": time, "slopes": slopes, "pareto": pareto, "budget": budget,
               "best": best and best["key"], "skipped": skipped}
    paths["summary"].write_text(json.dumps(summary, indent=1, default=str))
    return StudyResult(rows, slopes, pareto, best, budget, computed, skipped, paths, markdown)


def budget_text(rows, budget, best, skipped, time: str = "seconds") -> str:
    """One sentence: which setting gives the least error within ``budget`` seconds of ``time``."""
    if best is None:
        fastest = min((r for r in rows if eligible(r)), key=lambda r: r[time], default=None)
        about = f" The fastest setting, {label(fastest)}, took {fastest[time]:.3g} s." if fastest else ""
        return f"Budget {budget:g} s: no measured setting fits.{about}"
    return (f"Budget {budget:g} s: the least error comes from **{label(best)}** "
            f"({best[time]:.3g} s, RMSE {best['rmse']:.3g}, PSNR {best['psnr']:.1f} dB)"
            + (f"; {len(skipped)} settings were not run, being slower than the budget by construction"
               if skipped else "") + ".")


def scene_study(scene, out_dir=None, *, width=None, height=None, max_spp: int = 64,
                samplers: Sequence[str] | None = None, base_spp: int | None = None,
                cutoffs: Sequence[float] = CUTOFFS, depths: Sequence[int] | None = None,
                reference_spp: int | None = None, cache_dir=".rtref-cache/study", seed=None,
                repeat: int = 3, memory: bool = True, budget: float | None = None, clock: str = "wall",
                progress: bool = False, plots: bool = True, fresh: bool = False, workers: int = 1,
                scheduler: str | None = None) -> StudyResult:
    """Study a scene: every sweep of :func:`scene_settings`, against a cached high-sample reference.

    Parameters
    ----------
    scene : Scene, str, Path or dict
    out_dir : str or Path, optional
        Default ``out/study/NAME`` (the scene file's stem).
    width, height : int, optional
        The image size of the study (default the scene's own).
    max_spp : int
        The largest number of samples per pixel swept.
    samplers, base_spp, cutoffs, depths
        See :func:`scene_settings`.
    reference_spp : int, optional
        Default ``16 * max_spp``, at least 256.
    cache_dir : str or Path
        Where the reference is cached (:func:`reference_image`).
    seed : int, optional
    repeat, memory, budget, clock, progress, plots, fresh, workers, scheduler
        See :func:`run_study`.

    Returns
    -------
    StudyResult

    Examples
    --------
    >>> result = scene_study("scenes/whitted.toml", "out/study/whitted", width=80, height=60,
    ...                      max_spp=16)                                    # doctest: +SKIP
    >>> result.slopes["mean_spp"]["jittered"]                               # doctest: +SKIP
    """
    reference_spp = reference_spp or max(256, 16 * max_spp)
    target = SceneTarget(scene, width, height, seed, reference_spp, cache_dir)
    settings = scene_settings(target, max_spp, samplers, base_spp, cutoffs, depths)
    out_dir = Path("out/study") / target.name if out_dir is None else out_dir
    return run_study(target, settings, out_dir, repeat=repeat, memory=memory, budget=budget, clock=clock,
                     progress=progress, plots=plots, fresh=fresh, workers=workers, scheduler=scheduler)


def pattern_study(pattern: str = "edge", out_dir=None, *, width: int = 64, height: int = 64,
                  max_spp: int = 256, samplers: Sequence[str] | None = None, base_spp: int | None = None,
                  seed: int = 0, repeat: int = 3, memory: bool = True, budget: float | None = None,
                  clock: str = "wall", progress: bool = False, plots: bool = True,
                  fresh: bool = False, workers: int = 1, scheduler: str | None = None) -> StudyResult:
    """Study a 2D pattern of :data:`rtref.study.targets.EXACT_PATTERNS` against its exact pixel coverage.

    Each sampler renders the pattern with :func:`rtref.signals.demos.render_pattern` (the
    samplers and box filter of the tracer, without the rays), so the error is the
    sampling error alone.

    Parameters
    ----------
    pattern : str
        A name from :data:`rtref.study.targets.EXACT_PATTERNS`.
    out_dir : str or Path, optional
        Default ``out/study/pattern-NAME``.
    width, height : int
    max_spp, samplers, base_spp
        See :func:`rtref.study.settings.pattern_settings`.
    seed : int
    repeat, memory, budget, clock, progress, plots, fresh, workers, scheduler
        See :func:`run_study` (a pattern has no reference to render: ``workers`` is unused).

    Returns
    -------
    StudyResult

    Examples
    --------
    RMSE falls like ``N^-1/2`` with random samples and like ``N^-3/4`` with jittered ones:

    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as out:
    ...     r = pattern_study("edge", out, width=32, height=24, max_spp=256,
    ...                       samplers=("random", "jittered"), repeat=1, memory=False, plots=False)
    >>> round(r.slopes["mean_spp"]["random"], 1), round(r.slopes["mean_spp"]["jittered"], 1)
    (-0.5, -0.7)
    """
    target = PatternTarget(pattern, width, height, seed)
    settings = pattern_settings(max_spp, samplers, base_spp)
    out_dir = Path("out/study") / target.name if out_dir is None else out_dir
    return run_study(target, settings, out_dir, repeat=repeat, memory=memory, budget=budget, clock=clock,
                     progress=progress, plots=plots, fresh=fresh, scheduler=scheduler)
