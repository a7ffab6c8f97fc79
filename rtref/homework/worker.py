"""The grader's subprocess: runs the checks of one student folder, reporting each as it ends.

Started by :func:`rtref.homework.grader.grade` as ``python -m rtref.homework.worker JOB``
(``JOB`` a JSON file: the folder, the module, the checks to run, the hidden tests, the
settings). It writes one JSON object per line on its standard output, which nothing else
may write to: the student's ``print`` goes to stderr instead.

- ``{"event": "start", "id": ...}`` when a check (or ``import``, or a hidden test) begins;
- ``{"event": "result", "id": ..., "status": ..., "message": ..., "example": ...}`` when it ends;
- ``{"event": "done"}`` at the end.

Each check runs under an alarm (``SIGALRM``) of the job's time limit, which raises
:class:`rtref.homework.checks.StudentTimeout` wherever the student's code is; a hang the
alarm cannot break (inside a C routine) or a crash of the process is the parent's to
handle: it kills the worker, records the check, and starts a new worker at the next one.
"""

from __future__ import annotations

import json
import os
import signal
import sys
import time
import traceback
import warnings
from pathlib import Path

__all__ = ["main", "run_check"]

STATUS_WORDS = ("pass", "fail", "error", "timeout", "crash", "todo")


class _Protocol:
    """The result stream: the original stdout, while fd 1 (and ``sys.stdout``) goes to stderr."""

    def __init__(self):
        sys.stdout.flush()
        self.stream = os.fdopen(os.dup(1), "w", buffering=1)
        os.dup2(2, 1)

    def emit(self, **event):
        self.stream.write(json.dumps(event, default=str) + "\n")
        self.stream.flush()


class _Alarm:
    """Raise :class:`StudentTimeout` after ``seconds`` of wall time (0: never)."""

    def __init__(self, seconds: float):
        self.seconds = seconds

    def __enter__(self):
        from rtref.homework.checks import StudentTimeout

        def ring(signum, frame):
            raise StudentTimeout()

        self.previous = signal.signal(signal.SIGALRM, ring)
        if self.seconds > 0:
            signal.setitimer(signal.ITIMER_REAL, self.seconds)
        return self

    def __exit__(self, *exc):
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, self.previous)
        return False


def outcome(exc: BaseException | None, ctx, timeout: float, returned=None) -> dict:
    """The status, message and example of a check that returned or raised ``exc``."""
    from rtref.homework.checks import CheckFailed, StudentError, StudentTimeout, Unimplemented

    last = ctx.last_call_text() if ctx is not None else None
    if exc is None:
        return {"status": "pass", "message": returned if isinstance(returned, str) else ""}
    if isinstance(exc, Unimplemented):
        verb = "raise" if "," in exc.name else "raises"
        message = f"not implemented yet: {exc.name} {verb} NotImplementedError"
        return {"status": "todo", "message": message + (f"; {exc.detail}" if exc.detail else "")}
    if isinstance(exc, StudentTimeout) and ctx is not None and ctx.latest_failure is not None:
        failure, example = ctx.latest_failure
        row = outcome(failure, None, timeout)
        row["example"] = getattr(failure, "example", None) or example
        row["message"] += f" (the time limit of {timeout:g} s stopped hypothesis before it had shrunk this example)"
        return row
    if isinstance(exc, StudentTimeout):
        return {"status": "timeout", "example": last,
                "message": f"did not finish within the time limit of {timeout:g} s (an infinite loop?)"
                           + (" in the last call shown" if last else "")}
    if isinstance(exc, CheckFailed):
        return {"status": "fail", "message": exc.message, "example": exc.example or last}
    if isinstance(exc, StudentError):
        return {"status": "error", "message": str(exc), "example": last}
    if isinstance(exc, AssertionError):
        return {"status": "fail", "message": str(exc) or "an assertion failed", "example": last}
    if isinstance(exc, SystemExit):
        return {"status": "error", "message": f"the student's code called sys.exit({exc.code!r})", "example": last}
    name = type(exc).__name__
    if name.startswith("Flaky"):
        return {"status": "error", "example": last,
                "message": "the same input gave different results on two calls (does the code keep state "
                           "between calls, or use random numbers?)"}
    if type(exc).__module__.startswith("hypothesis"):
        return {"status": "error", "message": f"hypothesis could not run the check: {name}: {exc}", "example": last}
    frames = traceback.extract_tb(exc.__traceback__)
    where = f" ({Path(frames[-1].filename).name}, line {frames[-1].lineno})" if frames else ""
    return {"status": "error", "example": last,
            "message": f"the check could not run: {name}: {exc}{where}; if your function's results look "
                       "right, tell your instructor"}


