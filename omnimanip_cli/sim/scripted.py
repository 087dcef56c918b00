"""Scripted motions for oracle policies: straight-line TCP moves, gripper, grasp, lift, place.

Every helper drives a ``SimEnvironment`` through its public protocol (``command`` + ``step``), so
what an oracle does is what any planner could do; only the targets come from ground truth.
Poses are 4x4 world matrices of the TCP (between the finger pads). The TCP z axis is the approach
direction (out of the palm), the fingers close along the TCP y axis.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from omnimanip_cli.geometry.transforms import matrix_from_quat, pose, quat_from_matrix, rot_z, slerp
from omnimanip_cli.robot.errors import IKError
from omnimanip_cli.robot.panda import PAD_HALF_SIZE

if TYPE_CHECKING:
    from omnimanip_cli.sim.environment import SimEnvironment

WAYPOINT_SECONDS = 0.02
DEFAULT_SPEED = 0.25  # m/s along straight lines
DEFAULT_TURN_SPEED = 1.5  # rad/s of TCP rotation
OPEN, CLOSED = 1.0, 0.0
# The finger pads reach this far past the TCP along the approach axis (22 mm tall pads centred on it):
# the TCP height above a surface at which fingertips touch it.
PAD_HALF_HEIGHT = PAD_HALF_SIZE[2]


def down_pose(position: np.ndarray | tuple[float, float, float], yaw: float = 0.0) -> np.ndarray:
    """TCP pose pointing straight down at ``position``; fingers close along (sin yaw, -cos yaw, 0),
    i.e. across the horizontal direction (cos yaw, sin yaw) that the TCP x axis points along."""
    R = rot_z(yaw) @ np.diag([1.0, -1.0, -1.0])
    return pose(R, position)


def nearest_yaw(env: SimEnvironment, yaw: float, period: float = np.pi) -> float:
    """``yaw + k * period`` closest to the current TCP yaw (saves wrist rotation for symmetric grasps)."""
    T = env.target_pose
    current = float(np.arctan2(T[1, 0], T[0, 0]))
    k = np.round((current - yaw) / period)
    return float(yaw + k * period)


def move_to(
    env: SimEnvironment,
    T_target: np.ndarray,
    speed: float = DEFAULT_SPEED,
    turn_speed: float = DEFAULT_TURN_SPEED,
    settle: float = 0.15,
    gripper: float | None = None,
) -> None:
    """Move the TCP from the last commanded pose to ``T_target`` along a straight line (position
    linear, orientation slerp), one IK waypoint every 20 ms; then let the arm settle.
    Raises IKError when a waypoint is unreachable."""
    grip = env.gripper_command if gripper is None else gripper
    T0 = env.target_pose
    q0, q1 = quat_from_matrix(T0[:3, :3]), quat_from_matrix(T_target[:3, :3])
    distance = float(np.linalg.norm(T_target[:3, 3] - T0[:3, 3]))
    angle = 2.0 * float(np.arccos(min(1.0, abs(float(np.dot(q0, q1))))))
    duration = max(distance / speed, angle / turn_speed, WAYPOINT_SECONDS)
    n = max(1, int(np.ceil(duration / WAYPOINT_SECONDS)))
    for i in range(1, n + 1):
        s = i / n
        s = 3 * s**2 - 2 * s**3  # smooth start and stop
        T = pose(matrix_from_quat(slerp(q0, q1, s)), T0[:3, 3] + s * (T_target[:3, 3] - T0[:3, 3]))
        env.command(T, grip)
        env.step(WAYPOINT_SECONDS)
    if settle > 0:
        env.step(settle)


def move_by(env: SimEnvironment, offset: np.ndarray | tuple[float, float, float], **kw: float) -> None:
    """Translate the TCP by ``offset`` (world), keeping its orientation."""
    T = env.target_pose
    T[:3, 3] += np.asarray(offset, dtype=float)
    move_to(env, T, **kw)


def set_gripper(env: SimEnvironment, opening: float, seconds: float = 0.5) -> None:
    """Open (1) or close (0) the gripper at the current target and wait ``seconds``."""
    env.command(env.target_pose, opening)
    env.step(seconds)


def close_gradually(env: SimEnvironment, seconds: float = 0.4, hold: float = 0.4) -> None:
    """Close the gripper with a set-point ramped from its current command to closed over ``seconds``,
    then wait ``hold``. A step command slams the fingers shut at metres per second, fast enough for
    an 8 mm pad to tunnel through a 1.2 cm pen in one physics step."""
    start = env.gripper_command
    n = max(1, int(round(seconds / WAYPOINT_SECONDS)))
    for i in range(1, n + 1):
        env.command(env.target_pose, start * (1.0 - i / n))
        env.step(WAYPOINT_SECONDS)
    env.step(hold)


def path_reachable(env: SimEnvironment, poses: list[np.ndarray], steps: int = 8) -> bool:
    """Whether IK follows straight-line TCP segments through ``poses`` from the last commanded pose
    (``steps`` samples a segment, position linear, orientation slerp), warm-started from the arm's
    current joints like ``move_to`` is. Moves nothing: plan with it, then ``move_to``."""
    q = env.state.arm_q()
    previous = env.target_pose
    for T in poses:
        q0, q1 = quat_from_matrix(previous[:3, :3]), quat_from_matrix(T[:3, :3])
        for s in np.linspace(1.0 / steps, 1.0, steps):
            R = matrix_from_quat(slerp(q0, q1, s))
            try:
                q = env.ik.solve(pose(R, previous[:3, 3] + s * (T[:3, 3] - previous[:3, 3])), q).q
            except IKError:
                return False
        previous = T
    return True


def wait(env: SimEnvironment, seconds: float) -> None:
    env.step(seconds)


def grasp_top_down(
    env: SimEnvironment,
    position: np.ndarray,
    yaw: float,
    *,
    approach_height: float = 0.12,
    symmetric: bool = True,
    close_seconds: float = 0.6,
    speed: float = DEFAULT_SPEED,
) -> float:
    """Open, hover ``approach_height`` above ``position``, descend vertically, close.

    ``yaw`` is the TCP x direction; the fingers close across it. With ``symmetric`` the grasp yaw
    may flip by 180 degrees to spare the wrist. Returns the yaw used.
    """
    yaw = nearest_yaw(env, yaw, np.pi if symmetric else 2 * np.pi)
    position = np.asarray(position, dtype=float)
    above = down_pose(position + [0.0, 0.0, approach_height], yaw)
    move_to(env, above, speed=speed, gripper=OPEN)
    move_to(env, down_pose(position, yaw), speed=min(speed, 0.12))
    set_gripper(env, CLOSED, close_seconds)
    return yaw


def lift(env: SimEnvironment, height: float, speed: float = 0.15) -> None:
    """Raise the TCP by ``height`` metres, gripper as it is."""
    move_by(env, (0.0, 0.0, height), speed=speed)


def place_top_down(
    env: SimEnvironment,
    position: np.ndarray,
    *,
    approach_height: float = 0.10,
    release: bool = True,
    retreat: float = 0.10,
    speed: float = DEFAULT_SPEED,
) -> None:
    """Carry the held object above ``position`` (TCP position), lower to it, release, retreat up."""
    T = env.target_pose
    position = np.asarray(position, dtype=float)
    above = T.copy()
    above[:3, 3] = position + [0.0, 0.0, approach_height]
    move_to(env, above, speed=speed)
    target = T.copy()
    target[:3, 3] = position
    move_to(env, target, speed=min(speed, 0.12))
    if release:
        set_gripper(env, OPEN, 0.4)
        move_by(env, (0.0, 0.0, retreat))
