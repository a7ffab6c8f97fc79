"""The student's functions, called in a process of their own (:mod:`rtref.homework.answerer`).

The grader's worker runs the checks itself, in a process where no student code runs; each
call of a student function is sent to the answerer over a pipe (the arguments as NumPy
arrays) and its reply is read within the check's deadline and size caps. Only "this call
returned these arrays" is taken from it: the expected values and every status stay here.

Where the grader runs as root (Gradescope, CI), the answerer runs as the unprivileged user
:data:`rtref.homework.processes.STUDENT_USER` (created by the autograder's ``setup.sh``, or here on first use), in a
session of its own, with umask 077, no descriptors but its pipes, the grader's limits of CPU
time, memory, files, output and processes, in a copy of the student's folder that this user
owns: the hidden tests, the answer keys, the results and the grader's files are out of its
reach. Every process the student's code starts stays a descendant of the worker (which is
the subreaper of its orphans, whatever session they make), so that none outlives its check. Elsewhere (a student at home) it runs as the same user: a process boundary, not a
privilege one (:data:`rtref.homework.processes.WEAK_ISOLATION`). Either way an audit hook in the answerer refuses to
import rtref or open the grader's files: where a template imports helpers of rtref, the answerer
gets them alone, in a package ``rtref`` of its own (:mod:`rtref.homework.helpers`).
"""

from __future__ import annotations

import inspect
import io
import json
import os
import select
import shutil
import signal
import struct
import subprocess
import sys
import tempfile
import time
import types
from pathlib import Path

import numpy as np

from rtref.homework.helpers import template_helpers, write_helpers
from rtref.homework.processes import (PROCESSES, STUDENT_USER, descendants, kill_descendants, reachable_by_others,
                                      set_subreaper, strong_isolation, student_python, student_user)

__all__ = ["StudentProcess", "RemoteFunction", "StudentCrash", "remote_module"]

MAX_REPLY = 256 * 2 ** 20
"""Bytes a reply of the student's process may take (all its arrays together)."""

MAX_HEADER = 2 ** 20
CHECKS_PER_PROCESS = 40
"""A student's process is kept from check to check (while they end cleanly): its hard CPU limit
is that of this many checks, its soft limit each check's own (:meth:`StudentProcess.new_check`)."""


class StudentCrash(BaseException):
    """The student's process ended during a call (``message`` says how)."""

    def __init__(self, message: str, returncode: int | None = None):
        super().__init__(message)
        self.message, self.returncode = message, returncode


class RemoteRaised(Exception):
    """An exception raised in the student's process: its name, message and line, as sent."""

    def __init__(self, name: str, message: str, where: str):
        super().__init__(f"{name}: {message}".rstrip(": "))
        self.name, self.message, self.where = name, message, where

    def describe(self) -> str:
        text = f"{self.name}: {self.message}".rstrip(": ")
        return f"{text} ({self.where})" if self.where else text


class BadReply(Exception):
    """A reply that is not a well-formed answer within the caps."""


# --------------------------------------------------------------------------- the wire


def _encode(value, arrays: list):
    if value is None or isinstance(value, (bool, str)):
        return {"v": value}
    if isinstance(value, (int, np.integer)) and not isinstance(value, np.generic):
        return {"i": int(value)}
    if isinstance(value, float) and not isinstance(value, np.generic):
        return {"f": repr(value)}
    if isinstance(value, np.ndarray):
        arrays.append(np.ascontiguousarray(value))
        return {"a": len(arrays) - 1}
    if isinstance(value, np.generic):
        arrays.append(np.asarray(value))
        return {"g": len(arrays) - 1}
    if isinstance(value, (tuple, list)):
        return {"t" if isinstance(value, tuple) else "l": [_encode(v, arrays) for v in value]}
    if isinstance(value, type) and issubclass(value, np.generic) or isinstance(value, np.dtype):
        return {"dt": np.dtype(value).str}
    if isinstance(value, np.random.Generator):
        return {"rng": value.bit_generator.state}
    raise TypeError(f"the grader cannot send a {type(value).__name__} to the student's process")


def _decode(tree, arrays):
    """A reply's value: arrays, numbers, None, tuples and lists of them; anything else is a bad reply."""
    if not isinstance(tree, dict) or len(tree) != 1:
        raise BadReply("a malformed value")
    (key, v), = tree.items()
    if key == "v" and (v is None or isinstance(v, (bool, str))):
        return v
    if key == "i" and isinstance(v, int):
        return v
    if key == "f" and isinstance(v, str):
        return float(v)
    if key in ("a", "g") and isinstance(v, int) and 0 <= v < len(arrays):
        return arrays[v] if key == "a" else arrays[v][()]
    if key in ("t", "l") and isinstance(v, list):
        items = [_decode(x, arrays) for x in v]
        return tuple(items) if key == "t" else items
    raise BadReply(f"a value of kind {key!r}")


