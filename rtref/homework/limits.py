"""The limits of the grader's worker: CPU time, memory, open files, output, processes.

The worker (:mod:`rtref.homework.worker`) runs each check of a student's code inside a
:class:`CheckLimits`; what the student's code runs into ends that check with a one-line
reason, and the next check starts afresh:

==============  =============================================================================
limit           how it is enforced
==============  =============================================================================
CPU time        ``RLIMIT_CPU``: the soft limit is moved to ``used + cpu`` before each check;
                ``SIGXCPU`` raises :class:`CpuLimit` in the check
memory          ``RLIMIT_AS`` on the whole worker: an allocation past it is a ``MemoryError``
                (reported as "memory limit"), never the machine's out-of-memory killer
open files      ``RLIMIT_NOFILE``; the files a check leaves open are closed after it
output          ``sys.stdout`` and ``sys.stderr`` count what a check prints and raise
                :class:`OutputLimit` past the limit; ``RLIMIT_FSIZE`` bounds writes to the
                file descriptors themselves
processes       a child of ``os.fork`` exits at once; any other process of the worker's
                process group is killed after the check; the check fails
==============  =============================================================================

:class:`CpuLimit` and :class:`OutputLimit` derive from ``BaseException``, so that neither
the student's ``except Exception`` nor hypothesis's shrinking holds them up.
"""

from __future__ import annotations

import io
import math
import os
import resource
import signal
import stat
import sys
from dataclasses import asdict, dataclass
from pathlib import Path

__all__ = ["Limits", "CpuLimit", "OutputLimit", "CheckLimits", "apply_worker_limits", "limit_reason",
           "WALL_FACTOR", "DEFAULT_TIMEOUT", "signal_name"]

MB = 2 ** 20

DEFAULT_TIMEOUT = 10.0
"""Seconds of CPU time each check may take."""

WALL_FACTOR = 4
"""A check may take this many times its CPU time limit in wall-clock time (a shared machine, or
Gradescope's half a CPU, runs it slower than its CPU time; code that sleeps uses none)."""


@dataclass(frozen=True)
class Limits:
    """What one check of a student's code may use.

    Attributes
    ----------
    cpu : float
        CPU seconds per check.
    memory : int
        Bytes of address space of the whole worker (NumPy, hypothesis and rtref take about 1 GB
        of it before any student code runs).
    open_files : int
        File descriptors the worker may hold at once.
    output : int
        Bytes a check may print (stdout and stderr together).
    """

    cpu: float = 10.0
    memory: int = 3 * 1024 * MB
    open_files: int = 256
    output: int = 1 * MB

    def to_json(self) -> dict:
        return asdict(self)

    @classmethod
    def from_json(cls, data: dict | None) -> "Limits":
        return cls(**(data or {}))


class CpuLimit(BaseException):
    """The check used up its CPU time (``SIGXCPU``)."""


class OutputLimit(BaseException):
    """The check printed more than its output limit."""


def limit_reason(exc: BaseException, limits: Limits) -> tuple[str, str] | None:
    """``(status, one-line reason)`` if ``exc`` is a limit the student's code ran into, else None."""
    text = f"{type(exc).__name__}: {exc}"
    if isinstance(exc, CpuLimit):
        return "timeout", (f"CPU time limit: did not finish within the time limit of {limits.cpu:g} s of CPU "
                           "time (an infinite loop, or a very long computation)")
    if isinstance(exc, OutputLimit):
        return "error", (f"output limit: the check printed more than {limits.output / MB:g} MB "
                         "(remove the print calls from your functions)")
    if isinstance(exc, MemoryError) or "MemoryError" in text:
        return "error", (f"memory limit: the code asked for more memory than the grader's limit of "
                         f"{limits.memory / 2 ** 30:g} GB ({_first_line(exc)})")
    if isinstance(exc, OSError) and exc.errno == 24 or "Too many open files" in text:
        return "error", (f"open files limit: the code opened more than {limits.open_files} files "
                         "without closing them")
    if isinstance(exc, OSError) and exc.errno == 27 or "File too large" in text:
        return "error", f"output limit: the code wrote more than {limits.output / MB:g} MB to a file"
    return None


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return (text[0] if text else type(exc).__name__)[:200]


class _Counted(io.TextIOBase):
    """A text stream that passes writes on, and raises :class:`OutputLimit` past ``budget`` characters."""

    def __init__(self, stream, guard: "CheckLimits"):
        self.stream, self.guard = stream, guard

    def writable(self) -> bool:
        return True

    def write(self, text) -> int:
        self.guard.printed += len(text)
        if self.guard.printed > self.guard.limits.output:
            raise OutputLimit()
        return self.stream.write(text)

    def flush(self) -> None:
        self.stream.flush()

    def fileno(self) -> int:
        return self.stream.fileno()

    @property
    def encoding(self):
        return self.stream.encoding


