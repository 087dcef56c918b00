"""Where the robot's own hand is, so the tracker ignores the depth points it sees of it.

Boxes in the TCP frame of the protocol (z = approach, y = the closing direction) around the Panda
hand's palm and its two fingers at the current opening, with a few millimetres of margin for depth
noise. The space between the pads (where a held object is) stays free.
"""

from __future__ import annotations

import numpy as np

from omnimanip_cli.environment.protocol import FULL_OPENING_M
from omnimanip_cli.geometry.transforms import pose
from omnimanip_cli.perception.tracking import ExclusionBox

MARGIN = 0.003
PALM_CENTRE, PALM_HALF = np.array([0.0, 0.0, -0.073]), np.array([0.025, 0.105, 0.030])
FINGER_HALF = np.array([0.012, 0.0115, 0.030])  # core + pad, along x (across), y (thickness), z (length)
FINGER_Z = -0.017


def hand_boxes(T_world_tcp: np.ndarray, opening: float) -> list[ExclusionBox]:
    """The palm and both fingers (pads included) as boxes in the world."""
    T = np.asarray(T_world_tcp, float)
    half_gap = 0.5 * FULL_OPENING_M * float(np.clip(opening, 0.0, 1.0))
    boxes = [ExclusionBox(T @ pose(np.eye(3), PALM_CENTRE), PALM_HALF + MARGIN)]
    for sign in (1.0, -1.0):
        centre = np.array([0.0, sign * (half_gap + FINGER_HALF[1]), FINGER_Z])
        half = FINGER_HALF + np.array([MARGIN, 0.0, MARGIN])  # no margin inwards: the held object is there
        boxes.append(ExclusionBox(T @ pose(np.eye(3), centre), half))
    return boxes
