import numpy as np
import pytest

from omnimanip_cli.environment.protocol import EnvironmentError_
from omnimanip_cli.geometry.transforms import rotation_angle
from omnimanip_cli.robot import panda as robot
from omnimanip_cli.robot.errors import IKError
from omnimanip_cli.robot.ik import TcpIK
from omnimanip_cli.sim import scripted


def test_reachable_targets_are_solved_within_limits() -> None:
    ik = TcpIK()
    lo, hi = np.array(robot.JOINT_LIMITS).T
    q = robot.HOME_Q.copy()
    for x, y, z, yaw in [(0.4, 0.2, 0.1, 0.3), (0.65, -0.25, 0.05, -1.0), (0.5, 0.0, 0.3, 2.0)]:
        target = scripted.down_pose((x, y, z), yaw)
        result = ik.solve(target, q)
        assert np.all(result.q >= lo - 1e-6) and np.all(result.q <= hi + 1e-6)
        T = ik.forward(result.q)
        assert np.linalg.norm(T[:3, 3] - target[:3, 3]) < 1e-3
        assert rotation_angle(T[:3, :3], target[:3, :3]) < np.radians(1.0)
        q = result.q


def test_unreachable_target_raises_with_residuals() -> None:
    ik = TcpIK()
    with pytest.raises(IKError) as info:
        ik.solve(scripted.down_pose((1.4, 0.0, 0.1)), robot.HOME_Q)
    assert isinstance(info.value, EnvironmentError_)
    message = str(info.value)
    assert "position residual" in message and "orientation residual" in message
