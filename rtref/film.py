"""The film: accumulating samples into pixels, sRGB encoding, and writing image files.

Files are written whole or not at all: into a temporary file beside the target, which is
then renamed into place (``os.replace`` is atomic on one file system).
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

from rtref.util.arguments import check_rows, check_size

__all__ = ["pixel_sums", "box_filter", "accumulate", "encode_srgb", "check_image_path", "save_image", "write_8bit", "write_atomically", "LINEAR_SUFFIXES", "DISPLAY_SUFFIXES"]

DISPLAY_SUFFIXES = (".png", ".jpg", ".jpeg")
LINEAR_SUFFIXES = (".npy", ".tif", ".tiff")


def pixel_sums(index: np.ndarray, values: np.ndarray, n: int, weights=None, out=None) -> np.ndarray:
    """``sums[p] = sum_{k: index[k] = p} w_k values[k]``, (n, C) float64: one ``np.bincount`` per channel.

    The one scatter-add of rtref: pixel sums of the film, and the radiance of each pixel
    sample summed over the rays of its tree. With ``out``, the sums are added into it.
    """
    if weights is not None:
        values = values * np.asarray(weights)[:, None]
    out = np.zeros((n, values.shape[1])) if out is None else out
    for c in range(values.shape[1]):
        out[:, c] += np.bincount(index, weights=values[:, c], minlength=n)
    return out


def box_filter(pixel: np.ndarray, radiance: np.ndarray, n_pixels: int) -> np.ndarray:
    """Box-filter reconstruction: each pixel is the mean of the samples that fall in it.

    ``I_pixel = (1 / n) sum_{samples s in the pixel} L_s``.

    Parameters
    ----------
    pixel : ndarray, shape (N,), int
        Flat pixel index of each sample.
    radiance : ndarray, shape (N, 3)
    n_pixels : int

    Returns
    -------
    ndarray, shape (n_pixels, 3), float64
        Pixels without samples are 0.
    """
    count = np.bincount(pixel, minlength=n_pixels)
    return pixel_sums(pixel, radiance, n_pixels) / np.maximum(count, 1)[:, None]


def accumulate(
    pixel: np.ndarray,
    values: np.ndarray,
    width: int,
    height: int,
    weights: np.ndarray | None = None,
    rows: tuple[int, int] | None = None,
) -> np.ndarray:
    """Box-filter reconstruction: the (weighted) mean of the samples of each pixel.

    Parameters
    ----------
    pixel : ndarray of int, shape (N,)
        Flat pixel index ``row * width + col`` of each sample.
    values : ndarray, shape (N, C) or (N,)
        The samples' radiance.
    width, height : int
        The image size.
    weights : ndarray, shape (N,), optional
        Sample weights. Default: all 1.
    rows : (int, int), optional
        The band of rows the samples belong to; the result is then that band.

    Returns
    -------
    ndarray, shape (r1 - r0, width, C) or (r1 - r0, width)
        ``I_p = sum_k w_k L_k / sum_k w_k`` over the samples ``k`` of pixel
        ``p``; 0 where a pixel has no sample (or zero total weight). The dtype
        of ``values`` (float32 stays float32).

    Notes
    -----
    The box filter is the reference reconstruction of the lecture: each pixel
    is the average of the samples that fall inside it. It is computed with one
    ``np.bincount`` per channel.

    Examples
    --------
    >>> accumulate(np.array([0, 0, 1]), np.array([1.0, 3.0, 5.0]), 2, 1).tolist()
    [[2.0, 5.0]]
    """
    width = check_size(width, "width")
    height = check_size(height, "height")
    r0, r1 = check_rows(rows, height)
    values = np.asarray(values)
    dtype = values.dtype if values.dtype == np.float32 else np.float64
    channels = values.reshape(len(values), -1)
    index = np.asarray(pixel, dtype=np.int64) - r0 * width
    n = (r1 - r0) * width
    w = np.ones(len(index)) if weights is None else np.asarray(weights, dtype=np.float64)
    total = np.bincount(index, weights=w, minlength=n)
    mean = pixel_sums(index, channels, n, w) / np.where(total > 0, total, 1)[:, None]
    shape = (r1 - r0, width) + values.shape[1:]
    return mean.reshape(shape).astype(dtype, copy=False)


def encode_srgb(linear: np.ndarray) -> np.ndarray:
    """Linear RGB in ``[0, 1]`` (clipped) to 8-bit sRGB: the sRGB transfer function (IEC 61966-2-1).

    ``V = 12.92 L`` for ``L <= 0.0031308``, else ``1.055 L^(1/2.4) - 0.055``; then
    ``round(255 V)``. The same numbers as colour-science's ``colour.cctf_encoding(L,
    function="sRGB")`` (``tests/test_film.py`` checks every 8-bit level), written out here
    because importing colour-science (it loads SciPy and Matplotlib) takes longer than
    rendering a small image.
    """
    x = np.clip(np.asarray(linear, dtype=np.float64), 0, 1)
    encoded = np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055)
    return np.round(encoded * 255).astype(np.uint8)


def check_image_path(path) -> Path:
    """``path`` as a Path, if its suffix names a supported format and its folder exists.

    Raises
    ------
    ValueError
        Naming the path, what was expected and what was given.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in DISPLAY_SUFFIXES + LINEAR_SUFFIXES:
        raise ValueError(f"{path}: unsupported image format {suffix or '(no suffix)'!r}; "
                         f"expected one of {', '.join(DISPLAY_SUFFIXES + LINEAR_SUFFIXES)}")
    if not path.parent.is_dir():
        raise ValueError(f"{path}: the folder {str(path.parent)!r} does not exist")
    return path


