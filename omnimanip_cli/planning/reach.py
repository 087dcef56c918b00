"""IK reachability of TCP poses and paths with mink on the project's Panda (robot/ik.py)."""

from __future__ import annotations

import numpy as np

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


def follow(reach: Reach, T_world_tcp: np.ndarray, q_start: np.ndarray, max_step: float,
           ) -> tuple[np.ndarray | None, int]:
    """Joint angles (N, 7) for every waypoint, warm-started one from the next; (None, index) at the first
    waypoint IK cannot reach or reaches only with a joint jump larger than ``max_step``."""
    q = np.asarray(q_start, float)
    out = np.zeros((len(T_world_tcp), 7))
    for i, T in enumerate(T_world_tcp):
        q_new = reach.pose(T, q)
        if q_new is None or (i > 0 and np.abs(q_new - q).max() > max_step):
            return None, i
        out[i] = q = q_new
    return out, -1