def _cpu_seconds() -> float:
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def _set(kind, soft, hard=None) -> None:
    """Set a resource limit as far as the current hard limit allows (and the system supports)."""
    try:
        _set_limit(kind, soft, hard)
    except (ValueError, OSError):  # e.g. RLIMIT_AS on macOS: that limit does not hold there
        pass


def _set_limit(kind, soft, hard) -> None:
    old_soft, old_hard = resource.getrlimit(kind)
    hard = old_hard if hard is None else hard
    if old_hard != resource.RLIM_INFINITY:
        hard = min(hard, old_hard) if hard != resource.RLIM_INFINITY else old_hard
        soft = min(soft, hard) if soft != resource.RLIM_INFINITY else hard
    resource.setrlimit(kind, (soft, hard))


def apply_worker_limits(limits: Limits) -> "CheckLimits":
    """Set the limits of the whole worker process; return the guard to run each check in.

    Called once, after the worker's own imports (which need more than a check does).
    """
    _set(resource.RLIMIT_AS, limits.memory)
    _set(resource.RLIMIT_NOFILE, limits.open_files)
    _set(resource.RLIMIT_FSIZE, max(limits.output, 16 * MB))
    _set(resource.RLIMIT_CORE, 0)
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a write past RLIMIT_FSIZE fails (EFBIG) instead of killing

    def ring(signum, frame):
        raise CpuLimit()

    signal.signal(signal.SIGXCPU, ring)
    guard = CheckLimits(limits)
    os.register_at_fork(before=guard.forking, after_in_child=_leave)
    sys.stdout = _Counted(sys.stdout, guard)
    sys.stderr = _Counted(sys.stderr, guard)
    return guard


def _leave() -> None:
    """In a child of ``os.fork`` of the student's code: end at once, running nothing of the check."""
    os._exit(0)


class CheckLimits:
    """The per-check part of the limits: ``with guard: run the check``; then ``guard.violations``."""

    def __init__(self, limits: Limits):
        self.limits = limits
        self.printed = 0
        self.forks = 0
        self.violations: list[str] = []

    def forking(self) -> None:
        self.forks += 1

    def __enter__(self):
        self.printed, self.forks, self.violations = 0, 0, []
        self.fds = _open_fds()
        _rewind_stderr()
        soft = math.ceil(_cpu_seconds() + self.limits.cpu)
        _set(resource.RLIMIT_CPU, soft)
        return self

    def __exit__(self, *exc):
        _set(resource.RLIMIT_CPU, resource.RLIM_INFINITY)
        for fd in _open_fds() - self.fds:  # what the check left open
            try:
                os.close(fd)
            except OSError:
                pass
        others = _kill_the_group()
        if self.forks or others:
            count = max(self.forks, others)
            self.violations.append(f"processes: the code started {count} process{'es' if count > 1 else ''} "
                                   "(os.fork, subprocess, multiprocessing); the grader allows none and stopped "
                                   f"{'them' if count > 1 else 'it'}")
        return False


def _open_fds() -> set[int]:
    try:
        return {int(fd) for fd in os.listdir("/proc/self/fd")}
    except OSError:  # not Linux: nothing to close
        return set()


def _rewind_stderr() -> None:
    """Empty the worker's stderr file, so that one check's output never counts against the next."""
    try:
        if stat.S_ISREG(os.fstat(2).st_mode):
            os.ftruncate(2, 0)
            os.lseek(2, 0, os.SEEK_SET)
    except OSError:
        pass


def _kill_the_group() -> int:
    """Kill every other process of this process group (the worker leads it); how many there were."""
    me, group = os.getpid(), os.getpgrp()
    found = 0
    try:
        entries = [p for p in os.listdir("/proc") if p.isdigit()]
    except OSError:
        entries = []
    for entry in entries:
        pid = int(entry)
        if pid == me:
            continue
        try:
            line = Path(f"/proc/{entry}/stat").read_text()
        except OSError:
            continue
        state, _ppid, pgrp = line.rsplit(")", 1)[1].split()[:3]
        if int(pgrp) == group and state != "Z":
            found += 1
            try:
                os.kill(pid, signal.SIGKILL)
            except OSError:
                pass
    while True:  # reap the children (of os.fork, of subprocess) so that none is left a zombie
        try:
            pid, _ = os.waitpid(-1, os.WNOHANG)
        except ChildProcessError:
            break
        if pid == 0:
            break
    return found


def signal_name(number: int) -> str:
    """``signal 11 (SIGSEGV, a segmentation fault)``."""
    try:
        name = signal.Signals(number).name
    except ValueError:
        return f"signal {number}"
    what = {"SIGSEGV": ", a segmentation fault", "SIGKILL": ", killed", "SIGABRT": ", aborted",
            "SIGBUS": ", a bus error", "SIGFPE": ", an arithmetic fault"}.get(name, "")
    return f"signal {number} ({name}{what})"
