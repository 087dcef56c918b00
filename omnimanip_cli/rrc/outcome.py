"""The outcome of a candidate constraint: where it puts the active object (or the gripper), which TCP poses
that implies, and where an articulated motion ends."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from omnimanip_cli.artifacts.models import Constraint
from omnimanip_cli.geometry.placement import Preference, place_active, place_gripper
from omnimanip_cli.geometry.transforms import axis_angle, invert, pose, rotate_about_line
from omnimanip_cli.reasoning.primitives.scene import PerceivedObject

YAW_SAMPLES = 8  # free rotations tried about an outcome's free axis (reach)


@dataclass
class HeldGrasp:
    """How an object is held after its grasp stage: the object in the TCP frame."""

    object: str
    T_tcp_object: np.ndarray
    T_world_tcp: np.ndarray  # the grasp pose itself


@dataclass
class Outcome:
    T_active: np.ndarray  # world pose of the held object, or of the TCP for a gripper constraint
    tcp_options: list[np.ndarray]  # TCP poses that realise it (free rotations), best first
    T_end: np.ndarray | None = None  # the TCP at the end of an articulated motion
    held: bool = False


def _free_axis_options(T: np.ndarray, point: np.ndarray, axis: np.ndarray, n: int) -> list[np.ndarray]:
    """T turned about the line (point, axis) by 0, +-45, +-90 ... degrees: the constraint still holds."""
    angles = [0.0]
    for k in range(1, n // 2 + 1):
        angles += [k * 2 * np.pi / n, -k * 2 * np.pi / n]
    return [rotate_about_line(T, point, axis, a) for a in angles[:n]]


def motion_end(c: Constraint, T_tcp: np.ndarray) -> np.ndarray | None:
    m = c.motion
    if m is None:
        return None
    if m.type == "line":
        out = np.asarray(T_tcp, float).copy()
        out[:3, 3] += m.travel * np.asarray(m.axis, float)
        return out
    return rotate_about_line(T_tcp, np.asarray(m.origin, float), np.asarray(m.axis, float), np.radians(m.travel))


def candidate_outcome(c: Constraint, passive: PerceivedObject, active: PerceivedObject | None,
                      held: HeldGrasp | None, prefer: Preference, yaw: float = 0.0) -> Outcome:
    T_p = passive.T_world_canon
    if c.active.object is None:
        # the gripper: a grasp approaches along the passive direction; other contacts keep the grasp held on
        # this object (pull, turn) or point down
        R = held.T_world_tcp[:3, :3] if held is not None and held.object == c.passive.object else None
        T = place_gripper(c, T_p, R_tcp=R, yaw=yaw)
        if c.angle is not None:
            options = _free_axis_options(T, T[:3, 3], T[:3, 2], YAW_SAMPLES)  # spin about the approach
        elif R is None:
            options = [pose(axis_angle([0.0, 0.0, 1.0], a) @ T[:3, :3], T[:3, 3])
                       for a in np.linspace(0.0, np.pi, 4, endpoint=False)]
        else:
            options = [T]
        return Outcome(T, options, motion_end(c, T), held=False)
    if active is None or held is None or held.object != active.label:
        raise ValueError(f"constraint {c.id}: the active object {c.active.object!r} is not held (no grasp stage "
                         "before it)")
    T_now = held.T_world_tcp @ held.T_tcp_object  # where the object is once grasped (it has not moved yet)
    T_a = place_active(c, T_p, T_now, prefer=prefer)
    p_active = T_a[:3, :3] @ np.asarray(c.active.p, float) + T_a[:3, 3]
    axis = T_p[:3, :3] @ np.asarray(c.passive.v, float)
    objects = _free_axis_options(T_a, p_active, axis, YAW_SAMPLES) if c.angle is not None else [T_a]
    tcps = [T @ invert(held.T_tcp_object) for T in objects]
    return Outcome(T_a, tcps, None, held=True)
