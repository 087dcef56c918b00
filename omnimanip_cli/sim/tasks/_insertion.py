"""Shared pieces of the insertion tasks (insert_pen, insert_flower): geometry tests and the oracle motion.

A long object (pen, flower stem) lies on the table. The oracle grasps it top-down with the fingers
closing across its axis, lifts it level above every object, carries it over the container, turns the hand 90 degrees
about the finger axis so the object hangs vertically (the approach axis ends horizontal), lowers its
lower end to just above the container floor and lets go. Every target is recomputed from the
object's actual pose in the hand, so slip in the grasp does not accumulate.

Candidates for the sim core: ``close_gradually`` (a ramped gripper close: a step command tunnels
the pads through thin objects), ``path_reachable`` (IK check of a planned path before moving),
``point_in_open_cylinder`` (container membership of a point), ``hang_vertical`` / ``lower_into``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from omnimanip_cli.sim import scripted
from omnimanip_cli.sim.errors import IKError
from omnimanip_cli.sim.scripted import _slerp
from omnimanip_cli.sim.transforms import matrix_from_quat, pose, quat_from_matrix, rot_z

if TYPE_CHECKING:
    from omnimanip_cli.sim.environment import SimEnvironment
    from omnimanip_cli.sim.ground_truth import GroundTruth
    from omnimanip_cli.sim.state import SimState

PAD_HALF_HEIGHT = 0.011  # finger pads are 22 mm tall along the approach axis (robot.py)
# Horizontal approach azimuths (world, degrees) tried in this order after turning the object
# vertical; sideways approaches reach the whole workspace at the carry heights (measured with TcpIK).
APPROACH_AZIMUTHS_DEG = (90.0, -90.0, 60.0, -60.0, 120.0, -120.0, 30.0, -30.0, 0.0, 180.0)


def axis_tilt(lower: np.ndarray, upper: np.ndarray) -> float:
    """Angle (rad) between the line lower -> upper and world +z."""
    a = np.asarray(upper, dtype=float) - np.asarray(lower, dtype=float)
    return float(np.arccos(np.clip(a[2] / max(np.linalg.norm(a), 1e-12), -1.0, 1.0)))


def point_in_open_cylinder(
    T_container: np.ndarray, point: np.ndarray, inner_radius: float, floor_z: float, rim_z: float, slack: float = 0.002,
) -> dict[str, float | bool]:
    """Whether ``point`` lies inside an upright open cylinder given in its canonical frame.

    ``floor_z`` and ``rim_z`` are heights in the container frame; ``slack`` forgives contact
    penetration below the floor. Returns the verdict with the radial distance and height.
    """
    local = np.linalg.inv(T_container) @ np.append(np.asarray(point, dtype=float), 1.0)
    radial = float(np.hypot(local[0], local[1]))
    height = float(local[2])
    inside = radial < inner_radius and floor_z - slack <= height < rim_z
    return {"inside": bool(inside), "radial": radial, "height": height, "below_rim": bool(height < rim_z)}


def lower_end(state: SimState | GroundTruth, obj: str, end_a: str, end_b: str) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) of an object's two axis-end sites, by world height."""
    a, b = state.part_position(obj, end_a), state.part_position(obj, end_b)
    return (a, b) if a[2] <= b[2] else (b, a)


