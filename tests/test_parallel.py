"""Tile-parallel rendering: the same image for any number of workers and tile size, locally or on Dask."""

import numpy as np
import pytest

import rtref
from rtref.parallel import TileError, run_tiles, tile_bands
from tests.scenes import plane, point_light, scene_dict, sphere

MATS = {"glass": {"diffuse": 0.0, "specular": 0.5, "reflection": 0.1, "transmission": 0.85, "ior": 1.5},
        "floor": {"checker": {"color": [0.1, 0.1, 0.1], "size": 0.5}}}


def scene(**render):
    d = scene_dict([sphere(material="glass"), plane([0, -1, 0], material="floor")],
                   [point_light([2, 4, 4])], materials=MATS, width=40, height=30,
                   sampler="jittered", spp=4, **render)
    return rtref.load_scene(d)


def test_tile_bands_cover_the_image():
    assert tile_bands(10, 4) == [(0, 4), (4, 8), (8, 10)]
    with pytest.raises(ValueError, match="tile_rows"):
        tile_bands(10, 0)


@pytest.mark.parametrize("workers, tile_rows", [(1, 7), (2, 7), (2, 16)])
def test_same_image_for_any_workers_and_tiles(workers, tile_rows):
    reference = rtref.render(scene(), workers=1, tile_rows=30).image
    image = rtref.render(scene(), workers=workers, tile_rows=tile_rows).image
    np.testing.assert_array_equal(image, reference)


def test_stats_add_up_over_tiles():
    one = rtref.render(scene(), workers=1, tile_rows=30).stats
    many = rtref.render(scene(), workers=2, tile_rows=4).stats
    assert one["rays"] == many["rays"]
    assert one["effects"] == many["effects"]


def _fail_on_second_band(band):
    if band[0] > 0:
        raise ZeroDivisionError("boom")
    return band


@pytest.mark.parametrize("workers", [1, 2])
def test_a_failing_tile_is_named(workers):
    with pytest.raises(TileError, match=r"tile rows 5\.\.9: ZeroDivisionError: boom"):
        list(run_tiles(_fail_on_second_band, [(0, 5), (5, 10)], workers=workers))


def test_a_failing_worker_writes_no_file(tmp_path, monkeypatch):
    from rtref import cli, renderer

    def broken(*args, **kwargs):
        raise ZeroDivisionError("boom")

    monkeypatch.setattr(renderer, "render_band", broken)
    out = tmp_path / "x.png"
    assert cli.main(["render", "whitted", "--size", "16x12", "--workers", "1", "-o", str(out)]) == 2
    assert not out.exists()


def test_dask_cluster_gives_the_same_image():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        image = rtref.render(scene(), scheduler=cluster.scheduler_address, tile_rows=8).image
    np.testing.assert_array_equal(image, rtref.render(scene()).image)
