"""A Gradescope autograder of an assignment: the zip, and what runs inside it.

``rtref homework autograder ASSIGNMENT -o autograder.zip [--hidden FOLDER] [--points FILE]``
(:func:`build_autograder`) writes a zip that Gradescope takes as it is
(https://gradescope-autograders.readthedocs.io/en/latest/specs/):

==================  ==========================================================================
file                what it is
==================  ==========================================================================
``setup.sh``        run once when Gradescope builds the image: a Python >= 3.11, a virtual
                    environment in ``$AUTOGRADER_ROOT/venv``, the pinned ``requirements.txt``
                    and the rtref wheel of the zip
``run_autograder``  run for each submission: ``python -m rtref.homework.gradescope``
``requirements.txt``  the versions of rtref's dependencies that built the zip, pinned
``rtref-*.whl``     the rtref that built the zip (its grader and checks; not the solutions)
``autograder.json`` the assignment, points, visibility, time limit and examples
``hidden/``         the instructor's hidden tests (never shown to students)
==================  ==========================================================================

:func:`run` (what ``run_autograder`` starts) copies the submission of
``$AUTOGRADER_ROOT/submission`` (default ``/autograder``) into a folder of its own, grades it
(:func:`rtref.homework.grader.grade`) and writes ``$AUTOGRADER_ROOT/results/results.json``
(:func:`results_json`), whole or not at all.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
import tomllib
import zipfile
from importlib import metadata
from pathlib import Path

__all__ = ["build_autograder", "read_settings", "results_json", "validate_results", "run", "VISIBILITIES",
           "RESULTS_FIELDS", "TEST_FIELDS"]

VISIBILITIES = ("visible", "hidden", "after_due_date", "after_published")
"""Gradescope's visibility settings of a test (and of the whole result)."""

FORMATS = ("text", "html", "simple_format", "md", "ansi")

RESULTS_FIELDS = {"score": (int, float), "execution_time": (int, float), "output": str, "output_format": str,
                  "test_output_format": str, "test_name_format": str, "visibility": str,
                  "stdout_visibility": str, "extra_data": dict, "tests": list, "leaderboard": list}
"""The fields of results.json and their types (Gradescope's autograder specification)."""

TEST_FIELDS = {"score": (int, float), "max_score": (int, float), "status": str, "name": str, "name_format": str,
               "number": str, "output": str, "output_format": str, "tags": list, "visibility": str,
               "extra_data": dict}
"""The fields of one entry of ``tests`` and their types."""

GRADER_PACKAGES = ("hypothesis", "pytest")
"""What the grader needs besides rtref's own dependencies."""

SETUP_SH = """#!/usr/bin/env bash
# Gradescope runs this once, as root, when it builds the autograder's image: a Python >= 3.11,
# a virtual environment, rtref's dependencies pinned to the versions that built the zip, and
# the rtref wheel the zip carries. It reaches nothing but the package registries.
set -euo pipefail
ROOT="${AUTOGRADER_ROOT:-/autograder}"
SOURCE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
PYTHON=""
for candidate in python3.13 python3.12 python3.11 python3; do
  if command -v "$candidate" >/dev/null 2>&1 && "$candidate" -c 'import sys; sys.exit(sys.version_info < (3, 11))'; then
    PYTHON="$candidate"; break
  fi
done
if [ -z "$PYTHON" ]; then
  apt-get update && apt-get install -y python3.11 python3.11-venv
  PYTHON=python3.11
fi
"$PYTHON" -m venv "$ROOT/venv" || { apt-get install -y "$PYTHON-venv" && "$PYTHON" -m venv "$ROOT/venv"; }
"$ROOT/venv/bin/python" -m pip install --disable-pip-version-check --no-cache-dir \\
    -r "$SOURCE/requirements.txt" "$SOURCE/__WHEEL__"
"$ROOT/venv/bin/python" -c 'import rtref.homework.gradescope'
# the student's code runs as a user of its own, which may read neither the grader's files, the
# hidden tests nor the results
id rtref-student >/dev/null 2>&1 || useradd --system --no-create-home --shell /usr/sbin/nologin rtref-student
chmod 700 "$SOURCE" "$ROOT/results" 2>/dev/null || true
# nor rtref itself (its graded functions are the answers): the student's code gets the helpers
# that a template imports as a copy of their own (rtref.homework.helpers)
chmod -R go-rwx "$("$ROOT/venv/bin/python" -c 'import os, rtref; print(os.path.dirname(rtref.__file__))')"
"""

