"""A seeded RANSAC plane fit in numpy: the same points give the same plane on every run (open3d's parallel
RANSAC does not, which made segment's output differ between identical runs)."""

from __future__ import annotations

import numpy as np

SCORE_SAMPLE = 20000  # points an hypothesis is scored on (all of them when fewer)


def ransac_plane(points: np.ndarray, distance: float, iterations: int, seed: int = 0) -> np.ndarray:
    """Indices of the inliers (|n.x + d| < distance) of the best of ``iterations`` three-point hypotheses."""
    pts = np.asarray(points, float)
    n = len(pts)
    if n < 3:
        return np.zeros(0, np.int64)
    rng = np.random.default_rng(seed)
    score = pts if n <= SCORE_SAMPLE else pts[rng.choice(n, SCORE_SAMPLE, replace=False)]
    tri = pts[rng.integers(0, n, size=(iterations, 3))]
    normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    norm = np.linalg.norm(normals, axis=1)
    ok = norm > 1e-12
    if not ok.any():
        return np.zeros(0, np.int64)
    normals = normals[ok] / norm[ok, None]
    offsets = -np.einsum("ij,ij->i", normals, tri[ok, 0])
    best, best_count = 0, -1
    for start in range(0, len(normals), 64):  # batches keep the distance matrix small
        d = np.abs(score @ normals[start:start + 64].T + offsets[start:start + 64])
        counts = (d < distance).sum(axis=0)
        k = int(np.argmax(counts))
        if counts[k] > best_count:
            best, best_count = start + k, int(counts[k])
    return np.flatnonzero(np.abs(pts @ normals[best] + offsets[best]) < distance).astype(np.int64)
