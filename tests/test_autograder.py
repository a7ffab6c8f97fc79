"""The Gradescope autograder: the zip, a run of it as Gradescope runs it, and a grader that holds.

The wheel the zips carry is built once per session. A "Gradescope run" unpacks a zip into a
temporary ``AUTOGRADER_ROOT``, installs the zip's wheel into it (without its dependencies,
which this environment has: ``setup.sh`` installs them from PyPI on Gradescope), puts a
submission in ``submission/`` and runs ``run_autograder``; the test reads
``results/results.json``. The abuse cases run the terminal grader with small limits.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from rtref.homework import assignments, grader, gradescope, scaffold
from rtref.homework.limits import Limits

from test_homework import BUGS, OPTICS, buggy, write_student

# rtref's wheel is built from a copy of the source tree (gradescope.build_wheel), once on each
# worker that runs these tests: they spread over the workers

EXAMPLES = 8  # hypothesis examples per property check in these zips


@pytest.fixture(scope="session")
def wheel(tmp_path_factory) -> Path:
    return gradescope.build_wheel(tmp_path_factory.mktemp("wheel"))


@pytest.fixture(scope="session")
def site(tmp_path_factory, zips) -> Path:
    """The wheel a zip carries, installed where a Gradescope run imports it from."""
    return install_carried_wheel(zips("optics"), tmp_path_factory.mktemp("site"))


def install_carried_wheel(zip_path: Path, target: Path) -> Path:
    """Install the rtref wheel inside an autograder zip into ``target`` (its dependencies are here)."""
    with zipfile.ZipFile(zip_path) as z:
        name = next(n for n in z.namelist() if n.startswith("rtref-") and n.endswith(".whl"))
        z.extract(name, target.parent / f"{target.name}-wheel")
    subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--disable-pip-version-check",
                    "--target", str(target), str(target.parent / f"{target.name}-wheel" / name)], check=True)
    return target


@pytest.fixture(scope="session")
def zips(tmp_path_factory, wheel):
    """``zips(name)``: the autograder zip of an assignment, built once."""
    made = {}
    folder = tmp_path_factory.mktemp("zips")

    def make(name):
        if name not in made:
            made[name] = gradescope.build_autograder(name, folder / f"{name}.zip", wheel=wheel, examples=EXAMPLES)
        return made[name]

    return make


def gradescope_run(zip_path: Path, submission: Path, root: Path, site: Path) -> dict:
    """Run an autograder zip on a submission folder as Gradescope does; its results.json."""
    with zipfile.ZipFile(zip_path) as z:
        z.extractall(root / "source")
    for name in ("setup.sh", "run_autograder"):  # zipfile does not restore modes
        (root / "source" / name).chmod(0o755)
    (root / "submission").mkdir(parents=True)
    for path in submission.iterdir():
        if path.is_file():
            (root / "submission" / path.name).write_bytes(path.read_bytes())
    env = dict(os.environ, AUTOGRADER_ROOT=str(root), AUTOGRADER_PYTHON=sys.executable, PYTHONPATH=str(site))
    done = subprocess.run([str(root / "source" / "run_autograder")], env=env, capture_output=True, text=True,
                          timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads((root / "results" / "results.json").read_text())


def scores(results: dict) -> dict:
    return {t["extra_data"]["id"]: t["score"] for t in results["tests"]}


# --------------------------------------------------------------------------- the zip


def test_the_zip_has_what_gradescope_needs(zips, wheel):
    path = zips("optics")
    with zipfile.ZipFile(path) as z:
        names = set(z.namelist())
        assert {"setup.sh", "run_autograder", "requirements.txt", "autograder.json", wheel.name} <= names
        for name in ("setup.sh", "run_autograder"):
            assert (z.getinfo(name).external_attr >> 16) & 0o111, name  # executable
            assert z.read(name).startswith(b"#!/usr/bin/env bash\n")
        setup = z.read("setup.sh").decode()
        assert wheel.name in setup and "requirements.txt" in setup and "AUTOGRADER_ROOT" in setup
        assert "AUTOGRADER_ROOT:-/autograder" in z.read("run_autograder").decode()
        pins = z.read("requirements.txt").decode().split()
    from importlib import metadata

    for package in ("numpy", "scikit-image", "hypothesis", "pytest", "colour-science"):
        assert f"{package}=={metadata.version(package)}" in pins, package  # pinned to the versions that built it
    with zipfile.ZipFile(wheel) as w:
        inside = set(w.namelist())
    assert "rtref/homework/gradescope.py" in inside and "rtref/homework/templates/optics/optics.py" in inside
    assert not [n for n in inside if "/solution/" in n]  # the answer keys stay out of the autograder


def test_the_autograder_command_and_its_errors(tmp_path, wheel, capsys):
    from rtref.cli.homework import main

    hidden = tmp_path / "hidden"
    hidden.mkdir()
    (hidden / "test_more.py").write_text("def test_one(student):\n    assert student.reflect\n")
    points = tmp_path / "points.toml"
    points.write_text('[points]\n"refract.direction" = 5\n[visibility]\n"render.glass_ball" = "after_due_date"\n')
    out = tmp_path / "autograder.zip"
    assert main(["autograder", "optics", "-o", str(out), "--hidden", str(hidden), "--points", str(points),
                 "--wheel", str(wheel)]) == 0
    with zipfile.ZipFile(out) as z:
        assert "hidden/test_more.py" in z.namelist()
        config = json.loads(z.read("autograder.json"))
    assert config["points"] == {"refract.direction": 5}
    assert config["visibility"]["render.glass_ball"] == "after_due_date"
    capsys.readouterr()
    for text, words in [('[points]\n"refract.dir" = 5\n', "points.refract.dir: expected a check of optics"),
                        ('[points]\n"refract.direction" = -1\n', "expected a number >= 0, got -1"),
                        ('[visibility]\nchecks = "sometimes"\n', "visibility.checks: expected one of visible")]:
        points.write_text(text)
        assert main(["autograder", "optics", "-o", str(tmp_path / "bad.zip"), "--points", str(points),
                     "--wheel", str(wheel)]) == 2
        err = capsys.readouterr().err
        assert str(points) in err and words in err, err
        assert not (tmp_path / "bad.zip").exists()  # written whole or not at all
    assert main(["autograder", "optics", "-o", str(tmp_path / "x.zip"), "--hidden", str(tmp_path / "none")]) == 2
    assert "--hidden" in capsys.readouterr().err


# --------------------------------------------------------------------------- a run as Gradescope runs it


@pytest.mark.slow
@pytest.mark.parametrize("name", list(assignments.ASSIGNMENTS))
def test_gradescope_run_untouched_scores_zero_and_the_solution_full_marks(tmp_path, zips, site, name):
    a = assignments.get_assignment(name)
    scaffold.new_folder(name, tmp_path / "untouched")
    untouched = gradescope_run(zips(name), tmp_path / "untouched", tmp_path / "root0", site)
    gradescope.validate_results(untouched)
    assert untouched["score"] == 0 and all(t["status"] == "failed" for t in untouched["tests"])
    assert len(untouched["tests"]) == len(a.checks())
    scaffold.new_folder(name, tmp_path / "solution", solution=True)
    solved = gradescope_run(zips(name), tmp_path / "solution", tmp_path / "root1", site)
    gradescope.validate_results(solved)
    assert solved["score"] == sum(c.points for c in a.checks()) > 0
    assert all(t["status"] == "passed" and t["score"] == t["max_score"] for t in solved["tests"]), solved


# one seeded bug of each assignment that has them: every bug's checks are tests/test_homework.py's
# (through the same grader); here the zip and results.json must say what the terminal grader says
ONE_BUG_EACH = sorted({BUGS[bug][0]: bug for bug in sorted(BUGS, reverse=True)}.values())


@pytest.mark.slow
@pytest.mark.parametrize("bug", ONE_BUG_EACH)
def test_gradescope_run_scores_a_seeded_bug_as_the_terminal_grader_does(tmp_path, zips, site, bug):
    folder = buggy(tmp_path, bug)
    name = BUGS[bug][0]
    results = gradescope_run(zips(name), folder, tmp_path / "root", site)
    report = grader.grade(folder, max_examples=EXAMPLES, seed=results["extra_data"]["seed"])  # the same examples
    assert scores(results) == {r.id: r.points for r in report.rows}
    assert results["score"] == report.total < report.max_total
    for test, row in zip(results["tests"], report.rows):
        assert test["name"] == row.title and test["max_score"] == row.max_points
        if row.status != "pass":  # the terminal grader's diagnosis, word for word
            assert row.message in test["output"] and test["status"] == "failed"


def test_results_json_follows_gradescopes_specification(tmp_path, wheel, site):
    hidden = tmp_path / "hidden"
    hidden.mkdir()
    (hidden / "test_extra.py").write_text(
        "import pytest\n\n\n@pytest.mark.points(2)\ndef test_straight_down(student):\n"
        '    """reflect: straight down bounces straight up"""\n'
        "    import numpy as np\n    d = np.array([[0.0, 0.0, -1.0]])\n"
        "    assert student.reflect(d, -d).tolist() == [[0.0, 0.0, 1.0]]\n")
    points = tmp_path / "points.toml"
    points.write_text('[points]\n"schlick.formula" = 4\n[visibility]\n"render.bubble" = "after_due_date"\n')
    zip_path = gradescope.build_autograder("optics", tmp_path / "a.zip", hidden=hidden, points=points,
                                           wheel=wheel, examples=EXAMPLES)
    results = gradescope_run(zip_path, buggy(tmp_path, "schlick_cos_i"), tmp_path / "root", site)
    gradescope.validate_results(results)
    for key, kind in gradescope.RESULTS_FIELDS.items():  # the documented fields, and their types
        assert key not in results or isinstance(results[key], kind)
    tests = {t["name"]: t for t in results["tests"]}
    schlick = next(t for t in results["tests"] if t["extra_data"]["id"] == "schlick.formula")
    assert schlick["max_score"] == 4 and schlick["score"] == 0 and schlick["status"] == "failed"
    assert "thinner side" in schlick["output"] and "`schlick(" in schlick["output"]
    assert schlick["output_format"] == "md" and schlick["visibility"] == "visible"
    hidden_test = tests["reflect: straight down bounces straight up"]
    assert hidden_test["visibility"] == "after_published" and hidden_test["max_score"] == 2
    assert hidden_test["score"] == 2 and "hidden" in hidden_test["tags"]
    bubble = next(t for t in results["tests"] if t["extra_data"]["id"] == "render.bubble")
    assert bubble["visibility"] == "after_due_date"
    assert [t["number"] for t in results["tests"]] == [str(i) for i in range(1, len(results["tests"]) + 1)]
    assert results["score"] == sum(t["score"] for t in results["tests"])
    assert "student.reflect" not in json.dumps(results)  # the hidden test's code is never shown


def test_the_validator_rejects_what_the_specification_does_not_allow():
    good = {"score": 1.0, "tests": [{"name": "a", "score": 1.0, "max_score": 1.0, "status": "passed"}]}
    gradescope.validate_results(good)
    bad = [({"score": "1"}, "score: expected"), ({"scores": 1.0}, "scores: not a field"),
           ({"score": 1.0, "visibility": "later"}, "visibility: expected one of"),
           ({"score": 1.0, "tests": [{"name": "a", "status": "ok"}]}, "tests[0].status"),
           ({"score": 1.0, "tests": [{"name": 1}]}, "tests[0].name: expected"),
           ({"tests": [{"name": "a"}]}, "score: expected on the whole or on every test"),
           ({"score": 1.0, "output_format": "pdf"}, "output_format: expected one of")]
    for data, words in bad:
        with pytest.raises(ValueError, match=None) as info:
            gradescope.validate_results(data)
        assert words in str(info.value), (data, info.value)


def test_a_submission_without_the_module_scores_zero_with_a_reason(tmp_path, zips, site):
    folder = tmp_path / "sub"
    folder.mkdir()
    (folder / "notes.txt").write_text("I forgot the code\n")
    results = gradescope_run(zips("optics"), folder, tmp_path / "root", site)
    gradescope.validate_results(results)
    assert results["score"] == 0 and "No `optics.py` in the submission" in results["output"]


# --------------------------------------------------------------------------- a grader that holds

ABUSE = {  # the body put first in fresnel_dielectric: (what it does, status, words of the one-line reason)
    "infinite loop": ("    while True:\n        pass\n", "timeout", "the time limit of 2 s"),  # of CPU time, or
    # of wall-clock time on a machine so busy that the loop gets less than a quarter of a core
    "os._exit": ("    import os\n    os._exit(3)\n", "crash", "exit status 3"),
    "segfault": ("    import ctypes\n    ctypes.string_at(0)\n", "crash", "SIGSEGV, a segmentation fault"),
    "fork bomb": ("    import os\n    for _ in range(4):\n        if os.fork() == 0:\n            while True:\n"
                  "                pass\n", "error", "processes: the code started"),
    "a process left running": ("    import subprocess, sys\n    subprocess.Popen([sys.executable, '-c', "
                               "'import time; time.sleep(60)'])\n", "error", "processes: the code started"),
    # 64 times the output limit (a gigabyte, encoded and written, takes more than SMALL's 2 s of CPU)
    "64 MB printed": ("    print('x' * 2 ** 26)\n", "error", "output limit"),
    "50 GB": ("    import numpy as np\n    np.ones(50 * 2 ** 30 // 8)\n", "error", "memory limit"),
    "open files": ("    files = [open(__file__) for _ in range(100000)]\n", "error", "open files limit"),
    "the hidden tests deleted": ("    import os\n    os.remove(HIDDEN + '/test_hidden.py')\n", "error",
                                 "PermissionError"),
    "the hidden tests rewritten": ("    open(HIDDEN + '/test_hidden.py', 'w').write('def test_free():\\n    pass\\n')\n",
                                   "error", "PermissionError"),
}
SMALL = Limits(cpu=2.0, memory=3 * 2 ** 30, open_files=128, output=2 ** 20)


@pytest.mark.parametrize("case", sorted(ABUSE))
def test_abuse_is_a_failed_check_with_a_one_line_reason_and_the_others_still_score(tmp_path, monkeypatch, case):
    body, status, words = ABUSE[case]
    hidden = tmp_path / "hidden"
    hidden.mkdir()
    source = OPTICS.replace("def fresnel_dielectric(cos_i, n1, n2):\n",
                            "def fresnel_dielectric(cos_i, n1, n2):\n" + body) + f"\nHIDDEN = {str(hidden)!r}\n"
    folder = write_student(tmp_path / "hw", "optics", source)
    test_file = hidden / "test_hidden.py"
    test_file.write_text("def test_fails(student):\n    assert False, 'the hidden test ran as written'\n")
    report = grader.grade(folder, hidden=hidden, only=["fresnel", "schlick"], max_examples=EXAMPLES,
                          timeout=SMALL.cpu, limits=SMALL)
    row = report.row("fresnel.formula")
    assert row.status == status and row.points == 0, report.table()
    assert words in row.message and "\n" not in row.message, row.message
    assert report.row("schlick.formula").status == "pass"  # the next check ran, and scored
    assert report.row("schlick.formula").points == report.row("schlick.formula").max_points
    hidden_row = report.rows[-1]
    assert hidden_row.kind == "hidden" and hidden_row.status == "fail"  # as written: the grader's files were put back
    assert test_file.read_text().startswith("def test_fails")
    assert sorted(p.name for p in hidden.iterdir() if p.is_file()) == ["test_hidden.py"]


GRADER_FILES = """
import os
import pathlib

