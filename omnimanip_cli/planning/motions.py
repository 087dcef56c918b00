"""Articulated motions as TCP waypoints: along a line (drawer, button), about a hinge (lid, door) or an axis
(jar lid), from the pose at contact, with the contact carried along the motion exactly.

With the part in the hand the whole TCP pose turns with the part (the grasp stays on the handle); pushing
without a grasp only the position follows the arc and the hand keeps its orientation.
"""

from __future__ import annotations

import numpy as np

from omnimanip_cli.artifacts.models import MotionTerm
from omnimanip_cli.geometry.transforms import axis_angle, rotate_about_line


def line_waypoints(T_start: np.ndarray, axis: np.ndarray, travel: float, step: float) -> list[np.ndarray]:
    """Poses translating ``T_start`` by ``travel`` metres along ``axis`` (sign = sense), ``step`` apart."""
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    n = max(1, int(np.ceil(abs(travel) / step)))
    out = []
    for s in np.linspace(0.0, 1.0, n + 1):
        T = np.asarray(T_start, float).copy()
        T[:3, 3] += s * travel * a
        out.append(T)
    return out


def arc_waypoints(T_start: np.ndarray, origin: np.ndarray, axis: np.ndarray, travel_deg: float, step_deg: float,
                  turn_hand: bool) -> list[np.ndarray]:
    """Poses turning ``T_start`` by ``travel_deg`` about the line (origin, axis), right hand about +axis;
    ``turn_hand`` False keeps the orientation (a push follows the arc with the hand as it is)."""
    n = max(1, int(np.ceil(abs(travel_deg) / step_deg)))
    out = []
    for s in np.linspace(0.0, 1.0, n + 1):
        angle = np.radians(s * travel_deg)
        if turn_hand:
            out.append(rotate_about_line(T_start, origin, axis, angle))
        else:
            T = np.asarray(T_start, float).copy()
            R = axis_angle(axis, angle)
            T[:3, 3] = R @ (T[:3, 3] - np.asarray(origin, float)) + np.asarray(origin, float)
            out.append(T)
    return out


def motion_waypoints(motion: MotionTerm, T_start: np.ndarray, turn_hand: bool, line_step: float,
                     arc_step_deg: float) -> list[np.ndarray]:
    """The waypoints of a constraint's MotionTerm from the contact pose ``T_start``."""
    if motion.type == "line":
        return line_waypoints(T_start, np.asarray(motion.axis), motion.travel, line_step)
    return arc_waypoints(T_start, np.asarray(motion.origin), np.asarray(motion.axis), motion.travel, arc_step_deg,
                         turn_hand)


def contact_path_error(waypoints: list[np.ndarray], contact_in_tcp: np.ndarray, motion: MotionTerm,
                       T_start: np.ndarray) -> float:
    """Largest distance (m) of the contact point (fixed in the TCP frame) from the motion's path: off the line,
    or off the circle about the axis (height along the axis and radius)."""
    c0 = T_start[:3, :3] @ contact_in_tcp + T_start[:3, 3]
    worst = 0.0
    for T in waypoints:
        c = T[:3, :3] @ contact_in_tcp + T[:3, 3]
        v = c - c0
        a = np.asarray(motion.axis, float) / np.linalg.norm(motion.axis)
        if motion.type == "line":
            err = float(np.linalg.norm(v - (v @ a) * a))  # off the line
        else:
            o = np.asarray(motion.origin, float)
            r0, r = c0 - o, c - o
            # same height along the axis and the same radius about it
            err = float(np.hypot(abs((r - r0) @ a), abs(np.linalg.norm(r - (r @ a) * a) -
                                                          np.linalg.norm(r0 - (r0 @ a) * a))))
        worst = max(worst, err)
    return worst