def save_image(path, linear: np.ndarray) -> Path:
    """Write a linear ``(H, W, 3)`` image; the suffix chooses the format.

    ``.png``/``.jpg``: 8-bit sRGB. ``.npy``: the linear floats as they are. ``.tif``/``.tiff``:
    linear float32 (tifffile, which scikit-image brings). The file appears whole or not at all.

    Raises
    ------
    ValueError
        For any other suffix, naming it and the supported ones.
    """
    path = check_image_path(path)
    suffix = path.suffix.lower()
    return write_atomically(path, lambda tmp: _write(tmp, suffix, linear))


def write_atomically(path, write) -> Path:
    """Call ``write(tmp)`` on a temporary file beside ``path``, then rename it to ``path``.

    The file at ``path`` is either the old one or the whole new one, never half written;
    if ``write`` raises, the temporary file is removed and the error propagates.
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=f"{path.suffix}.tmp",
                               dir=path.parent if str(path.parent) else ".")
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, _file_mode(path))   # mkstemp makes it private (0600)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def _file_mode(path: Path) -> int:
    """The permissions ``open(path, "w")`` would give: the old file's, or ``0o666`` less the umask."""
    try:
        return path.stat().st_mode & 0o777
    except FileNotFoundError:
        umask = os.umask(0o022)
        os.umask(umask)
        return 0o666 & ~umask


def _write(tmp: str, suffix: str, linear: np.ndarray) -> None:
    if suffix == ".npy":
        with open(tmp, "wb") as f:
            np.save(f, linear)
    elif suffix in (".tif", ".tiff"):
        import tifffile

        tifffile.imwrite(tmp, np.ascontiguousarray(linear, dtype=np.float32), photometric="rgb")
    else:
        write_8bit(tmp, encode_srgb(linear), "PNG" if suffix == ".png" else "JPEG")


def write_8bit(file, pixels: np.ndarray, format: str = "PNG") -> None:
    """Write 8-bit pixels, ``(H, W, 3)`` uint8, as a PNG (or a ``"JPEG"``) into ``file``.

    ``file`` is a path or a binary file object (``io.BytesIO`` for the bytes of a notebook's
    inline image). The one image writer of rtref: Pillow itself, because imageio's writer
    loads every format plugin of Pillow (50 ms a run).
    """
    from PIL import Image

    Image.fromarray(np.ascontiguousarray(pixels, dtype=np.uint8)).save(file, format=format)
