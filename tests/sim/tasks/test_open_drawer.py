import numpy as np
import pytest

from omnimanip_cli.sim.environment import SimEnvironment
from omnimanip_cli.sim.tasks import get_task
from omnimanip_cli.sim.tasks._cabinet import SLIDE_JOINT

TASK = "open_drawer"


@pytest.fixture()
def env() -> SimEnvironment:
    env = SimEnvironment(TASK, image_size=(96, 72))
    env.build(seed=1)
    return env


def _set_open_fraction(env: SimEnvironment, fraction: float) -> None:
    env.state.set_joint_value(SLIDE_JOINT, fraction * env.scene.params["cabinet"]["travel"])
    env.state.forward()
    env.step(0.2)


def test_registered_with_instruction_and_stages() -> None:
    task = get_task(TASK)
    assert task.instruction == "open the drawer"
    assert task.expected_stages == (("grasp", None, "cabinet"), ("pull", None, "cabinet"))


def test_closed_drawer_fails(env: SimEnvironment) -> None:
    assert env.diagnostics()["open_fraction"] < 0.01
    assert not env.success()


def test_drawer_open_most_of_its_travel_passes(env: SimEnvironment) -> None:
    _set_open_fraction(env, 0.8)
    assert env.success(), env.diagnostics()


def test_drawer_open_40_percent_fails(env: SimEnvironment) -> None:
    _set_open_fraction(env, 0.4)
    d = env.diagnostics()
    assert 0.35 < d["open_fraction"] < 0.45, d
    assert not env.success()


def test_cabinet_faces_the_robot_and_names_its_parts(env: SimEnvironment) -> None:
    gt = env.ground_truth()
    assert {"top", "drawer/handle", "drawer/front", "drawer/opening", "drawer/bottom"} <= set(gt.part_names("cabinet"))
    T = gt.object_pose("cabinet")
    towards_robot = -T[:2, 3] / np.linalg.norm(T[:2, 3])
    assert float(T[:2, 0] @ towards_robot) > np.cos(np.radians(20.0))  # canonical +x out of the drawer front


def test_scene_is_seeded(env: SimEnvironment) -> None:
    again = get_task(TASK).build(np.random.default_rng(1))
    assert again.params == env.scene.params
    assert get_task(TASK).build(np.random.default_rng(2)).params != env.scene.params


def test_oracle_succeeds_on_one_seed(env: SimEnvironment) -> None:
    env.task.oracle(env, env.ground_truth())
    env.step(env.scene.episode_seconds)
    assert env.success(), env.diagnostics()
