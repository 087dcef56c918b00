"""Geometric instance segmentation: support plane, clusters standing on it, masks in every camera."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import cKDTree

from omnimanip_cli.environment.protocol import CameraFrame
from omnimanip_cli.perception.clustering import (
    cluster_labels,
    euclidean_clusters,
    gap_hidden,
    merge_through_unseen,
    split_by_colour_and_normals,
    split_stacked,
)
from omnimanip_cli.perception.config import GeometricSegmentParams
from omnimanip_cli.perception.descriptors import ShapeDescriptors, color_name, robust_color, shape_descriptors
from omnimanip_cli.perception.errors import NothingOnPlaneError
from omnimanip_cli.perception.masks import label_image
from omnimanip_cli.perception.plane import Plane, fit_support_plane, support_region
from omnimanip_cli.perception.pointcloud import FusedCloud, camera_cloud, far_edge_pixels, fuse, voxel_downsample
from omnimanip_cli.perception.table_colour import TableColour
from omnimanip_cli.perception.workspace import border_structures, in_box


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


def instance_mask(fused: FusedCloud, frames: Sequence[CameraFrame], labels: dict[str, np.ndarray], iid: int
                  ) -> np.ndarray:
    """Mask of the fused points whose pixel carries ``iid``."""
    keep = np.zeros(len(fused), bool)
    for ci, frame in enumerate(frames):
        in_cam = fused.camera_index == ci
        keep[in_cam] = labels[frame.name].reshape(-1)[fused.pixels[in_cam]] == iid
    return keep


def instance_cloud(fused: FusedCloud, frames: Sequence[CameraFrame], labels: dict[str, np.ndarray],
                   iid: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(points, colors, viewpoints) of every fused point whose pixel carries ``iid``."""
    return masked_cloud(fused, frames, instance_mask(fused, frames, labels, iid))


