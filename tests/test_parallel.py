"""Tile-parallel rendering: the same image for any number of workers and tile size, locally or on Dask."""

import os
import sys
from pathlib import Path

import numpy as np
import pytest

import rtref
from rtref.parallel import TileError, guided_bands, run_tiles, tile_bands
from rtref.samplers import SAMPLERS, CenterSampler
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


def test_guided_bands_cover_the_image_and_shrink_at_the_end():
    bands = guided_bands(768, 32, 2)
    assert bands[0] == (0, 32) and bands[-1][1] == 768
    assert all(a[1] == b[0] for a, b in zip(bands, bands[1:]))  # contiguous, in order
    rows = [r1 - r0 for r0, r1 in bands]
    assert max(rows) == 32 and min(rows[:-1]) == 8
    assert rows == sorted(rows, reverse=True)  # never larger than the band before
    assert rows[-4:] == [8, 8, 8, 6]
    assert guided_bands(5, 32, 4) == [(0, 5)]  # one band, clipped to the image
    with pytest.raises(ValueError, match="max_rows and workers"):
        guided_bands(10, 0, 2)


@pytest.mark.parametrize("workers, tile_rows", [(1, 7), (2, 7), (2, 16), (2, None)])
def test_same_image_for_any_workers_and_tiles(workers, tile_rows):
    reference = rtref.render(scene(), workers=1, tile_rows=30).image
    # chunks of 4 rows: guided tiles 4, 3, 2, 1
    image = rtref.render(scene(), workers=workers, tile_rows=tile_rows, chunk_samples=4 * 40 * 4).image
    np.testing.assert_array_equal(image, reference)


@pytest.mark.parametrize("name", ["penumbra_glossy", "motion_blur", "depth_of_field"])
def test_same_image_with_distributed_effects(name):
    from rtref.cli import SCENES_DIR

    bundled = rtref.load_scene(SCENES_DIR / f"{name}.toml")
    size = dict(width=32, height=24, spp=4)
    one = rtref.render(bundled, workers=1, **size)
    many = rtref.render(bundled, workers=2, tile_rows=5, **size)
    assert {"soft_shadows", "glossy_reflection", "motion_blur", "depth_of_field"} & set(one.stats["effects"])
    np.testing.assert_array_equal(many.image, one.image)


def test_stats_add_up_over_tiles():
    one = rtref.render(scene(), workers=1, tile_rows=30).stats
    many = rtref.render(scene(), workers=2, tile_rows=4).stats
    assert one["rays"] == many["rays"]
    assert one["effects"] == many["effects"]


def _fail_on_second_band(band):
    if band[0] > 0:
        raise ZeroDivisionError("boom")
    return (np.ones((band[1] - band[0], 2)),), band


@pytest.mark.parametrize("workers", [1, 2])
def test_a_failing_tile_is_named(workers):
    out = (np.zeros((10, 2)),)
    with pytest.raises(TileError, match=r"tile rows 5\.\.9: ZeroDivisionError: boom"):
        list(run_tiles(_fail_on_second_band, [(0, 5), (5, 10)], out, workers=workers))


def test_the_shared_film_is_removed_after_a_render_and_after_a_failure(monkeypatch):
    from rtref.parallel import workers

    made = []   # the film files of this test's renders (other tests may render at the same time)

    real_init = workers.SharedFilm.__init__

    def recording_init(self, like):
        real_init(self, like)
        made.extend(Path(path) for path, _, _ in self.specs)

    monkeypatch.setattr(workers.SharedFilm, "__init__", recording_init)
    rtref.render(scene(), workers=2, tile_rows=4)
    with pytest.raises(TileError):
        list(run_tiles(_fail_on_second_band, [(0, 5), (5, 10)], (np.zeros((10, 2)),), workers=2))
    assert len(made) >= 2 and not [path for path in made if path.exists()]


def test_the_pool_is_kept_between_renders():
    from rtref.parallel import workers

    rtref.render(scene(), workers=2, tile_rows=4)
    pool = workers.local_pool(2)
    rtref.render(scene(), workers=2, tile_rows=4)
    assert workers.local_pool(2) is pool
    workers.shutdown_pool()
    assert workers.local_pool(2) is not pool


