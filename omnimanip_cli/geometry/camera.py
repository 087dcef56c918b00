"""Pinhole camera maths in OpenCV axes (x right, y down, z forward)."""

from __future__ import annotations

import numpy as np


def backproject(depth: np.ndarray, K: np.ndarray, T_world_cam: np.ndarray, stride: int = 1
                ) -> tuple[np.ndarray, np.ndarray]:
    """World points of every valid depth pixel, and the (row, col) pixel of each.

    Returns ``(points (N, 3), pixels (N, 2))``; pixels with depth 0 or NaN are skipped.
    """
    d = np.asarray(depth, dtype=np.float64)[::stride, ::stride]
    rows, cols = np.nonzero(np.isfinite(d) & (d > 0))
    z = d[rows, cols]
    v = rows * stride
    u = cols * stride
    K = np.asarray(K, float)
    x = (u - K[0, 2]) / K[0, 0] * z
    y = (v - K[1, 2]) / K[1, 1] * z
    cam = np.stack([x, y, z], axis=1)
    T = np.asarray(T_world_cam, float)
    world = cam @ T[:3, :3].T + T[:3, 3]
    return world, np.stack([v, u], axis=1)


def project(points_world: np.ndarray, K: np.ndarray, T_world_cam: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pixel coordinates (u, v) and camera depth z of world points."""
    T = np.asarray(T_world_cam, float)
    R, t = T[:3, :3], T[:3, 3]
    cam = (np.asarray(points_world, float) - t) @ R
    z = cam[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        u = K[0, 0] * cam[:, 0] / z + K[0, 2]
        v = K[1, 1] * cam[:, 1] / z + K[1, 2]
    return np.stack([u, v], axis=1), z
