"""Draw 8 x 8 stratified samples mapped to the disk: yours (left) and rtref's (right).

Each stratum of the unit square gets a colour, and a thousand random points in it are
mapped with ``concentric_disk``: the coloured cells show how the strata land on the disk
(compact cells of equal area are what a good map gives). Writes samples.png.

    python show_samples.py
"""

import numpy as np

import disk as hw
from rtref.film import save_image
from rtref.samplers import concentric_disk as rtref_concentric_disk

SIZE, CELLS, PER_CELL = 256, 8, 1000


def draw(mapping):
    rng = np.random.default_rng(0)
    cell = np.repeat(np.arange(CELLS * CELLS), PER_CELL)
    a, b = np.divmod(cell, CELLS)
    u = np.stack([(b + rng.random(len(cell))) / CELLS, (a + rng.random(len(cell))) / CELLS], axis=1)
    p = np.asarray(mapping(u))
    hue = (a * 3 + b * 5) % 8 / 8
    colour = np.stack([0.5 + 0.5 * np.cos(2 * np.pi * (hue + k / 3)) for k in range(3)], axis=1)
    image = np.zeros((SIZE, SIZE, 3))
    ij = np.clip(((p * [1, -1] + 1) / 2 * (SIZE - 1)).round().astype(int), 0, SIZE - 1)
    image[ij[:, 1], ij[:, 0]] = colour
    return image


if __name__ == "__main__":
    try:
        left = draw(hw.concentric_disk)
    except NotImplementedError:
        print("concentric_disk is not implemented yet: showing rtref's on both sides")
        left = draw(rtref_concentric_disk)
    gap = np.ones((SIZE, 8, 3))
    save_image("samples.png", np.concatenate([left, gap, draw(rtref_concentric_disk)], axis=1))
    print("wrote samples.png (left: yours, right: rtref's)")
