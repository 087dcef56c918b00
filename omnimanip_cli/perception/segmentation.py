"""Geometric instance segmentation: support plane, clusters standing on it, masks in every camera."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import cKDTree

from omnimanip_cli.environment.protocol import CameraFrame
from omnimanip_cli.perception.clustering import euclidean_clusters
from omnimanip_cli.perception.config import GeometricSegmentParams
from omnimanip_cli.perception.descriptors import ShapeDescriptors, color_name, robust_color, shape_descriptors
from omnimanip_cli.perception.errors import NothingOnPlaneError
from omnimanip_cli.perception.masks import label_image
from omnimanip_cli.perception.plane import Plane, fit_support_plane
from omnimanip_cli.perception.pointcloud import FusedCloud, camera_cloud, fuse, voxel_downsample


@dataclass
class SegmentedInstance:
    id: int
    points: np.ndarray  # (N, 3) world points of its pixels in every camera
    colors: np.ndarray  # (N, 3) 0..1
    viewpoints: np.ndarray  # (N, 3) centre of the camera that saw each point
    shape: ShapeDescriptors
    mean_color: np.ndarray
    color_name: str
    pixels: dict[str, int]
    label: str | None = None
    flagged: str | None = None


@dataclass
class SceneSegmentation:
    plane: Plane
    instances: list[SegmentedInstance]
    labels: dict[str, np.ndarray]  # camera -> int32 (H, W), 0 background, value = instance id
    skipped: list[str] = field(default_factory=list)


def instance_cloud(fused: FusedCloud, frames: Sequence[CameraFrame], labels: dict[str, np.ndarray],
                   iid: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(points, colors, viewpoints) of every fused point whose pixel carries ``iid``."""
    keep = np.zeros(len(fused), bool)
    for ci, frame in enumerate(frames):
        in_cam = fused.camera_index == ci
        keep[in_cam] = labels[frame.name].reshape(-1)[fused.pixels[in_cam]] == iid
    eyes = np.stack([np.asarray(f.T_world_cam, float)[:3, 3] for f in frames])
    return fused.points[keep], fused.colors[keep], eyes[fused.camera_index[keep]]


def describe(iid: int, points: np.ndarray, colors: np.ndarray, viewpoints: np.ndarray, plane: Plane,
             pixels: dict[str, int], voxel: float, label: str | None = None) -> SegmentedInstance:
    """Descriptors of one instance from its fused points (downsampled for the normal estimate)."""
    sub = voxel_downsample(points, voxel / 2.0)
    shape = shape_descriptors(points[sub], plane, viewpoints[sub])
    rgb = robust_color(colors)
    return SegmentedInstance(id=iid, points=points, colors=colors, viewpoints=viewpoints, shape=shape,
                             mean_color=colors.mean(axis=0), color_name=color_name(rgb), pixels=pixels,
                             label=label)


def grow_into(points: np.ndarray, ids: np.ndarray, low: np.ndarray, eps: float, rounds: int = 30
              ) -> tuple[np.ndarray, np.ndarray]:
    """Attach the low points (a cup's floor, an object's foot) reachable from an instance within ``eps``.

    Region growing from the clustered points; low points that reach no instance stay out.
    """
    frontier_pts, frontier_ids = points, ids
    out_pts, out_ids = [points], [ids]
    for _ in range(rounds):
        if len(low) == 0 or len(frontier_pts) == 0:
            break
        dist, nearest = cKDTree(frontier_pts).query(low, distance_upper_bound=eps)
        hit = np.isfinite(dist)
        if not hit.any():
            break
        frontier_pts, frontier_ids = low[hit], frontier_ids[nearest[hit]]
        out_pts.append(frontier_pts)
        out_ids.append(frontier_ids)
        low = low[~hit]
    return np.concatenate(out_pts), np.concatenate(out_ids)


def segment_scene(frames: Sequence[CameraFrame], params: GeometricSegmentParams) -> SceneSegmentation:
    """Instances standing on the support plane, with a label image per camera.

    Raises NoSupportPlaneError or NothingOnPlaneError when the capture holds neither.
    """
    fused = fuse(frames)
    ds = voxel_downsample(fused.points, params.voxel_size)
    pts = fused.points[ds]
    plane = fit_support_plane(pts, distance=params.plane_distance, iterations=params.plane_iterations,
                              up_prior=None if params.up_prior is None else np.asarray(params.up_prior),
                              up_tolerance_deg=params.up_tolerance_deg)
    h = plane.height(pts)
    candidate = np.flatnonzero((h > params.min_height) & (h < params.max_height))
    skipped: list[str] = []
    kept: list[np.ndarray] = []
    for cluster in euclidean_clusters(pts[candidate], params.cluster_eps):
        members = pts[candidate[cluster.indices]]
        size = float(np.max(members.max(axis=0) - members.min(axis=0)))
        where = np.round(members.mean(axis=0), 3).tolist()
        if len(members) < params.min_points:
            skipped.append(f"cluster of {len(members)} points at {where}: fewer than min_points={params.min_points}")
        elif size > params.max_extent:
            skipped.append(f"cluster of {len(members)} points at {where}: {size:.2f} m across, larger than "
                           f"max_extent={params.max_extent} (robot or background)")
        else:
            kept.append(members)
    if not kept:
        raise NothingOnPlaneError(
            f"nothing stands on the support plane (plane with {plane.inliers} points; "
            f"{len(candidate)} points above it, {len(skipped)} clusters skipped"
            + (f": {skipped[0]}" if skipped else "") + ")")
    instance_points = np.concatenate(kept)
    instance_ids = np.concatenate([np.full(len(m), i + 1, np.int32) for i, m in enumerate(kept)])
    low = pts[(h > params.mask_min_height) & (h <= params.min_height)]
    instance_points, instance_ids = grow_into(instance_points, instance_ids, low, params.cluster_eps)
    labels: dict[str, np.ndarray] = {}
    for frame in frames:
        labels[frame.name] = label_image(camera_cloud(frame), (frame.height, frame.width), plane, instance_points,
                                         instance_ids, eps=max(params.cluster_eps, 1.5 * params.voxel_size),
                                         min_height=params.mask_min_height)
    instances = []
    for iid in range(1, len(kept) + 1):
        p, c, v = instance_cloud(fused, frames, labels, iid)
        pixels = {name: int((lab == iid).sum()) for name, lab in labels.items()}
        inst = describe(iid, p, c, v, plane, pixels, params.voxel_size)
        if max(pixels.values()) < params.min_mask_pixels:
            inst.flagged = (f"seen by at most {max(pixels.values())} pixels in any camera "
                            f"(min_mask_pixels={params.min_mask_pixels})")
        instances.append(inst)
    return SceneSegmentation(plane=plane, instances=instances, labels=labels, skipped=skipped)
