"""The student's user and processes: who runs the student's code, and what is left of it.

Where the grader runs as root (Gradescope, CI) the student's code runs as the unprivileged
user :data:`STUDENT_USER` (:func:`strong_isolation`); elsewhere as the grader's own user, in
a process of its own (:data:`WEAK_ISOLATION`). The grader's worker is the subreaper of its
orphans (:func:`set_subreaper`), so that every process the student's code starts stays one of
its :func:`descendants`, whatever session it makes, and can be killed after each check. The
answer keys and, on Gradescope, rtref itself are made root's (:func:`hide_answer_keys`,
:func:`hide_rtref`). The calls into the student's process are :mod:`rtref.homework.remote`'s.
"""

from __future__ import annotations

import ctypes
import os
import pwd
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

__all__ = ["STUDENT_USER", "WEAK_ISOLATION", "ISOLATION_VARIABLE", "PROCESSES", "strong_isolation", "student_user",
           "student_python", "set_subreaper", "descendants", "kill_descendants", "kill_student_user",
           "hide_answer_keys", "hide_rtref"]

STUDENT_USER = "rtref-student"
"""The user the student's code runs as where the grader is root."""

WEAK_ISOLATION = ("note: the student's code runs in a process of its own but as your user; the strong "
                  "isolation (a user of its own) needs the grader to run as root")

PROCESSES = 64
"""Processes (and threads) the student's user may have at once."""


ISOLATION_VARIABLE = "RTREF_GRADER_ISOLATION"
"""Set to ``process`` to keep the student's code under the grader's own user even as root."""


def strong_isolation() -> bool:
    """True where the grader can run the student's code as a user of its own (it is root)."""
    return os.geteuid() == 0 and os.environ.get(ISOLATION_VARIABLE, "user") != "process"


def student_user() -> pwd.struct_passwd:
    """The student's user, created if it is missing (the grader is root here)."""
    try:
        return pwd.getpwnam(STUDENT_USER)
    except KeyError:
        pass
    useradd = shutil.which("useradd") or "/usr/sbin/useradd"
    for attempt in range(5):  # two graders at once: one of them finds /etc/passwd locked
        done = subprocess.run([useradd, "--system", "--no-create-home", "--shell", "/usr/sbin/nologin", STUDENT_USER],
                              capture_output=True, text=True)
        try:
            return pwd.getpwnam(STUDENT_USER)
        except KeyError:
            time.sleep(0.2 * (attempt + 1))
    try:
        return pwd.getpwnam(STUDENT_USER)
    except KeyError:
        raise RuntimeError(f"the grader runs as root but cannot create the user {STUDENT_USER} that the student's "
                           f"code runs as ({done.stderr.strip() or 'no useradd'}); create it, or run as another "
                           "user") from None


def reachable_by_others(path: Path) -> bool:
    path = Path(path).resolve()
    if not path.exists() or not os.stat(path).st_mode & 0o001:
        return False
    return all(os.stat(p).st_mode & 0o001 for p in path.parents)


def student_python() -> str:
    """An interpreter of this Python version that the student's user may run."""
    version = f"python{sys.version_info.major}.{sys.version_info.minor}"
    candidates = [sys.executable, getattr(sys, "_base_executable", sys.executable),
                  f"/usr/bin/{version}", f"/usr/local/bin/{version}", shutil.which(version) or ""]
    for c in candidates:
        if c and reachable_by_others(Path(c)):
            return str(Path(c).resolve())
    raise RuntimeError(f"no {version} that the user {STUDENT_USER} may run (the grader's is {sys.executable})")


def set_subreaper() -> None:
    """Orphans of the processes this one starts come to it, where they are found and killed."""
    try:
        ctypes.CDLL(None, use_errno=True).prctl(36, 1, 0, 0, 0)  # PR_SET_CHILD_SUBREAPER
    except (OSError, AttributeError):
        pass


def _processes() -> list[tuple[int, int, int]]:
    """``(pid, parent pid, uid)`` of every process."""
    out = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/status") as f:
                fields = dict(line.split(":", 1) for line in f if ":" in line)
            out.append((int(entry), int(fields["PPid"]), int(fields["Uid"].split()[0])))
        except (OSError, KeyError, ValueError):
            continue
    return out


def descendants() -> set[int]:
    """The processes started from this one, and their orphans (which come back to it, their subreaper)."""
    me = os.getpid()
    children: dict = {}
    for pid, ppid, _uid in _processes():
        children.setdefault(ppid, []).append(pid)
    mine, todo = set(), list(children.get(me, []))
    while todo:
        pid = todo.pop()
        if pid not in mine:
            mine.add(pid)
            todo += children.get(pid, [])
    return mine


def kill_descendants(keep=frozenset()) -> int:
    """Kill every process started from this one (but those in ``keep``); how many there were."""
    found = 0
    for _ in range(5):  # a process may start another while its siblings are killed
        targets = descendants() - set(keep)
        if not targets:
            break
        found += _kill(targets)
        for pid in targets:  # only those: a child of someone else's waits for its own
            try:
                os.waitpid(pid, os.WNOHANG)
            except ChildProcessError:
                pass
    return found


def kill_student_user() -> None:
    """Kill every process of the student's user (where the grader is root; elsewhere nothing).

    Only for a machine that grades one submission at a time (Gradescope's container): elsewhere
    the user's processes may be another grading's.
    """
    if not strong_isolation():
        return
    try:
        uid = pwd.getpwnam(STUDENT_USER).pw_uid
    except KeyError:
        return
    for _ in range(5):
        pids = [pid for pid, _, u in _processes() if u == uid]
        if not pids:
            return
        _kill(pids)


def _kill(pids) -> int:
    """SIGKILL each of ``pids``; how many were still there. Then a moment for them to die."""
    killed = 0
    for pid in pids:
        try:
            os.kill(pid, signal.SIGKILL)
            killed += 1
        except (ProcessLookupError, PermissionError):
            pass
    time.sleep(0.02)
    return killed


def hide_answer_keys() -> None:
    """Make the solutions of the templates readable by root alone (the grader is root)."""
    from rtref.homework.scaffold import TEMPLATES

    for folder in TEMPLATES.glob("*/solution"):
        try:
            os.chmod(folder, 0o700)
        except OSError:
            pass


def hide_rtref() -> None:
    """Make the installed rtref reachable by its owner alone (Gradescope's container, as root).

    Its graded functions are the answers, and another program (``cat``) that the student's
    code starts reads whatever the student's user may read, past the answerer's audit hook:
    only the file permissions keep it out. Removing the group's and others' rights from the
    package's folder is enough (nothing inside can be reached without passing through it).
    """
    import rtref

    folder = Path(rtref.__file__).resolve().parent
    try:
        os.chmod(folder, folder.stat().st_mode & ~0o077)
    except OSError:
        pass
