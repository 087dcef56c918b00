import numpy as np
import pytest

from omnimanip_cli.sim import scripted
from omnimanip_cli.sim.environment import SimEnvironment
from omnimanip_cli.sim.tasks import get_task


@pytest.fixture()
def env() -> SimEnvironment:
    env = SimEnvironment("pick_cup_on_dish", image_size=(96, 72))
    env.build(seed=1)
    return env


def _hold_cup_at(env: SimEnvironment, lift: float) -> None:
    """Put the arm where the cup, lifted by ``lift``, sits between the closed fingers."""
    gt = env.ground_truth()
    T_cup = gt.object_pose("cup")
    rim = gt.part_position("cup", "rim")
    radius = env.scene.params["cup"]["outer_radius"]
    yaw = float(np.arctan2(T_cup[1, 0], T_cup[0, 0]))
    grasp = np.array([T_cup[0, 3], T_cup[1, 3], rim[2] - 0.025 + lift])
    T_tcp = scripted.down_pose(grasp, scripted.nearest_yaw(env, yaw))
    q = env.ik.solve(T_tcp, env.state.arm_q()).q
    T_new = T_cup.copy()
    T_new[2, 3] += lift
    env.state.set_object_pose("cup", T_new)
    env.set_arm_configuration(q, gripper=(radius - 0.001) / 0.04)
    env.command(T_tcp, 0.0)
    env.step(0.4)


def test_registered_with_instruction() -> None:
    task = get_task("pick_cup_on_dish")
    assert task.instruction == "pick up the cup on the dish"


def test_cup_resting_on_dish_fails(env: SimEnvironment) -> None:
    assert not env.success()
    assert env.diagnostics()["height_above_dish"] < 0.02


def test_cup_held_high_passes(env: SimEnvironment) -> None:
    _hold_cup_at(env, 0.15)
    d = env.diagnostics()
    assert d["held"], d
    assert env.success(), d


def test_cup_held_too_low_fails(env: SimEnvironment) -> None:
    _hold_cup_at(env, 0.05)
    d = env.diagnostics()
    assert d["held"] and d["height_above_dish"] < 0.10
    assert not env.success()


def test_scene_is_seeded(env: SimEnvironment) -> None:
    again = get_task("pick_cup_on_dish").build(np.random.default_rng(1))
    assert again.params == env.scene.params
    other = get_task("pick_cup_on_dish").build(np.random.default_rng(2))
    assert other.params != env.scene.params


def test_oracle_succeeds_on_one_seed(env: SimEnvironment) -> None:
    env.task.oracle(env, env.ground_truth())
    env.step(env.scene.episode_seconds)
    assert env.success(), env.diagnostics()
