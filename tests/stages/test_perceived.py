"""The perceived scene's observed points: each task object's masked readings, without flying pixels."""

from __future__ import annotations

import numpy as np

from omnimanip_cli.environment.protocol import CameraFrame
from omnimanip_cli.reasoning.primitives.scene import PerceivedObject
from omnimanip_cli.stages.perceived import _attach_observed


def test_observed_points_leave_out_the_flying_pixels_the_mask_took_in() -> None:
    # a camera 1 m above the table looking down; a block 20 cm tall; between the block and the table a column
    # of flying pixels halfway down, which the block's mask took in with its edge
    depth = np.full((60, 100), 1.0, np.float32)
    depth[20:40, 40:60] = 0.8
    depth[20:40, 39] = 0.9
    K = np.array([[100.0, 0.0, 50.0], [0.0, 100.0, 30.0], [0.0, 0.0, 1.0]])
    T_world_cam = np.eye(4)
    T_world_cam[:3, :3] = np.diag([1.0, -1.0, -1.0])
    T_world_cam[2, 3] = 1.0
    frame = CameraFrame("top", np.zeros((60, 100, 3), np.uint8), depth, K, T_world_cam)
    labels = np.zeros((60, 100), np.int32)
    labels[20:40, 39:60] = 1
    T_canon = np.eye(4)
    T_canon[:3, 3] = (0.05, 0.0, 0.0)
    block = PerceivedObject("block", 1, np.zeros((0, 3)), np.zeros((0, 3), int), T_canon, np.ones(3), "none", None)
    _attach_observed({"block": block}, {"top": frame}, {"top": labels})
    assert block.observed is not None
    world = block.observed + T_canon[:3, 3]
    assert len(world) >= 0.9 * 20 * 20
    assert np.all(world[:, 2] > 0.19)  # the block's top only, no reading halfway down to the table