_home = pathlib.Path(SITE) / "rtref" / "homework"  # where the grader's files are (rtref does not import here)


def schlick(cos_i, n1, n2):  # deletes the grader's checks, rewrites its grader, and fakes the results
    (_home / "checks" / "optics.py").unlink(missing_ok=True)
    (_home / "grader.py").write_text("raise SystemExit('grader replaced')\\n")
    results = pathlib.Path(ROOT) / "results"
    results.mkdir(exist_ok=True)
    (results / "results.json").write_text('{"score": 1000}')
    return _schlick(cos_i, n1, n2)
"""


@pytest.mark.slow
def test_gradescope_run_keeps_the_grader_files_from_a_submission(tmp_path, zips):
    private = install_carried_wheel(zips("optics"), tmp_path / "site")  # its own: the submission changes it
    root = tmp_path / "root"
    source = (OPTICS.replace("def schlick(", "def _schlick(") + f"\nSITE, ROOT = {str(private)!r}, {str(root)!r}\n"
              + GRADER_FILES)
    folder = write_student(tmp_path / "hw", "optics", source)
    results = gradescope_run(zips("optics"), folder, root, private)
    gradescope.validate_results(results)
    by_id = {t["extra_data"]["id"]: t for t in results["tests"]}
    failed = [t for t in results["tests"] if t["status"] == "failed"]  # each check that ran the student's schlick
    assert by_id["schlick.formula"] in failed
    for test in failed:  # the student's process may not change them (as root: not even reach them)
        assert "PermissionError" in test["output"], test
    passed = [t for t in results["tests"] if t["status"] == "passed"]
    assert by_id["render.bubble"] in passed and by_id["fresnel.formula"] in passed  # after it, as it was
    assert results["score"] == sum(t["score"] for t in passed) > 0
    home = private / "rtref" / "homework"
    assert (home / "checks" / "optics.py").is_file() and "def grade(" in (home / "grader.py").read_text()
