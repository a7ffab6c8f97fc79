"""The student's side of the grader: a process that imports the student's module and answers calls.

The trusted grader (:mod:`rtref.homework.remote`) starts it as ``python -I -S -c SOURCE``, the
source of this file (which imports only the standard library and NumPy, never rtref), as the
student's own unprivileged user where the grader is root. It knows nothing of the checks: it
imports the module, says which functions it has, and then answers one call at a time::

    grader -> {"call": "refract", "args": [...], "kwargs": {...}}  (and the arrays)
    answer <- {"return": ...} or {"raised": "ValueError", "message": ..., "where": "optics.py, line 9"}

A call of a function argument (``adaptive_sample``'s ``trace``) is asked back of the grader
(``{"callback": k, "args": ...}``) and waits for its answer. Arrays travel as ``.npy`` bytes
(``np.save``; the grader loads them with ``allow_pickle=False``). Whatever this process sends,
the grader believes only "this call returned these arrays", within size caps and a deadline.
"""

import json
import os
import struct
import sys
import traceback


def read_exact(fd, n):
    out = b""
    while len(out) < n:
        chunk = os.read(fd, n - len(out))
        if not chunk:
            os._exit(0)  # the grader has gone
        out += chunk
    return out


def read_message(fd, np):
    (size,) = struct.unpack("<I", read_exact(fd, 4))
    header = json.loads(read_exact(fd, size))
    arrays = []
    for _ in range(header.pop("n_arrays", 0)):
        (length,) = struct.unpack("<Q", read_exact(fd, 8))
        import io

        arrays.append(np.load(io.BytesIO(read_exact(fd, length)), allow_pickle=False))
    return header, arrays


def write_message(fd, header, arrays, np):
    import io

    blobs = []
    for a in arrays:
        buf = io.BytesIO()
        np.save(buf, a, allow_pickle=False)
        blobs.append(buf.getvalue())
    text = json.dumps(dict(header, n_arrays=len(blobs))).encode()
    data = struct.pack("<I", len(text)) + text + b"".join(struct.pack("<Q", len(b)) + b for b in blobs)
    while data:
        data = data[os.write(fd, data):]


def encode(value, arrays, np):
    """A JSON tree of ``value``, its arrays appended to ``arrays``."""
    if value is None or isinstance(value, (bool, str)):
        return {"v": value}
    if isinstance(value, int):
        return {"i": value}
    if isinstance(value, float):
        return {"f": repr(value)}
    if isinstance(value, np.ndarray):
        if value.dtype.hasobject:
            raise TypeError("an array of Python objects")
        arrays.append(value)
        return {"a": len(arrays) - 1}
    if isinstance(value, np.generic):
        arrays.append(np.asarray(value))
        return {"g": len(arrays) - 1}
    if isinstance(value, (tuple, list)):
        return {"t" if isinstance(value, tuple) else "l": [encode(v, arrays, np) for v in value]}
    if isinstance(value, np.random.Generator):
        return {"rng": value.bit_generator.state}
    raise TypeError(f"a {type(value).__name__}, not an array")


def decode(tree, arrays, np, callback):
    if "v" in tree:
        return tree["v"]
    if "i" in tree:
        return int(tree["i"])
    if "f" in tree:
        return float(tree["f"])
    if "a" in tree:
        return arrays[tree["a"]]
    if "g" in tree:
        return arrays[tree["g"]][()]
    if "t" in tree:
        return tuple(decode(v, arrays, np, callback) for v in tree["t"])
    if "l" in tree:
        return [decode(v, arrays, np, callback) for v in tree["l"]]
    if "dt" in tree:
        return np.dtype(tree["dt"]).type
    if "rng" in tree:
        bits = getattr(np.random, tree["rng"]["bit_generator"])()
        bits.state = tree["rng"]
        return np.random.Generator(bits)
    if "cb" in tree:
        return callback(tree["cb"])
    raise ValueError(f"cannot decode {sorted(tree)}")


def where(exc, path):
    frames = traceback.extract_tb(exc.__traceback__)
    if isinstance(exc, SyntaxError) and exc.lineno:
        return f"{os.path.basename(exc.filename or '?')}, line {exc.lineno}"
    mine = [f for f in frames if os.path.realpath(f.filename) == os.path.realpath(path)]
    frames = mine or frames
    return f"{os.path.basename(frames[-1].filename)}, line {frames[-1].lineno}" if frames else ""


def raised(exc, path):
    kind = ("NotImplementedError" if isinstance(exc, NotImplementedError)
            else "MemoryError" if isinstance(exc, MemoryError) else "")
    return {"raised": type(exc).__name__, "message": str(exc)[:2000], "where": where(exc, path), "kind": kind}


def apply_limits(limits):
    import resource

    cpu = max(1, int(limits["cpu"] + 0.999))
    for kind, value in ((resource.RLIMIT_CPU, cpu), (resource.RLIMIT_AS, limits["memory"]),
                        (resource.RLIMIT_NOFILE, limits["open_files"]), (resource.RLIMIT_FSIZE, limits["output"]),
                        (resource.RLIMIT_NPROC, limits.get("processes", 0)), (resource.RLIMIT_CORE, 0)):
        if not value:
            continue
        soft, hard = resource.getrlimit(kind)
        value = value if hard == resource.RLIM_INFINITY else min(value, hard)
        try:
            resource.setrlimit(kind, (value, limits["cpu_total"] if kind == resource.RLIMIT_CPU else value))
        except (ValueError, OSError):
            pass