RUN_AUTOGRADER = """#!/usr/bin/env bash
# Gradescope runs this for each submission. AUTOGRADER_ROOT (default /autograder) holds source/,
# submission/ and results/; AUTOGRADER_PYTHON (default the environment setup.sh made) runs the grader.
ROOT="${AUTOGRADER_ROOT:-/autograder}"
PYTHON="${AUTOGRADER_PYTHON:-$ROOT/venv/bin/python}"
cd "$ROOT" && exec "$PYTHON" -P -m rtref.homework.gradescope --root "$ROOT"
"""


# --------------------------------------------------------------------------- settings


def read_settings(path, assignment) -> dict:
    """The instructor's points and visibility (a TOML file), checked against the assignment's checks.

    The file::

        [points]                       # check id = points (default: the check's own)
        "refract.direction" = 5

        [visibility]                   # visible, hidden, after_due_date or after_published
        checks = "visible"             # every built-in check (the default)
        hidden = "after_published"     # every hidden test (the default)
        "render.glass_ball" = "after_due_date"

    Raises
    ------
    ValueError
        Naming the file, the key, what was expected and what was given.
    """
    settings = {"points": {}, "visibility": {"checks": "visible", "hidden": "after_published"}}
    if path is None:
        return settings
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise ValueError(f"--points: {path}: no such file") from None
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{path}: not valid TOML: {exc}") from None
    ids = {c.id for c in assignment.checks()}
    for key in data:
        if key not in ("points", "visibility"):
            raise ValueError(f"{path}: {key}: expected the tables [points] and [visibility], got [{key}]")
    for key, value in data.get("points", {}).items():
        if key not in ids:
            raise ValueError(f"{path}: points.{key}: expected a check of {assignment.name} "
                             f"({', '.join(sorted(ids))}), got {key!r}")
        if isinstance(value, bool) or not isinstance(value, (int, float)) or value < 0:
            raise ValueError(f"{path}: points.{key}: expected a number >= 0, got {value!r}")
        settings["points"][key] = value
    for key, value in data.get("visibility", {}).items():
        if key not in ("checks", "hidden") and key not in ids and not key.startswith("hidden:"):
            raise ValueError(f"{path}: visibility.{key}: expected checks, hidden, a check id or hidden:TEST, "
                             f"got {key!r}")
        if value not in VISIBILITIES:
            raise ValueError(f"{path}: visibility.{key}: expected one of {', '.join(VISIBILITIES)}, got {value!r}")
        settings["visibility"][key] = value
    return settings


def _visibility(row, visibility: dict) -> str:
    if row.id in visibility:
        return visibility[row.id]
    return visibility["hidden"] if row.kind == "hidden" else visibility["checks"]


# --------------------------------------------------------------------------- results.json


def _diagnosis(row) -> str:
    """The terminal grader's diagnosis of a row, in Markdown."""
    from rtref.homework.grader import status_word

    lines = [f"**{status_word(row.status)}** ({row.points:g}/{row.max_points:g})"]
    if row.status != "pass" and row.message:
        lines.append(row.message)
    if row.status != "pass" and row.example:
        label = "first failing example (shrunk by hypothesis)" if row.shrunk else "failing input"
        lines.append(f"{label}: `{row.example}`")
    lines += [f"note: {note}" for note in row.notes]
    return "\n\n".join(lines)