def _rotation_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The smallest rotation taking unit vector ``a`` onto unit vector ``b``."""
    a, b = a / np.linalg.norm(a), b / np.linalg.norm(b)
    v, c = np.cross(a, b), float(np.dot(a, b))
    if np.linalg.norm(v) < 1e-9:
        return np.eye(3) if c > 0 else -np.eye(3)
    K = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + K + K @ K * (1.0 / (1.0 + c))


def path_reachable(env: SimEnvironment, poses: list[np.ndarray], steps: int = 8) -> bool:
    """Whether IK follows straight-line segments through ``poses`` (from the last commanded pose),
    warm-started like ``move_to`` does."""
    q = env.state.arm_q()
    previous = env.target_pose
    for T in poses:
        for s in np.linspace(1.0 / steps, 1.0, steps):
            R = matrix_from_quat(_slerp(quat_from_matrix(previous[:3, :3]), quat_from_matrix(T[:3, :3]), s))
            try:
                q = env.ik.solve(pose(R, previous[:3, 3] + s * (T[:3, 3] - previous[:3, 3])), q).q
            except IKError:
                return False
        previous = T
    return True


def grasp_lying(env: SimEnvironment, gt: GroundTruth, obj: str, grasp_part: str, hanging_end: str) -> None:
    """Top-down grasp at site ``grasp_part``, TCP x along the object towards ``hanging_end``."""
    grasp = gt.part_position(obj, grasp_part).copy()
    # the pads reach PAD_HALF_HEIGHT below the TCP: stay that far off the table, the pads still
    # cover the axis of a thin lying object
    grasp[2] = max(grasp[2], PAD_HALF_HEIGHT + 0.001)
    towards = gt.part_position(obj, hanging_end) - grasp
    yaw = float(np.arctan2(towards[1], towards[0]))
    yaw = scripted.nearest_yaw(env, yaw)
    scripted.move_to(env, scripted.down_pose(grasp + [0.0, 0.0, 0.10], yaw), gripper=scripted.OPEN)
    scripted.move_to(env, scripted.down_pose(grasp, yaw), speed=0.1)
    close_gradually(env)


def close_gradually(env: SimEnvironment, seconds: float = 0.4, hold: float = 0.4) -> None:
    """Close the gripper with a ramped set-point. A step command slams the fingers shut at metres
    per second, fast enough for an 8 mm pad to tunnel through a 1.2 cm pen in one physics step."""
    start = env.gripper_command
    n = max(1, int(round(seconds / scripted.WAYPOINT_SECONDS)))
    for i in range(1, n + 1):
        env.command(env.target_pose, start * (1.0 - i / n))
        env.step(scripted.WAYPOINT_SECONDS)
    env.step(hold)


def hang_vertical(
    env: SimEnvironment, gt: GroundTruth, obj: str, hanging_end: str, other_end: str, over: np.ndarray,
    carry_z: float, lowest_z: float,
) -> None:
    """Lift the held (lying) object to TCP height ``carry_z``, carry it over ``over`` (world xy),
    and turn the hand so that ``hanging_end`` points straight down, choosing a horizontal approach
    azimuth whose path IK can follow down to a TCP height of ``lowest_z``."""
    T = env.target_pose
    T[2, 3] = carry_z
    scripted.move_to(env, T, speed=0.15)
    T[:2, 3] = np.asarray(over, dtype=float)[:2]
    scripted.move_to(env, T, speed=0.2, settle=0.2)
    axis_down = gt.part_position(obj, hanging_end) - gt.part_position(obj, other_end)
    R_vertical = _rotation_between(axis_down, np.array([0.0, 0.0, -1.0])) @ T[:3, :3]
    z_now = R_vertical[:, 2]
    phi_now = float(np.degrees(np.arctan2(z_now[1], z_now[0])))
    for phi in APPROACH_AZIMUTHS_DEG:
        R = rot_z(np.radians(phi - phi_now)) @ R_vertical
        low = pose(R, np.array([T[0, 3], T[1, 3], lowest_z]))
        if path_reachable(env, [pose(R, T[:3, 3]), low]):
            break
    else:
        where = np.round(T[:3, 3], 3).tolist()
        raise IKError(f"{obj}: no horizontal approach reaches {where} down to z={lowest_z:.3f}")
    scripted.move_to(env, pose(R, T[:3, 3]), turn_speed=0.8, settle=0.4)


def lower_into(
    env: SimEnvironment, gt: GroundTruth, obj: str, hanging_end: str, target: np.ndarray,
    release_above: float = 0.012, retreat: float = 0.08,
) -> None:
    """Lower the hanging object so its ``hanging_end`` comes to ``release_above`` over ``target``
    (container floor centre, world), re-aiming from its actual pose; open and back off."""
    target = np.asarray(target, dtype=float)

    def tcp_for(end_goal: np.ndarray) -> np.ndarray:
        offset = gt.part_position(obj, hanging_end) - env.state.tcp_pose()[:3, 3]
        T = env.target_pose
        T[:3, 3] = end_goal - offset
        return T

    end_z = float(gt.part_position(obj, hanging_end)[2])
    scripted.move_to(env, tcp_for(np.array([target[0], target[1], end_z])), speed=0.05, settle=0.2)
    scripted.move_to(env, tcp_for(target + [0.0, 0.0, release_above]), speed=0.06, settle=0.3)
    scripted.set_gripper(env, scripted.OPEN, 0.5)
    back = env.target_pose
    back[:3, 3] -= back[:3, 2] * retreat  # straight out along the (horizontal) approach axis
    scripted.move_to(env, back, speed=0.1)
    scripted.move_by(env, (0.0, 0.0, 0.08), speed=0.15)
