"""An instructor's hidden tests: a folder of pytest files run against the student's module.

``rtref homework grade DIR --hidden FOLDER`` runs every test in ``FOLDER`` (pytest's
usual discovery: ``test_*.py``, functions ``test_*``) inside the grader's worker, after
the built-in checks. A hidden test imports the student's module by its name
(``import optics``: a stand-in module whose functions are calls into the student's
process, never the student's file itself) or takes the fixture ``student``. Each test is one line of the grade table:

- its title is the first line of its docstring (else its name);
- it is worth ``@pytest.mark.points(N)`` points (default 1);
- it runs under the same time limit as a built-in check, and a hypothesis test's
  shrunk failing example is reported.
"""

from __future__ import annotations

import os
import re
import time
from pathlib import Path

__all__ = ["run_hidden", "HiddenPlugin"]


class HiddenPlugin:
    """The pytest plugin that reports each hidden test to the grader as it ends."""

    def __init__(self, job, emit, alarm):
        self.job, self.emit, self.alarm = job, emit, alarm
        self.skip = set(job.get("hidden_skip", ()))
        self.reports = {}
        self.items = {}
        self.started = {}

    # -- configuration and collection ---------------------------------------------------

    def pytest_configure(self, config):
        config.addinivalue_line("markers", "points(n): the points a hidden test is worth (default 1)")

    def pytest_collectreport(self, report):
        if report.failed:
            node = f"hidden:{report.nodeid}"
            if node not in self.skip:
                self.emit(event="start", id=node)
                self.emit(event="result", id=node, status="error", points=1, title=f"collect {report.nodeid}",
                          message=_crash_line(report) or "the hidden test file could not be collected")

    def pytest_collection_modifyitems(self, session, config, items):
        items[:] = [item for item in items if f"hidden:{item.nodeid}" not in self.skip]
        for item in items:
            self.items[item.nodeid] = item

    # -- running ------------------------------------------------------------------------

    def pytest_runtest_logstart(self, nodeid, location):
        self.started[nodeid] = time.perf_counter()
        self.emit(event="start", id=f"hidden:{nodeid}")

    def pytest_runtest_logreport(self, report):
        self.reports.setdefault(report.nodeid, []).append(report)

    def pytest_runtest_logfinish(self, nodeid, location):
        reports = self.reports.get(nodeid, [])
        item = self.items.get(nodeid)
        failed = [r for r in reports if r.failed]
        skipped = [r for r in reports if r.skipped]
        row = {"id": f"hidden:{nodeid}", "title": _title(item, nodeid), "points": _points(item),
               "seconds": round(time.perf_counter() - self.started.get(nodeid, time.perf_counter()), 3)}
        if failed:
            report = failed[0]
            text = report.longreprtext or ""
            status = "timeout" if "StudentTimeout" in text or "CpuLimit" in text else "fail"
            if status == "fail" and report.when != "call":
                status = "error"
            message = _crash_line(report)
            if status == "timeout":
                message = f"did not finish within the time limit of {self.job['timeout']:g} s (an infinite loop?)"
            elif "NotImplementedError" in text and "raise NotImplementedError" in text:
                status, message = "todo", "not implemented yet (NotImplementedError)"
            row.update(status=status, message=message, example=_falsifying_example(text))
        elif skipped:
            row.update(status="fail", message="skipped", points=row["points"])
        else:
            row.update(status="pass", message="")
        self.emit(event="result", **row)


def _install_alarm(plugin):
    """Wrap each hidden test's call in the grader's alarm (a hookwrapper)."""
    import pytest

    class Alarm:
        @pytest.hookimpl(wrapper=True)
        def pytest_runtest_call(self, item):
            from rtref.homework.limits import WALL_FACTOR

            with plugin.alarm(WALL_FACTOR * plugin.job["timeout"]):
                return (yield)

    return Alarm()


def _title(item, nodeid) -> str:
    doc = getattr(getattr(item, "function", None), "__doc__", None) if item is not None else None
    if doc and doc.strip():
        return doc.strip().splitlines()[0].strip()
    return nodeid.split("::", 1)[-1]


def _points(item) -> int:
    if item is None:
        return 1
    marker = item.get_closest_marker("points")
    if marker and marker.args:
        return int(marker.args[0])
    return 1


def _crash_line(report) -> str:
    crash = getattr(getattr(report, "longrepr", None), "reprcrash", None)
    if crash is not None and crash.message:
        return crash.message.strip().splitlines()[0][:500]
    text = (report.longreprtext or "").strip().splitlines()
    errors = [line[1:].strip() for line in text if line.startswith("E ")]
    return (errors[-1] if errors else (text[-1] if text else "failed"))[:500]


_EXAMPLE = re.compile(r"^(?:E\s+)?(Falsifying example|Failing test case): (.*)$")


def _falsifying_example(text: str) -> str | None:
    """The shrunk example hypothesis printed in a failure report, as one line."""
    lines = text.splitlines()
    for i, line in enumerate(lines):
        m = _EXAMPLE.match(line.strip()) or _EXAMPLE.match(line)
        if not m:
            continue
        parts = [m.group(2).strip()]
        depth = parts[0].count("(") - parts[0].count(")")
        j = i + 1
        while depth > 0 and j < len(lines):
            part = re.sub(r"^E\s+", "", lines[j].strip()).split("  #")[0].strip()
            parts.append(part)
            depth += part.count("(") - part.count(")")
            j += 1
        return " ".join(parts).replace("( ", "(").replace(", )", ")")
    return None


def run_hidden(job, emit, alarm, module) -> None:
    """Run the hidden tests of ``job["hidden"]`` with pytest, in this process.

    No student code runs here: ``module`` (also importable by the module's name) holds the
    student's functions as calls into the student's process (:mod:`rtref.homework.remote`).
    """
    import pytest

    folder = Path(job["hidden"]).resolve()
    plugin = HiddenPlugin(job, emit, alarm)

    class Fixtures:
        @pytest.fixture
        def student(self):
            """The student's module (its functions run in the student's process)."""
            return module

    # the folder's own settings or none, and its conftest.py files only: nothing from above it (a
    # world-writable /tmp, where the student's code may write) is read by this trusted process
    ini = folder / "pytest.ini"
    args = [str(folder), "-q", "-p", "no:cacheprovider", "--rootdir", str(folder), "--confcutdir", str(folder),
            "-c", str(ini if ini.is_file() else os.devnull), "-o", "addopts=",
            "--continue-on-collection-errors",
            "--no-header", "-o", "console_output_style=classic"]
    pytest.main(args, plugins=[plugin, _install_alarm(plugin), Fixtures()])
