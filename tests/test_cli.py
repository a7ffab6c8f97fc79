"""The command line: renders, stats, bundled scenes and one-line errors with exit status 2."""

import numpy as np
import pytest

from rtref.cli import SCENES_DIR, main


def test_render_writes_a_png_and_prints_stats(tmp_path, capsys):
    out = tmp_path / "w.png"
    assert main(["render", "whitted", "-o", str(out), "--size", "40x30", "--stats", "--quiet"]) == 0
    printed = capsys.readouterr().out
    assert out.exists() and out.stat().st_size > 100
    assert "eye" in printed and "1,200" in printed and "effects:" in printed
    import imageio.v3 as iio

    assert iio.imread(out).shape == (30, 40, 3)


def test_render_flags_reach_the_renderer(tmp_path, capsys):
    out = tmp_path / "d.npy"
    main(["render", str(SCENES_DIR / "bounces.toml"), "-o", str(out), "--size", "16x12",
          "--depth", "0", "--float32", "--stats"])
    image = np.load(out)
    assert image.dtype == np.float32 and image.shape == (12, 16, 3)
    assert "reflection" not in capsys.readouterr().out.split("effects:")[0]


@pytest.mark.parametrize("argv, message", [
    (["render", "whitted", "--size", "axb"], "WIDTHxHEIGHT"),
    (["render", "whitted", "--spp", "x"], "--spp"),
    (["render", "no_such_scene.toml"], "no_such_scene.toml"),
    (["render", "whitted", "--sampler", "magic"], "--sampler"),
    (["render", "whitted", "-o", "out.bmp", "--size", "4x4"], "unsupported image format"),
    (["render", "whitted", "--depth", "-1", "--size", "4x4"], "max_depth"),
    (["bogus"], "bogus"),
])
def test_bad_input_is_one_line_and_exit_2(argv, message, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


def test_invalid_scene_file_is_one_line(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text('[camera]\nfvo = 30\n')
    assert main(["render", str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "fvo" in err and "did you mean 'fov'" in err and "bad.toml" in err


def test_scenes_lists_every_bundled_scene(capsys):
    assert main(["scenes"]) == 0
    out = capsys.readouterr().out
    for name in ("whitted", "bounces", "refraction_dense", "refraction_rare", "bench_spheres"):
        assert name in out


def test_bench_quick_runs(capsys):
    assert main(["bench", "--quick", "--repeat", "1", "--only", "whitted-f32", "--json"]) == 0
    import json

    report = json.loads(capsys.readouterr().out)
    row = report["whitted-f32"]
    assert row["rays"]["eye"] == 128 * 96 and row["rays_per_second"] > 0


def test_samples_image_shows_where_the_adaptive_sampler_spent(tmp_path):
    out, counts = tmp_path / "w.png", tmp_path / "spp.npy"
    assert main(["render", "whitted", "--size", "40x30", "--sampler", "adaptive", "--quiet",
                 "-o", str(out), "--samples-image", str(counts)]) == 0
    spp = np.load(counts)[..., 0]
    assert spp.shape == (30, 40) and spp.min() >= 1 and spp.max() > 2 * spp.min()
