import mujoco
import numpy as np

from omnimanip_cli.robot import panda as robot
from omnimanip_cli.sim.controller import MAX_JOINT_SPEED, JointTracker


def test_reference_moves_in_a_synchronised_line_at_bounded_speed() -> None:
    xml = robot.robot_only_xml(with_gripper=True).replace(
        "</mujoco>", f"<actuator>{robot.robot_actuators_xml()}</actuator></mujoco>")
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    tracker = JointTracker(model, robot.HOME_Q)
    goal = robot.HOME_Q + np.array([0.5, -0.2, 0.1, 0.3, 0.0, -0.4, 1.0])
    tracker.set_goal(goal, 0.5)
    dt = 0.004
    tracker.update(data, dt)
    step = tracker.q_ref - robot.HOME_Q
    assert np.all(np.abs(step) <= MAX_JOINT_SPEED * dt + 1e-12)
    np.testing.assert_allclose(step / np.linalg.norm(step), (goal - robot.HOME_Q) / np.linalg.norm(goal - robot.HOME_Q))
    np.testing.assert_allclose(data.ctrl[tracker.vel_act], step / dt)
    assert data.ctrl[tracker.grip_act] == 0.5 * robot.FINGER_TRAVEL
    for _ in range(2000):
        tracker.update(data, dt)
    assert tracker.settled
    np.testing.assert_allclose(data.ctrl[tracker.pos_act], goal)
