"""The grader's subprocess: runs the checks of one student folder, reporting each as it ends.

Started by :func:`rtref.homework.grader.grade` as ``python -m rtref.homework.worker JOB``
(``JOB`` a JSON file: the folder, the module, the checks to run, the hidden tests, the
seed, the settings). No student code runs here: the student's module is imported in a
process of its own (:class:`rtref.homework.remote.StudentProcess`, kept from check to check
while they end cleanly), and the checks call its functions there, draw the inputs, and judge what comes back.
It writes one JSON object per line on its standard output:

- ``{"event": "start", "id": ...}`` when a check (or ``import``, or a hidden test) begins;
- ``{"event": "result", "id": ..., "status": ..., "message": ..., "example": ...}`` when it ends;
- ``{"event": "done"}`` at the end.

After each result it waits for the grader's reply (a line on its standard input), so that the
grader may look for files the last check changed (:mod:`rtref.homework.tamper`) before the
next one starts. Each check has a deadline (``WALL_FACTOR`` times its time limit), counted
here; a process or thread the student's code left running then fails the check and is
killed, and after any end but pass, fail or todo the student's process is too (the next
check starts a fresh one).
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import sys
import time
import traceback
import warnings
import zlib
from pathlib import Path

from rtref.homework.limits import WALL_FACTOR

__all__ = ["main", "run_check"]

STATUS_WORDS = ("pass", "fail", "error", "timeout", "crash", "todo")

CLEAN = ("pass", "fail", "todo")
"""The ends of a check after which its student's process goes on to the next one."""


class _Protocol:
    """The result stream: the original stdout, while fd 1 (and ``sys.stdout``) goes to stderr.

    The grader's replies come on the original stdin, while fd 0 (and ``sys.stdin``) reads
    nothing (``os.devnull``).
    """

    def __init__(self):
        sys.stdout.flush()
        self.stream = os.fdopen(os.dup(1), "w", buffering=1)
        os.dup2(2, 1)
        self.replies = os.fdopen(os.dup(0), "r")
        nothing = os.open(os.devnull, os.O_RDONLY)
        os.dup2(nothing, 0)
        os.close(nothing)
        self.pid = os.getpid()

    def emit(self, **event):
        """Write ``event``; after a result, wait until the grader has checked its files."""
        if os.getpid() != self.pid:  # a process the student's code started: it never speaks for the worker
            os._exit(0)
        self.stream.write(json.dumps(event, default=str) + "\n")
        self.stream.flush()
        if event.get("event") == "result" and not self.replies.readline():
            os._exit(0)  # the grader has gone (or stopped this worker): nothing more to run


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


def outcome(exc: BaseException | None, ctx, timeout: float, returned=None, limits=None) -> dict:
    """The status, message and example of a check that returned or raised ``exc``."""
    from rtref.homework.checks import CheckFailed, StudentError, StudentTimeout, Unimplemented
    from rtref.homework.limits import CpuLimit, Limits, limit_reason
    from rtref.homework.remote import StudentCrash

    last = ctx.last_call_text() if ctx is not None else None
    if exc is None:
        return {"status": "pass", "message": returned if isinstance(returned, str) else ""}
    if isinstance(exc, CpuLimit) and ctx is not None and ctx.latest_failure is not None:
        exc = StudentTimeout()
    reason = limit_reason(exc, limits or Limits())
    if reason is not None:
        return {"status": reason[0], "message": reason[1], "example": last}
    if isinstance(exc, StudentCrash):
        return {"status": "crash", "message": exc.message, "example": last}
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
                "message": f"did not finish within {WALL_FACTOR * timeout:g} s of wall-clock time (the time limit "
                           f"of {timeout:g} s of CPU time, {WALL_FACTOR}x: does it wait or sleep?)"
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


