import numpy as np
import pytest

from omnimanip_cli.sim.environment import SimEnvironment
from omnimanip_cli.sim.tasks import get_task
from omnimanip_cli.sim.tasks._cabinet import SLIDE_JOINT

TASK = "close_drawer"


@pytest.fixture()
def env() -> SimEnvironment:
    env = SimEnvironment(TASK, image_size=(96, 72))
    env.build(seed=1)
    return env


def _set_opening(env: SimEnvironment, metres: float) -> None:
    env.state.set_joint_value(SLIDE_JOINT, metres)
    env.state.forward()
    env.step(0.2)


def test_registered_with_instruction_and_stages() -> None:
    task = get_task(TASK)
    assert task.instruction == "close the drawer"
    assert task.expected_stages == (("push", None, "cabinet"),)


def test_drawer_starts_70_to_100_percent_open_and_fails(env: SimEnvironment) -> None:
    d = env.diagnostics()
    assert 0.7 <= d["open_fraction"] <= 1.0, d
    assert not env.success()


def test_drawer_closed_to_within_a_centimetre_passes(env: SimEnvironment) -> None:
    _set_opening(env, 0.006)
    assert env.success(), env.diagnostics()


def test_drawer_two_centimetres_out_fails(env: SimEnvironment) -> None:
    _set_opening(env, 0.02)
    assert not env.success(), env.diagnostics()


def test_initial_opening_varies_with_the_seed() -> None:
    task = get_task(TASK)
    starts = {round(task.build(np.random.default_rng(s)).params["initial_open_fraction"], 4) for s in range(4)}
    assert len(starts) == 4 and all(0.7 <= f <= 1.0 for f in starts)


def test_scene_is_seeded(env: SimEnvironment) -> None:
    again = get_task(TASK).build(np.random.default_rng(1))
    assert again.params == env.scene.params
    assert again.initial_joints == env.scene.initial_joints


def test_oracle_succeeds_on_one_seed(env: SimEnvironment) -> None:
    env.task.oracle(env, env.ground_truth())
    env.step(env.scene.episode_seconds)
    assert env.success(), env.diagnostics()