def run_check(check, assignment, module, path, job) -> dict:
    """Run one check under its alarm; the result row (without points)."""
    from rtref.homework.checks import _ACTIVE, Context, Submission

    ctx = Context(assignment, module, Path(path), max_examples=job.get("max_examples", 60),
                  render_scale=job.get("render_scale", 1.0))
    hw = Submission(assignment, module, path, ctx)
    start = time.perf_counter()
    returned, error = None, None
    _ACTIVE[:] = [ctx]
    try:
        with _Alarm(job["timeout"]):
            returned = check.run(hw, ctx)
    except KeyboardInterrupt:
        raise
    except BaseException as exc:  # everything the student's code can do is a result, never a crash
        error = exc
    finally:
        _ACTIVE.clear()
    row = outcome(error, ctx, job["timeout"], returned)
    row.update(id=check.id, seconds=round(time.perf_counter() - start, 3), shrunk=ctx.used_hypothesis)
    notes = [n.removeprefix("homework: ") for n in ctx.notes if "one ray at a time" in n]
    if notes:  # the same function, the same remedy: one note is enough
        name = notes[0].split()[0]
        row["notes"] = [f"{name} works one ray at a time, not on a batch: the grader and the renderer call it "
                        "once per ray (slow)"]
    return row


def _warm_up(assignment, job) -> None:
    """Import what the checks need before any time limit runs (a second or so, once per worker)."""
    import hypothesis  # noqa: F401

    import rtref.renderer  # noqa: F401

    checks = {c.id: c for c in assignment.checks()}
    if any(checks[c].kind == "render" for c in job["checks"] if c in checks):
        import skimage.metrics  # noqa: F401

        import rtref.homework.kernels  # noqa: F401


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    job = json.loads(Path(argv[0]).read_text())
    protocol = _Protocol()
    warnings.simplefilter("ignore")
    import numpy as np

    np.seterr(all="ignore")
    from rtref.homework.assignments import get_assignment
    from rtref.homework.plugin import describe_exception, import_path

    assignment = get_assignment(job["assignment"])
    path = Path(job["module"])
    _warm_up(assignment, job)
    protocol.emit(event="start", id="import")
    try:
        with _Alarm(job["timeout"]):
            module = import_path(path)
    except KeyboardInterrupt:
        raise
    except BaseException as exc:
        from rtref.homework.checks import StudentTimeout

        message = (f"importing {path.name} did not finish within {job['timeout']:g} s"
                   if isinstance(exc, StudentTimeout) else f"could not import {path.name}: {describe_exception(exc, path)}")
        protocol.emit(event="result", id="import", status="error", message=message)
        protocol.emit(event="done")
        return 0
    protocol.emit(event="result", id="import", status="pass", message="")
    sys.path.insert(0, str(path.parent))  # hidden tests import the student's module by name
    checks = {c.id: c for c in assignment.checks()}
    for check_id in job["checks"]:
        protocol.emit(event="start", id=check_id)
        protocol.emit(event="result", **run_check(checks[check_id], assignment, module, path, job))
    if job.get("hidden"):
        from rtref.homework.hidden import run_hidden

        run_hidden(job, protocol.emit, _Alarm)
    protocol.emit(event="done")
    return 0


if __name__ == "__main__":
    sys.exit(main())
