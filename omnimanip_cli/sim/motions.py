"""Oracle motions with a held object, built on :mod:`scripted`: grasp a lying object, move a held
part or the whole held object to a goal, follow a path of object poses, hang a long object
vertically and lower it into a container.

Everything is closed loop on the grasp as it is: the in-hand offset is re-read from the state
(through ``gt``, whose poses are live) every time a target is computed, so slip in the hand does
not accumulate. Poses are 4x4 world matrices; TCP conventions as in :mod:`scripted`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from omnimanip_cli.geometry.transforms import pose, rot_z, rotation_between
from omnimanip_cli.robot.errors import IKError
from omnimanip_cli.sim import scripted

if TYPE_CHECKING:
    from omnimanip_cli.sim.environment import SimEnvironment
    from omnimanip_cli.sim.ground_truth import GroundTruth

# Horizontal approach azimuths (world, degrees) ``hang_vertical`` tries in this order once the object
# hangs; sideways approaches reach the whole workspace at the carry heights (measured with TcpIK).
APPROACH_AZIMUTHS_DEG = (90.0, -90.0, 60.0, -60.0, 120.0, -120.0, 30.0, -30.0, 0.0, 180.0)


def grasp_lying(env: SimEnvironment, gt: GroundTruth, obj: str, grasp_part: str, towards_part: str) -> float:
    """Top-down grasp of a lying object at site ``grasp_part``, TCP x along the object towards
    ``towards_part`` (the fingers close across it), with a ramped close. Returns the yaw used.

    The TCP stays ``PAD_HALF_HEIGHT`` (+1 mm) off the table: the pads still cover the axis of a
    thin lying object (pen, stem, hammer handle)."""
    grasp = gt.part_position(obj, grasp_part).copy()
    grasp[2] = max(grasp[2], scripted.PAD_HALF_HEIGHT + 0.001)
    towards = gt.part_position(obj, towards_part) - grasp
    yaw = scripted.nearest_yaw(env, float(np.arctan2(towards[1], towards[0])))
    scripted.move_to(env, scripted.down_pose(grasp + [0.0, 0.0, 0.10], yaw), gripper=scripted.OPEN)
    scripted.move_to(env, scripted.down_pose(grasp, yaw), speed=0.1)
    scripted.close_gradually(env)
    return yaw


def tcp_for_held(env: SimEnvironment, gt: GroundTruth, obj: str, T_goal: np.ndarray) -> np.ndarray:
    """The TCP pose that puts the held object's canonical frame at ``T_goal``, from the grasp as it
    is now (the object creeps in the hand while it tilts)."""
    T_tcp_obj = np.linalg.inv(env.state.tcp_pose()) @ gt.object_pose(obj)
    return T_goal @ np.linalg.inv(T_tcp_obj)


def follow_held(
    env: SimEnvironment, gt: GroundTruth, obj: str, path: list[np.ndarray], gripper: float = scripted.CLOSED,
) -> None:
    """Carry the held object through the poses of ``path``, one waypoint every 20 ms, the in-hand
    offset re-read at every waypoint (``tcp_for_held``). The path must be finely sampled."""
    for T_obj in path:
        env.command(tcp_for_held(env, gt, obj, T_obj), gripper)
        env.step(scripted.WAYPOINT_SECONDS)


def tcp_for_part_at(env: SimEnvironment, gt: GroundTruth, obj: str, part: str, goal: np.ndarray) -> np.ndarray:
    """The commanded TCP orientation, translated so that the held object's site ``part`` comes to
    ``goal`` (offset from the actual TCP, read now)."""
    offset = gt.part_position(obj, part) - env.state.tcp_pose()[:3, 3]
    T = env.target_pose
    T[:3, 3] = np.asarray(goal, dtype=float) - offset
    return T


def move_part_to(env: SimEnvironment, gt: GroundTruth, obj: str, part: str, goal: np.ndarray, **kw: float) -> None:
    """Translate the hand (``scripted.move_by``) by the error between the held object's site ``part``
    and ``goal``, read now; call it again to correct what the move itself made the object slip."""
    scripted.move_by(env, np.asarray(goal, dtype=float) - gt.part_position(obj, part), **kw)


def hang_vertical(
    env: SimEnvironment, gt: GroundTruth, obj: str, hanging_end: str, other_end: str, over: np.ndarray,
    carry_z: float, lowest_z: float,
) -> None:
    """Lift the held (lying) object to TCP height ``carry_z``, carry it over ``over`` (world xy),
    and turn the hand so that ``hanging_end`` points straight down (the axis ``other_end`` ->
    ``hanging_end``), choosing a horizontal approach azimuth whose path IK can follow down to a TCP
    height of ``lowest_z``. Raises IKError when none does."""
    T = env.target_pose
    T[2, 3] = carry_z
    scripted.move_to(env, T, speed=0.15)
    T[:2, 3] = np.asarray(over, dtype=float)[:2]
    scripted.move_to(env, T, speed=0.2, settle=0.2)
    axis_down = gt.part_position(obj, hanging_end) - gt.part_position(obj, other_end)
    R_vertical = rotation_between(axis_down, np.array([0.0, 0.0, -1.0])) @ T[:3, :3]
    z_now = R_vertical[:, 2]
    phi_now = float(np.degrees(np.arctan2(z_now[1], z_now[0])))
    for phi in APPROACH_AZIMUTHS_DEG:
        R = rot_z(np.radians(phi - phi_now)) @ R_vertical
        low = pose(R, np.array([T[0, 3], T[1, 3], lowest_z]))
        if scripted.path_reachable(env, [pose(R, T[:3, 3]), low]):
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
    (container floor centre, world), re-aiming from its actual pose; open, back off along the
    (horizontal) approach axis and rise."""
    target = np.asarray(target, dtype=float)
    end_z = float(gt.part_position(obj, hanging_end)[2])
    scripted.move_to(env, tcp_for_part_at(env, gt, obj, hanging_end, np.array([target[0], target[1], end_z])),
                     speed=0.05, settle=0.2)
    scripted.move_to(env, tcp_for_part_at(env, gt, obj, hanging_end, target + [0.0, 0.0, release_above]),
                     speed=0.06, settle=0.3)
    scripted.set_gripper(env, scripted.OPEN, 0.5)
    back = env.target_pose
    back[:3, 3] -= back[:3, 2] * retreat
    scripted.move_to(env, back, speed=0.1)
    scripted.move_by(env, (0.0, 0.0, 0.08), speed=0.15)
