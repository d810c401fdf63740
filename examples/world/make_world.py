#!/usr/bin/env python3
"""Builds the planning world: a camera that moves over a large real image.

The image is a 3 × 2 mosaic of scikit-image's photos (each 320 × 320):

    cat (chelsea)   coffee    rocket
    astronaut       retina    galaxies (hubble_deep_field)

The camera sees a 160 × 160 crop centred on its position. Crops on a grid of
positions 20 px apart are encoded by EfficientNet-Lite0 (tools/encoder), and the
1280-d features are projected on their 64 leading principal components over the
world and unit-normalised: the world's embedding space. A fixed linear map
after the encoder, as a world model's latent space is in the paper. Between
grid points the planner's world interpolates bilinearly (etl-plan's
`world`).

Writes targets/*.npy (one view per place, and the eight hazard views as one
target set), world.npz (grid: gy × gx × 64; meta: x0, y0, step, crop, width, height,
variance kept) and world.jpg (the mosaic at half size, for plots).

    ETL_PYTHON=/tmp/etl-py/bin/python; $ETL_PYTHON examples/world/make_world.py
"""

import os
import sys

import cv2
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "tools", "encoder"))

from etl_encode import image  # noqa: E402

TILE = 320
LAYOUT = [["chelsea", "coffee", "rocket"], ["astronaut", "retina", "hubble_deep_field"]]
CROP = 160
STEP = 20
DIMS = 64
# Places (the centre of each photo) and hazards (eight views in the middle
# column, leaving a door at the seam between coffee and retina), all grid points.
PLACES = {
    "cat": (160, 160),
    "coffee": (480, 160),
    "rocket": (800, 160),
    "astronaut": (160, 480),
    "retina": (480, 480),
    "galaxies": (800, 480),
}
HAZARDS = [(440, 120), (520, 120), (440, 200), (520, 200), (440, 440), (520, 440), (440, 520), (520, 520)]


def square(rgb):
    h, w = rgb.shape[:2]
    side = min(h, w)
    top, left = (h - side) // 2, (w - side) // 2
    return cv2.resize(rgb[top : top + side, left : left + side], (TILE, TILE), interpolation=cv2.INTER_AREA)


def mosaic():
    rows = [np.hstack([square(image.load_image(f"skimage:{name}")) for name in row]) for row in LAYOUT]
    return np.vstack(rows)


def grid_positions(world):
    """The camera positions of the grid: xs, ys (pixels, STEP apart)."""
    height, width = world.shape[:2]
    half = CROP // 2
    return np.arange(half, width - half + 1, STEP), np.arange(half, height - half + 1, STEP)


def crops(world):
    """Every grid view as (row, col, crop), row by row, with progress on stderr."""
    xs, ys = grid_positions(world)
    half = CROP // 2
    for i, y in enumerate(ys):
        for j, x in enumerate(xs):
            yield i, j, world[y - half : y + half, x - half : x + half]
        print(f"\rrow {i + 1}/{len(ys)}", end="", file=sys.stderr, flush=True)
    print(file=sys.stderr)


def main():
    world = mosaic()
    height, width = world.shape[:2]
    xs, ys = grid_positions(world)
    encoder = image.ImageEncoder(unit=True)
    feats = np.zeros((len(ys), len(xs), 1280), dtype=np.float64)
    for i, j, crop in crops(world):
        feats[i, j] = encoder.encode(crop)
    flat = feats.reshape(-1, 1280)
    mean = flat.mean(axis=0)
    # Principal axes by SVD (deterministic up to sign; fix the sign by the largest entry).
    _, s, vt = np.linalg.svd(flat - mean, full_matrices=False)
    basis = vt[:DIMS]
    basis *= np.sign(basis[np.arange(DIMS), np.abs(basis).argmax(axis=1)])[:, None]
    kept = float((s[:DIMS] ** 2).sum() / (s**2).sum())
    z = (flat - mean) @ basis.T
    z /= np.linalg.norm(z, axis=1, keepdims=True)
    grid = z.reshape(len(ys), len(xs), DIMS).astype(np.float32)
    meta = np.array([xs[0], ys[0], STEP, CROP, width, height, kept], dtype=np.float32)
    np.savez(os.path.join(HERE, "world.npz"), grid=grid, meta=meta)
    os.makedirs(os.path.join(HERE, "targets"), exist_ok=True)

    def view(x, y):
        return grid[(y - ys[0]) // STEP, (x - xs[0]) // STEP]

    for name, (x, y) in PLACES.items():
        np.save(os.path.join(HERE, "targets", f"{name}.npy"), view(x, y))
    np.save(os.path.join(HERE, "targets", "hazards.npy"), np.stack([view(x, y) for x, y in HAZARDS]))
    small = cv2.resize(world, (width // 2, height // 2), interpolation=cv2.INTER_AREA)
    cv2.imwrite(os.path.join(HERE, "world.jpg"), cv2.cvtColor(small, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, 85])
    print(f"world {width} x {height}, grid {len(xs)} x {len(ys)} views, {DIMS} dims keep {kept:.1%} of the variance")


if __name__ == "__main__":
    main()