def _python(code: str, timeout: float = 60):
    """Run ``code`` in a new Python (with no thread but its main one at the start)."""
    import subprocess

    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=timeout)
    assert done.returncode == 0, done.stderr
    return done.stdout.split()


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="fork is a choice on Linux only")
def test_workers_are_forked_only_while_no_other_thread_runs():
    """With a thread running, the workers come from a fork server; forked or not, the image is the
    same, and the workers exit when asked (a forked worker must not stop its copy of the pool)."""
    whitted = str(Path(__file__).parents[1] / "scenes" / "whitted.toml")
    code = f"""if True:
        import threading
        import numpy as np
        import rtref
        from rtref.parallel.workers import shutdown_pool, start_method
        one = rtref.render({whitted!r}, width=40, height=30).image
        print(start_method())
        forked = rtref.render({whitted!r}, width=40, height=30, workers=2, tile_rows=5).image
        shutdown_pool()   # waits for the forked workers to exit
        print(np.array_equal(one, forked))
        stop = threading.Event()
        waiter = threading.Thread(target=stop.wait)
        waiter.start()
        try:
            print(start_method())
            two = rtref.render({whitted!r}, width=40, height=30, workers=2, tile_rows=5).image
            print(np.array_equal(one, two))
        finally:
            stop.set()
    """
    assert _python(code) == ["fork", "True", "forkserver", "True"]


def test_python_exits_without_waiting_for_a_busy_worker():
    """A worker that cannot finish (here: sleeping 120 s) does not keep Python from exiting."""
    code = """if True:
        import time
        from rtref.parallel.workers import local_pool
        local_pool(2).submit(time.sleep, 120).running() or time.sleep(1)
        print("leaving")
    """
    assert _python(code, timeout=30) == ["leaving"]


def test_progress_bars_start_no_thread():
    import io
    import threading

    from tqdm import tqdm

    from rtref.display import without_monitor

    before = threading.active_count()
    bar = without_monitor(tqdm)(total=3, file=io.StringIO())
    bar.update(3)
    assert threading.active_count() == before
    bar.close()


def test_workers_keep_freed_memory():
    import platform

    from rtref.parallel.heap import keep_freed_memory

    glibc = platform.system() == "Linux" and platform.libc_ver()[0] == "glibc"
    assert keep_freed_memory() is glibc


def test_ctrl_c_stops_the_workers_and_writes_nothing(tmp_path):
    import os
    import signal
    import subprocess
    import time

    out = tmp_path / "x.png"
    argv = [sys.executable, "-m", "rtref", "render", "bench_spheres", "--workers", "2", "--spp", "64",
            "--sampler", "jittered", "--quiet", "-o", str(out)]
    def as_from_a_terminal():   # Ctrl-C reaches the render whatever this process blocks or ignores
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
        signal.signal(signal.SIGINT, signal.SIG_DFL)

    render = subprocess.Popen(argv, stderr=subprocess.PIPE, text=True, preexec_fn=as_from_a_terminal)
    workers, ours = [], set()   # ours: the film files this render's processes hold (other tests may render too)
    for _ in range(300):   # until both workers run and the tiles are being written (at most 30 s)
        time.sleep(0.1)
        workers = _children(render.pid)
        ours |= _films_held(render.pid, *workers)
        if len(workers) >= 2 and (ours or not Path("/dev/shm").is_dir()):
            break
    time.sleep(0.5)
    ours |= _films_held(render.pid, *workers)
    render.send_signal(signal.SIGINT)
    assert render.wait(timeout=30) == 130
    assert "interrupted" in render.stderr.read()
    assert len(workers) >= 2 and not out.exists() and not [f for f in ours if f.exists()]
    time.sleep(0.5)
    assert not [pid for pid in workers if os.path.exists(f"/proc/{pid}")]


def _films_held(*pids) -> set:
    """The film files (``rtref-film-*``) that the processes ``pids`` have open or mapped."""

    held = set()
    for pid in pids:
        try:
            maps = Path(f"/proc/{pid}/maps").read_text().splitlines()
            fds = [os.readlink(p) for p in Path(f"/proc/{pid}/fd").iterdir()]
        except OSError:    # the process has ended
            continue
        held |= {Path(name) for name in [line.split(maxsplit=5)[-1] for line in maps] + fds
                 if "rtref-film-" in name}
    return held


