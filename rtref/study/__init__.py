"""``rtref study``: what accuracy costs in time.

A study sweeps the settings that trade accuracy for time, measures each one, and reports
the trade-off as a table and two plots:

- the **sampler** (every sampler of :data:`rtref.samplers.SAMPLERS`: ``center``, ``regular``,
  ``random``, ``jittered``, ``adaptive``) times the samples per pixel ``1, 4, 16, 64, ...``
  that suit it, up to a limit; the adaptive sampler does not take
  a sample count, so its threshold and deepest level are swept instead, and its cost is
  the mean number of samples it spent per pixel;
- the **recursion depth** ``0 .. max_depth``, the **weight cutoff**, and **float32**
  against float64, each at one fixed pixel sampling (the *base*: a regular grid);
- per distributed effect its **samples** (:data:`SAMPLE_KNOBS`, an extension point that
  picks up the settings a scene has), and each effect **switched off**
  (:data:`EFFECT_SWITCHES`), to show what it costs.

Each setting (a :class:`Setting`) is measured by :func:`measure_setting`: the median wall
time of ``repeat`` renders (and their median CPU time, which a busy machine disturbs less),
the rays by kind, the peak memory (``tracemalloc``, in a run of its own so that the timed
runs are not slowed down), and the error against a reference
(:func:`image_errors`: RMSE, PSNR, SSIM and the aliasing measure of
:mod:`rtref.signals.metrics`). The reference is exact where the target has one: the 2D coverage
patterns of :mod:`rtref.signals.patterns` (:func:`pattern_study`). For a scene
(:func:`scene_study`) it is a high-sample render, made once and cached on disk under a hash
of the scene and its settings (:func:`reference_image`).

Rows are appended to a CSV file as they complete, so an interrupted study keeps what it
finished, and a study run again resumes: it skips every setting already in the CSV with
the same scene and reference hashes. When all rows are in, the study writes a Markdown
table, ``error_vs_time.png`` (one line per sampler, the fitted slope of each, the Pareto
front marked) and ``costs.png`` (what a sample, each extra bounce and each effect cost).

``budget`` answers the practical question "for this scene and this much time, which
setting gives the least error": the sweep runs cheapest first along each convergence line
(a sampler's sample counts, the adaptive levels) and stops a line at the first setting
slower than the budget, since the rest of that line can only be slower; the answer is the
measured row with the least RMSE among those that took at most the budget
(:func:`best_within_budget`), whether measured now or resumed from the CSV, so a study
already run answers any budget at once. Rows with an effect switched off render a
different scene, so they are left out of the answer and the Pareto front. ``clock``
chooses the time that the budget, the front, the slopes and the plots use: the wall time
(default) or the CPU time.

The x axis of a convergence plot can be wall time or samples per pixel. Wall time is what
a user pays; samples per pixel do not depend on the machine, and for a 2D pattern (which
costs nothing to evaluate) they are the honest measure of cost, since there the wall time
is mostly the sampler's own overhead. Both slopes are reported: for ``N`` samples per
pixel, RMSE falls like ``N^-1/2`` for random sampling and like ``N^-3/4`` for jittered
sampling of an edge (the strata that the edge crosses, about ``sqrt(N)`` of them, each add
a variance of at most ``1/(4 N^2)``).

The package, by concept:

- :mod:`rtref.study.model`: what a study renders (:class:`Target`) and how (:class:`Setting`);
- :mod:`rtref.study.settings`: the sweep and its extension points;
- :mod:`rtref.study.targets`: what is rendered (a scene, or a 2D pattern);
- :mod:`rtref.study.reference`: the cached reference render of a scene;
- :mod:`rtref.study.measure`: measuring one setting (time, rays, memory, error);
- :mod:`rtref.study.rows`: the CSV the rows are appended to, and resumed from;
- :mod:`rtref.study.analysis`: slopes, Pareto front, the best setting for a budget;
- :mod:`rtref.study.report`: the Markdown table and the plots;
- :mod:`rtref.study.run`: :func:`run_study`, :func:`scene_study`, :func:`pattern_study`;
- :mod:`rtref.study.command`: the ``rtref study`` command (:func:`add_study_parser`).

The names above are loaded on first use, so that the command line can build its parser
without NumPy; scikit-image, matplotlib and tqdm are imported by the functions that use
them.
"""

from __future__ import annotations

import importlib

_LAZY = {
    "scene_study": "run", "pattern_study": "run", "run_study": "run", "StudyResult": "run",
    "Setting": "model", "scene_settings": "settings", "pattern_settings": "settings",
    "CUTOFFS": "settings", "sampler_settings": "settings", "Target": "model",
    "SampleKnob": "settings", "SAMPLE_KNOBS": "settings", "register_sample_knob": "settings",
    "EffectSwitch": "settings", "EFFECT_SWITCHES": "settings", "register_effect_switch": "settings",
    "SceneTarget": "targets", "PatternTarget": "targets", "EXACT_PATTERNS": "targets",
    "reference_image": "reference", "scene_hash": "reference",
    "image_errors": "measure", "measure_setting": "measure",
    "COLUMNS": "rows", "read_rows": "rows",
    "fit_slopes": "analysis", "samplers_of": "analysis", "pareto_front": "analysis", "best_within_budget": "analysis",
    "markdown_table": "report", "plot_error_vs_time": "report", "plot_costs": "report",
    "add_study_parser": "command",
}

__all__ = sorted(_LAZY)


def __getattr__(name: str):
    if name in _LAZY:
        return getattr(importlib.import_module(f"rtref.study.{_LAZY[name]}"), name)
    raise AttributeError(f"module 'rtref.study' has no attribute {name!r}")


def __dir__():
    return __all__
