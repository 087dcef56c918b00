"""Geometric instance segmentation: support plane, clusters standing on it, masks in every camera."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import cKDTree

from omnimanip_cli.environment.protocol import CameraFrame
from omnimanip_cli.perception.clustering import euclidean_clusters, merge_through_unseen, split_stacked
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
             pixels: dict[str, int], voxel: float, label: str | None = None,
             frames: Sequence[CameraFrame] | None = None) -> SegmentedInstance:
    """Descriptors of one instance from its fused points (downsampled for the normal estimate).

    With ``frames``, an instance seen from one level side only gets its unseen depth estimated and
    bounded by free space (``shape.one_sided``: its depth extent is partly a guess)."""
    sub = voxel_downsample(points, voxel / 2.0)
    shape = shape_descriptors(points[sub], plane, viewpoints[sub], frames)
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


def skip_reason(members: np.ndarray, heights: np.ndarray, camera_index: np.ndarray, pixels: np.ndarray,
                sizes: list[tuple[int, int]], params: GeometricSegmentParams) -> str | None:
    """Why a cluster is not an object on the table (None when it is one)."""
    where = np.round(members.mean(axis=0), 3).tolist()
    size = float(np.max(members.max(axis=0) - members.min(axis=0)))
    if len(members) < params.min_points:
        return f"cluster of {len(members)} points at {where}: fewer than min_points={params.min_points}"
    if size > params.max_extent:
        return (f"cluster of {len(members)} points at {where}: {size:.2f} m across, larger than "
                f"max_extent={params.max_extent} (robot or background)")
    if float(heights.min()) > params.max_float_height:
        return (f"cluster of {len(members)} points at {where}: its lowest point is {heights.min():.3f} m above "
                f"the plane, it does not stand on it (robot, held object)")
    if params.drop_cut_by_border and cut_in_every_camera(camera_index, pixels, sizes):
        return (f"cluster of {len(members)} points at {where}: cut by the image border in every camera "
                "that sees it (drop_cut_by_border)")
    return None


def cut_in_every_camera(camera_index: np.ndarray, pixels: np.ndarray, sizes: list[tuple[int, int]]) -> bool:
    """Whether a cluster touches the image border in every camera that sees it (partly out of view)."""
    return all(_touches_border(pixels[camera_index == ci], sizes[ci]) for ci in np.unique(camera_index))


def column_seen_free(members: np.ndarray, plane: Plane, frames: Sequence[CameraFrame], *, low: float,
                     min_height: float, margin: float = 0.01, cell: float = 0.01) -> float:
    """Share of the space below a cluster, down to the plane, that some camera saw through.

    A lid, a tray or a cabinet seen from straight above shows only its top: the part below is hidden
    by the top itself, so the column under it reads as occluded in every camera and the cluster may
    stand on the plane. A gripper or a held object has the table visible beneath it. Samples outside
    every view are unknown and count as not seen through. 1.0 when there is no column to test.
    """
    from omnimanip_cli.perception.completion import free_space_violations

    top = low - margin
    if top <= min_height + margin:
        return 1.0
    foot = members[voxel_downsample(members, cell)]
    foot = foot - np.outer(plane.height(foot), plane.normal)  # straight down onto the plane
    heights = np.linspace(min_height + margin, top, 4)
    column = (foot[None, :, :] + heights[:, None, None] * plane.normal).reshape(-1, 3)
    return float(free_space_violations(column, frames, margin).mean())


def surely_seen_through(frames: Sequence[CameraFrame], margin: float):
    """``f(world) -> bool``: points some camera surely saw through, in front of every depth reading of
    the 3x3 pixels around their projection (a pixel without a reading saw through to infinity).

    A pixel covers a footprint, not a point: on a surface seen at a grazing angle the readings of
    neighbouring pixels lie centimetres apart along the view, and a point between two of them is on
    the surface, not in front of it. The nearest neighbouring reading decides.
    """
    import cv2

    from omnimanip_cli.perception.pointcloud import project

    def nearest_reading(depth: np.ndarray) -> np.ndarray:
        d = np.where(depth > 0, depth, 1e3).astype(np.float32)  # no reading: seen through to infinity
        return cv2.erode(d, np.ones((3, 3), np.uint8))

    near = [nearest_reading(np.asarray(f.depth)) for f in frames]

    def seen(world: np.ndarray) -> np.ndarray:
        out = np.zeros(len(world), bool)
        for frame, depth in zip(frames, near, strict=False):
            uv, z, inside = project(world, frame)
            out |= inside & (z < depth[uv[:, 1], uv[:, 0]] - margin)
        return out

    return seen


def nearest_cluster(points: np.ndarray, clusters: list[np.ndarray], within: float) -> int | None:
    """Index of the cluster closest to ``points`` if closer than ``within``."""
    best, best_d = None, within
    for k, c in enumerate(clusters):
        d = float(cKDTree(c).query(points, distance_upper_bound=best_d)[0].min())
        if d < best_d:
            best, best_d = k, d
    return best


def _touches_border(pixels: np.ndarray, size: tuple[int, int], margin: int = 2) -> bool:
    h, w = size
    v, u = np.divmod(pixels, w)
    return bool(np.any((u < margin) | (u >= w - margin) | (v < margin) | (v >= h - margin)))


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
    inside = np.ones(len(pts), bool)
    if params.workspace_min is not None:
        inside &= np.all(pts >= np.asarray(params.workspace_min), axis=1)
    if params.workspace_max is not None:
        inside &= np.all(pts <= np.asarray(params.workspace_max), axis=1)
    candidate = np.flatnonzero((h > params.min_height) & (h < params.max_height) & inside)
    skipped: list[str] = []
    kept: list[np.ndarray] = []
    floating: list[np.ndarray] = []
    cut_by_border: set[int] = set()  # indices into kept
    sizes = [(f.height, f.width) for f in frames]
    groups = [c.indices for c in euclidean_clusters(pts[candidate], params.cluster_eps)]
    if params.merge_gap > 0:
        groups = merge_through_unseen(pts[candidate], fused.colors[ds][candidate], groups,
                                      surely_seen_through(frames, params.merge_margin), max_gap=params.merge_gap)
    for group in groups:
        idx = candidate[group]
        parts = [idx]
        if params.split_stacked and len(idx) >= 2 * params.min_points:
            xy = (pts[idx] - plane.frame()[:3, 3]) @ plane.frame()[:3, :2]
            parts = [idx[p] for p in split_stacked(pts[idx], fused.colors[ds][idx], h[idx], xy,
                                                   params.cluster_eps, params.min_points)]
        for part in parts:
            if len(part) >= params.min_points and float(h[part].min()) > params.max_float_height:
                floating.append(part)
                continue
            reason = skip_reason(pts[part], h[part], fused.camera_index[ds][part], fused.pixels[ds][part],
                                 sizes, params)
            if reason:
                skipped.append(reason)
                continue
            # an object standing on the plane but running off every image (a cabinet near the view's edge)
            # is still an object: kept, and flagged as partly out of view
            if cut_in_every_camera(fused.camera_index[ds][part], fused.pixels[ds][part], sizes):
                cut_by_border.add(len(kept))
            kept.append(pts[part])
    for part in floating:  # an open drawer or a lid seen apart from its body joins it; a gripper does not
        host = nearest_cluster(pts[part], kept, params.attach_distance)
        if host is not None:
            kept[host] = np.concatenate([kept[host], pts[part]])
            continue
        args = (pts[part], h[part], fused.camera_index[ds][part], fused.pixels[ds][part], sizes)
        free = column_seen_free(pts[part], plane, frames, low=float(h[part].min()), min_height=params.min_height)
        if free <= params.hidden_support_max_free:  # seen from above only: its lower part is hidden, not absent
            # a top that stands on hidden support inside the workspace is no robot base: one too large
            # for the view (a cabinet from straight above) is kept, flagged as partly out of view
            lenient = params.model_copy(update={"max_float_height": float("inf"), "drop_cut_by_border": False})
            reason = skip_reason(*args, lenient)
            if reason is None:
                if cut_in_every_camera(args[2], args[3], sizes):
                    cut_by_border.add(len(kept))
                kept.append(pts[part])
                continue
        else:
            reason = skip_reason(*args, params)
        skipped.append((reason or f"floating cluster of {len(part)} points") + f" ({free:.0%} of the space below "
                       "it seen through)")
    if not kept:
        raise NothingOnPlaneError(
            f"nothing stands on the support plane (plane with {plane.inliers} points; "
            f"{len(candidate)} points above it, {len(skipped)} clusters skipped"
            + (f": {skipped[0]}" if skipped else "") + ")")
    instance_points = np.concatenate(kept)
    instance_ids = np.concatenate([np.full(len(m), i + 1, np.int32) for i, m in enumerate(kept)])
    low = pts[(h > params.mask_min_height) & (h <= params.min_height) & inside]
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
        inst = describe(iid, p, c, v, plane, pixels, params.voxel_size, frames=frames)
        if max(pixels.values()) < params.min_mask_pixels:
            inst.flagged = (f"seen by at most {max(pixels.values())} pixels in any camera "
                            f"(min_mask_pixels={params.min_mask_pixels})")
        elif iid - 1 in cut_by_border:
            inst.flagged = "cut by the image border in every camera that sees it: partly out of view"
        instances.append(inst)
    return SceneSegmentation(plane=plane, instances=instances, labels=labels, skipped=skipped)