def results_json(report, settings: dict | None = None, output: str = "") -> dict:
    """Gradescope's results of a :class:`rtref.homework.grader.Report`.

    One test per check (the hidden tests included), numbered as in the terminal table, with
    the terminal grader's diagnosis as its Markdown output.
    """
    visibility = (settings or read_settings(None, None))["visibility"]
    tests = []
    for i, row in enumerate(report.rows, 1):
        tests.append({"name": row.title, "number": str(i), "score": float(row.points),
                      "max_score": float(row.max_points), "status": "passed" if row.status == "pass" else "failed",
                      "output": _diagnosis(row), "output_format": "md", "visibility": _visibility(row, visibility),
                      "tags": [row.kind, *row.functions], "extra_data": {"id": row.id, "status": row.status}})
    passed = sum(r.status == "pass" for r in report.rows)
    summary = (f"Assignment {report.number} ({report.assignment}), `{report.module}`: "
               f"**{report.total:g} / {report.max_total:g}** points; {passed} of {len(report.rows)} checks pass. "
               f"Examples drawn from seed {report.seed}.")
    return {"score": float(report.total), "execution_time": int(round(report.seconds)),
            "output": "\n\n".join(x for x in (output, summary) if x), "output_format": "md",
            "visibility": "visible", "stdout_visibility": "hidden", "tests": tests,
            "extra_data": {"seed": report.seed, "isolation": report.isolation}}


def validate_results(data: dict) -> None:
    """Check a results.json against the fields and types of Gradescope's specification.

    Raises
    ------
    ValueError
        Naming the field, what was expected and what was given.
    """
    def check(where, value, fields):
        for key, item in value.items():
            if key not in fields:
                raise ValueError(f"results.json: {where}{key}: not a field of the specification")
            if isinstance(item, bool) or not isinstance(item, fields[key]):
                raise ValueError(f"results.json: {where}{key}: expected {fields[key]}, got {type(item).__name__}")
        for key in ("visibility", "stdout_visibility"):
            if key in value and value[key] not in VISIBILITIES:
                raise ValueError(f"results.json: {where}{key}: expected one of {VISIBILITIES}, got {value[key]!r}")
        for key in ("output_format", "name_format", "test_output_format", "test_name_format"):
            if key in value and value[key] not in FORMATS:
                raise ValueError(f"results.json: {where}{key}: expected one of {FORMATS}, got {value[key]!r}")

    check("", data, RESULTS_FIELDS)
    tests = data.get("tests", [])
    if "score" not in data and not all("score" in t for t in tests):
        raise ValueError("results.json: score: expected on the whole or on every test")
    for i, test in enumerate(tests):
        if not isinstance(test, dict):
            raise ValueError(f"results.json: tests[{i}]: expected an object, got {type(test).__name__}")
        check(f"tests[{i}].", test, TEST_FIELDS)
        if test.get("status", "passed") not in ("passed", "failed"):
            raise ValueError(f"results.json: tests[{i}].status: expected passed or failed, got {test['status']!r}")
        if not all(isinstance(tag, str) for tag in test.get("tags", [])):
            raise ValueError(f"results.json: tests[{i}].tags: expected a list of strings")


