from types import SimpleNamespace

import numpy as np
import pytest

from omnimanip_cli.geometry.transforms import pose, rot_x, rot_y, rotation_between, slerp
from omnimanip_cli.robot.errors import IKError
from omnimanip_cli.sim import motions, scripted


def test_down_pose_axes() -> None:
    T = scripted.down_pose((0.5, 0.1, 0.2), yaw=np.pi / 2)
    np.testing.assert_allclose(T[:3, 2], [0, 0, -1], atol=1e-12)  # approach straight down
    np.testing.assert_allclose(T[:3, 0], [0, 1, 0], atol=1e-12)  # TCP x along the yaw
    np.testing.assert_allclose(T[:3, 1], [1, 0, 0], atol=1e-12)  # fingers close across it
    np.testing.assert_allclose(np.linalg.det(T[:3, :3]), 1.0)
    np.testing.assert_allclose(T[:3, 3], [0.5, 0.1, 0.2])


def test_slerp_endpoints() -> None:
    q0 = np.array([1.0, 0, 0, 0])
    q1 = np.array([np.cos(0.5), 0, 0, np.sin(0.5)])
    np.testing.assert_allclose(slerp(q0, q1, 0.0), q0, atol=1e-12)
    np.testing.assert_allclose(slerp(q0, q1, 1.0), q1, atol=1e-12)
    mid = slerp(q0, q1, 0.5)
    np.testing.assert_allclose(mid, [np.cos(0.25), 0, 0, np.sin(0.25)], atol=1e-12)


class _FakeIK:
    """Reaches every pose with x below ``limit``."""

    def __init__(self, limit: float) -> None:
        self.limit, self.calls = limit, []

    def solve(self, T: np.ndarray, q: np.ndarray) -> SimpleNamespace:
        self.calls.append(T[:3, 3].copy())
        if T[0, 3] > self.limit:
            raise IKError("out of reach")
        return SimpleNamespace(q=q)


class _FakeEnv:
    """The parts of SimEnvironment the helpers use: command, step, target_pose, gripper, state, ik."""

    def __init__(self, ik_limit: float = 1.0) -> None:
        self._target, self.gripper_command = scripted.down_pose((0.5, 0.0, 0.2)), scripted.OPEN
        self.commands, self.stepped = [], 0.0
        self.ik = _FakeIK(ik_limit)
        self.state = SimpleNamespace(arm_q=lambda: np.zeros(7), tcp_pose=lambda: self._target.copy())

    @property
    def target_pose(self) -> np.ndarray:
        return self._target.copy()

    def command(self, T: np.ndarray, gripper: float) -> None:
        self._target, self.gripper_command = T.copy(), gripper
        self.commands.append(gripper)

    def step(self, seconds: float) -> None:
        self.stepped += seconds


def test_close_gradually_ramps_the_set_point() -> None:
    env = _FakeEnv()
    scripted.close_gradually(env, seconds=0.2, hold=0.3)
    np.testing.assert_allclose(env.commands, np.linspace(0.9, 0.0, 10))
    assert env.stepped == pytest.approx(0.5)


def test_path_reachable_checks_every_segment_without_moving() -> None:
    env = _FakeEnv(ik_limit=0.62)
    near, far = scripted.down_pose((0.6, 0.0, 0.2)), scripted.down_pose((0.7, 0.0, 0.2))
    assert scripted.path_reachable(env, [near, scripted.down_pose((0.5, 0.1, 0.1))], steps=4)
    assert len(env.ik.calls) == 8
    np.testing.assert_allclose(env.ik.calls[3], [0.6, 0.0, 0.2])  # segment ends are sampled
    assert not scripted.path_reachable(env, [near, far])
    assert env.commands == [] and env.stepped == 0.0


def test_rotation_between_is_a_rotation() -> None:
    for a, b in (([1, 0, 0], [0, 0, -1]), ([0.3, 0.2, 0.9], [0.3, 0.2, 0.9]), ([0, 0, 1], [0, 0, -1])):
        R = rotation_between(np.array(a, dtype=float), np.array(b, dtype=float))
        np.testing.assert_allclose(R @ (np.array(a) / np.linalg.norm(a)), np.array(b) / np.linalg.norm(b), atol=1e-12)
        np.testing.assert_allclose(np.linalg.det(R), 1.0)


def test_held_object_motions_use_the_grasp_as_it_is() -> None:
    env = _FakeEnv()
    T_obj = pose(rot_y(0.3), (0.52, 0.01, 0.15))  # the object as it sits in the hand now
    part = np.array([0.55, 0.0, 0.1])
    gt = SimpleNamespace(object_pose=lambda name: T_obj.copy(), part_position=lambda name, p: part.copy())
    goal = pose(rot_x(0.5), (0.4, -0.1, 0.3))
    T_tcp = motions.tcp_for_held(env, gt, "pot", goal)
    # the rigid in-hand offset carried to the goal puts the object exactly there
    np.testing.assert_allclose(T_tcp @ np.linalg.inv(env.state.tcp_pose()) @ T_obj, goal, atol=1e-12)
    motions.follow_held(env, gt, "pot", [goal, goal])
    assert env.commands == [scripted.CLOSED, scripted.CLOSED]
    T = motions.tcp_for_part_at(env, gt, "pot", "spout", np.array([0.6, 0.0, 0.1]))
    np.testing.assert_allclose(T[:3, 3] - env.state.tcp_pose()[:3, 3], [0.05, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(T[:3, :3], env.target_pose[:3, :3])
