"""Joint-space tracking: move the joint reference towards the IK goal, write the actuators.

The reference moves in a straight joint-space line at a bounded speed (synchronised over joints),
so a far target never produces a jump in the position setpoint; the velocity actuators get the
reference velocity as feed-forward. Gravity compensation is in the model (``gravcomp``).
"""

from __future__ import annotations

import mujoco
import numpy as np

from omnimanip_cli.robot import panda as robot

MAX_JOINT_SPEED = np.array([1.2, 1.2, 1.2, 1.2, 1.8, 1.8, 1.8])  # rad/s, below the Panda's limits


class JointTracker:
    """Holds the joint reference of the arm and the gripper setpoint, writes ``data.ctrl``."""

    def __init__(self, model: mujoco.MjModel, q_initial: np.ndarray) -> None:
        def ids(names: tuple[str, ...]) -> np.ndarray:
            return np.array([mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, n) for n in names])

        self.pos_act = ids(robot.POS_ACTUATORS)
        self.vel_act = ids(robot.VEL_ACTUATORS)
        self.grip_act = int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, robot.GRIPPER_ACTUATOR))
        self.q_ref = np.asarray(q_initial, dtype=float).copy()
        self.q_goal = self.q_ref.copy()
        self.gripper_opening = 1.0

    def set_goal(self, q_goal: np.ndarray, gripper_opening: float) -> None:
        self.q_goal = np.asarray(q_goal, dtype=float).copy()
        self.gripper_opening = float(np.clip(gripper_opening, 0.0, 1.0))

    @property
    def settled(self) -> bool:
        return bool(np.allclose(self.q_ref, self.q_goal, atol=1e-9))

    def update(self, data: mujoco.MjData, dt: float) -> None:
        """Advance the reference by ``dt`` seconds and write the controls for the next steps."""
        delta = self.q_goal - self.q_ref
        # the slowest joint sets the pace, so the joints arrive together (a straight joint-space line)
        ratio = float(np.max(np.abs(delta) / (MAX_JOINT_SPEED * dt)))
        step = delta / max(1.0, ratio)
        self.q_ref = self.q_ref + step
        data.ctrl[self.pos_act] = self.q_ref
        data.ctrl[self.vel_act] = step / dt
        data.ctrl[self.grip_act] = self.gripper_opening * robot.FINGER_TRAVEL
