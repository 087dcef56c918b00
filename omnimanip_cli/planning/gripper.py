"""The Panda hand as boxes in the TCP frame (from robot/panda.py's model), sampled as collision points.

TCP frame: z the approach axis (towards the fingertips), y the closing direction, x = y cross z. The hand
model is built in the hand body's frame, whose axes are the TCP's; the TCP sits ``TCP_OFFSET`` past the
flange, so a hand-frame z becomes ``z - TCP_OFFSET`` here. ``opening`` is the gap between the pads, m.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from omnimanip_cli.robot import panda

MAX_OPENING = 2.0 * panda.FINGER_TRAVEL  # 8 cm stroke
PAD_HALF = np.asarray(panda.PAD_HALF_SIZE)  # across (x), thickness (y), along the finger (z)
FINGER_CORE_HALF = np.array([0.01, 0.006, 0.028])
FINGER_CORE_Y = 0.014  # core centre beyond the finger's slide position
PALM_HALF = np.array([0.022, 0.1, 0.026])
PALM_Z = 0.03  # palm centre along the hand z
FINGERTIP_REACH = float(PAD_HALF[2])  # the pads reach this far past the TCP along the approach


@dataclass(frozen=True)
class Box:
    name: str
    centre: np.ndarray  # TCP frame
    half: np.ndarray


def hand_boxes(opening: float) -> list[Box]:
    """Palm, two finger cores and two pads with the pads ``opening`` apart (clipped to the stroke)."""
    q = float(np.clip(opening, 0.0, MAX_OPENING)) / 2.0
    z_finger = panda.HAND_TO_FINGER - panda.TCP_OFFSET
    boxes = [Box("palm", np.array([0.0, 0.0, PALM_Z - panda.TCP_OFFSET]), PALM_HALF)]
    for side, sign in (("left", 1.0), ("right", -1.0)):
        boxes.append(Box(f"{side}_core", np.array([0.0, sign * (q + FINGER_CORE_Y), z_finger + FINGER_CORE_HALF[2]]),
                         FINGER_CORE_HALF))
        boxes.append(Box(f"{side}_pad", np.array([0.0, sign * (q + PAD_HALF[1]), z_finger + panda.PAD_CENTRE]),
                         PAD_HALF))
    return boxes


def box_surface_points(box: Box, spacing: float) -> np.ndarray:
    """Points on a box's surface about ``spacing`` apart (its corners and edges included)."""
    n = np.maximum(np.ceil(2.0 * box.half / spacing).astype(int) + 1, 2)
    axes = [np.linspace(-box.half[i], box.half[i], n[i]) for i in range(3)]
    g = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    on_face = np.any(np.isclose(np.abs(g), box.half, atol=1e-9), axis=1)
    return g[on_face] + box.centre


def hand_points(opening: float, count: int = 120) -> np.ndarray:
    """About ``count`` points on the hand's boxes (TCP frame), for the opening rounded to 0.1 mm (cached)."""
    return _hand_points(round(float(np.clip(opening, 0.0, MAX_OPENING)), 4), int(count)).copy()


@lru_cache(maxsize=256)
def _hand_points(opening: float, count: int) -> np.ndarray:
    boxes = hand_boxes(opening)
    area = sum(8 * (b.half[0] * b.half[1] + b.half[1] * b.half[2] + b.half[0] * b.half[2]) for b in boxes)
    spacing = float(np.sqrt(area / max(count, 1)))
    return np.concatenate([box_surface_points(b, spacing) for b in boxes])


def opening_command(opening: float) -> float:
    """The protocol's gripper command (0 closed .. 1 open) for a pad gap in metres."""
    return float(np.clip(opening / MAX_OPENING, 0.0, 1.0))
