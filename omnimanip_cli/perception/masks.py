"""Instance masks in every camera from the clustered 3D instances.

A pixel belongs to an instance when its own back-projected point lies within ``eps`` of that
instance's points. This is the projection of the instance into the camera with an exact depth
test: a pixel sees only the front-most surface, so occluded parts of an instance never claim a
pixel that shows the occluder. Near the table, where the depth cannot tell an object from it, the
colour may (:mod:`omnimanip_cli.perception.table_colour`). A pixel without a reading between two
pixels of one instance (the sensor's dropout at an edge inside the object, a speckle hole) takes that
instance's label.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from omnimanip_cli.perception.plane import Plane
from omnimanip_cli.perception.pointcloud import CameraCloud
from omnimanip_cli.perception.table_colour import TableColour


def label_image(cloud: CameraCloud, shape: tuple[int, int], plane: Plane, instance_points: np.ndarray,
                instance_ids: np.ndarray, *, eps: float, min_height: float,
                table: TableColour | None = None, colour_min_height: float | None = None,
                far_edge: np.ndarray | None = None, table_max_height: float | None = None) -> np.ndarray:
    """int32 (H, W): 0 background, else the id of the instance whose points are nearest the pixel's point.
    Pixels higher than ``min_height`` above the plane may join; with ``table``, those between
    ``colour_min_height`` and ``min_height`` may too where their colour is unlike the table's, unless
    ``far_edge`` (per pixel, flat) marks them: a flying pixel's colour is a mix; and with ``table_max_height``,
    pixels of the table's colour at or under that height do not (patches of the table raised by depth noise)."""
    labels = np.zeros(shape[0] * shape[1], np.int32)
    if len(instance_points) == 0 or len(cloud.points) == 0:
        return labels.reshape(shape)
    h = plane.height(cloud.points)
    above = h > min_height
    if table is not None and table_max_height is not None:
        above &= ~table.raised(cloud.colors, h, min_height, table_max_height)
    if table is not None and colour_min_height is not None:
        excluded = far_edge[cloud.pixels] if far_edge is not None else np.zeros(len(h), bool)
        above |= table.joins(cloud.colors, h, colour_min_height, min_height, excluded)
    dist, nearest = cKDTree(instance_points).query(cloud.points[above], distance_upper_bound=eps)
    hit = np.isfinite(dist)
    pix = cloud.pixels[above][hit]
    labels[pix] = instance_ids[nearest[hit]]
    read = np.zeros(shape[0] * shape[1], bool)
    read[cloud.pixels] = True
    return fill_unread_gaps(labels.reshape(shape), read.reshape(shape))


GAP_OFFSETS = ((0, 1), (1, 0), (1, 1), (1, -1))  # row, column steps: across, down and both diagonals


def fill_unread_gaps(labels: np.ndarray, read: np.ndarray) -> np.ndarray:
    """Labels with each one-pixel gap of unread pixels filled where both opposite neighbours (along a
    row, a column or a diagonal) carry the same instance: no reading is no evidence of background."""
    out = labels.copy()
    padded = np.pad(labels, 1)
    h, w = labels.shape
    gap = ~read & (labels == 0)
    for dy, dx in GAP_OFFSETS:
        before = padded[1 - dy:1 - dy + h, 1 - dx:1 - dx + w]
        after = padded[1 + dy:1 + dy + h, 1 + dx:1 + dx + w]
        fill = gap & (before > 0) & (before == after) & (out == 0)
        out[fill] = before[fill]
    return out


def bbox_xyxy(mask: np.ndarray) -> list[int] | None:
    ys, xs = np.nonzero(mask)
    if len(xs) == 0:
        return None
    return [int(xs.min()), int(ys.min()), int(xs.max()), int(ys.max())]
