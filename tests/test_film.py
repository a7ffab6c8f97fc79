"""Film: box filter, sRGB encoding, and files written whole or not at all."""

import numpy as np
import pytest

from rtref import film


def test_box_filter_is_the_mean_of_each_pixel():
    pixel = np.array([0, 0, 1, 2, 2, 2])
    radiance = np.arange(18, dtype=float).reshape(6, 3)
    out = film.box_filter(pixel, radiance, 4)
    np.testing.assert_allclose(out[0], radiance[:2].mean(0))
    np.testing.assert_allclose(out[2], radiance[3:].mean(0))
    np.testing.assert_array_equal(out[3], 0)


def test_srgb_encoding_matches_the_standard():
    linear = np.array([0.0, 0.0031308, 0.18, 0.5, 1.0, 2.0])
    encoded = film.encode_srgb(linear)
    expected = np.where(linear <= 0.0031308, 12.92 * linear, 1.055 * np.minimum(linear, 1) ** (1 / 2.4) - 0.055)
    np.testing.assert_array_equal(encoded, np.round(expected * 255).astype(np.uint8))
    assert encoded[2] == 118   # mid grey 0.18 -> 118


def test_srgb_encoding_is_colour_sciences_to_the_8_bit_level():
    import colour

    # a dense ramp, the levels' rounding boundaries and the knee of the curve, where a
    # difference of one ulp would show
    boundaries = colour.cctf_decoding((np.arange(256) + 0.5) / 255, function="sRGB")
    linear = np.concatenate([np.linspace(0, 1, 200_001), boundaries, np.nextafter(boundaries, 0),
                             np.nextafter(boundaries, 1), [0.0031308, np.nextafter(0.0031308, 1)]])
    reference = np.round(colour.cctf_encoding(np.clip(linear, 0, 1), function="sRGB") * 255).astype(np.uint8)
    np.testing.assert_array_equal(film.encode_srgb(linear), reference)


@pytest.mark.parametrize("suffix", [".png", ".npy", ".tiff"])
def test_files_round_trip(tmp_path, suffix):
    image = np.random.default_rng(0).random((6, 5, 3))
    path = film.save_image(tmp_path / f"x{suffix}", image)
    if suffix == ".npy":
        np.testing.assert_array_equal(np.load(path), image)
    elif suffix == ".tiff":
        import tifffile

        np.testing.assert_array_equal(tifffile.imread(path), image.astype(np.float32))
    else:
        import imageio.v3 as iio

        np.testing.assert_array_equal(iio.imread(path), film.encode_srgb(image))
    assert [p.name for p in tmp_path.iterdir()] == [path.name]   # no temporary left behind


def test_8_bit_pixels_go_into_a_file_object_as_a_png_or_a_jpeg():
    import io

    import imageio.v3 as iio

    pixels = np.random.default_rng(1).integers(0, 256, (4, 5, 3), dtype=np.uint8)
    png = io.BytesIO()
    film.write_8bit(png, pixels)
    assert png.getvalue().startswith(b"\x89PNG\r\n\x1a\n")
    np.testing.assert_array_equal(iio.imread(png.getvalue()), pixels)
    jpeg = io.BytesIO()
    film.write_8bit(jpeg, np.full((8, 8, 3), 128, np.uint8), "JPEG")
    assert jpeg.getvalue().startswith(b"\xff\xd8") and iio.imread(jpeg.getvalue()).shape == (8, 8, 3)


def test_a_failed_write_leaves_no_file(tmp_path, monkeypatch):
    target = tmp_path / "out.png"
    target.write_bytes(b"old")

    def boom(tmp, suffix, linear):
        open(tmp, "wb").write(b"half")
        raise RuntimeError("disk full")

    monkeypatch.setattr(film, "_write", boom)
    with pytest.raises(RuntimeError):
        film.save_image(target, np.zeros((2, 2, 3)))
    assert target.read_bytes() == b"old"            # the old file is untouched
    assert [p.name for p in tmp_path.iterdir()] == ["out.png"]


def test_unsupported_suffix_names_it(tmp_path):
    with pytest.raises(ValueError, match=r"\.bmp"):
        film.save_image(tmp_path / "x.bmp", np.zeros((2, 2, 3)))
    assert not list(tmp_path.iterdir())


def test_a_written_file_has_the_usual_permissions(tmp_path):
    import os

    umask = os.umask(0o027)
    try:
        new = film.save_image(tmp_path / "new.png", np.zeros((2, 3, 3)))
        assert new.stat().st_mode & 0o777 == 0o640  # 0666 less the umask, not mkstemp's 0600
        old = tmp_path / "old.png"
        old.write_bytes(b"")
        old.chmod(0o604)
        film.save_image(old, np.zeros((2, 3, 3)))
        assert old.stat().st_mode & 0o777 == 0o604  # an overwritten file keeps its permissions
    finally:
        os.umask(umask)
