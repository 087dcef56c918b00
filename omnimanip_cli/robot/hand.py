"""The Panda hand's shape in the TCP frame (palm, finger cores, pads as boxes), from the model in panda.py:
for rendering a planned grasp and for collision checks of the gripper. The TCP frame: z the approach axis,
y the closing direction, origin between the pad centres."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from omnimanip_cli.robot.panda import FINGER_TRAVEL, HAND_TO_FINGER, PAD_CENTRE, PAD_HALF_SIZE, TCP_OFFSET

PALM_HALF = (0.022, 0.1, 0.026)
PALM_Z = 0.03  # palm centre past the flange
CORE_HALF = (0.01, 0.006, 0.028)
CORE_Y = 0.014  # finger core centre beside the finger's slide origin
PAD_Y = 0.004


@dataclass(frozen=True)
class Box:
    name: str
    center: np.ndarray  # TCP frame
    half: np.ndarray


def hand_boxes(opening: float) -> list[Box]:
    """The hand at ``opening`` (0 closed .. 1 open, the protocol's gripper value), in the TCP frame."""
    q = float(np.clip(opening, 0.0, 1.0)) * FINGER_TRAVEL
    finger_z = HAND_TO_FINGER - TCP_OFFSET
    boxes = [Box("palm", np.array([0.0, 0.0, PALM_Z - TCP_OFFSET]), np.array(PALM_HALF))]
    for side, sign in (("left", 1.0), ("right", -1.0)):
        boxes.append(Box(f"{side}_core", np.array([0.0, sign * (q + CORE_Y), finger_z + CORE_HALF[2]]),
                         np.array(CORE_HALF)))
        boxes.append(Box(f"{side}_pad", np.array([0.0, sign * (q + PAD_Y), finger_z + PAD_CENTRE]),
                         np.array(PAD_HALF_SIZE)))
    return boxes


def hand_mesh(opening: float) -> tuple[np.ndarray, np.ndarray]:
    """(vertices, faces) of the hand's boxes in the TCP frame."""
    import trimesh

    meshes = []
    for b in hand_boxes(opening):
        m = trimesh.creation.box(extents=2 * b.half)
        m.apply_translation(b.center)
        meshes.append(m)
    merged = trimesh.util.concatenate(meshes)
    return np.asarray(merged.vertices), np.asarray(merged.faces)
