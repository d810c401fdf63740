#!/usr/bin/env python3
"""The planning world's views as patch sets, for chamfer (docs/PLANNING.md).

The same mosaic, camera and grid of positions as make_world.py; each view
is EfficientNet-Lite0's last feature map (1280 × 7 × 7, before pooling)
average-pooled to 2 × 2 regions, each region projected by one PCA fitted
over every region of the world's views to 16 dimensions, then
unit-normalised: a view is a set of 4 unit patches of 16 floats, 64 floats
in all as in world.npz (tools/encoder's `encode.py patches`, here over a
grid of crops instead of a video).

Writes patches.npz (grid: rows × cols × 4 × 16; meta as world.npz's, plus
the variance the 16 components keep), patches-pca.npz (the projection, with
its SHA-256) and targets/patches/*.npz (each place's view as one patch set,
the eight hazard views as a set of them; each records the projection's
SHA-256, which the compiler checks).

    target/ci-python/bin/python examples/world/make_patches.py
"""

import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "tools", "encoder"))
sys.path.insert(0, HERE)

from etl_encode import image, patches  # noqa: E402
from make_world import CROP, HAZARDS, PLACES, STEP, crops, grid_positions, mosaic  # noqa: E402

GRID = 2
DIMS = 16


def main():
    world = mosaic()
    height, width = world.shape[:2]
    xs, ys = grid_positions(world)
    encoder = image.ImageEncoder(output="features")
    regions = np.zeros((len(ys), len(xs), GRID * GRID, 1280), dtype=np.float32)
    for i, j, crop in crops(world):
        regions[i, j] = patches.frame_regions(encoder, crop, GRID)
    flat = regions.reshape(-1, 1280)
    projection = patches.Projection.fit(flat, DIMS)
    centred = flat.astype(np.float64) - projection.mean
    kept = float(np.linalg.norm(centred @ projection.components.T.astype(np.float64)) ** 2 / np.linalg.norm(centred) ** 2)
    grid = projection.apply(flat).reshape(len(ys), len(xs), GRID * GRID, DIMS)
    meta = np.array([xs[0], ys[0], STEP, CROP, width, height, kept], dtype=np.float32)
    np.savez(os.path.join(HERE, "patches.npz"), grid=grid, meta=meta)
    projection.save(os.path.join(HERE, "patches-pca.npz"))
    out = os.path.join(HERE, "targets", "patches")
    os.makedirs(out, exist_ok=True)
    digest = np.frombuffer(bytes.fromhex(projection.sha256), dtype=np.uint8)

    def view(x, y):
        return grid[(y - ys[0]) // STEP, (x - xs[0]) // STEP]

    def save(name, array):
        np.savez(os.path.join(out, f"{name}.npz"), target=np.ascontiguousarray(array, dtype=np.float32), projection_sha256=digest)

    for name, (x, y) in PLACES.items():
        save(name, view(x, y))
    save("hazards", np.stack([view(x, y) for x, y in HAZARDS]))
    print(
        f"patches: grid {len(xs)} x {len(ys)} views of {GRID * GRID} patches, {DIMS} dims keep {kept:.1%} "
        f"of the regions' variance; projection sha256 {projection.sha256[:16]}…"
    )


if __name__ == "__main__":
    main()
