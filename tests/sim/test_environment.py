import numpy as np
import pytest

from omnimanip_cli.environment.protocol import Environment, EnvironmentError_, Observation
from omnimanip_cli.robot import panda as robot
from omnimanip_cli.sim import scripted
from omnimanip_cli.sim.environment import SimEnvironment
from omnimanip_cli.sim.errors import SimError, UnknownTaskError


@pytest.fixture(scope="module")
def env() -> SimEnvironment:
    env = SimEnvironment("pick_cup_on_dish", image_size=(96, 72))
    env.reset(0)
    return env


def test_is_an_environment_and_observes_both_cameras(env: SimEnvironment) -> None:
    assert isinstance(env, Environment)
    obs = env.observe()
    assert isinstance(obs, Observation) and obs.instruction == "pick up the cup on the dish"
    assert set(obs.cameras) == {"third_person", "wrist"}
    for frame in obs.cameras.values():
        assert frame.rgb.shape == (72, 96, 3) and frame.rgb.dtype == np.uint8
        assert frame.depth.shape == (72, 96) and frame.depth.dtype == np.float32
        assert frame.K.shape == (3, 3) and frame.T_world_cam.shape == (4, 4)
        np.testing.assert_allclose(frame.T_world_cam[:3, :3].T @ frame.T_world_cam[:3, :3], np.eye(3), atol=1e-9)


def test_command_tracks_a_pose_and_time_advances(env: SimEnvironment) -> None:
    t0 = env.time
    target = scripted.down_pose((0.5, 0.1, 0.25), 0.4)
    scripted.move_to(env, target)
    T = env.ee_pose()
    assert np.linalg.norm(T[:3, 3] - target[:3, 3]) < 0.002
    assert np.degrees(np.arccos(np.clip((np.trace(T[:3, :3].T @ target[:3, :3]) - 1) / 2, -1, 1))) < 1.0
    assert env.time > t0


def test_straight_line_moves_stay_on_the_line(env: SimEnvironment) -> None:
    start = env.target_pose[:3, 3].copy()
    end = start + np.array([0.12, -0.15, -0.05])
    worst = 0.0
    T_end = env.target_pose
    T_end[:3, 3] = end
    direction = (end - start) / np.linalg.norm(end - start)
    T0 = env.target_pose
    n = 30
    for i in range(1, n + 1):
        T = T0.copy()
        T[:3, 3] = start + (end - start) * i / n
        env.command(T, 1.0)
        env.step(0.02)
        p = env.ee_pose()[:3, 3] - start
        worst = max(worst, float(np.linalg.norm(p - direction * (p @ direction))))
    assert worst < 0.005


def test_gripper_opens_and_closes(env: SimEnvironment) -> None:
    scripted.set_gripper(env, 0.0, 0.5)
    assert env.gripper_state() < 0.05
    scripted.set_gripper(env, 1.0, 0.5)
    assert env.gripper_state() > 0.95


def test_unreachable_pose_raises_environment_error(env: SimEnvironment) -> None:
    with pytest.raises(EnvironmentError_, match="residual"):
        env.command(scripted.down_pose((1.5, 0.0, 0.2)), 1.0)


def test_needs_reset_and_known_task() -> None:
    with pytest.raises(UnknownTaskError, match="known tasks"):
        SimEnvironment("no_such_task")
    fresh = SimEnvironment("pick_cup_on_dish", image_size=(64, 64))
    with pytest.raises(SimError, match="reset"):
        fresh.ee_pose()


def test_same_seed_same_scene_and_azimuth_jitter_per_seed() -> None:
    a = SimEnvironment("recycle_battery", image_size=(64, 64), cameras=())
    b = SimEnvironment("recycle_battery", image_size=(64, 64), cameras=())
    a.build(5)
    b.build(5)
    assert a.xml == b.xml
    np.testing.assert_allclose(a.data.qpos, b.data.qpos)
    azimuths = set()
    for seed in range(4):
        a.build(seed)
        azimuths.add(round(a.camera.azimuth_deg, 6))
        assert abs(a.camera.azimuth_deg) <= 20.0
    assert len(azimuths) == 4


def test_robot_depth_shows_the_robot_alone(env: SimEnvironment) -> None:
    from omnimanip_cli.sim.environment import robot_geoms

    mine = robot_geoms(env.model)
    assert 0 < mine.sum() < env.model.ngeom
    obs = env.observe()
    for cam, frame in obs.cameras.items():
        assert frame.robot_depth is not None and frame.robot_depth.shape == frame.depth.shape
        ids = env.rig.geom_ids(env.data, cam)
        seen_robot = (ids >= 0) & mine[np.clip(ids, 0, None)]
        # where the robot is what the camera sees, its model depth is the reading
        np.testing.assert_allclose(frame.robot_depth[seen_robot], frame.depth[seen_robot], atol=1e-4)
        # a pixel showing the table or an object has no robot behind it, or the robot lies farther
        other = (ids >= 0) & ~mine[np.clip(ids, 0, None)]
        behind = frame.robot_depth[other]
        assert ((behind == 0) | (behind > frame.depth[other])).all()
    assert obs.cameras["wrist"].robot_depth.any()  # the wrist camera sees the fingers


def test_robot_depth_can_be_left_out() -> None:
    env = SimEnvironment("pick_cup_on_dish", image_size=(64, 64), robot_depth=False)
    try:
        frames = env.reset(0).cameras.values()
        assert all(f.robot_depth is None for f in frames)
    finally:
        env.close()


def test_a_joint_hint_keeps_the_arm_on_the_planners_branch() -> None:
    env = SimEnvironment("pick_cup_on_dish", image_size=(96, 72))
    env.reset(0)
    target = env.target_pose  # the home pose: the same TCP pose on another point of the redundancy
    other = env.ik.solve(target, robot.HOME_Q + np.array([0.15, 0.0, -0.15, 0.0, 0.0, 0.0, 0.0])).q
    assert np.abs(other - robot.HOME_Q).max() > 0.05
    env.command(target, 1.0)
    assert np.allclose(env.tracker.q_goal, robot.HOME_Q, atol=1e-3)  # no hint: IK goes on from the goal
    env.hint_joints(other)
    env.command(target, 1.0)
    assert np.allclose(env.tracker.q_goal, other, atol=1e-3)
    env.command(target, 1.0)  # a hint holds for one command only: from the goal, which is now there
    assert np.allclose(env.tracker.q_goal, other, atol=1e-3)
    far = robot.HOME_Q.copy()
    far[0] += 1.0  # on no branch near the arm's: ignored
    env.hint_joints(far)
    env.command(target, 1.0)
    assert np.allclose(env.tracker.q_goal, other, atol=1e-3)
    with pytest.raises(SimError):
        env.hint_joints(np.zeros(3))
    env.close()
