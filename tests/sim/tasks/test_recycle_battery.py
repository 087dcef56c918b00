import numpy as np
import pytest

from omnimanip_cli.geometry.transforms import pose
from omnimanip_cli.sim.environment import SimEnvironment
from omnimanip_cli.sim.tasks import get_task


@pytest.fixture()
def env() -> SimEnvironment:
    env = SimEnvironment("recycle_battery", image_size=(96, 72))
    env.build(seed=4)
    return env


def _drop_battery_in_bin(env: SimEnvironment, offset_xy: tuple[float, float] = (0.0, 0.0)) -> None:
    gt = env.ground_truth()
    T_bin = gt.object_pose("bin")
    floor = gt.part_position("bin", "bottom")
    target = T_bin[:3, :3] @ np.array([*offset_xy, 0.0]) + floor + [0, 0, 0.01]
    env.state.set_object_pose("battery", pose(T_bin[:3, :3], target))
    env.step(0.5)


def test_instruction_and_roles() -> None:
    task = get_task("recycle_battery")
    assert task.instruction == "recycle the battery"
    scene = task.build(np.random.default_rng(0))
    roles = {o.name: o.role for o in scene.objects}
    assert roles["battery"] == "task" and roles["bin"] == "task"
    assert 1 <= sum(r == "distractor" for r in roles.values()) <= 3


def test_battery_on_table_fails(env: SimEnvironment) -> None:
    assert not env.success()
    assert not env.diagnostics()["inside_bin"]


def test_battery_in_bin_passes(env: SimEnvironment) -> None:
    _drop_battery_in_bin(env)
    assert env.success(), env.diagnostics()


def test_battery_beside_bin_fails(env: SimEnvironment) -> None:
    inner_x = env.scene.params["bin"]["inner_x"]
    gt = env.ground_truth()
    T_bin = gt.object_pose("bin")
    beside = T_bin[:3, :3] @ np.array([inner_x / 2 + 0.06, 0.0, 0.0]) + T_bin[:3, 3] + [0, 0, 0.002]
    env.state.set_object_pose("battery", pose(T_bin[:3, :3], beside))
    env.step(0.3)
    assert not env.success(), env.diagnostics()


def test_oracle_succeeds_on_one_seed(env: SimEnvironment) -> None:
    env.task.oracle(env, env.ground_truth())
    env.step(env.scene.episode_seconds)
    assert env.success(), env.diagnostics()
