import numpy as np
import pytest

from omnimanip_cli.geometry.camera import intrinsics
from omnimanip_cli.robot import panda as robot
from omnimanip_cli.sim.cameras import WRIST, camera_extrinsics
from omnimanip_cli.sim.environment import SimEnvironment
from omnimanip_cli.sim.errors import SimConfigError, SimError
from omnimanip_cli.sim.look import camera_looking_at, wrist_view


@pytest.fixture(scope="module")
def env() -> SimEnvironment:
    e = SimEnvironment("pick_cup_on_dish", image_size=(96, 72))
    e.build(3)
    yield e
    e.close()


def test_camera_looking_at_is_a_rotation_that_sees_the_target_from_above_the_robot_side() -> None:
    target = np.array([0.55, 0.05, 0.08])
    T = camera_looking_at(target, 60.0, 0.6)
    R = T[:3, :3]
    assert np.allclose(R.T @ R, np.eye(3), atol=1e-9) and np.isclose(np.linalg.det(R), 1.0)
    to_target = (target - T[:3, 3]) / np.linalg.norm(target - T[:3, 3])
    assert np.allclose(R[:, 2], to_target, atol=1e-9)  # optical axis through the target
    assert T[0, 3] < target[0] and np.isclose(T[2, 3] - target[2], 0.6 * np.sin(np.radians(60)))
    assert R[2, 1] < 0  # image y (down) points down in the world: the image is upright


def test_wrist_view_puts_the_wrist_camera_where_it_says(env: SimEnvironment) -> None:
    view = wrist_view(env)
    env.place_arm(view.q)
    T = camera_extrinsics(env.model, env.data, WRIST)
    assert np.linalg.norm(T[:3, 3] - view.T_world_cam[:3, 3]) < 2e-3
    assert np.degrees(np.arccos(np.clip(T[:3, 2] @ view.T_world_cam[:3, 2], -1, 1))) < 1.0
    # the workspace centre lands near the image centre
    centre = np.asarray(env.scene.workspace_center, float)
    p = np.linalg.inv(T) @ np.append(centre, 1.0)
    K = intrinsics(96, 72, float(env.model.cam_fovy[env.model.camera(WRIST).id]))
    u, v = (K @ (p[:3] / p[2]))[:2]
    assert abs(u - 47.5) < 3 and abs(v - 35.5) < 3
    assert np.allclose(env.target_pose, env.ee_pose(), atol=1e-6)  # held there, not sprung back home


def test_wrist_view_names_what_it_tried_when_nothing_is_reachable(env: SimEnvironment) -> None:
    with pytest.raises(SimError, match="no wrist-camera look at .* is reachable: 65 deg at 0.6 m"):
        wrist_view(env, target=np.array([3.0, 0.0, 0.0]))


def test_place_arm_refuses_a_wrong_shape(env: SimEnvironment) -> None:
    with pytest.raises(SimConfigError, match="expected 7 finite joint angles"):
        env.place_arm(np.zeros(6))
    with pytest.raises(SimConfigError):
        env.place_arm(np.full(7, np.nan))
    env.place_arm(robot.HOME_Q)
