"""Instance masks in every camera from the clustered 3D instances.

A pixel belongs to an instance when its own back-projected point lies within ``eps`` of that
instance's points. This is the projection of the instance into the camera with an exact depth
test: a pixel sees only the front-most surface, so occluded parts of an instance never claim a
pixel that shows the occluder.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from omnimanip_cli.perception.plane import Plane
from omnimanip_cli.perception.pointcloud import CameraCloud


def label_image(cloud: CameraCloud, shape: tuple[int, int], plane: Plane, instance_points: np.ndarray,
                instance_ids: np.ndarray, *, eps: float, min_height: float) -> np.ndarray:
    """int32 (H, W): 0 background, else the id of the instance whose points are nearest the pixel's point."""
    labels = np.zeros(shape[0] * shape[1], np.int32)
    if len(instance_points) == 0 or len(cloud.points) == 0:
        return labels.reshape(shape)
    above = plane.height(cloud.points) > min_height
    dist, nearest = cKDTree(instance_points).query(cloud.points[above], distance_upper_bound=eps)
    hit = np.isfinite(dist)
    pix = cloud.pixels[above][hit]
    labels[pix] = instance_ids[nearest[hit]]
    return labels.reshape(shape)


def bbox_xyxy(mask: np.ndarray) -> list[int] | None:
    ys, xs = np.nonzero(mask)
    if len(xs) == 0:
        return None
    return [int(xs.min()), int(ys.min()), int(xs.max()), int(ys.max())]
