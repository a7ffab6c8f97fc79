"""A pytest plugin (``-p tests.numpy_printing`` in ``pyproject.toml``): every test and every
doctest runs with NumPy's default print options.

Importing colour-science sets ``np.set_printoptions(legacy="1.13")`` for the whole process,
which prints ``array([[ 0.6,  0. ,  0.8]])`` where NumPy 2 prints ``array([[0.6, 0. , 0.8]])``.
Without this plugin the output of an example in a docstring would depend on whether a test
that imported colour-science ran before it in the same worker process.
"""

import numpy as np
import pytest

#: NumPy's own defaults (``numpy.get_printoptions()`` of a fresh interpreter).
DEFAULTS = dict(edgeitems=3, threshold=1000, floatmode="maxprec", precision=8, suppress=False,
                linewidth=75, nanstr="nan", infstr="inf", sign="-", formatter=None, legacy=False)


@pytest.hookimpl(wrapper=True)
def pytest_runtest_call(item):
    with np.printoptions(**DEFAULTS):
        return (yield)
