"""Shared test settings.

Hypothesis profiles, chosen with the environment variable ``HYPOTHESIS_PROFILE``:

- ``default``: fast, for local runs (random examples, about 100 per test);
- ``ci``: derandomized (the same examples on every run) and thorough, used by ``.ci/run``.
"""

import os

from hypothesis import settings

settings.register_profile("default", max_examples=100, deadline=None)
settings.register_profile("ci", derandomize=True, max_examples=1000, deadline=None, print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))