def _children(pid: int) -> list:
    path = Path(f"/proc/{pid}/task/{pid}/children")
    return path.read_text().split() if path.exists() else []


class BrokenSampler(CenterSampler):
    """The centre sampler, but the rows from 6 on fail: a tile that raises (in a worker, with workers)."""

    type_name = "broken"

    def render_rows(self, trace, rows):
        if rows[0] >= 6:
            raise ZeroDivisionError("boom")
        return super().render_rows(trace, rows)


@pytest.mark.parametrize("workers", [1, 2])
def test_a_failing_worker_is_named_and_writes_no_file(workers, tmp_path, monkeypatch, capsys):
    from rtref import cli
    from rtref.parallel import workers as pool
    from rtref.parallel.workers import shutdown_pool

    if workers > 1 and not sys.platform.startswith("linux"):
        pytest.skip("the workers see the registered sampler only when forked")
    shutdown_pool()   # new workers, forked with the broken sampler registered (whatever threads run here)
    monkeypatch.setattr(pool, "start_method", lambda: "fork")
    monkeypatch.setitem(SAMPLERS, "broken", BrokenSampler)
    out = tmp_path / "x.png"
    argv = ["render", "whitted", "--size", "16x12", "--tile-rows", "3", "--workers", str(workers),
            "--sampler", "broken", "-o", str(out)]
    try:
        assert cli.main(argv) == 2
    finally:
        shutdown_pool()
    err = capsys.readouterr().err.strip()
    assert err.startswith("rtref: error: tile rows ") and err.endswith("ZeroDivisionError: boom")
    assert len(err.splitlines()) == 1 and not out.exists()


@pytest.fixture(scope="module")
def cluster():
    """A Dask cluster of two worker processes on this machine."""
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=":0") as cluster:
        yield cluster


def test_dask_cluster_gives_the_same_image(cluster):
    image = rtref.render(scene(), scheduler=cluster.scheduler_address, tile_rows=8).image
    np.testing.assert_array_equal(image, rtref.render(scene()).image)


def test_a_tile_failing_on_the_cluster_is_named(cluster):
    with pytest.raises(TileError, match=r"^tile rows 5\.\.9: ZeroDivisionError: boom"):
        list(run_tiles(_fail_on_second_band, [(0, 5), (5, 10)], (np.zeros((10, 2)),),
                       scheduler=cluster.scheduler_address))


def test_dask_study_gives_the_rows_of_a_local_study(cluster, tmp_path):
    from rtref import study
    from rtref.study.rows import TIMING_COLUMNS

    kw = dict(width=16, height=12, max_spp=4, samplers=("center", "jittered"), cutoffs=(0.0, 0.1),
              reference_spp=16, repeat=1, memory=False, plots=False)
    here = study.scene_study(scene(), tmp_path / "here", cache_dir=tmp_path / "cache-here", **kw)
    before = _tasks_run(cluster)
    there = study.scene_study(scene(), tmp_path / "there", cache_dir=tmp_path / "cache-there",
                              scheduler=cluster.scheduler_address, **kw)
    assert there.computed == len(here.rows) > 4
    untimed = [{k: v for k, v in r.items() if k not in TIMING_COLUMNS} for r in here.rows]
    assert [{k: v for k, v in r.items() if k not in TIMING_COLUMNS} for r in there.rows] == untimed
    [a], [b] = (list((tmp_path / f"cache-{w}").glob("*.npy")) for w in ("here", "there"))
    np.testing.assert_array_equal(np.load(a), np.load(b))
    ran = _tasks_run(cluster)
    assert ran["measure_on_worker"] - before.get("measure_on_worker", 0) == len(here.rows)
    assert ran["call"] > before.get("call", 0)  # the reference's tiles (parallel._call)


def _tasks_run(cluster) -> dict:
    """How many tasks the cluster's workers have finished, by name (tasks that reached 'memory')."""
    import distributed

    def count(dask_scheduler):
        return {name: p.state_counts["memory"] for name, p in dask_scheduler.task_prefixes.items()}

    with distributed.Client(cluster) as client:
        return client.run_on_scheduler(count)