def write_json(path: Path, data: dict) -> None:
    """Write ``data`` to ``path`` whole or not at all (a temporary file, then a rename)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".results-", suffix=".json")
    with os.fdopen(fd, "w") as f:
        json.dump(data, f, indent=2)
    os.replace(tmp, path)


# --------------------------------------------------------------------------- the zip


def pinned_requirements() -> list[str]:
    """``name==version`` of rtref's dependencies and the grader's, with all they need, as installed here."""
    from packaging.markers import default_environment
    from packaging.requirements import Requirement
    from packaging.utils import canonicalize_name

    environment = dict(default_environment(), extra="")
    todo = [Requirement(r) for r in metadata.requires("rtref") or []] + [Requirement(p) for p in GRADER_PACKAGES]
    pinned: dict[str, str] = {}
    while todo:
        req = todo.pop()
        if req.marker is not None and not req.marker.evaluate(environment):
            continue
        name = canonicalize_name(req.name)
        if name in pinned or name == "rtref":
            continue
        try:
            dist = metadata.distribution(req.name)
        except metadata.PackageNotFoundError:
            raise ValueError(f"requirements: {req.name} is not installed here, expected it (needed by rtref's "
                             "grader); install rtref's test extra") from None
        pinned[name] = f"{name}=={dist.version}"
        todo += [Requirement(r) for r in dist.requires or []]
    return sorted(pinned.values())


def source_tree() -> Path:
    """The folder rtref is built from (its pyproject.toml), for the wheel the zip carries."""
    import rtref

    root = Path(rtref.__file__).resolve().parents[1]
    project = root / "pyproject.toml"
    if not project.is_file() or 'name = "rtref"' not in project.read_text():
        raise ValueError(f"--wheel: rtref is not installed from its source tree ({root} has no rtref "
                         "pyproject.toml); give the rtref wheel to carry with --wheel FILE")
    return root


SOURCE_IGNORED = (".git", ".venv", "build", "*.egg-info", "__pycache__", ".hypothesis", ".rtref-cache", "out",
                  "solution")
"""What the wheel is not built from: a ``build/`` folder left in the tree would add stale modules, and
the answer keys (``templates/*/solution``) have no place in an autograder's wheel."""


def build_wheel(folder: Path) -> Path:
    """Build rtref's wheel into ``folder`` from a clean copy of its source tree.

    The copy leaves the source tree as it is (the build writes ``build/`` and ``*.egg-info``
    into the folder it builds), so that two builds at once do not meet there.
    """
    with tempfile.TemporaryDirectory(prefix="rtref-wheel-") as tmp:
        copy = Path(tmp) / "rtref"
        shutil.copytree(source_tree(), copy, ignore=shutil.ignore_patterns(*SOURCE_IGNORED))
        done = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "--quiet",
                               "--disable-pip-version-check", "-w", str(folder), str(copy)],
                              capture_output=True, text=True)
    wheels = sorted(folder.glob("rtref-*.whl"))
    if done.returncode != 0 or not wheels:
        tail = (done.stderr or done.stdout).strip().splitlines()[-1:] or ["no wheel"]
        raise ValueError(f"building rtref's wheel failed: {tail[0]}")
    return wheels[-1]


def build_autograder(assignment, output, hidden=None, points=None, wheel=None, timeout: float | None = None,
                     examples: int = 60) -> Path:
    """Write the Gradescope autograder zip of ``assignment`` (see the module notes).

    Parameters
    ----------
    assignment : str or int
    output : str or Path
        The zip file (written whole or not at all).
    hidden : str or Path, optional
        A folder of hidden pytest files (``test_*.py``) to carry.
    points : str or Path, optional
        A TOML file of points and visibility (:func:`read_settings`).
    wheel : str or Path, optional
        The rtref wheel to carry (default: built from rtref's source tree).
    timeout : float, optional
        Seconds each check may take (default 10).
    examples : int
        Hypothesis examples per property check.

    Returns
    -------
    Path
    """
    from rtref.homework.assignments import get_assignment
    from rtref.homework.grader import DEFAULT_TIMEOUT

    a = get_assignment(assignment)
    output = Path(output)
    if output.suffix != ".zip":
        raise ValueError(f"-o: expected a .zip file, got {output}")
    settings = read_settings(points, a)
    hidden_files = []
    if hidden is not None:
        hidden = Path(hidden)
        if not hidden.is_dir():
            raise ValueError(f"--hidden: {hidden}: no such folder")
        hidden_files = sorted(p for p in hidden.rglob("*") if p.is_file() and "__pycache__" not in p.parts)
        if not any(p.name.startswith("test_") and p.suffix == ".py" for p in hidden_files):
            raise ValueError(f"--hidden: {hidden}: expected pytest files test_*.py, found none")
    config = {"assignment": a.name, "timeout": DEFAULT_TIMEOUT if timeout is None else float(timeout),
              "examples": int(examples), "points": settings["points"], "visibility": settings["visibility"],
              "python": ".".join(map(str, sys.version_info[:3]))}
    requirements = pinned_requirements()
    with tempfile.TemporaryDirectory(prefix="rtref-autograder-") as tmp:
        wheel = Path(wheel) if wheel is not None else build_wheel(Path(tmp))
        if not wheel.is_file():
            raise ValueError(f"--wheel: {wheel}: no such file")
        output.parent.mkdir(parents=True, exist_ok=True)
        partial = output.with_name(f".{output.name}.partial")
        with zipfile.ZipFile(partial, "w", zipfile.ZIP_DEFLATED) as z:
            _add(z, "setup.sh", SETUP_SH.replace("__WHEEL__", wheel.name), executable=True)
            _add(z, "run_autograder", RUN_AUTOGRADER, executable=True)
            _add(z, "requirements.txt", "\n".join(requirements) + "\n")
            _add(z, "autograder.json", json.dumps(config, indent=2) + "\n")
            z.write(wheel, wheel.name)
            for path in hidden_files:
                z.write(path, (Path("hidden") / path.relative_to(hidden)).as_posix())
        os.replace(partial, output)
    return output


def _add(z: zipfile.ZipFile, name: str, text: str, executable: bool = False) -> None:
    info = zipfile.ZipInfo(name, date_time=time.localtime()[:6])
    info.compress_type = zipfile.ZIP_DEFLATED
    info.external_attr = (0o100755 if executable else 0o100644) << 16
    z.writestr(info, text)


# --------------------------------------------------------------------------- inside Gradescope


def find_module(submission: Path, module: str) -> Path | None:
    """The student's module in a submission: the shallowest file of that name (None if there is none)."""
    found = sorted((p for p in submission.rglob(module) if p.is_file() and "__MACOSX" not in p.parts),
                   key=lambda p: (len(p.parts), str(p)))
    return found[0] if found else None


def run(root) -> dict:
    """Grade ``root/submission`` with the autograder in ``root/source``; write ``root/results/results.json``."""
    from rtref.homework.assignments import get_assignment
    from rtref.homework.grader import grade
    from rtref.homework.processes import hide_rtref, strong_isolation
    from rtref.homework.student_folder import MARKER

    root = Path(root)
    source = root / "source"
    config = json.loads((source / "autograder.json").read_text())
    a = get_assignment(config["assignment"])
    settings = {"points": config.get("points", {}), "visibility": config["visibility"]}
    results_path = root / "results" / "results.json"
    hidden = source / "hidden" if (source / "hidden").is_dir() else None
    if strong_isolation():
        hide_rtref()  # the autograder's own installation: its graded functions are the answers
    with tempfile.TemporaryDirectory(prefix="rtref-submission-") as tmp:
        module = find_module(root / "submission", a.module)
        if module is None:
            data = {"score": 0.0, "execution_time": 0, "output_format": "md", "visibility": "visible",
                    "output": f"No `{a.module}` in the submission: upload the file `{a.module}` of your "
                              f"assignment folder (assignment {a.number}, {a.name})."}
            write_json(results_path, data)
            return data
        folder = Path(tmp) / "submission"
        shutil.copytree(module.parent, folder, symlinks=False, ignore_dangling_symlinks=True)
        (folder / MARKER).write_text(f'assignment = "{a.name}"\nmodule = "{a.module}"\n')
        report = grade(folder, hidden=hidden, timeout=config["timeout"], max_examples=config["examples"],
                       points=settings["points"], protect=[source, results_path.parent])
    from rtref.homework.processes import kill_student_user

    if root.resolve() == Path("/autograder"):  # Gradescope's container, one submission: nothing of the
        kill_student_user()                    # student's runs while the results are written
    print(report.table())
    data = results_json(report, settings)
    validate_results(data)
    write_json(results_path, data)
    return data


def main(argv=None) -> int:
    """``python -m rtref.homework.gradescope [--root ROOT]``: what ``run_autograder`` runs."""
    parser = argparse.ArgumentParser(prog="python -m rtref.homework.gradescope",
                                     description="Grade a Gradescope submission with rtref's autograder.")
    parser.add_argument("--root", default=os.environ.get("AUTOGRADER_ROOT", "/autograder"),
                        help="the autograder's folder (default $AUTOGRADER_ROOT or /autograder)")
    args = parser.parse_args(argv)
    run(args.root)
    return 0


if __name__ == "__main__":
    sys.exit(main())
