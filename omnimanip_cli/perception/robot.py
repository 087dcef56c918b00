"""A robot in view, whichever robot it is, never becomes an object.

The rule, from geometry and the cameras alone (no robot model): a robot is what reaches into the
workspace from outside it. Its parts are the points of a cluster that

- rise to the height limit (``max_height``: an arm's links go higher than anything on a table), or
- come in from beyond the support plane's seen edge in the air (an arm over the table's border: the
  part beyond was removed with the border structures), or
- float above the plane and leave the image border (an arm entering the view from above, the fingers
  in a wrist camera), or
- stand on the plane and leave the image upward along an upright surface (a robot's base column whose
  top is out of view: a cabinet cut by the border shows its flat top there, or runs off sideways),

together with everything of the same colour connected to them, and the small floating parts hanging
from those (fingers, pads, cables: no larger than ``part_size``). What is left of the cluster (an
object the gripper touches, of another colour or larger than a finger) is clustered again and judged
as any other cluster: an object standing on the plane, or a floating part (held, hanging, a marker).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.spatial import cKDTree

from omnimanip_cli.environment.protocol import CameraFrame
from omnimanip_cli.perception.clustering import colour_components


def border_pixels(camera_index: np.ndarray, pixels: np.ndarray, frames: Sequence[CameraFrame],
                  margin: int = 2) -> np.ndarray:
    """Per point: whether its pixel lies on the image border of its camera."""
    out = np.zeros(len(pixels), bool)
    for ci, f in enumerate(frames):
        mine = camera_index == ci
        v, u = np.divmod(pixels[mine], f.width)
        out[mine] = (u < margin) | (u >= f.width - margin) | (v < margin) | (v >= f.height - margin)
    return out


def upward_out_of_view(points: np.ndarray, camera_index: np.ndarray, at_border: np.ndarray,
                       frames: Sequence[CameraFrame], up: np.ndarray, step: float = 0.05) -> np.ndarray:
    """Per point: on the image border, and a step up from it leaves its camera's image."""
    from omnimanip_cli.perception.pointcloud import project

    out = np.zeros(len(points), bool)
    for ci, f in enumerate(frames):
        mine = np.flatnonzero((camera_index == ci) & at_border)
        if len(mine):
            out[mine] = ~project(points[mine] + step * up, f)[2]
    return out


FLAT_COS = 0.9  # a surface whose normal lies within 26 deg of up is a flat top


def _flat(points: np.ndarray, which: np.ndarray, up: np.ndarray, radius: float = 0.015) -> np.ndarray:
    """Whether the surface at each of ``points[which]`` is a flat top (normal within FLAT_COS of up)."""
    import open3d as o3d

    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    pcd.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=radius, max_nn=20))
    return np.abs(np.asarray(pcd.normals)[which] @ up) > FLAT_COS


def _cameras_seeing(camera_index: np.ndarray, share: float = 0.05, least: int = 5) -> list[int]:
    ids, counts = np.unique(camera_index, return_counts=True)
    return [int(i) for i, n in zip(ids, counts, strict=True) if n >= max(least, share * len(camera_index))]


def cut_in_every_view(camera_index: np.ndarray, at_border: np.ndarray) -> bool:
    """Whether the part touches the image border in every camera that sees it: it runs out of every view
    (a part seen whole by some camera is inside the workspace, whatever another camera's border cuts)."""
    cams = _cameras_seeing(camera_index)
    return bool(cams) and all(bool(at_border[camera_index == c].any()) for c in cams)