def test_an_unreachable_scheduler_is_one_line():
    pytest.importorskip("distributed")
    from rtref.parallel import connect

    with pytest.raises(ValueError, match=r"^scheduler: no Dask scheduler answered at 'tcp://127\.0\.0\.1:9'"):
        connect("tcp://127.0.0.1:9", timeout=0.5)


def _die_on_second_band(band):
    import os

    if band[0] > 0:
        os._exit(3)   # as if killed
    return (np.ones((band[1] - band[0], 2)),), band


def test_a_worker_that_dies_is_a_tile_error():
    with pytest.raises(TileError, match=r"^tile rows [05]\.\.[49]: not rendered, a worker process died"):
        list(run_tiles(_die_on_second_band, [(0, 5), (5, 10)], (np.zeros((10, 2)),), workers=2))
    image = rtref.render(scene(), workers=2, tile_rows=8).image   # a new pool takes over
    np.testing.assert_array_equal(image, rtref.render(scene()).image)


def test_the_film_is_in_memory_only_if_it_fits(monkeypatch):
    import os
    from types import SimpleNamespace

    from rtref.parallel import workers

    monkeypatch.setattr(os, "statvfs", lambda path: SimpleNamespace(f_bavail=100, f_frsize=4096))
    assert workers._film_folder(200 * 4096) is None  # the temporary folder
    assert workers._film_folder(50 * 4096) == "/dev/shm"


def test_workers_of_another_rtref_are_refused(cluster, monkeypatch):
    from rtref.parallel import connect

    monkeypatch.setattr(rtref, "__version__", "0.0.0-other")
    with pytest.raises(ValueError, match=r"^scheduler: the workers of 'tcp://.*' run rtref .*; "
                                         r"this is rtref 0\.0\.0-other$"):
        connect(cluster.scheduler_address)


def test_a_cluster_without_workers_is_refused():
    distributed = pytest.importorskip("distributed")
    from rtref.parallel import connect

    with distributed.LocalCluster(n_workers=0, dashboard_address=":0") as empty:
        with pytest.raises(ValueError, match=r"^scheduler: the Dask scheduler at '.*' has no workers$"):
            connect(empty.scheduler_address)


def _where_i_run(_):
    import os
    import time

    time.sleep(0.3)   # long enough for every worker to take one
    return os.getpid(), sorted(os.sched_getaffinity(0))


def test_each_worker_has_a_core_of_its_own():
    import os

    from rtref.parallel import workers

    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else 1
    if not 2 <= cores <= 8:
        pytest.skip("needs Linux and 2 to 8 cores")
    workers.shutdown_pool()
    placed = dict(workers.local_pool(cores).map(_where_i_run, range(cores)))
    workers.shutdown_pool()
    assert len(placed) == cores   # one worker per core, each pinned to one core, not the same one
    assert all(len(where) == 1 for where in placed.values())
    assert len({where[0] for where in placed.values()}) == cores


def test_default_workers_keep_to_the_cpu_quota(tmp_path):
    import os

    from rtref.parallel import default_workers

    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    v2, v1 = tmp_path / "v2", tmp_path / "v1"
    v2.mkdir()
    (v1 / "cpu").mkdir(parents=True)
    (v2 / "cpu.max").write_text("max 100000\n")
    assert default_workers(str(v2)) == cores                       # no limit
    (v2 / "cpu.max").write_text("50000 100000\n")
    assert default_workers(str(v2)) == 1                           # half a CPU: one worker
    (v1 / "cpu" / "cpu.cfs_quota_us").write_text("-1\n")
    (v1 / "cpu" / "cpu.cfs_period_us").write_text("100000\n")
    assert default_workers(str(v1)) == cores
    (v1 / "cpu" / "cpu.cfs_quota_us").write_text(f"{100000 * cores + 1}\n")
    assert default_workers(str(v1)) == cores                       # a quota above the cores
    (v1 / "cpu" / "cpu.cfs_quota_us").write_text("80000\n")
    assert default_workers(str(v1)) == 1
    assert default_workers(str(tmp_path / "none")) == cores         # no cgroup files
