"""Back-projection of depth images and the fused world-frame cloud of every camera."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from omnimanip_cli.environment.protocol import CameraFrame
from omnimanip_cli.geometry import camera
from omnimanip_cli.geometry.camera import backproject_pixels, to_world


@dataclass
class CameraCloud:
    """The valid pixels of one camera as world points; ``pixels`` are flat indices into its image."""

    camera: str
    points: np.ndarray  # (N, 3) world, metres
    colors: np.ndarray  # (N, 3) RGB 0..1
    pixels: np.ndarray  # (N,) int64 flat index y * W + x


@dataclass
class FusedCloud:
    """Every camera's points concatenated; ``camera_index`` says which camera a point came from."""

    points: np.ndarray  # (N, 3)
    colors: np.ndarray  # (N, 3)
    camera_index: np.ndarray  # (N,) int32 index into ``cameras``
    pixels: np.ndarray  # (N,) flat pixel index in that camera
    cameras: list[str]

    def __len__(self) -> int:
        return int(len(self.points))

    def subset(self, keep: np.ndarray) -> FusedCloud:
        return FusedCloud(self.points[keep], self.colors[keep], self.camera_index[keep], self.pixels[keep],
                          self.cameras)


def camera_cloud(frame: CameraFrame) -> CameraCloud:
    pts_cam, flat = backproject_pixels(np.asarray(frame.depth), np.asarray(frame.K, float))
    colors = np.asarray(frame.rgb).reshape(-1, 3)[flat].astype(np.float64) / 255.0
    return CameraCloud(frame.name, to_world(pts_cam, np.asarray(frame.T_world_cam, float)), colors, flat)


def fuse(frames: Sequence[CameraFrame]) -> FusedCloud:
    clouds = [camera_cloud(f) for f in frames]
    return FusedCloud(
        points=np.concatenate([c.points for c in clouds]) if clouds else np.zeros((0, 3)),
        colors=np.concatenate([c.colors for c in clouds]) if clouds else np.zeros((0, 3)),
        camera_index=np.concatenate([np.full(len(c.points), i, np.int32) for i, c in enumerate(clouds)])
        if clouds else np.zeros(0, np.int32),
        pixels=np.concatenate([c.pixels for c in clouds]) if clouds else np.zeros(0, np.int64),
        cameras=[c.camera for c in clouds],
    )


def project(points_world: np.ndarray, frame: CameraFrame) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pixel coordinates (u, v) as int, depth along the optical axis, and whether each lands in the image."""
    uv, z = camera.project(points_world, frame.K, frame.T_world_cam)
    u, v = np.round(uv[:, 0]), np.round(uv[:, 1])
    inside = (z > 1e-6) & (u >= 0) & (u < frame.width) & (v >= 0) & (v < frame.height)
    u = np.where(inside, u, 0).astype(np.int64)
    v = np.where(inside, v, 0).astype(np.int64)
    return np.stack([u, v], axis=1), z, inside


def voxel_downsample(points: np.ndarray, voxel: float) -> np.ndarray:
    """Indices of one representative point per occupied voxel (the first one), in input order."""
    if len(points) == 0:
        return np.zeros(0, np.int64)
    cells = np.floor(points / voxel).astype(np.int64)
    cells -= cells.min(axis=0)
    span = cells.max(axis=0) + 1
    keys = (cells[:, 0] * span[1] + cells[:, 1]) * span[2] + cells[:, 2]  # one integer per voxel: a 1-D unique
    _, first = np.unique(keys, return_index=True)
    return np.sort(first)
