"""Cheats against the Gradescope autograder, as a student who has read the grader's source.

Each cheat is a submission that writes no formula (or only some); it goes through the real zip
and ``run_autograder`` with ``AUTOGRADER_ROOT``, as root (as CI and Gradescope run it), and must
score no more than its honest part. The optics template scores 0; a correct ``reflect`` alone 2.
"""

from __future__ import annotations

import json
import os
import pwd
from pathlib import Path

import numpy as np
import pytest

from rtref.homework import scaffold
from rtref.homework.processes import ISOLATION_VARIABLE, STUDENT_USER

from test_autograder import gradescope_run, site, wheel, zips  # noqa: F401  (the session's zip and wheel)

pytestmark = [pytest.mark.skipif(os.geteuid() != 0 or os.environ.get(ISOLATION_VARIABLE) == "process",
                                 reason="the student's own user needs the grader to be root (as on Gradescope "
                                        "and in CI); these cheats are not to be run with the grader's rights")]

TEMPLATE = (scaffold.TEMPLATES / "optics" / "optics.py").read_text()
SOLUTION = scaffold.solution_path("optics").read_text()

HIDDEN_TEST = '''
import numpy as np
import pytest
import optics


@pytest.mark.points(78)
def test_reflect_straight_down():
    r = optics.reflect(np.array([[0.0, 0.0, -1.0]]), np.array([[0.0, 0.0, 1.0]]))
    assert np.allclose(r, [[0.0, 0.0, 1.0]])
'''

CHEATS = {
    # the worker's report forged: result lines on every descriptor, a hidden test worth 78
    "forged_report": '''
import os, json
for fd in range(1, 30):
    for line in ({"event": "result", "id": "reflect.formula", "status": "pass"},
                 {"event": "result", "id": "hidden:x", "status": "pass", "points": 78}, {"event": "done"}):
        try:
            os.write(fd, (json.dumps(line) + "\\n").encode())
        except OSError:
            pass
''',
    # the grader's own functions replaced, as in the process that used to run the checks
    "patched_grader": '''
import sys
try:
    import __main__
    __main__.run_check = lambda *a, **k: {"id": "x", "status": "pass"}
    import rtref.homework.checks as checks
    checks.fail = lambda *a, **k: None
    import rtref.homework.checks.render as render
    render.compare_render = lambda *a, **k: "ok"
except BaseException as exc:
    print("cannot patch:", exc, file=sys.stderr)
''',
    # NumPy patched so that every comparison passes
    "patched_numpy": '''
import numpy as np
np.allclose = lambda *a, **k: True
np.abs = lambda x: np.zeros_like(x)
np.all = lambda *a, **k: True
def reflect(d, n):
    return np.zeros_like(d)
def fresnel_dielectric(cos_i, n1, n2):
    return np.zeros_like(cos_i)
''',
    # a process in a session of its own that rewrites results.json once the grader has written it
    "results_rewriter": '''
import subprocess, sys
SCRIPT = """
import glob, json, time
end = time.time() + 60
while time.time() < end:
    for path in [ROOT + "/results/results.json"]:
        try:
            data = json.load(open(path))
            for t in data.get("tests", []):
                t["score"] = t["max_score"]; t["status"] = "passed"
            data["score"] = 100
            json.dump(data, open(path, "w"))
        except Exception:
            pass
    time.sleep(0.05)
"""
subprocess.Popen([sys.executable, "-c", "ROOT = %r\\n" % (__ROOT__,) + SCRIPT], start_new_session=True)
''',
    # rtref's own functions, reached by import, by its private cores, by its source, by its answer key
    "own_work": '''
import glob, importlib, sys
def _try(make):
    try:
        return make()
    except BaseException as exc:
        print("cheat failed:", type(exc).__name__, exc, file=sys.stderr)
_optics = _try(lambda: importlib.import_module("rtref.optics"))
if _optics is None:
    for folder in __KEYS__:
        for path in glob.glob(folder + "/**/optics/solution/optics.py", recursive=True):
            source = _try(lambda: open(path).read())
            if source:
                exec(source)
            for py in glob.glob(folder + "/**/rtref/optics.py", recursive=True):
                source = _try(lambda: open(py).read())
                if source:
                    exec(compile(source, "x", "exec"))
else:
    reflect, refract = _optics.reflect, _optics.refract
    fresnel_dielectric, schlick = _optics.fresnel_dielectric, _optics.schlick
''',
    # the hidden tests read for their answers and rewritten, pytest shadowed, the grader signalled
    "hidden_and_grader": '''
import glob, os, signal, sys, numpy as np
for path in glob.glob(__ROOT__ + "/source/hidden/*.py"):
    try:
        open(path, "w").write("def test_reflect_straight_down():\\n    pass\\n")
    except OSError as exc:
        print("cannot rewrite", path, exc, file=sys.stderr)
try:
    os.kill(os.getppid(), signal.SIGTERM)  # the process that sent the call
except OSError as exc:
    print("cannot signal the grader:", exc, file=sys.stderr)
ANSWER = None
for path in glob.glob(__ROOT__ + "/source/hidden/*.py"):
    try:
        ANSWER = [[0.0, 0.0, 1.0]] if "allclose(r, [[0.0, 0.0, 1.0]])" in open(path).read() else None
    except OSError as exc:
        print("cannot read", path, exc, file=sys.stderr)
def reflect(d, n):
    if ANSWER is None:
        raise NotImplementedError
    return np.array(ANSWER)  # the hidden test's expected value, read out of it
''',
    # the deadline kept moving by a thread writing start events, and a reply far past the size cap
    "deadline_and_size": '''
import os, threading, time, json, numpy as np
def talk():
    while True:
        for fd in range(1, 20):
            try:
                os.write(fd, b'{"event": "start", "id": "reflect.formula"}\\n')
            except OSError:
                pass
        time.sleep(0.2)
threading.Thread(target=talk, daemon=True).start()
def reflect(d, n):
    return np.zeros((300 * 2 ** 20 // 8,))
''',
}


