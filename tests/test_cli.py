"""The command line: renders, stats, bundled scenes and one-line errors with exit status 2."""

import sys

import numpy as np
import pytest

from rtref.cli import main
from rtref.resources import SCENES_DIR, resolve_scene_path, scene_names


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


def test_bench_times_a_compared_command_beside_the_tinyraytracer_case(capsys, tmp_path):
    import json
    import shlex

    marker = tmp_path / "ran"
    command = f"{shlex.quote(sys.executable)} -c \"open({str(marker)!r}, 'a').write('x')\""
    assert main(["bench", "--quick", "--repeat", "2", "--only", "tinyraytracer-f32", "--json",
                 "--compare", command]) == 0
    report = json.loads(capsys.readouterr().out)
    assert sorted(report) == ["tinyraytracer-f32", "tinyraytracer-f32-2workers"]
    assert marker.read_text() == "xxxx"                  # once beside each of the two renders of each case
    for row in report.values():
        assert row["compare_seconds"] > 0 and len(row["seconds_over_compare_pairs"]) == 2
        assert row["rays"]["eye"] == 128 * 96
    row = report["tinyraytracer-f32"]
    assert row["seconds_over_compare"] == pytest.approx(row["seconds"] / row["compare_seconds"])


def test_bench_compare_that_fails_is_one_line(capsys):
    assert main(["bench", "--quick", "--repeat", "1", "--only", "tinyraytracer-f32",
                 "--compare", f"{sys.executable} -c 'raise SystemExit(3)'"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "--compare" in err and "status 3" in err


def test_samples_image_shows_where_the_adaptive_sampler_spent(tmp_path):
    out, counts = tmp_path / "w.png", tmp_path / "spp.npy"
    assert main(["render", "whitted", "--size", "40x30", "--sampler", "adaptive", "--quiet",
                 "-o", str(out), "--samples-image", str(counts)]) == 0
    spp = np.load(counts)[..., 0]
    assert spp.shape == (30, 40) and spp.min() >= 1 and spp.max() > 2 * spp.min()


def _subcommands(parser):
    import argparse

    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return action.choices
    return {}


def _every_command():
    from rtref.cli import build_parser

    out = []
    for name, sub in _subcommands(build_parser()).items():
        out.append([name])
        out += [[name, inner] for inner in _subcommands(sub)]
    return out


@pytest.mark.parametrize("command", _every_command(), ids=" ".join)
def test_every_command_answers_help(command, capsys):
    assert main([*command, "-h"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("usage: rtref " + " ".join(command))


def test_every_command_that_takes_a_scene_file_takes_a_bundled_name():
    from rtref.cli import build_parser

    parser = build_parser()
    takes_scene = []
    for command in _every_command():
        sub = parser
        for name in command:
            sub = _subcommands(sub)[name]
        if any(a.dest == "scene" for a in sub._actions):
            takes_scene.append(" ".join(command))
            help_text = next(a.help for a in sub._actions if a.dest == "scene")
            assert "bundled scene" in help_text, command
    assert {"render", "view", "study", "homework render"} <= set(takes_scene)


def test_scene_names_resolve_to_the_bundled_files(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert scene_names() == sorted(p.stem for p in SCENES_DIR.glob("*.toml"))
    assert resolve_scene_path("whitted") == SCENES_DIR / "whitted.toml"
    assert resolve_scene_path("whitted.toml") == SCENES_DIR / "whitted.toml"
    (tmp_path / "whitted").write_text("")                   # a file of that name wins
    assert resolve_scene_path("whitted") == tmp_path.joinpath("whitted").relative_to(tmp_path)
    from pathlib import Path

    assert resolve_scene_path("sub/whitted") == Path("sub/whitted")   # a path is never a name


def test_render_by_bundled_name_from_another_folder(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["render", "whitted", "--size", "8x6", "--quiet"]) == 0
    assert (tmp_path / "whitted.png").exists()


def test_a_render_imports_neither_the_study_nor_the_homework_nor_colour_science(tmp_path):
    import subprocess

    code = ("import sys\nfrom rtref.cli import main\n"
            f"assert main(['render', 'whitted', '--size', '4x3', '--quiet', '-o', {str(tmp_path / 'w.png')!r}]) == 0\n"
            "heavy = [m for m in sys.modules if m.startswith(('rtref.study', 'rtref.homework', 'colour', 'scipy'))]\n"
            "assert not heavy, heavy\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "w.png").exists()


def test_the_help_lists_every_command_with_study_and_homework(capsys):
    assert main(["-h"]) == 0
    out = capsys.readouterr().out
    for name in ("render", "scenes", "optics", "bench", "study", "view", "homework"):
        assert name in out
