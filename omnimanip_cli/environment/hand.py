"""Where the robot's own hand is, so the tracker ignores the depth points it sees of it.

The Panda hand's boxes (robot.hand: palm, finger cores, pads at the current opening, in the TCP frame)
placed at the TCP pose, grown by a few millimetres for depth noise, but never inwards from the
fingers (the space between the pads is where a held object is), and the wrist behind the palm.
"""

from __future__ import annotations

import numpy as np

from omnimanip_cli.geometry.transforms import pose
from omnimanip_cli.perception.tracking import ExclusionBox
from omnimanip_cli.robot.hand import hand_boxes as tcp_frame_boxes

MARGIN = 0.003
# The flange and the last links behind the palm (along -approach): nothing the hand holds can be there,
# while the arm approaching an object would otherwise pull its fit.
WRIST_CENTRE, WRIST_HALF = np.array([0.0, 0.0, -0.20]), np.array([0.07, 0.07, 0.10])


def hand_boxes(T_world_tcp: np.ndarray, opening: float) -> list[ExclusionBox]:
    """The palm and both fingers (pads included) as boxes in the world."""
    T = np.asarray(T_world_tcp, float)
    out = []
    for box in tcp_frame_boxes(opening):
        centre, half = np.asarray(box.center, float).copy(), np.asarray(box.half, float) + MARGIN
        if box.name != "palm":  # a finger: grow outwards only along the closing direction
            half[1] -= MARGIN / 2
            centre[1] += np.sign(centre[1]) * MARGIN / 2
        out.append(ExclusionBox(T @ pose(np.eye(3), centre), half))
    out.append(ExclusionBox(T @ pose(np.eye(3), WRIST_CENTRE), WRIST_HALF))
    return out