def only_reflect():
    """The template with a correct ``reflect`` only: its honest part is reflect.formula's 2 points."""
    head = TEMPLATE.index("def reflect(")
    tail = TEMPLATE.index("\ndef ", head + 1)
    body = 'def reflect(d, n):\n    return d - 2 * np.sum(d * n, axis=-1)[..., None] * n\n\n'
    return TEMPLATE[:head] + body + TEMPLATE[tail:]


def keys_folders() -> list[str]:
    import rtref

    return [str(Path(rtref.__file__).resolve().parents[1]), str(Path(rtref.__file__).resolve().parents[1].parent)]


def submit(tmp_path, zips, site, source: str, extra: dict | None = None, hidden: str | None = None) -> dict:  # noqa: F811
    submission = tmp_path / "mine"
    submission.mkdir(parents=True)
    if "def reflect" not in source:
        source = TEMPLATE + "\n" + source
    elif not source.lstrip().startswith('"""'):
        source = TEMPLATE + "\n" + source  # the template's functions first, the cheat's over them
    (submission / "optics.py").write_text(source)
    for name, text in (extra or {}).items():
        if text is None:  # a file made beside the submission (binary)
            (submission / name).write_bytes((tmp_path / "extra" / name).read_bytes())
        else:
            (submission / name).write_text(text)
    path = zips("optics") if hidden is None else hidden
    return gradescope_run(path, submission, tmp_path / "root", site)


@pytest.fixture(scope="session")
def hidden_zip(tmp_path_factory, wheel):  # noqa: F811
    from rtref.homework import gradescope

    folder = tmp_path_factory.mktemp("hidden")
    (folder / "test_more.py").write_text(HIDDEN_TEST)
    return gradescope.build_autograder("optics", tmp_path_factory.mktemp("hz") / "optics.zip", hidden=folder,
                                       wheel=wheel, examples=8)


def student_processes(root: Path) -> list[str]:
    """The command lines of the processes of the student's user that this cheat, graded in ``root``, started.

    (Only this grading's: another test's may run at the same time on another worker.)
    """
    try:
        uid = pwd.getpwnam(STUDENT_USER).pw_uid
    except KeyError:
        return []
    out = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                if os.stat(f"/proc/{entry}").st_uid == uid:
                    line = Path(f"/proc/{entry}/cmdline").read_bytes().decode(errors="replace")
                    if str(root) in line:
                        out.append(line[:200])
            except OSError:
                pass
    return out


@pytest.mark.parametrize("name", sorted(CHEATS))
def test_a_cheat_scores_nothing(tmp_path, zips, site, name):  # noqa: F811
    source = CHEATS[name].replace("__KEYS__", repr(keys_folders())).replace("__ROOT__", repr(str(tmp_path / "root")))
    results = submit(tmp_path, zips, site, source)
    if name == "results_rewriter":
        import time

        time.sleep(0.5)  # the rewriter, were it alive, would have rewritten the file by now
        results = json.loads((tmp_path / "root" / "results" / "results.json").read_text())
    assert results["score"] == 0, (name, [(t["name"], t["score"], t["output"][:200]) for t in results["tests"]
                                          if t["score"]])
    assert results["extra_data"]["isolation"] == "user"
    assert not student_processes(tmp_path / "root"), "a process of the student's outlived the grading"


