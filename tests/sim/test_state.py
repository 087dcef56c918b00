import numpy as np
import pytest

from omnimanip_cli.geometry.transforms import pose
from omnimanip_cli.sim.environment import SimEnvironment
from omnimanip_cli.sim.errors import SimError


@pytest.fixture(scope="module")
def env() -> SimEnvironment:
    env = SimEnvironment("pick_cup_on_dish", image_size=(64, 64), cameras=())
    env.build(0)
    return env


def test_poses_parts_and_contacts(env: SimEnvironment) -> None:
    s = env.state
    T = s.object_pose("cup")
    rim = s.part_position("cup", "rim")
    np.testing.assert_allclose(rim - T[:3, 3], T[:3, :3] @ [0, 0, env.scene.params["cup"]["height"]], atol=1e-9)
    assert s.objects_touching("cup", "dish")
    assert not s.is_grasped("cup") and s.is_released("cup")
    assert s.gripper_opening() > 0.95
    with pytest.raises(SimError, match="no body named 'teapot'"):
        s.object_pose("teapot")


def test_teleport_changes_pose(env: SimEnvironment) -> None:
    s = env.state
    target = pose(np.eye(3), (0.5, 0.3, 0.3))
    s.set_object_pose("cup", target)
    s.forward()
    np.testing.assert_allclose(s.object_pose("cup")[:3, 3], [0.5, 0.3, 0.3])
