"""IK reachability of TCP poses and paths with mink on the project's Panda (robot/ik.py)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from omnimanip_cli.artifacts.trajectory import Trajectory
from omnimanip_cli.geometry.transforms import matrix_from_quat, pose, quat_from_matrix, slerp
from omnimanip_cli.robot.errors import IKError
from omnimanip_cli.robot.ik import TcpIK


class Reach:
    """IK warm-started along a plan: ``pose`` and ``path`` return joint angles or None when unreachable."""

    def __init__(self, ik: TcpIK | None = None, max_joint_step: float = 0.5) -> None:
        self.ik = ik or TcpIK()
        self.max_joint_step = max_joint_step

    def pose(self, T: np.ndarray, q_start: np.ndarray) -> np.ndarray | None:
        try:
            return self.ik.solve(np.asarray(T, float), q_start).q
        except IKError:
            return None

    def path(self, poses: list[np.ndarray], q_start: np.ndarray, T_from: np.ndarray | None = None,
             steps: int = 4) -> np.ndarray | None:
        """Joint angles at the end of straight segments through ``poses`` (from ``T_from`` when given),
        ``steps`` IK samples a segment; None when a sample is unreachable or the joints jump (a branch flip)
        between samples (without ``T_from`` the first pose is solved alone, jumps unchecked)."""
        q = np.asarray(q_start, float)
        prev = T_from
        for T in poses:
            if prev is None:
                targets = [T]
            else:
                q0, q1 = quat_from_matrix(prev[:3, :3]), quat_from_matrix(T[:3, :3])
                targets = [pose(matrix_from_quat(slerp(q0, q1, s)), prev[:3, 3] + s * (T[:3, 3] - prev[:3, 3]))
                           for s in np.linspace(1.0 / steps, 1.0, steps)]
            for target in targets:
                q_new = self.pose(target, q)
                if q_new is None or (prev is not None and np.abs(q_new - q).max() > self.max_joint_step):
                    return None
                q = q_new
            prev = T
        return q


def follow(reach: Reach, traj: Trajectory, q_start: np.ndarray, max_speed: float, max_jump: float,
           ) -> tuple[Trajectory | None, int]:
    """The trajectory with joint angles for every waypoint (IK warm-started one from the next), slowed where
    a joint would move faster than ``max_speed`` (rad/s): interpolated waypoints are inserted there (position
    linear, orientation slerp, gripper linear), the times re-spaced by the same dt; and -1. At the first
    waypoint IK cannot reach, or where a joint still jumps more than ``max_jump`` (rad) between inserted
    waypoints (an IK branch flip): the part followed so far (None when nothing was) and that index."""
    dt = float(traj.times[1] - traj.times[0]) if len(traj) > 1 else 0.02
    limit = max_speed * dt
    q = np.asarray(q_start, float)
    Ts, qs, grip, stage, phase = [], [], [], [], []
    prev_T, prev_g = None, None
    for i in range(len(traj)):
        T, g = traj.T_world_tcp[i], float(traj.gripper[i])
        q_new = reach.pose(T, q)
        if q_new is None:
            return _timed(Ts, qs, grip, stage, phase, dt), i
        step = float(np.abs(q_new - q).max()) if i > 0 else 0.0
        if i > 0 and step > limit:
            n = int(np.ceil(step / limit))
            q0, q1 = quat_from_matrix(prev_T[:3, :3]), quat_from_matrix(T[:3, :3])
            for s in np.arange(1, n + 1) / n:
                Ti = T if s == 1.0 else pose(matrix_from_quat(slerp(q0, q1, s)), prev_T[:3, 3] + s * (T[:3, 3] -
                                                                                                 prev_T[:3, 3]))
                qi = reach.pose(Ti, q)
                if qi is None or np.abs(qi - q).max() > max_jump:
                    return _timed(Ts, qs, grip, stage, phase, dt), i
                Ts.append(Ti)
                qs.append(qi)
                grip.append(prev_g + s * (g - prev_g))
                stage.append(traj.stage[i])
                phase.append(traj.phase[i])
                q = qi
        else:
            Ts.append(T)
            qs.append(q_new)
            grip.append(g)
            stage.append(traj.stage[i])
            phase.append(traj.phase[i])
            q = q_new
        prev_T, prev_g = T, g
    return _timed(Ts, qs, grip, stage, phase, dt), -1


# a fallback IK stops at this share of the tolerances: a stronger posture pull slows the last tenth of a mm
# (94 iterations a waypoint at 0.1, 2 at 0.3), and its pull acts a little every waypoint anyway
FALLBACK_CONVERGED = 0.3


def follow_with_fallbacks(reach: Reach, traj: Trajectory, q_start: np.ndarray, max_speed: float, max_jump: float,
                          posture_costs: Sequence[float]) -> tuple[Trajectory | None, int]:
    """:func:`follow` with ``reach``; where it cannot follow it all, again from the start with an IK of each
    posture cost in turn (a stronger pull to the home posture keeps the redundant joints from drifting into a
    limit on the way). The first that follows it all wins, else the first attempt's result. The joint angles
    in the result are what the executor hands the robot as IK hints."""
    first = follow(reach, traj, q_start, max_speed, max_jump)
    if first[1] < 0:
        return first
    for cost in posture_costs:
        ik = TcpIK(posture_cost=cost, converged=FALLBACK_CONVERGED)
        timed, bad = follow(Reach(ik), traj, q_start, max_speed, max_jump)
        if bad < 0:
            return timed, bad
    return first


def _timed(Ts: list[np.ndarray], qs: list[np.ndarray], grip: list[float], stage: list[int], phase: list[int],
           dt: float) -> Trajectory | None:
    n = len(Ts)
    if n == 0:
        return None
    return Trajectory(times=np.arange(n) * dt, T_world_tcp=np.stack(Ts), gripper=np.asarray(grip),
                      stage=np.asarray(stage, np.int64), phase=np.asarray(phase, np.int64), q=np.stack(qs))
