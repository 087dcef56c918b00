import numpy as np

from omnimanip_cli.robot.hand import hand_boxes, hand_mesh
from omnimanip_cli.robot.panda import FINGER_TRAVEL, PAD_HALF_SIZE


def test_pads_sit_beside_the_tcp_and_open_with_the_gripper() -> None:
    closed = {b.name: b for b in hand_boxes(0.0)}
    opened = {b.name: b for b in hand_boxes(1.0)}
    for b in (closed["left_pad"], closed["right_pad"]):
        assert abs(b.center[2]) < 1e-9  # the TCP lies between the pad centres
    gap_closed = closed["left_pad"].center[1] - closed["right_pad"].center[1] - 2 * PAD_HALF_SIZE[1]
    gap_open = opened["left_pad"].center[1] - opened["right_pad"].center[1] - 2 * PAD_HALF_SIZE[1]
    assert abs(gap_closed) < 1e-9 and abs(gap_open - 2 * FINGER_TRAVEL) < 1e-9
    assert closed["palm"].center[2] < -0.05  # behind the fingers, away from the approach


def test_hand_mesh_is_closed_boxes() -> None:
    v, f = hand_mesh(0.5)
    assert v.shape[1] == 3 and len(f) == 5 * 12 and np.all(np.isfinite(v))
