"""The list of packages; the rest of the packaging is in pyproject.toml.

- rtref's own packages, found in rtref/;
- the homework templates (folders of data and student modules, no ``__init__.py``);
- two folders of the checkout that install under the rtref name (pyproject.toml maps them):
  viewer/ as ``rtref.viewer``, scenes/ as ``rtref.scenes`` (data only, read with
  ``importlib.resources``). No top-level package other than ``rtref`` is installed.
"""

from setuptools import find_namespace_packages, find_packages, setup


def under(prefix: str, folder: str, find=find_packages) -> list[str]:
    """The packages found in ``folder``, named under ``prefix``."""
    return [f"{prefix}.{name}" for name in find(folder)]


TEMPLATES = "rtref.homework.templates"

setup(packages=[*find_packages(include=["rtref", "rtref.*"]),
                TEMPLATES, *under(TEMPLATES, TEMPLATES.replace(".", "/"), find_namespace_packages),
                "rtref.viewer", *under("rtref.viewer", "viewer"),
                "rtref.scenes"])
