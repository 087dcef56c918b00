"""Where a constraint puts the active object (or the gripper): the outcome pose RRC renders and checks, and the
pose solve starts its optimisation from. Pure geometry on the constraint's terms (geometry.constraints).

Rotation: the smallest turn of the active direction that gives the target angle to the passive direction
(when the two are parallel, the turn goes towards ``tilt_towards`` or, with prefer='point_low', towards the
active point so that it ends lowest: a spout pouring). Translation: the active point where the distance term
puts it (along the passive direction, or at the distance on the line to where it is now).
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from omnimanip_cli.artifacts.models import Constraint
from omnimanip_cli.geometry.constraints import to_world
from omnimanip_cli.geometry.transforms import angle_between, axis_angle, perpendicular, pose

Preference = Literal["upright", "point_low"]
PARALLEL = 1e-6


def rotation_for_angle(R0: np.ndarray, v_local: np.ndarray, v_target: np.ndarray, theta: float,
                       tilt_towards: np.ndarray | None = None) -> np.ndarray:
    """R = Rot @ R0 with angle(R v_local, v_target) = theta (rad), by the smallest rotation of R0 v_local.

    When R0 v_local is parallel to v_target, the turn goes towards the horizontal ``tilt_towards`` (any
    perpendicular when None)."""
    w = R0 @ (np.asarray(v_local, float) / np.linalg.norm(v_local))
    t = np.asarray(v_target, float) / np.linalg.norm(v_target)
    current = angle_between(w, t)
    axis = np.cross(w, t)
    if np.linalg.norm(axis) < PARALLEL:
        side = tilt_towards if tilt_towards is not None else perpendicular(w)
        side = side - (side @ w) * w
        if np.linalg.norm(side) < PARALLEL:
            side = perpendicular(w)
        side = side / np.linalg.norm(side)
        # turning w towards ``side`` moves it away from t when w is along t, and towards t when opposite
        axis = np.cross(side, w) if w @ t > 0 else np.cross(w, side)
    axis = axis / np.linalg.norm(axis)
    # rotating about axis = w x t by +a turns w towards t
    return axis_angle(axis, current - theta) @ R0


def place_active(c: Constraint, T_world_passive: np.ndarray, T_world_active_now: np.ndarray,
                 prefer: Preference = "upright") -> np.ndarray:
    """The pose of the active object (held object, or the TCP frame for a gripper constraint) meeting ``c``."""
    T_now = np.asarray(T_world_active_now, float)
    p = to_world(c.passive, T_world_passive)
    R = T_now[:3, :3].copy()
    if c.angle is not None:
        tilt = None
        if prefer == "point_low":
            # tilt the active direction towards the active point, seen from the object's origin: it goes down
            d = R @ np.asarray(c.active.p, float)
            d = d - (d @ p.direction) * p.direction
            tilt = d if np.linalg.norm(d) > 1e-6 else None
        R = rotation_for_angle(R, np.asarray(c.active.v, float), p.direction, np.radians(c.angle.target_deg), tilt)
    a_local = np.asarray(c.active.p, float)
    a_now = T_now[:3, :3] @ a_local + T_now[:3, 3]
    if c.distance is None:
        goal = a_now
    elif c.distance.along == "passive_direction":
        goal = p.point + c.distance.target * p.direction
    else:
        away = a_now - p.point
        n = np.linalg.norm(away)
        away = away / n if n > 1e-9 else p.direction
        goal = p.point + c.distance.target * away
    return pose(R, goal - R @ a_local)


def gripper_down(yaw: float) -> np.ndarray:
    """A TCP rotation pointing straight down; the TCP x axis at ``yaw`` in the horizontal plane."""
    cz, sz = np.cos(yaw), np.sin(yaw)
    return np.array([[cz, sz, 0.0], [sz, -cz, 0.0], [0.0, 0.0, -1.0]])


def place_gripper(c: Constraint, T_world_passive: np.ndarray, R_tcp: np.ndarray | None = None,
                  yaw: float = 0.0) -> np.ndarray:
    """The TCP pose at contact for a gripper constraint: its approach along the passive direction when the
    constraint has an angle term (a grasp), else ``R_tcp`` (the grasp kept) or pointing down at ``yaw``."""
    p = to_world(c.passive, T_world_passive)
    if c.angle is not None:
        z = p.direction
        x = np.array([np.cos(yaw), np.sin(yaw), 0.0])
        x = x - (x @ z) * z
        if np.linalg.norm(x) < 1e-6:
            x = perpendicular(z)
        x = x / np.linalg.norm(x)
        R = np.stack([x, np.cross(z, x), z], axis=1)
        R = rotation_for_angle(R, np.array([0.0, 0.0, 1.0]), z, np.radians(c.angle.target_deg))
    else:
        R = np.asarray(R_tcp, float) if R_tcp is not None else gripper_down(yaw)
    if c.distance is not None and c.distance.along == "passive_direction":
        contact = p.point + c.distance.target * p.direction
    else:
        contact = p.point
    return pose(R, contact - R @ np.asarray(c.active.p, float))