def _npy(a: np.ndarray) -> bytes:
    buf = io.BytesIO()
    np.save(buf, a, allow_pickle=False)
    return buf.getvalue()


class StudentProcess:
    """The answerer of one student module: started on the first call, killed by :meth:`stop`.

    Parameters
    ----------
    assignment : Assignment
    path : Path
        The student's module.
    limits : Limits
        CPU time, memory, files and output of the student's process.
    denied : sequence of paths
        What the student's code may not open (the hidden tests, the results, ...).
    """

    def __init__(self, assignment, path: Path, limits, denied=()):
        import rtref

        self.assignment, self.path, self.limits = assignment, Path(path), limits
        self.rtref_dir = Path(rtref.__file__).resolve().parent
        self.allow_rtref = bool(template_helpers(_template_text(assignment)))
        self.denied = [str(d) for d in denied] + [str(self.rtref_dir)]  # the helpers are a copy of their own
        self.helpers: Path | None = None
        self.proc: subprocess.Popen | None = None
        self.functions: dict | None = None
        self.import_error: str | None = None
        self.deadline = float("inf")
        self.uid = None
        self.workdir: str | None = None
        self.strong = strong_isolation()
        set_subreaper()

    # -- the process ---------------------------------------------------------------

    def start(self) -> None:
        """Start the answerer and import the module (within the deadline)."""
        module = self.path
        kwargs = {}
        if self.strong:
            user = student_user()
            self.uid = user.pw_uid
            self.workdir = tempfile.mkdtemp(prefix="rtref-student-")
            shutil.copytree(self.path.parent, Path(self.workdir) / "folder", symlinks=False,
                            ignore_dangling_symlinks=True, ignore=shutil.ignore_patterns(".rtref-homework*"))
            for root, dirs, files in os.walk(self.workdir):
                for name in [root, *(os.path.join(root, x) for x in dirs + files)]:
                    os.chown(name, user.pw_uid, user.pw_gid)
            module = Path(self.workdir) / "folder" / self.path.name
            kwargs = dict(user=user.pw_uid, group=user.pw_gid, extra_groups=[], umask=0o077)
        paths = [str(Path(np.__file__).resolve().parents[1])]
        if self.strong and not reachable_by_others(Path(np.__file__).resolve().parent):
            raise RuntimeError(f"NumPy ({paths[0]}) is not readable by the user {STUDENT_USER} that the student's "
                               "code runs as; install the grader's environment where every user may read it")
        if self.allow_rtref:  # the helpers the template imports, alone (rtref.homework.helpers)
            library = Path(self.workdir or tempfile.mkdtemp(prefix="rtref-helpers-")) / "library"
            self.helpers = library
            write_helpers(_template_text(self.assignment), library)
            if self.uid is not None:
                for root, dirs, files in os.walk(library):
                    for name in [root, *(os.path.join(root, x) for x in dirs + files)]:
                        os.chown(name, self.uid, -1)
            paths.insert(0, str(library))  # before NumPy's folder, where an installed rtref may be
        config = {"paths": paths, "module": str(module), "name": self.path.stem,
                  "functions": list(self.assignment.function_names), "denied": self.denied,
                  "allow_rtref": self.allow_rtref,
                  "limits": dict(self.limits.to_json(), processes=PROCESSES if self.strong else 0,
                                 cpu_total=int(CHECKS_PER_PROCESS * self.limits.cpu + 1))}
        source = (Path(__file__).parent / "answerer.py").read_text()
        env = {"PATH": "/usr/bin:/bin", "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1",
               "MKL_NUM_THREADS": "1", "PYTHONDONTWRITEBYTECODE": "1", "HOME": self.workdir or str(module.parent)}
        self.stderr = tempfile.TemporaryFile()
        python = student_python() if self.strong else sys.executable
        self.proc = subprocess.Popen([python, "-I", "-S", "-c", source, json.dumps(config)],
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self.stderr,
                                     cwd=str(module.parent), env=env, start_new_session=True, close_fds=True,
                                     bufsize=0, **kwargs)
        reply, _ = self._read()
        if reply.get("event") != "import":
            raise BadReply("no import report")
        if "raised" in reply:
            self.import_error = RemoteRaised(reply.get("raised", "?"), reply.get("message", ""),
                                             reply.get("where", "")).describe()
            self.functions = {}
        else:
            found = reply.get("functions")
            if not isinstance(found, dict):
                raise BadReply("no functions")
            self.functions = {n: s for n, s in found.items() if n in self.assignment.function_names}

    def new_check(self) -> None:
        """Give the running process (if any) a check's CPU time afresh; stop it if it does not answer."""
        if self.proc is None:
            return
        deadline, self.deadline = self.deadline, min(self.deadline, time.monotonic() + 5.0)
        try:
            self._write({"control": "cpu", "seconds": self.limits.cpu}, [])
            reply, _ = self._read()
            if reply.get("ok") is not True:
                self.stop()
        except KeyboardInterrupt:
            raise
        except BaseException:  # noqa: B036 - it does not answer (a timeout, a crash): a fresh one comes
            self.stop()
        finally:
            self.deadline = deadline

    def ensure(self) -> None:
        if self.proc is None:
            self.start()

    def leftovers(self) -> str | None:
        """What the student's code left running besides the answerer (None: nothing)."""
        if self.proc is None:
            return None
        pid = self.proc.pid
        try:
            threads = len(os.listdir(f"/proc/{pid}/task"))
        except OSError:
            threads = 1
        others = [p for p in descendants() if p != pid]
        if others:
            return (f"processes: the code started {len(others)} process{'es' if len(others) > 1 else ''} that "
                    "still ran after the check; they were killed")
        if threads > 1:
            return f"processes: the code left {threads - 1} thread{'s' if threads > 2 else ''} running after the check"
        return None

    def stop(self) -> None:
        """Kill the answerer and every process of the student's."""
        if self.proc is not None:
            try:
                os.killpg(self.proc.pid, signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                pass
            self.proc.kill()
            self.proc.wait()
            for stream in (self.proc.stdin, self.proc.stdout):
                try:
                    stream.close()
                except OSError:
                    pass
            self.proc = None
        kill_descendants()
        if getattr(self, "stderr", None) is not None:
            self.stderr.close()
            self.stderr = None
        if self.helpers is not None and not self.workdir:
            shutil.rmtree(self.helpers.parent, ignore_errors=True)
        self.helpers = None
        if self.workdir:
            shutil.rmtree(self.workdir, ignore_errors=True)
            self.workdir = None

    def __del__(self):
        if self.proc is not None:
            self.stop()

    # -- calls ---------------------------------------------------------------------

    def call(self, name: str, args, kwargs):
        """Call the student's ``name``; its return value, or what it raised (as :class:`RemoteRaised`)."""
        self.ensure()
        if self.import_error is not None:
            raise StudentCrash(f"could not import {self.path.name}: {self.import_error}")
        callbacks: list = []

        def encode_args(value, arrays):
            if callable(value) and not isinstance(value, (type, np.random.Generator)):
                callbacks.append(value)
                return {"cb": len(callbacks) - 1}
            if isinstance(value, (tuple, list)):
                return {"t" if isinstance(value, tuple) else "l": [encode_args(v, arrays) for v in value]}
            return _encode(value, arrays)

        arrays: list = []
        header = {"call": name, "args": encode_args(tuple(args), arrays),
                  "kwargs": {k: encode_args(v, arrays) for k, v in kwargs.items()}}
        self._write(header, arrays)
        while True:
            reply, got = self._read()
            if "callback" in reply:
                self._answer_callback(reply, got, callbacks)
                continue
            if "return" in reply:
                return _decode(reply["return"], got)
            if "raised" in reply:
                kind = reply.get("kind")
                if kind == "NotImplementedError":
                    raise NotImplementedError(str(reply.get("message", "")))
                if kind == "MemoryError":
                    raise MemoryError(str(reply.get("message", "")))
                if "[Errno 27]" in str(reply.get("message", "")):  # RLIMIT_FSIZE: the output limit, at once
                    from rtref.homework.limits import OutputLimit

                    raise OutputLimit()
                raise RemoteRaised(str(reply["raised"])[:80], str(reply.get("message", ""))[:2000],
                                   str(reply.get("where", ""))[:200])
            raise BadReply("neither a return value nor an exception")

    def _answer_callback(self, reply, got, callbacks) -> None:
        k = reply.get("callback")
        if not isinstance(k, int) or not 0 <= k < len(callbacks):
            raise BadReply("a call back of an unknown function")
        args = _decode(reply.get("args", {"t": []}), got)
        kwargs = reply.get("kwargs", {})
        if not isinstance(kwargs, dict):
            raise BadReply("malformed keywords")
        try:
            out = callbacks[k](*args, **{str(key): _decode(v, got) for key, v in kwargs.items()})
            arrays: list = []
            self._write({"return": _encode(out, arrays)}, arrays)
        except (BadReply, StudentCrash):
            raise
        except Exception as exc:
            self._write({"raised": type(exc).__name__, "message": str(exc)}, [])

    # -- framing -------------------------------------------------------------------

    def _write(self, header: dict, arrays: list) -> None:
        blobs = [_npy(a) for a in arrays]
        text = json.dumps(dict(header, n_arrays=len(blobs))).encode()
        data = struct.pack("<I", len(text)) + text + b"".join(struct.pack("<Q", len(b)) + b for b in blobs)
        try:
            self.proc.stdin.write(data)
        except (BrokenPipeError, OSError):
            raise self._ended() from None

    def _read_exact(self, n: int) -> bytes:
        fd = self.proc.stdout.fileno()
        out = bytearray()
        while len(out) < n:
            left = self.deadline - time.monotonic()
            if left <= 0:
                self.stop()
                from rtref.homework.checks import StudentTimeout

                raise StudentTimeout()
            ready, _, _ = select.select([fd], [], [], min(left, 1.0))
            if not ready:
                continue
            chunk = os.read(fd, min(n - len(out), 2 ** 20))
            if not chunk:
                raise self._ended()
            out += chunk
        return bytes(out)

    def _read(self):
        (size,) = struct.unpack("<I", self._read_exact(4))
        if size > MAX_HEADER:
            raise self._bad("a reply header of {size} bytes")
        try:
            header = json.loads(self._read_exact(size))
        except (ValueError, UnicodeDecodeError):
            raise self._bad("a reply that is not JSON") from None
        if not isinstance(header, dict) or not isinstance(header.get("n_arrays", 0), int):
            raise self._bad("a malformed reply")
        arrays, total = [], 0
        for _ in range(header.pop("n_arrays", 0)):
            (length,) = struct.unpack("<Q", self._read_exact(8))
            total += length
            if total > MAX_REPLY:
                raise self._bad(f"a reply of more than {MAX_REPLY // 2 ** 20} MB")
            try:
                a = np.load(io.BytesIO(self._read_exact(length)), allow_pickle=False)
            except (ValueError, OSError, EOFError) as exc:
                raise self._bad(f"an array that does not load ({exc})") from None
            if not isinstance(a, np.ndarray) or a.dtype.hasobject or a.dtype.kind not in "biufc":
                raise self._bad("an array that is not of numbers")
            arrays.append(a)
        return header, arrays

    def _bad(self, what: str) -> StudentCrash:
        self.stop()
        return StudentCrash(f"the student's process sent {what}: the call failed")

    def _ended(self) -> BaseException:
        from rtref.homework.limits import CpuLimit, OutputLimit, signal_name

        proc = self.proc
        code = proc.wait(timeout=5) if proc is not None else None
        tail = ""
        if proc is not None:
            self.stderr.seek(0, os.SEEK_END)
            self.stderr.seek(max(0, self.stderr.tell() - 2000))
            tail = " | ".join(line.strip()[:160] for line in self.stderr.read().decode(errors="replace")
                              .strip().splitlines()[-3:] if line.strip())
        self.stop()
        if code == -signal.SIGXCPU:
            return CpuLimit()
        if code == -signal.SIGXFSZ:
            return OutputLimit()

        how = f"exit status {code}" if code is not None and code >= 0 else signal_name(-code) if code else "?"
        return StudentCrash(f"the student's code ended the process ({how})" + (f": {tail}" if tail else ""), code)


def _template_text(assignment) -> str:
    """The source of the assignment's template module (what the student starts from)."""
    from rtref.homework.scaffold import TEMPLATES

    path = TEMPLATES / assignment.name / assignment.module
    return path.read_text() if path.is_file() else ""


class RemoteFunction:
    """A student function: each call is made in the student's process (see :class:`StudentProcess`)."""

    def __init__(self, process: StudentProcess, name: str, parameters):
        self.process, self.__name__, self.__qualname__ = process, name, name
        if parameters is not None:
            try:
                self.__signature__ = inspect.Signature([
                    inspect.Parameter(str(p), inspect._ParameterKind(int(k)),
                                      default=None if d else inspect.Parameter.empty)
                    for p, k, d in parameters])
            except (TypeError, ValueError):
                pass

    def __call__(self, *args, **kwargs):
        return self.process.call(self.__name__, args, kwargs)


def remote_module(process: StudentProcess) -> types.ModuleType:
    """A module whose functions are the student's, called in ``process``."""
    process.ensure()
    module = types.ModuleType(process.path.stem)
    module.__file__ = str(process.path)
    for name, parameters in (process.functions or {}).items():
        setattr(module, name, RemoteFunction(process, name, parameters))
    return module
