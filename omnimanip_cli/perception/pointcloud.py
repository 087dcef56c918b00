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


# Depth post-processing, as a depth camera's SDK offers it. Readings are compared in log depth: the
# step between neighbouring pixels of one surface is a share of the distance (a pixel's footprint
# grows with it), so one relative tolerance holds near and far.
LOG_DEPTH_UNIT = 5000.0  # int16 code = this * ln(z / LOG_DEPTH_MIN_M): 0.1 m .. 30 m fit
LOG_DEPTH_MIN_M = 0.1
SPECKLE_MAX_STEP = 0.03  # neighbours whose depths differ by less than this share connect
SPECKLE_MAX_AREA = 2e-4  # connected patches smaller than this share of the image are dropped
SMOOTH_KERNEL = 5  # median window of the edge-preserving smoothing, pixels
SMOOTH_MIN_NOISE = 5e-4  # relative depth noise below which the image is not smoothed (an exact render)
FAR_EDGE_STEP = SPECKLE_MAX_STEP  # a neighbour this share nearer makes a pixel the far side of an edge


def far_side_of_edge(code: np.ndarray, step: int) -> np.ndarray:
    """Pixels with a reading and an 8-neighbour nearer by more than ``step`` (int16 log-depth codes, 0 no
    reading) beyond what the neighbour's own surface slopes by (the next pixel on): the far side of a
    depth edge, where a stereo camera's matching window straddles both surfaces. A reading there lies
    anywhere between them (a flying pixel); one within the speckle tolerance of the background survives
    the speckle filter and, near the table, stands a few millimetres above it beside the object,
    stretching the object's footprint. A surface seen at a grazing angle steps as much from pixel to
    pixel, but evenly: no edge. What is lost is one pixel of background around each near surface."""
    h, w = code.shape
    depth = code.astype(np.int32)
    padded = np.pad(depth, 2)  # 0: no reading
    out = np.zeros((h, w), bool)
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            if not (dy or dx):
                continue
            n1 = padded[2 + dy:2 + dy + h, 2 + dx:2 + dx + w]
            n2 = padded[2 + 2 * dy:2 + 2 * dy + h, 2 + 2 * dx:2 + 2 * dx + w]
            jump = depth - n1
            slope = np.where(n2 > 0, np.abs(n1 - n2), 0)
            out |= (n1 > 0) & (jump > step) & (jump - slope > step)
    return (depth > 0) & out


def relative_noise(log_depth: np.ndarray, valid: np.ndarray, step: float) -> float:
    """Robust estimate of the per-pixel depth noise as a share of the depth: the spread of the second
    difference along rows, on pixels whose three readings lie on one surface."""
    a, b, c = log_depth[:, :-2], log_depth[:, 1:-1], log_depth[:, 2:]
    ok = valid[:, :-2] & valid[:, 1:-1] & valid[:, 2:]
    r = (a - 2.0 * b + c)[ok]
    r = r[np.abs(r) < step]
    if len(r) < 100:
        return 0.0
    return float(1.4826 * np.median(np.abs(r - np.median(r))) / np.sqrt(6.0) / LOG_DEPTH_UNIT)


def clean_depth(depth: np.ndarray) -> np.ndarray:
    """Depth with speckle (isolated patches: flying pixels, mixed pixels at edges) removed, then, when
    the readings are noisy, a median over each pixel's neighbourhood where it agrees with the pixel
    (edges stay sharp); 0 stays no reading."""
    import cv2

    d = np.asarray(depth, np.float32)
    valid = np.isfinite(d) & (d > 0)
    if not valid.any():
        return np.where(valid, d, 0.0).astype(np.float32)
    log = _log_depth(d, valid)
    code = np.round(log).astype(np.int16)
    step = int(round(LOG_DEPTH_UNIT * SPECKLE_MAX_STEP))
    cv2.filterSpeckles(code, 0, max(4, int(SPECKLE_MAX_AREA * d.size)), step)
    keep = code > 0
    if SMOOTH_KERNEL > 1 and relative_noise(log, keep, step) >= SMOOTH_MIN_NOISE:
        smoothed = cv2.medianBlur(np.where(keep, log, 0.0).astype(np.float32), SMOOTH_KERNEL)
        log = np.where(keep & (np.abs(smoothed - log) <= step), smoothed, log)
    out = np.zeros(d.shape, np.float32)
    out[keep] = LOG_DEPTH_MIN_M * np.exp(log[keep] / LOG_DEPTH_UNIT)
    return out


def _log_depth(d: np.ndarray, valid: np.ndarray) -> np.ndarray:
    log = np.zeros(d.shape, np.float32)
    log[valid] = LOG_DEPTH_UNIT * np.log(np.clip(d[valid], LOG_DEPTH_MIN_M * 1.0001, 30.0) / LOG_DEPTH_MIN_M)
    return log


def far_edge_pixels(depth: np.ndarray) -> np.ndarray:
    """(H, W) bool: the raw readings on the far side of a depth edge (:func:`far_side_of_edge`). Segment
    leaves them out of an object's shape descriptors: a flying pixel there that took a depth within the
    speckle tolerance of the table stands a few millimetres above it beside the object and stretches
    the object's footprint."""
    d = np.asarray(depth, np.float32)
    valid = np.isfinite(d) & (d > 0)
    code = np.round(_log_depth(d, valid)).astype(np.int16)
    return far_side_of_edge(code, int(round(LOG_DEPTH_UNIT * FAR_EDGE_STEP)))


def camera_cloud(frame: CameraFrame) -> CameraCloud:
    pts_cam, flat = backproject_pixels(clean_depth(np.asarray(frame.depth)), np.asarray(frame.K, float))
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
