"""The robot's hand: where it is, so the tracker ignores the depth points it sees of it; how a held object has
moved in it.

The Panda hand's boxes (robot.hand: palm, finger cores, pads at the current opening, in the TCP frame)
placed at the TCP pose, grown by a few millimetres for depth noise, but never inwards from the
fingers (the space between the pads is where a held object is), and the wrist behind the palm.
"""

from __future__ import annotations

import numpy as np

from omnimanip_cli.geometry.transforms import axis_angle, invert, pose, quat_from_matrix, rotation_angle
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


def grasp_change(T_tcp_object: np.ndarray, T_tcp_grasp: np.ndarray) -> tuple[float, float, float]:
    """How a held object has moved in the hand since the grasp, both as T_tcp_object: (slide, swing, turn). slide:
    how far the object's point that was between the pads at the grasp now is from there, m; swing: its rotation
    about the fingers' closing axis (TCP y), degrees; turn: the rest of its rotation, degrees. Pads pinch: they
    hold a slide and a turn far more firmly than a swing (a teapot held by its handle swung 30-48 degrees about
    that axis under its own weight, pour_tea 10123-10142)."""
    A, G = np.asarray(T_tcp_object, float), np.asarray(T_tcp_grasp, float)
    gripped = invert(G)[:3, 3]  # the TCP origin in the object's frame at the grasp
    slide = float(np.linalg.norm(A[:3, :3] @ gripped + A[:3, 3]))
    R = A[:3, :3] @ G[:3, :3].T  # the object's rotation since the grasp, in the TCP frame
    w, _, y, _ = quat_from_matrix(R)
    swing = 2.0 * float(np.arctan2(y, w))  # the twist about TCP y (swing-twist decomposition)
    turn = float(np.degrees(rotation_angle(R, axis_angle(np.array([0.0, 1.0, 0.0]), swing))))
    return slide, abs(float(np.degrees(swing))), turn
