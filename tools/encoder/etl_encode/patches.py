"""Patch sets: one embedding per image region, for the chamfer metric.

A network's last feature map (EfficientNet-Lite0: 1280 × 7 × 7 at 224 px, the
``features`` output; any ONNX model's output of shape C × H × W or tokens × C
works the same) is average-pooled to a ``grid`` × ``grid`` of regions, each
region's feature projected to ``dims`` dimensions by a PCA fitted once and
saved (so that targets made later use the same projection), and unit-normalised
(declare the input ``normalized``). A frame becomes ``(grid², dims)``: a trace
is ``(n, grid², dims)``, as ``input z: f32[grid²][dims] normalized`` reads it.
"""

import hashlib

import numpy as np


def regions(features, grid):
    """``C × H × W`` (or ``tokens × C``) features → ``grid² × C``, each row the
    mean of one region (regions as ``adaptive_avg_pool2d`` bins them: row
    ``i`` spans ``floor(i·H/grid) … ceil((i+1)·H/grid)``)."""
    f = np.asarray(features, dtype=np.float64)
    if f.ndim == 4 and f.shape[0] == 1:
        f = f[0]
    if f.ndim == 2:  # tokens × C: a square grid of tokens (a ViT without its class token)
        side = int(round(np.sqrt(f.shape[0])))
        if side * side != f.shape[0]:
            raise ValueError(f"{f.shape[0]} tokens are not a square grid (drop the class token first)")
        f = f.T.reshape(f.shape[1], side, side)
    if f.ndim != 3:
        raise ValueError(f"features of shape {np.shape(features)}: expected C × H × W or tokens × C")
    c, h, w = f.shape
    if not 1 <= grid <= min(h, w):
        raise ValueError(f"a grid of {grid} needs a feature map of at least {grid} × {grid}, this is {h} × {w}")
    rows = []
    for i in range(grid):
        y0, y1 = (i * h) // grid, -((-(i + 1) * h) // grid)
        for j in range(grid):
            x0, x1 = (j * w) // grid, -((-(j + 1) * w) // grid)
            rows.append(f[:, y0:y1, x0:x1].mean(axis=(1, 2)))
    return np.stack(rows)


class Projection:
    """A PCA projection ``x ↦ (x − mean) · componentsᵀ``, fitted once and saved
    with its SHA-256, which names it in the patch traces and targets made
    through it."""

    def __init__(self, mean, components):
        self.mean = np.asarray(mean, dtype=np.float32)
        self.components = np.asarray(components, dtype=np.float32)
        if self.components.ndim != 2 or self.mean.shape != (self.components.shape[1],):
            raise ValueError(f"a projection needs mean (C,) and components (d, C), not {self.mean.shape}, {self.components.shape}")

    @property
    def dims(self):
        return self.components.shape[0]

    @property
    def sha256(self):
        h = hashlib.sha256()
        for a in (self.mean, self.components):
            h.update(np.ascontiguousarray(a, dtype="<f4").tobytes())
        return h.hexdigest()

    @staticmethod
    def fit(rows, dims):
        """The ``dims`` leading principal components of ``rows`` (n × C)."""
        x = np.asarray(rows, dtype=np.float64)
        if x.ndim != 2 or x.shape[0] < 2:
            raise ValueError(f"a PCA needs at least 2 rows of features, not {x.shape}")
        dims = min(dims, x.shape[0], x.shape[1])
        mean = x.mean(axis=0)
        _, _, vt = np.linalg.svd(x - mean, full_matrices=False)
        # A sign convention, so that the same data always gives the same file:
        # each component's largest coefficient is positive.
        vt = vt[:dims]
        vt *= np.sign(vt[np.arange(dims), np.abs(vt).argmax(axis=1)])[:, None]
        return Projection(mean, vt)

    def save(self, path):
        np.savez(path, mean=self.mean, components=self.components, sha256=np.array(self.sha256))

    @staticmethod
    def load(path):
        with np.load(path) as f:
            p = Projection(f["mean"], f["components"])
            if "sha256" in f.files and str(f["sha256"]) != p.sha256:
                raise ValueError(f"{path}: its arrays do not hash to the sha256 it records (the file was changed)")
        return p

    def apply(self, rows):
        """``n × C`` → ``n × dims``, each row unit-normalised."""
        z = (np.asarray(rows, dtype=np.float64) - self.mean) @ self.components.T.astype(np.float64)
        norms = np.linalg.norm(z, axis=1, keepdims=True)
        if np.any(norms == 0):
            raise ValueError("a region projects to zero: it cannot be unit-normalised")
        return (z / norms).astype(np.float32)


def frame_regions(encoder, rgb, grid, output="features"):
    """One image → its ``grid² × C`` region features through ``encoder``."""
    (features,) = encoder.run(rgb, [output])
    return regions(features, grid)
