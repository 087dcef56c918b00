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


def free_space_violations(world: np.ndarray, frames: Sequence[CameraFrame], margin: float,
                          missing_is_free: bool = True) -> np.ndarray:
    """True for points some camera saw through: projected in front of its depth reading, or, with
    ``missing_is_free``, where it read nothing. Without it a pixel with no reading tells nothing: a stereo camera
    loses the surfaces it sees at grazing angles (a jar's side seen from above), at depth edges and in its
    shadow band, so an absent reading is no sight of free space."""
    bad = np.zeros(len(world), bool)
    for frame in frames:
        uv, z, inside = project(world, frame)
        depth = np.asarray(frame.depth)[uv[:, 1], uv[:, 0]]
        seen_through = (depth > 0) & (z < depth - margin)
        if missing_is_free:
            seen_through |= depth <= 0
        bad |= inside & seen_through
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
             frames: Sequence[CameraFrame], *, tolerance: float, voxel: float, margin: float,
             sweep_missing_is_free: bool = False) -> CompletedCloud:
    """Observed points plus the symmetric copies that no camera contradicts (:func:`free_space_violations`).

    A rotational sweep's copies lie on the fitted body's own surface, where a camera that has no reading saw
    it at a grazing angle (the side of a jar seen from above lost 56 percent of its sweep that way, and the
    jar's axis moved 3 cm toward its seen side); unless ``sweep_missing_is_free``, such a pixel does not carve
    them. Mirror copies can land anywhere, e.g. in the shadow under a cabinet's handle bar, which filled turned
    the cabinet's footprint from a box into something else: where a camera read nothing they are dropped."""
    fit = fit_rotational(local, normals_local)
    body_of = body_mask(local, fit, tolerance) if fit is not None else None
    # a body of revolution explains most points; a handle or a spout is a small remainder
    if fit is not None and fit.spread <= tolerance and body_of.mean() >= MIN_BODY_SHARE:
        body = local[body_of]
        r_max = float(np.max(np.linalg.norm(body[:, :2] - fit.center, axis=1))) if len(body) else 0.0
        extra = _rotate_about(body, fit.center, voxel / max(r_max, voxel)) if len(body) else np.zeros((0, 3))
        kind: Completion = "rotational"
        axis = fit.center
        missing_is_free = sweep_missing_is_free
    else:
        extra, kind, axis = mirror_copies(local), "mirror", None
        missing_is_free = True
    extra = extra[voxel_downsample(extra, voxel / 2.0)]  # the sweep repeats points; the surface needs one a voxel
    world = extra @ T_world_local[:3, :3].T + T_world_local[:3, 3]
    keep = ~free_space_violations(world, frames, margin, missing_is_free)
    extra = extra[keep]
    if len(extra) == 0:
        kind = "none"
    return CompletedCloud(local=np.concatenate([local, extra]), completion=kind, axis=axis)


SUPPORT_BODY_RADIUS = 0.012  # m: footprint parts narrower than ~2.4 cm (a handle, a spout) overhang: no fill


def support_fill(local: np.ndarray, T_world_local: np.ndarray, frames: Sequence[CameraFrame], *, voxel: float,
                 margin: float, gap: float, others_local: np.ndarray | None = None) -> np.ndarray:
    """Points filling the unseen space between a cloud seen without its foot and the support plane (local z = 0).

    An object rests on the plane: when its lowest seen point is more than ``gap`` above it (a cabinet seen from
    above shows its top and its drawer's floor, nothing of its sides), the columns under its body are solid down
    to the plane. Not filled: thin parts of the footprint (a handle's underside is open), columns above another
    instance's points (the object rests on that one), and any point a camera saw through (free space)."""
    empty = np.zeros((0, 3))
    if len(local) < 10 or float(np.percentile(local[:, 2], 1)) <= gap:
        return empty
    lo = local[:, :2].min(axis=0)
    ij = np.floor((local[:, :2] - lo) / voxel).astype(np.int64)
    shape = tuple(ij.max(axis=0) + 1)
    lowest = np.full(shape, np.inf)
    np.minimum.at(lowest, (ij[:, 0], ij[:, 1]), local[:, 2])
    from scipy import ndimage

    seen = np.isfinite(lowest)
    closed = ndimage.binary_closing(seen, np.ones((3, 3), bool), border_value=0) | seen
    r = max(1, int(round(SUPPORT_BODY_RADIUS / voxel)))
    disk = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * r + 1, 2 * r + 1))
    body = cv2.morphologyEx(closed.astype(np.uint8), cv2.MORPH_OPEN, disk).astype(bool)
    # a cell the closing added takes the lowest surface of its neighbours
    top = np.where(seen, lowest, ndimage.minimum_filter(np.where(seen, lowest, np.inf), size=3))
    body &= np.isfinite(top)
    if others_local is not None and len(others_local):
        oij = np.floor((others_local[:, :2] - lo) / voxel).astype(np.int64)
        inside = np.all((oij >= 0) & (oij < np.asarray(shape)), axis=1)
        oij, oz = oij[inside], others_local[inside, 2]
        below = oz < top[oij[:, 0], oij[:, 1]] - voxel
        under = np.zeros(shape, bool)
        under[oij[below, 0], oij[below, 1]] = True
        body &= ~ndimage.binary_dilation(under, np.ones((3, 3), bool))
    cells = np.argwhere(body)
    if len(cells) == 0:
        return empty
    heights = top[cells[:, 0], cells[:, 1]]
    levels = np.maximum(0, np.floor(heights / voxel).astype(np.int64))  # z = 0, voxel, ... below the seen surface
    rep = np.repeat(np.arange(len(cells)), levels)
    if len(rep) == 0:
        return empty
    z = (np.arange(len(rep)) - np.repeat(np.cumsum(levels) - levels, levels)) * voxel
    xy = lo + (cells[rep] + 0.5) * voxel
    fill = np.column_stack([xy, z])
    world = fill @ T_world_local[:3, :3].T + T_world_local[:3, 3]
    return fill[~free_space_violations(world, frames, margin)]
