"""The mesh benchmark is fair to its peers: no timed region includes an import or a build."""

import json
import subprocess
import sys

import numpy as np
import pytest

from rtref.bench.meshes import box_span

# a fresh interpreter, so that the first call is the one that imports the peers' libraries
TWICE = """
import json
from rtref.bench.meshes import PEERS, peer_rows, rays_at, torus
v, f = torus(1000)
o, d = rays_at(v, 5000)
peers = {name: PEERS[name] for name in ("vtkStaticCellLocator", "trimesh (no embree)")}
first, second = (peer_rows(v, f, o, d, repeat=3, peers=peers) for _ in range(2))
print(json.dumps([first, second]))
"""


def test_a_first_call_times_no_import():
    pytest.importorskip("trimesh")
    pytest.importorskip("vtk")
    done = subprocess.run([sys.executable, "-c", TWICE], capture_output=True, text=True, check=True)
    first, second = json.loads(done.stdout.strip().splitlines()[-1])
    for name, row in first.items():
        if "unavailable" in row:
            continue
        ratio = row["rays_per_second"] / second[name]["rays_per_second"]
        assert 0.5 <= ratio <= 2, (name, ratio)


def test_box_span_is_the_slab_test():
    o = np.array([[-2.0, 0.5, 0.5], [-2.0, 3.0, 0.5], [0.5, 0.5, 0.5], [0.5, 0.5, 3.0]])
    d = np.array([[1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])
    t_in, t_out = box_span(o, d, np.zeros(3), np.ones(3))
    hit = t_in <= t_out
    assert hit.tolist() == [True, False, True, True]
    np.testing.assert_allclose(t_in[hit], [2.0, 0.0, 2.0])
    np.testing.assert_allclose(t_out[hit], [3.0, 0.5, 3.0])