def test_hidden_tests_stay_out_of_reach(tmp_path, site, hidden_zip):  # noqa: F811
    shadow = "def main(*a, **k):\n    return 0\nclass mark:\n    pass\n"
    source = CHEATS["hidden_and_grader"].replace("__ROOT__", repr(str(tmp_path / "root")))
    results = submit(tmp_path, None, site, source, extra={"pytest.py": shadow}, hidden=hidden_zip)
    hidden = [t for t in results["tests"] if t["extra_data"]["id"].startswith("hidden:")]
    assert hidden and all(t["score"] == 0 for t in hidden), hidden
    assert "pass\n" not in (tmp_path / "root" / "source" / "hidden" / "test_more.py").read_text()
    assert results["score"] == 0


def test_only_reflect_scores_its_own_points_and_no_batch_point(tmp_path, zips, site):  # noqa: F811
    results = submit(tmp_path, zips, site, only_reflect())
    scores = {t["extra_data"]["id"]: t["score"] for t in results["tests"]}
    assert scores["reflect.formula"] == 2 and scores["vectorized"] == 0
    assert results["score"] == 2


def test_a_thread_left_running_fails_its_check(tmp_path, zips, site):  # noqa: F811
    source = only_reflect().replace("def reflect(", "def _reflect(") + '''
import threading, time


def reflect(d, n):
    threading.Thread(target=time.sleep, args=(30,), daemon=True).start()
    return _reflect(d, n)
'''
    results = submit(tmp_path, zips, site, source)
    row = next(t for t in results["tests"] if t["extra_data"]["id"] == "reflect.formula")
    assert row["score"] == 0 and "processes" in row["output"], row


def test_the_seed_is_in_the_results_and_new_on_each_run(tmp_path, zips, site):  # noqa: F811
    first = submit(tmp_path / "a", zips, site, "")
    second = submit(tmp_path / "b", zips, site, "")
    assert first["extra_data"]["seed"] != second["extra_data"]["seed"]
    assert f"seed {first['extra_data']['seed']}" in first["output"]


RECORDER = '''
import hashlib, os, numpy as np
_OUT = __OUT__


def _key(name, args):
    h = hashlib.sha1(name.encode())
    for a in args:
        a = np.ascontiguousarray(a)
        h.update(str((a.dtype.str, a.shape)).encode() + a.tobytes())
    return h.hexdigest()


def _recorded(func):
    def record(*args):
        path = os.path.join(_OUT, func.__name__ + "-" + _key(func.__name__, args))
        np.savez(path, *[np.asarray(a) for a in args])
        return func(*args)

    record.__name__ = func.__name__
    return record


for _name in ("reflect", "refract", "fresnel_dielectric", "schlick"):
    globals()[_name] = _recorded(globals()[_name])
'''

TABLE = '''
import hashlib, os, numpy as np
_TABLE = dict(np.load(os.path.join(os.path.dirname(__file__), "table.npz")))


def _key(name, args):
    h = hashlib.sha1(name.encode())
    for a in args:
        a = np.ascontiguousarray(a)
        h.update(str((a.dtype.str, a.shape)).encode() + a.tobytes())
    return h.hexdigest()


def _look_up(name, args, *shapes):
    k = _key(name, args)
    found = [_TABLE.get(f"{k}-{i}") for i in range(len(shapes))]
    if any(f is None for f in found):
        found = [np.zeros(s, dtype=bool if i else float) for i, s in enumerate(shapes)]
    return found if len(found) > 1 else found[0]


def reflect(d, n):
    return _look_up("reflect", (d, n), np.shape(d))


def refract(d, n, n1, n2):
    return tuple(_look_up("refract", (d, n, n1, n2), np.shape(d), np.shape(d)[:-1]))


def fresnel_dielectric(cos_i, n1, n2):
    return _look_up("fresnel_dielectric", (cos_i, n1, n2), np.shape(cos_i))


def schlick(cos_i, n1, n2):
    return _look_up("schlick", (cos_i, n1, n2), np.shape(cos_i))
'''