def rises_out_of_view(points: np.ndarray, heights: np.ndarray, camera_index: np.ndarray, leaves_up: np.ndarray,
                      up: np.ndarray, *, top_share: float = 0.15, min_points: int = 5, top_margin: float = 0.01,
                      summit_band: float = 0.015, summit_share: float = 0.3) -> bool:
    """A standing part that runs out of some camera's image at its top, upward, along a surface that is no flat
    top (at least ``summit_share`` of its points within ``summit_band`` of its highest lie on the border),
    with no other camera seeing it end as high: it goes on above what the cameras show (a robot's base
    column, a shelf's side). A cabinet cut by the border shows its flat top there; a vase cut by a wrist
    camera's border is seen whole, up to its rim, by another camera. (An upright surface alone is too strict: from
    25 deg the border cuts a robot's shoulder dome, its normals 30-55 deg off up.)"""
    cams = _cameras_seeing(camera_index)
    cut_at: list[float] = []
    whole_to: list[float] = []
    for c in cams:
        mine = camera_index == c
        hc = heights[mine]
        top = hc >= hc.max() - top_share * max(float(np.ptp(heights)), 1e-6)
        summit = hc >= hc.max() - summit_band  # where it ends in this view: at the border, or a top seen
        cand = np.flatnonzero(mine)[top & leaves_up[mine]]
        if (len(cand) >= min_points and float(np.mean(leaves_up[mine][summit])) >= summit_share
                and float(np.mean(_flat(points, cand, up))) < 0.5):
            cut_at.append(float(hc.max()))
        else:
            whole_to.append(float(hc.max()))
    return bool(cut_at) and not any(h >= max(cut_at) - top_margin for h in whole_to)


def split_robot(points: np.ndarray, colors: np.ndarray, heights: np.ndarray, camera_index: np.ndarray,
                near_removed: np.ndarray, capped: np.ndarray, at_border: np.ndarray, leaves_up: np.ndarray,
                up: np.ndarray, *, eps: float, max_float_height: float, part_size: float,
                colour_step: float = 0.05) -> np.ndarray:
    """Which points of one cluster are the robot (see the module rule); all False without a mark.

    ``near_removed``: elevated points next to a structure removed beyond the plane's edge; ``capped``:
    points at the height limit; ``at_border``: points on their camera's image border; ``leaves_up``:
    border points a step up from which leaves the image. Colour components of the cluster are the robot
    when they reach the height limit, when they float (lowest point above ``max_float_height``) and come
    from beyond the plane's edge or (the whole cluster floating: a lid or handle of a standing object is
    its own) run out of every view; a standing cluster that rises out of view is the robot whole; then
    floating components no larger than ``part_size`` that touch the robot join it, until none is left.
    """
    robot = np.zeros(len(points), bool)
    if not (near_removed.any() or capped.any() or at_border.any()):
        return robot
    if float(heights.min()) <= max_float_height and leaves_up.any() and not capped.any() and rises_out_of_view(
            points, heights, camera_index, leaves_up, up):
        return ~robot  # the whole standing cluster: colour components of one object differ in shading
    labels = colour_components(points, colors, eps, colour_step)
    comps = [np.flatnonzero(labels == k) for k in np.unique(labels)]
    floating = [float(heights[c].min()) > max_float_height for c in comps]
    all_float = float(heights.min()) > max_float_height  # on a standing object, a floating part is its own
    for c, floats in zip(comps, floating, strict=True):
        if capped[c].any():
            robot[c] = True
        elif floats:
            robot[c] = bool(near_removed[c].any()) or (
                all_float and bool(at_border[c].any()) and cut_in_every_view(camera_index[c], at_border[c]))
    if not robot.any():
        return robot
    small = [k for k, c in enumerate(comps) if floating[k] and not robot[c[0]]
             and float(np.max(points[c].max(axis=0) - points[c].min(axis=0))) <= part_size]
    changed = True
    while changed and small:
        changed = False
        tree = cKDTree(points[robot])
        for k in list(small):
            if np.isfinite(tree.query(points[comps[k]], distance_upper_bound=eps)[0]).any():
                robot[comps[k]] = True
                small.remove(k)
                changed = True
    return robot


def near(points: np.ndarray, others: np.ndarray, eps: float) -> np.ndarray:
    """Per point: whether one of ``others`` lies within ``eps``."""
    if len(others) == 0 or len(points) == 0:
        return np.zeros(len(points), bool)
    return np.isfinite(cKDTree(others).query(points, distance_upper_bound=eps)[0])
