"""Inverse kinematics of the TCP with mink (daqp), on a robot-only model, within joint limits.

A FrameTask on the TCP site, a weak PostureTask towards the home posture (keeps the elbow up and
picks one branch of the redundancy), a ConfigurationLimit; warm-started from the last solution.
"""

from __future__ import annotations

from dataclasses import dataclass

import mink
import mujoco
import numpy as np

from omnimanip_cli.geometry.transforms import rotation_angle
from omnimanip_cli.robot import panda as robot
from omnimanip_cli.robot.errors import IKError

POSITION_TOLERANCE = 1e-3  # m
ORIENTATION_TOLERANCE = np.radians(1.0)
STALL_STEP = 1e-6  # rad: an iteration moving no joint further has converged, within tolerance or not


@dataclass(frozen=True)
class IKResult:
    q: np.ndarray  # (7,) arm joints
    position_error: float  # m
    orientation_error: float  # rad
    iterations: int


class TcpIK:
    """Solves arm joint angles for a TCP pose; one instance per environment (it keeps a warm start)."""

    def __init__(self, posture_cost: float = 1e-4, damping: float = 1e-3, converged: float = 0.1) -> None:
        self.converged = converged  # share of the tolerances at which an iteration stops
        self.model = mujoco.MjModel.from_xml_string(robot.robot_only_xml(with_gripper=False))
        self.configuration = mink.Configuration(self.model)
        self.frame_task = mink.FrameTask(robot.TCP_SITE, "site", position_cost=1.0, orientation_cost=1.0)
        self.posture_task = mink.PostureTask(self.model, cost=posture_cost)
        self.posture_task.set_target(robot.HOME_Q.copy())
        self.limits = [mink.ConfigurationLimit(self.model)]
        self.damping = damping
        self._site = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_SITE, robot.TCP_SITE)
        self.configuration.update(robot.HOME_Q.copy())

    def forward(self, q: np.ndarray) -> np.ndarray:
        """TCP pose (4x4) of arm configuration ``q``."""
        self.configuration.update(np.asarray(q, dtype=float))
        return self._tcp()

    def _tcp(self) -> np.ndarray:
        T = np.eye(4)
        T[:3, :3] = self.configuration.data.site_xmat[self._site].reshape(3, 3)
        T[:3, 3] = self.configuration.data.site_xpos[self._site]
        return T

    def solve(self, T_target: np.ndarray, q_start: np.ndarray, max_iterations: int = 200) -> IKResult:
        """Joint angles putting the TCP at ``T_target``; raises IKError if it cannot get within tolerance."""
        q0 = np.clip(np.asarray(q_start, dtype=float), self.model.jnt_range[:, 0], self.model.jnt_range[:, 1])
        self.configuration.update(q0)
        self.frame_task.set_target(mink.SE3.from_matrix(np.asarray(T_target, dtype=float)))
        tasks = [self.frame_task, self.posture_task]
        iteration = 0

        def errors() -> tuple[float, float]:
            T = self._tcp()
            return float(np.linalg.norm(T[:3, 3] - T_target[:3, 3])), rotation_angle(T[:3, :3], T_target[:3, :3])

        pos_err, rot_err = errors()
        while iteration < max_iterations and not (pos_err < POSITION_TOLERANCE * self.converged
                                                  and rot_err < ORIENTATION_TOLERANCE * self.converged):
            iteration += 1
            velocity = mink.solve_ik(self.configuration, tasks, 1.0, "daqp", damping=self.damping, limits=self.limits)
            self.configuration.integrate_inplace(velocity, 1.0)
            pos_err, rot_err = errors()
            if np.abs(velocity).max() < STALL_STEP:  # settled where the posture pull balances the frame task
                break
        if pos_err > POSITION_TOLERANCE or rot_err > ORIENTATION_TOLERANCE:
            p = np.round(T_target[:3, 3], 4).tolist()
            raise IKError(
                f"IK failed: TCP target at {p} is unreachable within joint limits; "
                f"position residual {pos_err * 1000:.1f} mm (tolerance {POSITION_TOLERANCE * 1000:.1f} mm), "
                f"orientation residual {np.degrees(rot_err):.2f} deg "
                f"(tolerance {np.degrees(ORIENTATION_TOLERANCE):.1f} deg) after {iteration} iterations"
            )
        return IKResult(self.configuration.q.copy(), pos_err, rot_err, iteration)