def run_check(check, assignment, module, path, job, guard=None, own_work=None, limits=None) -> dict:
    """Run one check under its alarm and ``guard`` (a :class:`rtref.homework.limits.CheckLimits`);
    the result row (without points)."""
    from rtref.homework.checks import _ACTIVE, Context, Submission

    ctx = Context(assignment, module, Path(path), max_examples=job.get("max_examples", 60),
                  render_scale=job.get("render_scale", 1.0), own_work=own_work,
                  seed=(int(job.get("seed") or 0) + zlib.crc32(check.id.encode())) % 2 ** 32)
    hw = Submission(assignment, module, path, ctx)
    start = time.perf_counter()
    returned, error = None, None
    _ACTIVE[:] = [ctx]
    try:
        with guard or contextlib.nullcontext(), _Alarm(WALL_FACTOR * job["timeout"]):
            returned = check.run(hw, ctx)
    except KeyboardInterrupt:
        raise
    except BaseException as exc:  # everything the student's code can do is a result, never a crash
        error = exc
    finally:
        _ACTIVE.clear()
    row = outcome(error, ctx, job["timeout"], returned, guard.limits if guard else limits)
    if guard is not None and guard.violations:
        row.update(status="error", message=guard.violations[0])
    if own_work is not None and own_work.found:
        row["borrowed"] = dict(own_work.found)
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


def _import(process, path, job) -> str | None:
    """Start the student's process and import the module there; the error message, or None."""
    from rtref.homework.checks import StudentTimeout
    from rtref.homework.limits import CpuLimit
    from rtref.homework.remote import StudentCrash

    process.deadline = time.monotonic() + WALL_FACTOR * job["timeout"]
    try:
        process.ensure()
    except (StudentTimeout, CpuLimit):
        return f"importing {path.name} did not finish within {job['timeout']:g} s"
    except StudentCrash as exc:
        return f"could not import {path.name}: {exc.message}"
    if process.import_error is not None:
        return f"could not import {path.name}: {process.import_error}"
    return None


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    job = json.loads(Path(argv[0]).read_text())
    protocol = _Protocol()
    warnings.simplefilter("ignore")
    import numpy as np

    np.seterr(all="ignore")
    from rtref.homework.assignments import get_assignment
    from rtref.homework.limits import Limits
    from rtref.homework.remote import StudentProcess, remote_module

    assignment = get_assignment(job["assignment"])
    path = Path(job["module"])
    _warm_up(assignment, job)
    limits = Limits.from_json(job.get("limits"))
    process = StudentProcess(assignment, path, limits, job.get("denied", ()))
    protocol.emit(event="start", id="import")
    error = _import(process, path, job)
    if error is not None:
        process.stop()
        protocol.emit(event="result", id="import", status="error", message=error)
        protocol.emit(event="done")
        return 0
    module = remote_module(process)
    process.stop()
    protocol.emit(event="result", id="import", status="pass", message="")
    checks = {c.id: c for c in assignment.checks()}
    for check_id in job["checks"]:
        protocol.emit(event="start", id=check_id)
        process.deadline = time.monotonic() + WALL_FACTOR * job["timeout"]
        process.new_check()
        row = run_check(checks[check_id], assignment, module, path, job, None, None, limits)
        left = process.leftovers()
        if left or row["status"] not in CLEAN:
            process.stop()  # the next check starts a fresh one
        if left and row["status"] != "crash":
            row.update(status="error", message=left, example=None)
        protocol.emit(event="result", **row)
    process.stop()
    if job.get("hidden"):
        from rtref.homework.hidden import run_hidden

        @contextlib.contextmanager
        def guarded(seconds):  # each hidden test under the alarm and a deadline of its own
            process.deadline = time.monotonic() + seconds
            process.new_check()
            try:
                with _Alarm(seconds):
                    yield
            finally:
                process.stop()

        sys.modules[path.stem] = module  # the hidden tests import the student's module by name
        run_hidden(job, protocol.emit, guarded, module)
    protocol.emit(event="done")
    return 0


if __name__ == "__main__":
    sys.exit(main())
