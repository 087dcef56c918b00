"""Shape and colour descriptors of an instance, the words a reasoner can match nouns against."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import cv2
import numpy as np
from scipy.spatial import cKDTree

from omnimanip_cli.environment.protocol import CameraFrame
from omnimanip_cli.geometry.transforms import perpendicular
from omnimanip_cli.perception.plane import Plane
from omnimanip_cli.perception.pointcloud import voxel_downsample

# (name, RGB 0..1) of the colours a person would use; the nearest in hue/lightness wins
_HUES: list[tuple[str, float]] = [("red", 0.0), ("orange", 30.0), ("yellow", 55.0), ("green", 120.0),
                                  ("teal", 180.0), ("blue", 220.0), ("purple", 280.0), ("pink", 330.0),
                                  ("red", 360.0)]


@dataclass
class ShapeDescriptors:
    center: np.ndarray  # world, centre of the oriented box
    extents: np.ndarray  # long, short, height (m)
    axes: np.ndarray  # (3, 3) columns: long axis, short axis, up (world)
    height: float
    aspect: float
    open_top: bool | None  # None: no camera looked down into the top steeply enough to tell
    one_sided: bool = False  # seen from one level side only: the depth extent is an estimate, not observed


def color_name(rgb: np.ndarray) -> str:
    """A colour word for an RGB triple in 0..1 (HSV rules: greys by value, colours by hue)."""
    r, g, b = (float(c) for c in np.clip(rgb, 0.0, 1.0))
    hsv = cv2.cvtColor(np.array([[[r, g, b]]], np.float32), cv2.COLOR_RGB2HSV)[0, 0]
    hue, sat, val = float(hsv[0]), float(hsv[1]), float(hsv[2])
    if val < 0.22:
        return "dark"
    if sat < 0.2:
        return "white" if val > 0.75 else "grey"
    if 15.0 <= hue < 45.0 and val < 0.6:
        return "brown"
    return min(_HUES, key=lambda h: abs(h[1] - hue))[0]


def robust_color(colors: np.ndarray) -> np.ndarray:
    """Mean colour of the brighter half of the points: shading darkens faces turned from the light."""
    if len(colors) == 0:
        return np.zeros(3)
    value = colors.max(axis=1)
    return colors[value >= np.median(value)].mean(axis=0)


FOOTPRINT_RADIUS = 0.01  # m
FOOTPRINT_MIN_NEIGHBOURS = 4
FOOTPRINT_MIN_DENSITY = 0.1  # of the median neighbour count


def dense_readings(local: np.ndarray, dims: int = 2) -> np.ndarray:
    """Mask of the points whose neighbourhood (in the footprint plane, or in 3D with ``dims=3``) is not
    much sparser than the object's: a noisy depth camera leaves stray readings (flying pixels, table
    noise) near an object, and a few of them would stretch its bounding box."""
    if len(local) < 4 * FOOTPRINT_MIN_NEIGHBOURS:
        return np.ones(len(local), bool)
    tree = cKDTree(local[:, :dims])
    counts = tree.query_ball_point(local[:, :dims], FOOTPRINT_RADIUS, return_length=True)
    keep = counts > max(FOOTPRINT_MIN_NEIGHBOURS, FOOTPRINT_MIN_DENSITY * float(np.median(counts)))
    return keep if keep.sum() >= 3 else np.ones(len(local), bool)


def shape_descriptors(points: np.ndarray, plane: Plane, viewpoints: np.ndarray | None = None,
                      frames: Sequence[CameraFrame] | None = None,
                      cavity: tuple[np.ndarray, np.ndarray] | None = None) -> ShapeDescriptors:
    """Gravity-aligned oriented box (min-area rectangle of the footprint) and the cavity test.

    ``viewpoints``: (N, 3) position of the camera that saw each point, for the cavity test.
    ``frames``: the cameras, to bound the unseen depth of an object seen from one level side only
    (see :func:`one_sided_depth`); without them such an object keeps its visible (shell) depth.
    ``cavity``: the points and viewpoints the cavity test reads instead (all of an object's readings
    where ``points`` leave some out: the inside of a cup lies on the far side of its rim's edge).
    """
    cavity_pts, cavity_views = cavity if cavity is not None else (points, viewpoints)
    T = plane.frame(points.mean(axis=0))
    local = (points - T[:3, 3]) @ T[:3, :3]
    (cx, cy), (w, h), angle = cv2.minAreaRect(local[dense_readings(local), :2].astype(np.float32))
    a = np.radians(angle)
    d1 = np.array([np.cos(a), np.sin(a)])
    d2 = np.array([-np.sin(a), np.cos(a)])
    if h > w:
        w, h, d1, d2 = h, w, d2, -d1
    # the top from readings with neighbours: a streak of flying pixels above a dish made it 5.3 cm tall for 1.8
    top = float(max(local[dense_readings(local, dims=3), 2].max(), 0.0))
    axes = np.stack([T[:3, :2] @ d1, T[:3, :2] @ d2, plane.normal], axis=1)
    center = T[:3, 3] + T[:3, :2] @ np.array([cx, cy]) + plane.normal * top / 2.0
    extents = np.array([max(w, 1e-4), max(h, 1e-4), max(top, 1e-4)])
    open_top: bool | None = False
    tested = viewpoints is not None and top >= 0.015 and min(w, h) >= 0.02
    if tested:
        open_top = cavity_seen(cavity_pts, cavity_views, center, plane.normal, frames,
                               top_center=center + plane.normal * top / 2, opening=min(w, h))
    shape = ShapeDescriptors(center=center, extents=extents, axes=axes, height=top,
                             aspect=float(top / max(w, 1e-4)), open_top=open_top)
    if viewpoints is not None and frames:
        deeper = one_sided_depth(points, viewpoints, plane, frames)
        if deeper is not None:
            view_dir, visible, depth = deeper
            shape = _deepen(shape, points, plane, view_dir, visible, depth)
            if not tested and top >= 0.015:
                # a front shell too thin for the cavity test is no closed top: ask the test about
                # the deepened object (None when no camera looked down into its top)
                shape = replace(shape, open_top=cavity_seen(
                    cavity_pts, cavity_views, shape.center, plane.normal, frames,
                    top_center=shape.center + plane.normal * top / 2, opening=float(shape.extents[1])))
    return shape


TOP_VIEW_DEG = 20.0  # a camera looks into an opening only from (well) above its rim


def top_observable(points: np.ndarray, viewpoints: np.ndarray, up: np.ndarray,
                   min_deg: float = TOP_VIEW_DEG, top_share: float = 0.25) -> bool:
    """Whether some camera looked down onto the object's top at more than ``min_deg`` below horizontal.

    The rays to the upper ``top_share`` of the object's height decide: an opening at the rim is
    seen only along rays that descend into it; a level view sees the outer wall up to the rim and
    says nothing of what is inside. One camera counts when at least a few of its rays are steep.
    """
    h = points @ up
    upper = h >= h.max() - top_share * max(float(h.max() - h.min()), 1e-6)
    rays = points[upper] - viewpoints[upper]
    rays /= np.maximum(np.linalg.norm(rays, axis=1, keepdims=True), 1e-9)
    elevation = np.degrees(np.arcsin(np.clip(-(rays @ up), -1.0, 1.0)))
    return bool(np.sum(elevation > min_deg) >= max(5, 0.1 * len(elevation)))


OPEN_SHARE = 0.12  # share of inward-facing wall points that makes a cavity
INNER_REACH = 0.95  # an inner wall lies inside this share of the outer radius
RIM_MARGIN = 0.005  # and this far below the top of the outer wall (m)


def cavity_seen(points: np.ndarray, viewpoints: np.ndarray, center: np.ndarray, up: np.ndarray,
                frames: Sequence[CameraFrame] | None = None, top_center: np.ndarray | None = None,
                opening: float | None = None) -> bool | None:
    """True when a cavity open at the top was seen, False when none was though one could have been,
    None when no camera looked down into the top (:func:`top_observable`). With ``frames``, no cavity
    seen is a claim only when the middle of the top (``top_center``) lay in such a camera's image: one
    whose view ends halfway across the object sees the near rim, not the far inner wall; and, given the
    top's narrower width (``opening``, m), only when that width spans MIN_OPENING_PX of its pixels and
    so does the far inner wall an open top would show (the width times the tangent of the ray's descent:
    a low camera sees too thin a band of it to tell).

    Only the cameras that look down into the top are asked: a level camera sees the outer wall
    alone, and its points would outvote the inner wall that a steep camera sees through the opening.
    """
    if inward_facing_fraction(points, viewpoints, center, up) > OPEN_SHARE:
        return True
    eyes, which = np.unique(viewpoints, axis=0, return_inverse=True)
    which = which.reshape(-1)
    looking = np.zeros(len(points), bool)
    whole_top = False
    for k in range(len(eyes)):
        mine = which == k
        if mine.sum() >= 20 and top_observable(points[mine], viewpoints[mine], up):
            looking |= mine
            if frames is None or top_center is None or _top_resolved(top_center, opening, eyes[k], frames, up):
                whole_top = True
    if not looking.any():
        return None
    if not looking.all() and inward_facing_fraction(points[looking], viewpoints[looking], center, up) > OPEN_SHARE:
        return True
    if floor_inside_rim(points[looking], center, up):
        return True
    return False if whole_top else None  # no camera had the middle of the top in view: no claim


def floor_inside_rim(points: np.ndarray, center: np.ndarray, up: np.ndarray, inner_share: float = 0.3,
                     drop_share: float = 0.4, rim_share: float = 0.75) -> bool:
    """A cavity as a camera looking down sees it: a rim all round, the surface inside it far below.

    From (nearly) straight above the inner wall of a vase runs along the rays and shows few points;
    what shows is its floor, deep below the rim. The points near the vertical axis through
    ``center`` lie lower than ``drop_share`` of the height below the top, and the rim (points above
    ``rim_share`` of the height, away from the axis) surrounds them in every quadrant. A laptop's
    screen rises on one side only; a jar's lid and knob are near the top.
    """
    if len(points) < 30:
        return False
    h = (points - center) @ up
    lo, hi = float(h.min()), float(h.max())
    height = hi - lo
    radial = points - center
    radial -= np.outer(radial @ up, up)
    r = np.linalg.norm(radial, axis=1)
    reach = float(np.percentile(r, 95))
    inner = r < inner_share * reach
    if inner.sum() < 5 or np.median(h[inner]) > hi - drop_share * height:
        return False
    rim = (h > lo + rim_share * height) & (r > 0.6 * reach)
    if rim.sum() < 8:
        return False
    e1 = perpendicular(up)
    e2 = np.cross(up, e1)
    angle = np.arctan2(radial[rim] @ e2, radial[rim] @ e1)
    quadrants = np.unique(np.floor((angle + np.pi) / (np.pi / 2)).astype(int) % 4)
    return len(quadrants) == 4


MIN_OPENING_PX = 12.0
# an opening narrower than this in the image shows too few inner-wall readings to tell (realsense-class noise,
# normals over a centimetre): at 320x240, 45 deg, a pen holder's 3.3-3.8 cm top spanning 10-11 pixels showed
# its cavity in none of 5 dev scenes (seeds 500-529), one spanning 11-17 pixels in 23 of 25. The far inner wall
# must span as many pixels tall: from 25 deg a vase's 5 cm top (14 px across) shows a band of 6-7 px, and 2-7 percent of
# its points faced inward (dev seeds 600-602 of insert_flower), never the 12 percent OPEN_SHARE asks


def _top_resolved(world: np.ndarray, opening: float | None, eye: np.ndarray, frames: Sequence[CameraFrame],
                  up: np.ndarray | None = None, margin: int = 4) -> bool:
    """Whether ``world`` projects inside the image of the camera at ``eye`` with a width ``opening`` there spanning
    at least MIN_OPENING_PX pixels and, given ``up``, the inner wall an opening that wide would show (its
    far side, ``opening`` times the tangent of the ray's descent tall) as many (True when no such camera
    is in ``frames``)."""
    from omnimanip_cli.geometry import camera

    for f in frames:
        T = np.asarray(f.T_world_cam, float)
        if np.linalg.norm(T[:3, 3] - eye) < 1e-6:
            uv, z = camera.project(world[None, :], f.K, f.T_world_cam)
            u, v = float(uv[0, 0]), float(uv[0, 1])
            seen = bool(z[0] > 0 and margin <= u < f.width - margin and margin <= v < f.height - margin)
            if opening is None:
                return seen
            ray = eye - world
            dist = float(np.linalg.norm(ray))
            across = float(np.asarray(f.K, float)[0, 0]) * opening / dist
            wall = across
            if up is not None:
                rise = float(np.clip(ray @ up / dist, -1.0, 1.0))
                wall = across * rise / max(np.sqrt(1.0 - rise * rise), 1e-6)
            return seen and across >= MIN_OPENING_PX and wall >= MIN_OPENING_PX
    return True


LEVEL_VIEW_DEG = 15.0  # view rays flatter than this see the front of an object, not its top
SHELL_SHARE = 0.45  # a visible depth below this share of the width is a front shell, not the object's depth


def one_sided_depth(points: np.ndarray, viewpoints: np.ndarray, plane: Plane, frames: Sequence[CameraFrame],
                    step: float = 0.01, margin: float = 0.01, free_share: float = 0.3
                    ) -> tuple[np.ndarray, float, float] | None:
    """(horizontal view direction, visible depth, estimated depth) of an object seen from one level side.

    From a level camera a box shows its front face only: the visible depth is ~0 and says nothing of
    the object. The unseen part lies behind the front, along the view; it is pushed back step by step
    until some camera saw through the pushed copy (free space: the object cannot reach there) and is
    at most as deep as the object is wide (a square footprint, the symmetric guess). None when the
    object was seen from above or from several sides (its observed footprint is its depth).
    """
    if len(points) < 20:
        return None
    rays = points - viewpoints
    rays /= np.maximum(np.linalg.norm(rays, axis=1, keepdims=True), 1e-9)
    elevation = np.degrees(np.arcsin(np.clip(-(rays @ plane.normal), -1.0, 1.0)))
    if np.percentile(elevation, 90) > LEVEL_VIEW_DEG:
        return None
    horiz = rays - np.outer(rays @ plane.normal, plane.normal)
    horiz /= np.maximum(np.linalg.norm(horiz, axis=1, keepdims=True), 1e-9)
    d = horiz.mean(axis=0)
    if np.linalg.norm(d) < 0.9:  # seen along directions far apart: more than one side
        return None
    d /= np.linalg.norm(d)
    across = np.cross(plane.normal, d)
    along, side = points @ d, points @ across
    visible = float(np.percentile(along, 97) - np.percentile(along, 3))
    width = float(np.percentile(side, 99) - np.percentile(side, 1))
    if width <= 0.02 or visible >= SHELL_SHARE * width:
        return None
    from omnimanip_cli.perception.completion import free_space_violations

    front = points[voxel_downsample(points, 0.01)]
    depth = visible
    for k in range(1, int(np.ceil(width / step)) + 1):
        shift = min(k * step, width)
        if free_space_violations(front + shift * d, frames, margin).mean() > free_share:
            break
        depth = max(depth, shift)
    return d, visible, float(min(max(depth, visible), width))


def _deepen(shape: ShapeDescriptors, points: np.ndarray, plane: Plane, view_dir: np.ndarray, visible: float,
            depth: float) -> ShapeDescriptors:
    """The oriented box of an object seen from one side, extended behind its front to ``depth``."""
    across = np.cross(plane.normal, view_dir)
    along, side = points @ view_dir, points @ across
    lo_a, hi_s, lo_s = float(np.percentile(along, 3)), float(side.max()), float(side.min())
    width = hi_s - lo_s
    mid = shape.center - view_dir * (shape.center @ view_dir) - across * (shape.center @ across)
    center = mid + view_dir * (lo_a + depth / 2.0) + across * (lo_s + width / 2.0)
    if depth >= width:
        extents, axes = np.array([depth, width, shape.height]), np.stack([view_dir, -across, plane.normal], axis=1)
    else:
        extents, axes = np.array([width, depth, shape.height]), np.stack([across, view_dir, plane.normal], axis=1)
    extents = np.maximum(extents, 1e-4)
    return ShapeDescriptors(center=center, extents=extents, axes=axes, height=shape.height,
                            aspect=float(shape.height / extents[0]), open_top=shape.open_top, one_sided=True)


def view_oriented_normals(points: np.ndarray, viewpoints: np.ndarray, radius: float = 0.01) -> np.ndarray:
    """Surface normals (open3d, local PCA) turned towards the camera that saw each point."""
    import open3d as o3d

    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    pcd.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=radius, max_nn=20))
    n = np.asarray(pcd.normals)
    flip = np.einsum("ij,ij->i", n, viewpoints - points) < 0
    n[flip] *= -1.0
    return n


def inward_facing_fraction(points: np.ndarray, viewpoints: np.ndarray, center: np.ndarray,
                           up: np.ndarray) -> float:
    """Share of the upper points whose visible side faces the vertical axis through ``center``.

    On a convex solid every visible surface faces away from its axis; the inner wall of a cup, bin
    or vase, seen through the opening, faces towards it.
    """
    if len(points) < 20:
        return 0.0
    n = view_oriented_normals(points, viewpoints)
    radial = points - center
    radial -= np.outer(radial @ up, up)
    n_h = n - np.outer(n @ up, up)
    rn = np.linalg.norm(radial, axis=1) * np.linalg.norm(n_h, axis=1)
    ok = (np.linalg.norm(n_h, axis=1) > 0.7) & (rn > 1e-9)  # wall points only: top faces say nothing
    h = (points - center) @ up
    upper = ok & (h > -0.2 * (h.max() - h.min()))
    if upper.sum() < 10:
        return 0.0
    cos = np.einsum("ij,ij->i", radial[upper], n_h[upper]) / rn[upper]
    r = np.linalg.norm(radial[upper], axis=1)
    # an inner wall lies inside the outer one: a point at the outer radius facing in is the outer wall
    # seen grazing (its normal ambiguous), not a cavity; and it lies within the outer wall's height,
    # not on what rises above the rim (a lid's knob bar from straight above)
    reach = float(np.percentile(r, 95))
    outer = (cos > 0.5) & (r > 0.7 * reach)
    rim = float(h[upper][outer].max()) if outer.any() else float(h.max())
    inward = (cos < -0.5) & (r < INNER_REACH * reach) & (h[upper] < rim - RIM_MARGIN)
    if inward.sum() < 5:
        return 0.0
    # a cavity's rim runs all round: the outer wall on the camera's side reaches up as high as the
    # inner wall seen beyond it; a laptop's screen faces the axis above a low base edge
    outward = cos > 0.5
    hu = h[upper]
    if not outward.any() or hu[outward].max() < 0.75 * hu[inward].max():
        return 0.0
    return float(np.mean(inward))
