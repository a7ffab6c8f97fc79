"""The film: accumulating samples into pixels, sRGB encoding, and writing image files.

Files are written whole or not at all: into a temporary file beside the target, which is
then renamed into place (``os.replace`` is atomic on one file system).
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

__all__ = ["box_filter", "encode_srgb", "check_image_path", "save_image", "write_atomically", "LINEAR_SUFFIXES", "DISPLAY_SUFFIXES"]

DISPLAY_SUFFIXES = (".png", ".jpg", ".jpeg")
LINEAR_SUFFIXES = (".npy", ".tif", ".tiff")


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
    sums = np.stack([np.bincount(pixel, weights=radiance[:, c], minlength=n_pixels)
                     for c in range(3)], axis=1)
    return sums / np.maximum(count, 1)[:, None]


def encode_srgb(linear: np.ndarray) -> np.ndarray:
    """Linear RGB in ``[0, 1]`` (clipped) to 8-bit sRGB with colour-science's sRGB transfer function.

    ``V = 12.92 L`` for ``L <= 0.0031308``, else ``1.055 L^(1/2.4) - 0.055``.
    """
    import colour  # heavy: imported only when an image is encoded

    encoded = colour.cctf_encoding(np.clip(linear, 0, 1).astype(np.float64), function="sRGB")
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
        import imageio.v3 as iio

        iio.imwrite(tmp, encode_srgb(linear), extension=suffix)
