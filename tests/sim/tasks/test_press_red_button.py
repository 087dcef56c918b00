import mujoco
import numpy as np
import pytest

from omnimanip_cli.sim.environment import SimEnvironment
from omnimanip_cli.sim.tasks import get_task


@pytest.fixture()
def env() -> SimEnvironment:
    env = SimEnvironment("press_red_button", image_size=(96, 72))
    env.build(seed=1)
    return env


def _other(env: SimEnvironment) -> str:
    return env.scene.params["other_button"]["name"]


def _set(env: SimEnvironment, joint: str, value: float) -> None:
    env.state.set_joint_value(joint, value)
    env.state.forward()


def _push_cap(env: SimEnvironment, button: str, force: float, seconds: float = 0.5) -> None:
    """Press a cap with a vertical force (no robot), then let it go and spring back."""
    body = mujoco.mj_name2id(env.model, mujoco.mjtObj.mjOBJ_BODY, f"{button}/cap")
    for f in np.linspace(0.0, force, 25):  # ramped: a step force would overshoot the spring twofold
        env.data.xfrc_applied[body, 2] = -f
        env.step(0.01)
    env.step(seconds)
    env.data.xfrc_applied[body, 2] = 0.0
    env.step(seconds)


def test_registered_with_instruction_and_stages() -> None:
    task = get_task("press_red_button")
    assert task.instruction == "press the red button"
    assert task.expected_stages == (("press", None, "red_button"),)


def test_scene_has_a_red_and_another_button(env: SimEnvironment) -> None:
    names = [o.name for o in env.scene.task_objects]
    assert names[0] == "red_button" and names[1].endswith("_button") and names[1] != "red_button"
    assert all(d["color"] not in ("red", "orange", "pink") for d in env.scene.params["distractors"])
    assert {"cap/top", "base_top"} <= set(env.ground_truth().part_names("red_button"))


def test_nothing_pressed_fails(env: SimEnvironment) -> None:
    env.step(2.0)  # the latch must not creep on its own
    d = env.diagnostics()
    assert not d["red_pressed"] and not d["other_pressed"] and abs(d["red_latched"]) < 1e-5, d
    assert not env.success()


def test_red_latched_passes(env: SimEnvironment) -> None:
    _set(env, "red_button/latch/slide", 0.002)
    assert env.success(), env.diagnostics()


def test_red_held_down_now_passes(env: SimEnvironment) -> None:
    _set(env, "red_button/cap/press", 0.008)
    assert env.success(), env.diagnostics()


def test_red_pressed_only_40_percent_fails(env: SimEnvironment) -> None:
    _set(env, "red_button/cap/press", 0.004)
    assert not env.success(), env.diagnostics()


def test_both_pressed_fails(env: SimEnvironment) -> None:
    _set(env, "red_button/latch/slide", 0.002)
    _set(env, f"{_other(env)}/latch/slide", 0.002)
    assert not env.success()
    _set(env, f"{_other(env)}/latch/slide", 0.0)
    _set(env, f"{_other(env)}/cap/press", 0.007)  # the other one held down at the end
    assert not env.success()


def test_only_other_pressed_fails(env: SimEnvironment) -> None:
    _set(env, f"{_other(env)}/latch/slide", 0.002)
    assert not env.success()


def test_latch_remembers_a_real_press_but_not_a_light_one(env: SimEnvironment) -> None:
    # spring 300 N/m with 1.5 mm preload: 1.6 N holds the cap ~3.8 mm down (38 %), 5 N bottoms it out
    _push_cap(env, "red_button", 1.6)
    assert not env.diagnostics()["red_pressed"], env.diagnostics()
    _push_cap(env, "red_button", 5.0)
    d = env.diagnostics()
    assert d["red_depth_now"] < 0.001 and d["red_latched"] > 0.002, d  # sprang back, latch stayed
    assert env.success(), d


def test_scene_is_seeded(env: SimEnvironment) -> None:
    again = get_task("press_red_button").build(np.random.default_rng(1))
    assert again.params == env.scene.params
    other = get_task("press_red_button").build(np.random.default_rng(2))
    assert other.params != env.scene.params


def test_oracle_succeeds_on_one_seed(env: SimEnvironment) -> None:
    env.task.oracle(env, env.ground_truth())
    env.step(env.scene.episode_seconds)
    assert env.success(), env.diagnostics()
