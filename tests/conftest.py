"""Shared test settings.

Hypothesis profiles, chosen with the environment variable ``HYPOTHESIS_PROFILE``:

- ``default``: fast, for local runs (random examples, about 100 per test);
- ``ci``: derandomized (the same examples on every run) and thorough, used by ``.ci/run``.

A test that hangs is ended by pytest-timeout (``timeout`` in ``pyproject.toml``); a process
of the suite that has not exited :data:`EXIT_GRACE` seconds after its tests (a thread or a
child process it waits for) prints the stack of every thread and exits with status 1 (the
process that runs pytest: an xdist worker that is done waits for the others' tests).
"""

import faulthandler
import os
import sys

from hypothesis import settings

settings.register_profile("default", max_examples=100, deadline=None)
settings.register_profile("ci", derandomize=True, max_examples=1000, deadline=None, print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))

EXIT_GRACE = 120


def pytest_unconfigure(config):
    if hasattr(config, "workerinput"):
        return  # an xdist worker done with its tests waits for the others' (its controller has the timer)
    faulthandler.dump_traceback_later(EXIT_GRACE, exit=True, file=sys.__stderr__)