PATH_EVENTS = {"open", "os.remove", "os.rename", "os.rmdir", "os.truncate", "os.chmod", "os.chown", "os.utime",
               "os.mkdir", "os.listdir", "os.scandir", "shutil.rmtree", "os.symlink", "os.link"}


def deny_hook(denied, allowed_modules):
    """An audit hook (it cannot be removed) that refuses to open the grader's files and import rtref."""
    denied = tuple(os.path.realpath(d) for d in denied)

    def refuse(path):
        if isinstance(path, (str, bytes, os.PathLike)):
            real = os.path.realpath(os.fsdecode(path))
            if any(real == d or real.startswith(d + os.sep) for d in denied):
                raise PermissionError(f"the grader's files are not the student's to read or change: {path}")

    def hook(event, args):
        if event in PATH_EVENTS and args:
            refuse(args[0])
            if event == "os.rename":
                refuse(args[1])
        elif event == "import" and args and isinstance(args[0], str):
            name = args[0]
            if (name == "rtref" or name.startswith("rtref.")) and not allowed_modules:
                raise ImportError("rtref is not available to the graded code: write the formula yourself")

    return hook


def main():
    requests, replies = os.dup(0), os.dup(1)
    nothing = os.open(os.devnull, os.O_RDONLY)
    os.dup2(nothing, 0)
    os.dup2(2, 1)  # the student's print goes to stderr
    config = json.loads(sys.argv[1])
    os.umask(0o077)
    sys.path[:0] = config["paths"]
    apply_limits(config["limits"])
    sys.addaudithook(deny_hook(config["denied"], config["allow_rtref"]))
    import warnings

    warnings.simplefilter("ignore")
    import numpy as np

    np.seterr(all="ignore")
    path = config["module"]
    sys.path.insert(0, os.path.dirname(path))
    import importlib.util

    try:
        spec = importlib.util.spec_from_file_location(config["name"], path)
        module = importlib.util.module_from_spec(spec)
        sys.modules[config["name"]] = module
        spec.loader.exec_module(module)
    except BaseException as exc:  # noqa: B036 - everything the import does is the student's
        write_message(replies, dict(raised(exc, path), event="import"), [], np)
        return
    functions = {}
    for name in config["functions"]:
        func = getattr(module, name, None)
        if callable(func):
            functions[name] = func
    write_message(replies, {"event": "import", "functions": {n: signature(f) for n, f in functions.items()}}, [], np)
    while True:
        request, arrays = read_message(requests, np)
        if request.get("control") == "cpu":  # a new check: its CPU time counts from now
            set_cpu(request["seconds"])
            write_message(replies, {"ok": True}, [], np)
            continue
        answer(request, arrays, functions, path, requests, replies, np)


def set_cpu(seconds):
    """Move the soft CPU limit to the CPU time used so far plus ``seconds`` (under the hard one)."""
    import resource

    used = resource.getrusage(resource.RUSAGE_SELF)
    soft, hard = resource.getrlimit(resource.RLIMIT_CPU)
    want = int(used.ru_utime + used.ru_stime + seconds + 0.999)
    try:
        resource.setrlimit(resource.RLIMIT_CPU, (want if hard == resource.RLIM_INFINITY else min(want, hard), hard))
    except (ValueError, OSError):
        pass


def signature(func):
    """The parameters of ``func`` as ``[name, kind, has a default]`` (None if it has no signature)."""
    import inspect

    try:
        return [[p.name, int(p.kind), p.default is not p.empty] for p in inspect.signature(func).parameters.values()]
    except (TypeError, ValueError):
        return None


def answer(request, arrays, functions, path, requests, replies, np):
    def callback(k):
        def ask(*args, **kwargs):
            out = []
            tree = {"args": encode(tuple(args), out, np),
                    "kwargs": {key: encode(v, out, np) for key, v in kwargs.items()}}
            write_message(replies, dict(tree, callback=k), out, np)
            reply, got = read_message(requests, np)
            if "raised" in reply:
                raise RuntimeError(reply.get("message", "the grader's function failed"))
            return decode(reply["return"], got, np, callback)

        return ask

    try:
        args = decode(request["args"], arrays, np, callback)
        kwargs = {k: decode(v, arrays, np, callback) for k, v in request.get("kwargs", {}).items()}
        result = functions[request["call"]](*args, **kwargs)
        out = []
        tree = encode(result, out, np)
    except BaseException as exc:  # noqa: B036 - a result of the student's code, reported as it is
        if isinstance(exc, TypeError) and str(exc).endswith("not an array"):
            write_message(replies, {"raised": "TypeError", "kind": "", "where": "",
                                    "message": f"returned {exc}"}, [], np)
            return
        write_message(replies, raised(exc, path), [], np)
        return
    write_message(replies, {"return": tree}, out, np)


if __name__ == "__main__":
    main()
