"""Robot self-filter: the pixels where a camera sees the robot's own body, from the robot's model.

An environment with a robot model hands each camera frame the robot's depth alone (``robot_depth``:
the robot rendered from its model at its sensed joint state, as a URDF self-filter renders it). A
pixel shows the robot where its reading lies within ``tolerance`` of the model's depths at the pixels
within ``window_px`` (the reading's noise, the model's and the calibration's error, and the
silhouette's mixed pixels). A reading nearer than that is something between the camera and the robot
(an object in front of the arm) and stays. Frames without a robot depth pass unchanged: the segmenter
then tells the robot apart from geometry alone (``perception.robot``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np
from scipy.ndimage import maximum_filter, minimum_filter

from omnimanip_cli.environment.protocol import CameraFrame


def robot_pixels(depth: np.ndarray, robot_depth: np.ndarray, *, tolerance: float, window_px: int) -> np.ndarray:
    """(H, W) bool: a reading between the nearest model surface within ``window_px`` pixels less
    ``tolerance`` and the farthest one plus ``tolerance``."""
    on_robot = robot_depth > 0
    size = 2 * window_px + 1
    nearest = minimum_filter(np.where(on_robot, robot_depth, np.inf), size=size, mode="nearest")
    farthest = maximum_filter(np.where(on_robot, robot_depth, 0.0), size=size, mode="nearest")
    return (depth > 0) & np.isfinite(nearest) & (depth >= nearest - tolerance) & (depth <= farthest + tolerance)


def without_robot(frames: Sequence[CameraFrame], *, tolerance: float, window_px: int) -> list[CameraFrame]:
    """Each frame with its robot pixels' readings removed (depth 0 = no reading); frames without a
    robot depth unchanged."""
    out = []
    for f in frames:
        if f.robot_depth is None:
            out.append(f)
            continue
        mask = robot_pixels(f.depth, f.robot_depth, tolerance=tolerance, window_px=window_px)
        out.append(replace(f, depth=np.where(mask, 0.0, f.depth).astype(np.float32)))
    return out