def masked_cloud(fused: FusedCloud, frames: Sequence[CameraFrame], keep: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(points, colors, viewpoints) of the fused points ``keep`` selects."""
    eyes = np.stack([np.asarray(f.T_world_cam, float)[:3, 3] for f in frames])
    return fused.points[keep], fused.colors[keep], eyes[fused.camera_index[keep]]


def far_edge_points(fused: FusedCloud, far_images: Sequence[np.ndarray]) -> np.ndarray:
    """Mask of the fused points read on the far side of a depth edge, from each camera's flat
    :func:`far_edge_pixels` image (in the fused cloud's camera order)."""
    out = np.zeros(len(fused), bool)
    for ci, far in enumerate(far_images):
        in_cam = fused.camera_index == ci
        out[in_cam] = far[fused.pixels[in_cam]]
    return out


def describe(iid: int, points: np.ndarray, colors: np.ndarray, viewpoints: np.ndarray, plane: Plane,
             pixels: dict[str, int], voxel: float, label: str | None = None,
             frames: Sequence[CameraFrame] | None = None, far_edge: np.ndarray | None = None) -> SegmentedInstance:
    """Descriptors of one instance from its fused points (downsampled for the normal estimate).

    With ``frames``, an instance seen from one level side only gets its unseen depth estimated and
    bounded by free space (``shape.one_sided``: its depth extent is partly a guess). ``far_edge``: which of
    ``points`` were read on the far side of a depth edge; they are left out of the box (flying pixels
    beside the object) while at least half the points remain, not out of the cavity test (a cup's inside
    lies on the far side of its rim's edge: without it a Meta-World mug lost its open top)."""
    shaped = np.ones(len(points), bool) if far_edge is None else ~np.asarray(far_edge, bool)
    if shaped.sum() < max(10, len(points) // 2):
        shaped[:] = True
    sub = np.flatnonzero(shaped)[voxel_downsample(points[shaped], voxel / 2.0)]
    cavity = None
    if not shaped.all():
        every = voxel_downsample(points, voxel / 2.0)
        cavity = (points[every], viewpoints[every])
    shape = shape_descriptors(points[sub], plane, viewpoints[sub], frames, cavity=cavity)
    rgb = robust_color(colors)
    return SegmentedInstance(id=iid, points=points, colors=colors, viewpoints=viewpoints, shape=shape,
                             mean_color=colors.mean(axis=0), color_name=color_name(rgb), pixels=pixels,
                             label=label)


def _low_readings(colors: np.ndarray, h: np.ndarray, inside: np.ndarray, far_edge: np.ndarray,
                  table: TableColour | None, params: GeometricSegmentParams) -> np.ndarray:
    """The readings under min_height that may join an instance (:func:`grow_into`): those above mask_min_height
    and, where the table's colour is known, those above colour_min_height whose colour is unlike the table's. A
    stem lying on the table keeps its far end this way, whose readings fall 2-8 mm above the plane. Far-edge
    readings never join by colour: a flying pixel's colour mixes the object's and the table's. Nor do readings
    of the table's own colour join by height: correlated depth noise lifts patches of the table 6-8 mm, and
    beside a lying pen they made its mask 2.7 cm wide and its mesh 3.2 cm, for 1.4 (insert_pen 10235)."""
    low = (h > params.mask_min_height) & (h <= params.min_height) & inside
    if table is None:
        return low
    low &= ~table.raised(colors, h, params.mask_min_height, params.min_height)
    return low | table.joins(colors, h, params.colour_min_height, params.mask_min_height, ~inside | far_edge)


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


def join_fragments(parts: list[np.ndarray], points: np.ndarray, bridge: np.ndarray, *, eps: float,
                   min_points: int) -> list[np.ndarray]:
    """The pieces smaller than ``min_points`` joined with the ``bridge`` readings that link them (chains within
    ``eps``) into one part where together they reach ``min_points``; the other parts are returned unchanged.

    A thin object lying on the table (a pen 1.2 cm high) keeps only the tops of its readings above min_height:
    where the depth noise pulls the rest under it, the object breaks into pieces each below min_points, or
    leaves one. Its readings under min_height still carry its colour, unlike the table's (``bridge``): they link
    the pieces and count with them. Noise specks on the table are table-coloured and link nothing; the readings
    within ``eps`` of a larger part are its foot (grown into it later) and link nothing either. (The pieces' own
    colours need not agree: a piece of a dozen readings is mostly its edge, its colour mixed with the table's.)
    ``parts`` and ``bridge`` index ``points``."""
    small = [k for k, p in enumerate(parts) if len(p) < min_points]
    if not small or not bridge.any():
        return parts
    frag = np.concatenate([parts[k] for k in small])
    owner = np.concatenate([np.full(len(parts[k]), k) for k in small])
    links = np.setdiff1d(np.flatnonzero(bridge), np.concatenate(parts))
    large = [p for p in parts if len(p) >= min_points]
    if large and len(links):
        links = links[~np.isfinite(cKDTree(points[np.concatenate(large)]).query(points[links],
                                                                                 distance_upper_bound=eps)[0])]
    component = cluster_labels(points[np.concatenate([frag, links])], eps)
    link_component = component[len(frag):]
    groups: dict[int, list[int]] = {}
    for k in small:
        groups.setdefault(int(component[:len(frag)][owner == k][0]), []).append(k)
    joined: set[int] = set()
    out: list[np.ndarray] = []
    for c, members in groups.items():
        linked = links[link_component == c]
        if not len(linked) or sum(len(parts[k]) for k in members) + len(linked) < min_points:
            continue
        out.append(np.concatenate([*(parts[k] for k in members), linked]))
        joined.update(members)
    return [p for k, p in enumerate(parts) if k not in joined] + out


def _line(xy: np.ndarray) -> tuple[np.ndarray, np.ndarray, float, float]:
    """Centre, unit axis and the widths along and across it (4 standard deviations: about the full width of an
    even spread) of points on the plane."""
    centre = xy.mean(axis=0)
    spread, axes = np.linalg.eigh(np.cov((xy - centre).T))
    return centre, axes[:, -1], 4.0 * float(np.sqrt(max(spread[-1], 0.0))), 4.0 * float(np.sqrt(max(spread[0], 0.0)))


def join_collinear(parts: list[np.ndarray], points: np.ndarray, xy: np.ndarray, heights: np.ndarray,
                   bridge: np.ndarray, *, eps: float, min_points: int, thin_width: float,
                   max_width: float) -> list[np.ndarray]:
    """A thin part lying on the table joined to the part past its end, where the two together still make one
    thin line and readings coloured unlike the table (``bridge``) link them across the gap.

    A flower lying on the table keeps its head and the top of its stem above min_height; where the noise pulls a
    stretch of its 1 cm stem under it, the rest of the stem becomes a part of its own (join_fragments builds it
    from pieces) a couple of cm from the first, each too large to be a fragment and neither shaped like a flower.
    Thin: no wider and no higher than ``thin_width``, at least three times longer than wide. Past its end: most
    of the other part lies beyond the thin one's extreme along its axis (two pens side by side stay apart), within
    2 ``eps``. One line: the two together no wider than ``max_width`` across their common axis (a holder or a bin
    that a lying pen points at is wider). ``parts``, ``bridge``, ``xy`` (plane coordinates) and ``heights`` index
    ``points``."""
    parts = list(parts)
    links = np.setdiff1d(np.flatnonzero(bridge), np.concatenate(parts)) if parts else np.zeros(0, np.int64)
    if not len(links):
        return parts
    changed = True
    while changed:
        changed = False
        for a in sorted(range(len(parts)), key=lambda k: len(parts[k])):
            thin = parts[a]
            if len(thin) < min_points or float(heights[thin].max()) > thin_width:
                continue
            centre, axis, length, width = _line(xy[thin])
            if width > thin_width or length < 3.0 * width:
                continue
            along = (xy[thin] - centre) @ axis
            tree = cKDTree(points[thin])
            near = links[np.isfinite(tree.query(points[links], distance_upper_bound=2 * eps)[0])]
            best, best_gap = None, 2 * eps
            for b, other in enumerate(parts):
                if b == a or len(other) < min_points:
                    continue
                gap = float(tree.query(points[other], distance_upper_bound=best_gap)[0].min())
                if gap >= best_gap:
                    continue
                past = float(np.median((xy[other] - centre) @ axis))
                if along.min() <= past <= along.max() or _line(xy[np.concatenate([thin, other])])[3] > max_width:
                    continue
                component = cluster_labels(points[np.concatenate([thin, other, near])], eps)
                if component[0] in component[len(thin):len(thin) + len(other)]:
                    best, best_gap = b, gap
            if best is not None:
                merged = np.concatenate([parts[best], thin])
                parts = [p for k, p in enumerate(parts) if k not in (a, best)] + [merged]
                changed = True
                break
    return parts


def nearest_cluster(points: np.ndarray, clusters: list[np.ndarray], within: float) -> int | None:
    """Index of the cluster closest to ``points`` if closer than ``within``."""
    best, best_d = None, within
    for k, c in enumerate(clusters):
        d = float(cKDTree(c).query(points, distance_upper_bound=best_d)[0].min())
        if d < best_d:
            best, best_d = k, d
    return best


def attached_beside(part: np.ndarray, host: np.ndarray, tolerance: float = 0.01) -> bool:
    """Whether a floating ``part`` near ``host`` is a piece on its side: within the host's height (not above its top:
    a lid held over a box stays apart) and no larger than it. A handle stands off a front, an open drawer slides out
    of its cabinet, with gaps cameras see through; nothing else holds them up there."""
    lo, hi = float(host[:, 2].min()), float(host[:, 2].max())
    within = float(part[:, 2].min()) >= lo - tolerance and float(part[:, 2].max()) <= hi + tolerance
    return within and _extent(part) <= _extent(host)


def _touches_border(pixels: np.ndarray, size: tuple[int, int], margin: int = 2) -> bool:
    h, w = size
    v, u = np.divmod(pixels, w)
    return bool(np.any((u < margin) | (u >= w - margin) | (v < margin) | (v >= h - margin)))


@dataclass
class _Cloud:
    """The downsampled fused cloud segment works on, with what each point is."""

    points: np.ndarray
    colors: np.ndarray
    camera_index: np.ndarray
    pixels: np.ndarray
    heights: np.ndarray
    at_border: np.ndarray  # on its camera's image border
    leaves_up: np.ndarray  # on the border, and a step up from it leaves the image
    on_region: np.ndarray | None = None  # m: footprint inside the support region's border (< 0 outside)
    to_absent: np.ndarray | None = None  # m: footprint to where a camera saw the plane absent


def _robot_marks(cloud: _Cloud, removed: np.ndarray, params: GeometricSegmentParams) -> tuple[np.ndarray, np.ndarray]:
    """(near_removed, capped) per point: elevated points next to what was removed beyond the plane's edge;
    points at the height limit or next to points above it (within ``height_cap_band`` over it)."""
    from omnimanip_cli.perception.robot import near

    h = cloud.heights
    elevated = h > params.max_float_height
    next_to_removed = np.zeros(len(h), bool)
    if removed.any():
        next_to_removed[elevated] = near(cloud.points[elevated], cloud.points[removed & elevated],
                                         params.cluster_eps)
    capped = h >= params.max_height - params.height_cap_margin
    high = (h >= params.max_height) & (h < params.max_height + params.height_cap_band)
    if high.any():  # next to what goes on above the limit: the arm's links over the gripper
        low_enough = ~capped & elevated
        capped[low_enough] = near(cloud.points[low_enough], cloud.points[high], params.cluster_eps)
    return next_to_removed, capped


def robot_part(points: np.ndarray, colors: np.ndarray, robot_tree: cKDTree, robot_pts: np.ndarray,
               robot_colors: np.ndarray, seen_free, params: GeometricSegmentParams, small_counts: bool = True) -> bool:
    """A part that belongs to the robot seen elsewhere: within ``merge_gap`` of it with the gap seen
    through by no camera, and of its colour, or (``small_counts``: a floating part) no larger than a
    finger (``robot_part_size``) or a sliver (fewer than ten times ``min_points``)."""
    from omnimanip_cli.perception.clustering import chroma

    if not gap_hidden(points, robot_tree, robot_pts, seen_free, max_gap=max(params.merge_gap, params.cluster_eps)):
        return False
    if small_counts and (_extent(points) <= params.robot_part_size or len(points) < 10 * params.min_points):
        return True  # a finger, or a sliver of the arm the colour split left over
    _, j = robot_tree.query(points, distance_upper_bound=params.merge_gap)
    near = robot_colors[j[j < len(robot_pts)]]
    return len(near) > 0 and bool(np.linalg.norm(chroma(colors).mean(axis=0) - chroma(near).mean(axis=0)) <= 0.06)


def _parts_of(idx: np.ndarray, cloud: _Cloud, plane: Plane, frames: Sequence[CameraFrame], seeds: np.ndarray,
              capped: np.ndarray, params: GeometricSegmentParams, skipped: list[str], robot: list[np.ndarray]
              ) -> list[np.ndarray]:
    """A cluster less its robot points, clustered again; split from the support it stands on."""
    from omnimanip_cli.perception.robot import split_robot

    if params.exclude_robot:
        at_border = cloud.at_border[idx]
        low = float(cloud.heights[idx].min())
        if low > params.max_float_height and at_border.any() and column_seen_free(
                cloud.points[idx], plane, frames, low=low,
                min_height=params.min_height) <= params.hidden_support_max_free:
            at_border = np.zeros_like(at_border)  # a top on hidden support (a cabinet from above) is no arm
        mine = split_robot(cloud.points[idx], cloud.colors[idx], cloud.heights[idx], cloud.camera_index[idx],
                           seeds[idx], capped[idx], at_border, cloud.leaves_up[idx], plane.normal,
                           eps=params.cluster_eps, max_float_height=params.max_float_height,
                           part_size=params.robot_part_size)
        if mine.any():
            robot.append(idx[mine])
            rest = idx[~mine]
            groups = [rest[c.indices] for c in euclidean_clusters(cloud.points[rest], params.cluster_eps)]
        else:
            groups = [idx]
    else:
        groups = [idx]
    parts: list[np.ndarray] = []
    T = plane.frame()
    for g in groups:
        if params.split_stacked and len(g) >= 2 * params.min_points:
            xy = (cloud.points[g] - T[:3, 3]) @ T[:3, :2]
            parts += [g[p] for p in split_stacked(cloud.points[g], cloud.colors[g], cloud.heights[g], xy,
                                                  params.cluster_eps, params.min_points)]
        else:
            parts.append(g)
    out: list[np.ndarray] = []
    for p in parts:
        out += _split_oversized(p, cloud, params)
    return out


def _off_region(idx: np.ndarray, cloud: _Cloud, params: GeometricSegmentParams, share: float = 0.8) -> str | None:
    """Why a part standing on the plane is no object on the table: its footprint lies beyond the support
    region (a wall piece seen at a grazing angle past the table's edge)."""
    if cloud.on_region is None or len(idx) < params.min_points:
        return None
    out = float(np.mean((cloud.on_region[idx] < -params.border_margin) & (cloud.to_absent[idx] < params.absent_reach)))
    if out < share:
        return None
    where = np.round(cloud.points[idx].mean(axis=0), 3).tolist()
    return (f"cluster of {len(idx)} points at {where}: {out:.0%} of its footprint lies beyond the support "
            "plane's seen edge (a wall or rim past the table's edge)")


def _extent(points: np.ndarray) -> float:
    return float(np.max(points.max(axis=0) - points.min(axis=0))) if len(points) else 0.0


def _split_oversized(idx: np.ndarray, cloud: _Cloud, params: GeometricSegmentParams) -> list[np.ndarray]:
    """A part larger than ``max_extent`` split by colour, then at upright planes and normal creases
    (:func:`split_by_colour_and_normals`), before it is skipped; parts within the limit come back as they are."""
    if len(idx) < params.min_points or _extent(cloud.points[idx]) <= params.max_extent:
        return [idx]
    pieces = split_by_colour_and_normals(cloud.points[idx], cloud.colors[idx], params.cluster_eps,
                                         params.min_points, params.max_extent)
    return [idx[p] for p in pieces]


def segment_scene(frames: Sequence[CameraFrame], params: GeometricSegmentParams) -> SceneSegmentation:
    """Instances standing on the support plane, with a label image per camera.

    Raises NoSupportPlaneError or NothingOnPlaneError when the capture holds neither.
    """
    from omnimanip_cli.perception.robot import border_pixels, upward_out_of_view

    fused = fuse(frames)
    ds = voxel_downsample(fused.points, params.voxel_size)
    pts = fused.points[ds]
    plane = fit_support_plane(pts, distance=params.plane_distance, iterations=params.plane_iterations,
                              up_prior=None if params.up_prior is None else np.asarray(params.up_prior),
                              up_tolerance_deg=params.up_tolerance_deg)
    h = plane.height(pts)
    at_border = border_pixels(fused.camera_index[ds], fused.pixels[ds], frames)
    cloud = _Cloud(pts, fused.colors[ds], fused.camera_index[ds], fused.pixels[ds], h, at_border,
                   upward_out_of_view(pts, fused.camera_index[ds], at_border, frames, plane.normal))
    inside = in_box(pts, params.workspace_min, params.workspace_max)
    above = (h > params.min_height) & (h < params.max_height) & inside
    table = TableColour.fit(cloud.colors[(np.abs(h) <= params.plane_distance) & inside], params.table_colour_sigmas,
                            params.table_colour_min, params.colour_min_saturation)
    far_images = [far_edge_pixels(f.depth).reshape(-1) for f in frames]
    far = far_edge_points(fused, far_images)
    low = _low_readings(cloud.colors, h, inside, far[ds], table, params)
    skipped: list[str] = []
    removed = np.zeros(len(pts), bool)
    if params.workspace_from_plane:
        region = support_region(plane, pts, distance=params.plane_distance,
                                seen_through=surely_seen_through(frames, params.absent_margin))
        ws = border_structures(pts, above, region, margin=params.border_margin, band=params.border_band,
                               absent_reach=params.absent_reach, max_extent=params.max_extent,
                               eps=params.cluster_eps, min_points=params.min_points)
        removed = above & ~ws.candidate
        above, skipped = ws.candidate, ws.skipped
        cloud.on_region, cloud.to_absent = region.signed_distance(pts), region.distance_to_absent(pts)
        low &= cloud.on_region >= params.border_band  # a wall's foot is not an object's
    seeds, capped = _robot_marks(cloud, removed, params)
    candidate = np.flatnonzero(above)
    kept: list[np.ndarray] = []
    floating: list[np.ndarray] = []
    robot: list[np.ndarray] = []  # index arrays of the robot's parts
    cut_by_border: set[int] = set()  # indices into kept
    sizes = [(f.height, f.width) for f in frames]
    groups = [candidate[c.indices] for c in euclidean_clusters(pts[candidate], params.cluster_eps)]
    if params.merge_gap > 0:
        merged = merge_through_unseen(pts[candidate], cloud.colors[candidate],
                                      [np.searchsorted(candidate, g) for g in groups],
                                      surely_seen_through(frames, params.merge_margin), max_gap=params.merge_gap,
                                      colour_gap=params.merge_colour_gap, colour_chroma_step=params.merge_colour_chroma,
                                      colour_free_share=params.merge_colour_free)
        groups = [candidate[g] for g in merged]
    parts = [part for group in groups
             for part in _parts_of(group, cloud, plane, frames, seeds, capped, params, skipped, robot)]
    if params.join_fragments and table is not None:
        bridge = table.joins(cloud.colors, h, params.colour_min_height, params.min_height, ~inside | far[ds])
        parts = join_fragments(parts, pts, bridge, eps=params.cluster_eps, min_points=params.min_points)
        if params.join_collinear:
            T = plane.frame()
            parts = join_collinear(parts, pts, (pts - T[:3, 3]) @ T[:3, :2], h, bridge, eps=params.cluster_eps,
                                   min_points=params.min_points, thin_width=params.collinear_thin_width,
                                   max_width=params.collinear_max_width)
    seen_free = surely_seen_through(frames, params.merge_margin)
    robot_idx = np.concatenate(robot) if robot else np.zeros(0, np.int64)
    robot_pts, robot_colors = pts[robot_idx], cloud.colors[robot_idx]
    robot_tree = cKDTree(robot_pts) if len(robot_pts) else None
    for part in parts:
        floats = float(h[part].min()) > params.max_float_height
        if robot_tree is not None and robot_part(pts[part], cloud.colors[part], robot_tree, robot_pts,
                                                 robot_colors, seen_free, params, small_counts=floats):
            robot.append(part)  # connected to the arm: its base column below the links, a finger
            continue
        if len(part) >= params.min_points and floats:
            floating.append(part)
            continue
        reason = skip_reason(pts[part], h[part], cloud.camera_index[part], cloud.pixels[part], sizes, params)
        reason = reason or _off_region(part, cloud, params)
        if reason:
            skipped.append(reason)
            continue
        # an object standing on the plane but running off every image (a cabinet near the view's edge)
        # is still an object: kept, and flagged as partly out of view
        if cut_in_every_camera(cloud.camera_index[part], cloud.pixels[part], sizes):
            cut_by_border.add(len(kept))
        kept.append(part)
    floated: dict[int, float] = {}  # index into kept -> height above the plane of a floating object
    for part in floating:
        # an open drawer or a lid seen apart from its body joins it when no camera saw through the gap; a piece
        # close beside an object's side joins it anyway (attached_beside)
        host = nearest_cluster(pts[part], [pts[k] for k in kept], max(params.attach_distance, params.attach_beside))
        if host is not None:
            host_tree = cKDTree(pts[kept[host]])
            gap = float(host_tree.query(pts[part])[0].min())
            if (gap <= params.attach_distance and gap_hidden(pts[part], host_tree, pts[kept[host]], seen_free,
                                                            max_gap=params.attach_distance)) \
                    or (gap <= params.attach_beside and attached_beside(pts[part], pts[kept[host]])):
                kept[host] = np.concatenate([kept[host], part])
                continue
        args = (pts[part], h[part], cloud.camera_index[part], cloud.pixels[part], sizes)
        free = column_seen_free(pts[part], plane, frames, low=float(h[part].min()), min_height=params.min_height)
        lenient = params.model_copy(update={"max_float_height": float("inf"), "drop_cut_by_border": False})
        if free <= params.hidden_support_max_free:  # seen from above only: its lower part is hidden, not absent
            # a top that stands on hidden support inside the workspace is no robot base: one too large
            # for the view (a cabinet from straight above) is kept, flagged as partly out of view
            reason = skip_reason(*args, lenient)
            if reason is None:
                if cut_in_every_camera(args[2], args[3], sizes):
                    cut_by_border.add(len(kept))
                kept.append(part)
                continue
        elif params.keep_floating:  # no robot part: a held or hanging object, or a marker
            reason = skip_reason(*args, lenient)
            if reason is None:
                floated[len(kept)] = float(h[part].min())
                kept.append(part)
                continue
        else:
            reason = skip_reason(*args, params)
        skipped.append((reason or f"floating cluster of {len(part)} points") + f" ({free:.0%} of the space below "
                       "it seen through)")
    if robot:
        r = pts[np.concatenate(robot)]
        skipped.append(f"robot: {len(r)} points in {len(robot)} part(s) around {np.round(r.mean(axis=0), 3).tolist()}"
                       f", {np.round(r.max(axis=0) - r.min(axis=0), 2).tolist()} m across (reaches the height limit, "
                       "into the view from the image border or from beyond the plane's edge, or rises out of view)")
    if not kept:
        raise NothingOnPlaneError(
            f"nothing stands on the support plane (plane with {plane.inliers} points; "
            f"{len(candidate)} points above it, {len(skipped)} clusters skipped"
            + (f": {skipped[0]}" if skipped else "") + ")")
    instance_points = np.concatenate([pts[k] for k in kept])
    instance_ids = np.concatenate([np.full(len(m), i + 1, np.int32) for i, m in enumerate(kept)])
    instance_points, instance_ids = grow_into(instance_points, instance_ids, pts[low], params.cluster_eps)
    labels: dict[str, np.ndarray] = {}
    for frame, far_image in zip(frames, far_images, strict=True):
        labels[frame.name] = label_image(camera_cloud(frame), (frame.height, frame.width), plane, instance_points,
                                         instance_ids, eps=max(params.cluster_eps, 1.5 * params.voxel_size),
                                         min_height=params.mask_min_height, table=table,
                                         colour_min_height=params.colour_min_height, far_edge=far_image,
                                         table_max_height=params.min_height)
    instances = []
    for iid in range(1, len(kept) + 1):
        keep = instance_mask(fused, frames, labels, iid)
        p, c, v = masked_cloud(fused, frames, keep)
        pixels = {name: int((lab == iid).sum()) for name, lab in labels.items()}
        inst = describe(iid, p, c, v, plane, pixels, params.voxel_size, frames=frames, far_edge=far[keep])
        if max(pixels.values()) < params.min_mask_pixels:
            inst.flagged = (f"seen by at most {max(pixels.values())} pixels in any camera "
                            f"(min_mask_pixels={params.min_mask_pixels})")
        elif iid - 1 in floated and _extent(p) <= params.marker_size:
            # a small floating thing is a marker (or a held object): flagged, so no stage builds on it; a larger
            # one (a lid held above its box) is an object like any other
            inst.flagged = (f"floats {floated[iid - 1]:.3f} m above the plane with the space below it seen through: "
                            "a marker or a held object")
        elif iid - 1 in cut_by_border:
            inst.flagged = "cut by the image border in every camera that sees it: partly out of view"
        instances.append(inst)
    return SceneSegmentation(plane=plane, instances=instances, labels=labels, skipped=skipped)
