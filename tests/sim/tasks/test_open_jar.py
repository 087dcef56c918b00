import mujoco
import numpy as np
import pytest

from omnimanip_cli.sim.environment import SimEnvironment
from omnimanip_cli.sim.tasks import get_task

LID = "jar/lid/twist"


@pytest.fixture()
def env() -> SimEnvironment:
    env = SimEnvironment("open_jar", image_size=(96, 72))
    env.build(seed=1)
    return env


def _turn_lid(env: SimEnvironment, degrees: float) -> None:
    env.state.set_joint_value(LID, np.radians(degrees))
    env.state.forward()


def test_registered_with_instruction_and_stages() -> None:
    task = get_task("open_jar")
    assert task.instruction == "open the jar"
    assert task.expected_stages == (("grasp", None, "jar"), ("rotate", None, "jar"))


def test_jar_is_fixed_and_has_its_parts(env: SimEnvironment) -> None:
    gt = env.ground_truth()
    assert gt.joint_names("jar") == [LID]  # no free joint: the jar cannot spin with its lid
    assert {"mouth", "lid/top", "lid/knob"} <= set(gt.part_names("jar"))
    knob_x = gt.part_pose("jar", "lid/knob")[:3, 0]
    np.testing.assert_allclose(knob_x, gt.object_pose("jar")[:3, 0], atol=1e-6)  # knob along canonical +x


def test_closed_lid_fails(env: SimEnvironment) -> None:
    assert abs(env.diagnostics()["lid_angle_deg"]) < 1.0
    assert not env.success()


def test_lid_turned_130_degrees_passes(env: SimEnvironment) -> None:
    _turn_lid(env, 130.0)
    env.step(1.0)  # the friction loss keeps the lid where it was turned
    assert env.diagnostics()["lid_angle_deg"] > 129.0
    assert env.success(), env.diagnostics()


def test_lid_turned_90_degrees_fails(env: SimEnvironment) -> None:
    _turn_lid(env, 90.0)
    assert not env.success(), env.diagnostics()


def test_lid_cannot_turn_the_closing_way(env: SimEnvironment) -> None:
    lid = mujoco.mj_name2id(env.model, mujoco.mjtObj.mjOBJ_BODY, "jar/lid")
    env.data.xfrc_applied[lid, 5] = -1.0  # 1 N m clockwise seen from above: tightening
    env.step(0.5)
    assert env.diagnostics()["lid_angle_deg"] < 1.0
    env.data.xfrc_applied[lid, 5] = 0.2  # below the friction loss: the lid does not turn by itself
    env.step(0.5)
    assert env.diagnostics()["lid_angle_deg"] < 1.0
    assert not env.success()


def test_scene_is_seeded(env: SimEnvironment) -> None:
    again = get_task("open_jar").build(np.random.default_rng(1))
    assert again.params == env.scene.params
    other = get_task("open_jar").build(np.random.default_rng(2))
    assert other.params != env.scene.params


def test_oracle_succeeds_on_one_seed(env: SimEnvironment) -> None:
    T_jar = env.ground_truth().object_pose("jar")
    env.task.oracle(env, env.ground_truth())
    env.step(env.scene.episode_seconds)
    assert env.success(), env.diagnostics()
    assert env.diagnostics()["lid_released"]
    np.testing.assert_allclose(env.ground_truth().object_pose("jar"), T_jar, atol=1e-9)
