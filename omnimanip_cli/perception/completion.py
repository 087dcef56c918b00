"""Symmetry-aware completion of a partial object cloud, checked against what the cameras saw.

Rotational: the body (points near the outer-radius profile) is swept about the fitted vertical
axis; parts off the profile (handle, spout) stay as observed. Mirror: the cloud is reflected about
the two vertical planes of its footprint rectangle. Either way, a completed point that a camera
would have seen in front of its observed surface (free space) contradicts the view and is dropped.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import cv2
import numpy as np

from omnimanip_cli.environment.protocol import CameraFrame
from omnimanip_cli.perception.pointcloud import project, voxel_downsample
from omnimanip_cli.perception.symmetry import RotationalFit, fit_rotational

Completion = Literal["rotational", "mirror", "none"]
MIN_BODY_SHARE = 0.75


@dataclass
class CompletedCloud:
    local: np.ndarray  # (N, 3) points in the gravity-aligned local frame, observed + completed
    completion: Completion
    axis: np.ndarray | None  # (2,) rotational axis in local xy


def free_space_violations(world: np.ndarray, frames: Sequence[CameraFrame], margin: float) -> np.ndarray:
    """True for points some camera saw through: projected in front of its depth reading, or where it read nothing."""
    bad = np.zeros(len(world), bool)
    for frame in frames:
        uv, z, inside = project(world, frame)
        depth = np.asarray(frame.depth)[uv[:, 1], uv[:, 0]]
        bad |= inside & ((depth <= 0) | (z < depth - margin))
    return bad


def _rotate_about(local: np.ndarray, center: np.ndarray, step: float) -> np.ndarray:
    """Copies of ``local`` rotated about the vertical axis at ``center`` by multiples of ``step`` (rad)."""
    n = max(1, int(np.ceil(2 * np.pi / step)))
    rel = local[:, :2] - center
    out = []
    for k in range(n):
        c, s = np.cos(k * 2 * np.pi / n), np.sin(k * 2 * np.pi / n)
        xy = rel @ np.array([[c, s], [-s, c]]) + center
        out.append(np.column_stack([xy, local[:, 2]]))
    return np.concatenate(out)


def body_mask(local: np.ndarray, fit: RotationalFit, tolerance: float) -> np.ndarray:
    """Points within the outer-radius profile (plus tolerance): the body of revolution, not the handle."""
    r = np.linalg.norm(local[:, :2] - fit.center, axis=1)
    return r <= fit.radius_at(local[:, 2]) * (1.0 + tolerance) + 0.002


def mirror_copies(local: np.ndarray) -> np.ndarray:
    """Reflections about the two vertical planes of the footprint's min-area rectangle, and both."""
    (cx, cy), _, angle = cv2.minAreaRect(local[:, :2].astype(np.float32))
    a = np.radians(angle)
    d1, d2 = np.array([np.cos(a), np.sin(a)]), np.array([-np.sin(a), np.cos(a)])
    c = np.array([cx, cy])
    rel = local[:, :2] - c
    u, v = rel @ d1, rel @ d2
    out = []
    for su, sv in ((-1, 1), (1, -1), (-1, -1)):
        xy = c + np.outer(su * u, d1) + np.outer(sv * v, d2)
        out.append(np.column_stack([xy, local[:, 2]]))
    return np.concatenate(out)


def complete(local: np.ndarray, normals_local: np.ndarray | None, T_world_local: np.ndarray,
             frames: Sequence[CameraFrame], *, tolerance: float, voxel: float, margin: float) -> CompletedCloud:
    """Observed points plus the symmetric copies that no camera contradicts."""
    fit = fit_rotational(local, normals_local)
    body_of = body_mask(local, fit, tolerance) if fit is not None else None
    # a body of revolution explains most points; a handle or a spout is a small remainder
    if fit is not None and fit.spread <= tolerance and body_of.mean() >= MIN_BODY_SHARE:
        body = local[body_of]
        r_max = float(np.max(np.linalg.norm(body[:, :2] - fit.center, axis=1))) if len(body) else 0.0
        extra = _rotate_about(body, fit.center, voxel / max(r_max, voxel)) if len(body) else np.zeros((0, 3))
        kind: Completion = "rotational"
        axis = fit.center
    else:
        extra, kind, axis = mirror_copies(local), "mirror", None
    extra = extra[voxel_downsample(extra, voxel / 2.0)]  # the sweep repeats points; the surface needs one a voxel
    world = extra @ T_world_local[:3, :3].T + T_world_local[:3, 3]
    keep = ~free_space_violations(world, frames, margin)
    extra = extra[keep]
    if len(extra) == 0:
        kind = "none"
    return CompletedCloud(local=np.concatenate([local, extra]), completion=kind, axis=axis)