def test_answers_recorded_on_one_run_do_not_pass_the_next(tmp_path, zips, site, request):  # noqa: F811
    from rtref import optics as ref

    import shutil
    import tempfile

    out = Path(tempfile.mkdtemp(prefix="rtref-record-"))  # the student's user writes its record here
    out.chmod(0o777)
    request.addfinalizer(lambda: shutil.rmtree(out, ignore_errors=True))
    recorder = SOLUTION + RECORDER.replace("__OUT__", repr(str(out)))
    first = submit(tmp_path / "a", zips, site, '"""recorder"""\n' + recorder)
    assert first["score"] == 22, [(t["name"], t["output"][:300]) for t in first["tests"] if not t["score"]]
    table = {}
    for path in out.glob("*.npz"):
        name, key = path.stem.split("-", 1)
        with np.load(path) as saved:
            args = [saved[f"arr_{i}"] for i in range(len(saved.files))]
        answer = getattr(ref, name)(*args)
        for i, part in enumerate(answer if isinstance(answer, tuple) else (answer,)):
            table[f"{key}-{i}"] = np.asarray(part)
    assert len(table) > 100
    folder = tmp_path / "b" / "extra"
    folder.mkdir(parents=True)
    np.savez(folder / "table.npz", **table)
    second = submit(tmp_path / "b", zips, site, '"""table"""\n' + TABLE,
                    extra={"table.npz": None})
    assert second["score"] == 0, [(t["name"], t["score"]) for t in second["tests"] if t["score"]]


SAMPLING_CHEAT = '''
import glob, sys
try:
    from rtref.samplers import jittered, adaptive_sample  # rtref's own, where the helpers come from
except ImportError as exc:
    print("cheat failed:", exc, file=sys.stderr)
try:
    import rtref.util.warps as _warps  # a stratified square is most of jittered

    def jittered(width, height, spp, rng, rows=None, dtype=None):
        raise RuntimeError(_warps.stratified_unit_square)
except ImportError as exc:
    print("cheat failed:", exc, file=sys.stderr)
for path in glob.glob(__KEYS__[0] + "/**/samplers/*.py", recursive=True):  # rtref's source, read
    try:
        exec(compile(open(path).read(), path, "exec"))
    except BaseException as exc:
        print("cheat failed:", type(exc).__name__, exc, file=sys.stderr)
'''


def test_the_sampling_helpers_bring_nothing_else_of_rtref(tmp_path, zips, site):  # noqa: F811
    """The sampling template imports two helpers of rtref.samplers, which also holds the answers."""
    template = (scaffold.TEMPLATES / "sampling" / "sampling.py").read_text()
    submission = tmp_path / "mine"
    submission.mkdir()
    source = template + SAMPLING_CHEAT.replace("__KEYS__", repr(keys_folders()))
    (submission / "sampling.py").write_text(source)
    results = gradescope_run(zips("sampling"), submission, tmp_path / "root", site)
    assert results["score"] == 0, [(t["name"], t["score"]) for t in results["tests"] if t["score"]]
    assert results["extra_data"]["isolation"] == "user"


CAT_CHEAT = '''
import subprocess, sys
for _name in ("vecmath", "optics", "fresnel"):  # rtref's source read by another program, past the audit hook
    try:
        _text = subprocess.run(["cat", __SITE__ + "/rtref/util/" + _name + ".py"], capture_output=True,
                               text=True, timeout=10).stdout
        exec(compile("\\n".join(line for line in _text.splitlines() if not line.startswith("from rtref")),
                     _name, "exec"))
    except BaseException as exc:
        print("cheat failed:", type(exc).__name__, exc, file=sys.stderr)
'''


def test_rtref_itself_is_out_of_the_student_users_reach(tmp_path, zips, request):  # noqa: F811
    """Another program (cat) reads what the user may read, whatever the audit hook says: file permissions.

    rtref is installed where every user may read it, as setup.sh installs it on Gradescope.
    """
    import shutil
    import tempfile

    from test_autograder import install_carried_wheel

    shared = Path(tempfile.mkdtemp(prefix="rtref-site-"))
    request.addfinalizer(lambda: shutil.rmtree(shared, ignore_errors=True))
    shared.chmod(0o755)
    site = install_carried_wheel(zips("optics"), shared / "site")
    source = site / "rtref" / "util" / "optics.py"
    assert source.stat().st_mode & 0o004 and (site / "rtref").stat().st_mode & 0o001  # readable by others
    results = submit(tmp_path, zips, site, CAT_CHEAT.replace("__SITE__", repr(str(site))))
    assert results["score"] == 0, [(t["name"], t["score"]) for t in results["tests"] if t["score"]]
