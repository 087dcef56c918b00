import numpy as np
import pytest

from omnimanip_cli.sim.environment import SimEnvironment
from omnimanip_cli.sim.tasks import get_task
from omnimanip_cli.sim.tasks.close_laptop import HINGE_JOINT

TASK = "close_laptop"


@pytest.fixture()
def env() -> SimEnvironment:
    env = SimEnvironment(TASK, image_size=(96, 72))
    env.build(seed=1)
    return env


def _set_lid(env: SimEnvironment, degrees: float) -> None:
    env.state.set_joint_value(HINGE_JOINT, np.radians(degrees))
    env.state.forward()
    env.step(0.2)


def test_registered_with_instruction_and_stages() -> None:
    task = get_task(TASK)
    assert task.instruction == "close the lid of the laptop"
    assert task.expected_stages == (("push", None, "laptop"),)


def test_lid_starts_open_90_to_120_degrees_and_stays(env: SimEnvironment) -> None:
    start = env.diagnostics()["lid_angle_deg"]
    assert 90.0 <= start <= 120.5
    env.step(1.0)  # the stiff hinge holds the lid against its weight
    assert abs(env.diagnostics()["lid_angle_deg"] - start) < 0.5
    assert not env.success()


def test_lid_nearly_closed_passes(env: SimEnvironment) -> None:
    _set_lid(env, 5.0)
    assert env.success(), env.diagnostics()


def test_lid_tilted_20_degrees_fails(env: SimEnvironment) -> None:
    _set_lid(env, 20.0)
    assert not env.success(), env.diagnostics()


def test_laptop_names_its_parts_and_faces_its_hinge_to_the_robot(env: SimEnvironment) -> None:
    gt = env.ground_truth()
    assert {"hinge", "keyboard", "lid/edge", "lid/cover", "lid/screen"} <= set(gt.part_names("laptop"))
    T = gt.object_pose("laptop")
    towards_robot = -T[:2, 3] / np.linalg.norm(T[:2, 3])
    assert float(T[:2, 0] @ towards_robot) > np.cos(np.radians(25.0))


def test_scene_is_seeded(env: SimEnvironment) -> None:
    again = get_task(TASK).build(np.random.default_rng(1))
    assert again.params == env.scene.params
    assert get_task(TASK).build(np.random.default_rng(2)).params != env.scene.params


def test_oracle_succeeds_on_one_seed(env: SimEnvironment) -> None:
    env.task.oracle(env, env.ground_truth())
    env.step(env.scene.episode_seconds)
    assert env.success(), env.diagnostics()
