"""Pinhole camera maths in OpenCV axes (x right, y down, z forward): the one home of (back-)projection."""

from __future__ import annotations

import numpy as np


def backproject_pixels(depth: np.ndarray, K: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Camera-frame points of the pixels with a reading (depth > 0, finite), and their flat pixel indices."""
    d = np.asarray(depth)
    w = d.shape[1]
    flat = np.flatnonzero(np.isfinite(d) & (d > 0))
    z = d.reshape(-1)[flat].astype(np.float64)
    v, u = np.divmod(flat, w)
    K = np.asarray(K, float)
    x = (u - K[0, 2]) * z / K[0, 0]
    y = (v - K[1, 2]) * z / K[1, 1]
    return np.stack([x, y, z], axis=1), flat


def to_world(points_cam: np.ndarray, T_world_cam: np.ndarray) -> np.ndarray:
    T = np.asarray(T_world_cam, float)
    return np.asarray(points_cam, float) @ T[:3, :3].T + T[:3, 3]


def backproject(depth: np.ndarray, K: np.ndarray, T_world_cam: np.ndarray, stride: int = 1
                ) -> tuple[np.ndarray, np.ndarray]:
    """World points of every ``stride``-th valid pixel and the (row, col) of each."""
    d = np.asarray(depth)[::stride, ::stride]
    K = np.asarray(K, float)
    K_strided = np.array([[K[0, 0] / stride, 0, K[0, 2] / stride], [0, K[1, 1] / stride, K[1, 2] / stride],
                          [0, 0, 1]])
    points_cam, flat = backproject_pixels(d, K_strided)
    rows, cols = np.divmod(flat, d.shape[1])
    return to_world(points_cam, T_world_cam), np.stack([rows * stride, cols * stride], axis=1)


def project(points_world: np.ndarray, K: np.ndarray, T_world_cam: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pixel coordinates (u, v) (float, (N, 2)) and depth along the optical axis (N,) of world points."""
    T = np.asarray(T_world_cam, float)
    cam = (np.asarray(points_world, float).reshape(-1, 3) - T[:3, 3]) @ T[:3, :3]
    z = cam[:, 2]
    K = np.asarray(K, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        u = K[0, 0] * cam[:, 0] / z + K[0, 2]
        v = K[1, 1] * cam[:, 1] / z + K[1, 2]
    return np.stack([u, v], axis=1), z


# MuJoCo cameras look down their -z with y up; OpenCV cameras look down +z with y down.
OPENCV_FROM_MUJOCO = np.diag([1.0, -1.0, -1.0])


def intrinsics(width: int, height: int, fovy_deg: float) -> np.ndarray:
    """Pinhole K of a camera with vertical field of view ``fovy_deg``: square pixels, principal point at
    the pixel-grid centre ((W-1)/2, (H-1)/2), as MuJoCo renders (0.19 px reprojection error, SIM-NOTES)."""
    f = (height / 2.0) / np.tan(np.radians(fovy_deg) / 2.0)
    return np.array([[f, 0.0, (width - 1) / 2.0], [0.0, f, (height - 1) / 2.0], [0.0, 0.0, 1.0]])


def opencv_from_mujoco_rotation(R_world_mjcam: np.ndarray) -> np.ndarray:
    """World rotation of a camera in OpenCV axes from a MuJoCo camera's (``cam_xmat``)."""
    return np.asarray(R_world_mjcam, float).reshape(3, 3) @ OPENCV_FROM_MUJOCO


def mujoco_from_opencv_rotation(R_world_cvcam: np.ndarray) -> np.ndarray:
    """The inverse of :func:`opencv_from_mujoco_rotation` (the matrix is its own inverse)."""
    return np.asarray(R_world_cvcam, float).reshape(3, 3) @ OPENCV_FROM_MUJOCO


def look_at(eye: np.ndarray, target: np.ndarray, up: np.ndarray | None = None) -> np.ndarray:
    """T_world_cam with OpenCV axes (x right, y down, z forward) looking from ``eye`` at ``target``."""
    up = np.array([0.0, 0.0, 1.0]) if up is None else np.asarray(up, float)
    eye = np.asarray(eye, float)
    z = np.asarray(target, float) - eye
    z /= np.linalg.norm(z)
    x = np.cross(z, up)
    if np.linalg.norm(x) < 1e-6:  # looking along up: any horizontal x will do
        x = np.cross(z, np.array([0.0, 1.0, 0.0]))
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = x, y, z, eye
    return T
