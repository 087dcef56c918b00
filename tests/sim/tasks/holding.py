"""Test helper: put the gripper around a long object standing upright, as if it still held it."""

from __future__ import annotations

import numpy as np

from omnimanip_cli.geometry.transforms import pose, rot_y, rot_z
from omnimanip_cli.robot.errors import IKError
from omnimanip_cli.sim.environment import SimEnvironment


def hold_upright_stick(env: SimEnvironment, grasp: np.ndarray, radius: float) -> None:
    """Fingers closed across a vertical stick of ``radius`` at ``grasp``, the approach horizontal."""
    for phi in (np.pi / 2, -np.pi / 2, np.pi / 4, -np.pi / 4):
        T = pose(rot_z(phi) @ rot_y(np.pi / 2), grasp)  # TCP x down the stick
        try:
            q = env.ik.solve(T, env.state.arm_q()).q
            break
        except IKError:
            continue
    else:
        raise AssertionError(f"no horizontal grasp of the stick at {grasp} is reachable")
    env.set_arm_configuration(q, gripper=(radius - 0.001) / 0.04)
    env.command(T, 0.0)
    env.step(0.3)
