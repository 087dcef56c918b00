import numpy as np
import pytest

from omnimanip_cli.geometry.transforms import pose, rot_z
from omnimanip_cli.sim import scripted
from omnimanip_cli.sim.environment import SimEnvironment
from omnimanip_cli.sim.tasks import get_task
from omnimanip_cli.sim.tasks.hammer_button import PRESS_JOINT, handle_side

SEED = 2


@pytest.fixture()
def env() -> SimEnvironment:
    env = SimEnvironment("hammer_button", image_size=(96, 72))
    env.build(seed=SEED)
    return env


def _hammer_on_button(env: SimEnvironment, depth: float, slide: float = 0.0, held: bool = True) -> None:
    """Cap pressed ``depth`` down, the hammer's face on it (shifted ``slide`` towards the handle end),
    the handle lying along y towards the table's centre; the fingers closed on the handle if ``held``."""
    state = env.state
    state.set_joint_value(PRESS_JOINT, depth)
    state.forward()
    cap = state.part_position("button", "cap/top").copy()
    head_yaw = float(np.arctan2(-handle_side(float(cap[1])), 0.0))
    R = rot_z(head_yaw)
    state.set_object_pose("hammer", pose(R, np.zeros(3)))
    state.forward()
    face = state.part_position("hammer", "face")
    # 0.5 mm into the cap, so the contact exists without stepping the physics
    state.set_object_pose("hammer", pose(R, cap - face + R @ np.array([slide, 0.0, -0.0005])))
    state.forward()
    if held:
        grasp = state.part_position("hammer", "handle")
        T = scripted.down_pose(grasp, head_yaw)
        q = env.ik.solve(T, state.arm_q()).q
        width = env.scene.params["hammer"]["handle_width"]
        env.set_arm_configuration(q, gripper=(width / 2.0 - 0.0005) / 0.04)
        env.command(T, 0.0)


def test_registered_with_instruction_and_stages() -> None:
    task = get_task("hammer_button")
    assert task.instruction == "hammer the button"
    assert task.expected_stages == (("grasp", None, "hammer"), ("hammer", "hammer", "button"))


def test_button_untouched_fails(env: SimEnvironment) -> None:
    d = env.diagnostics()
    assert d["press_depth"] < 0.001 and not d["head_on_cap"]
    assert not env.success()


def test_held_hammer_pressing_button_passes(env: SimEnvironment) -> None:
    _hammer_on_button(env, depth=0.008)
    env.step(0.3)  # the arm holds the hammer down against the spring
    d = env.diagnostics()
    assert d["press_depth"] >= d["threshold"], d
    assert env.success(), d


def test_shallow_press_fails(env: SimEnvironment) -> None:
    _hammer_on_button(env, depth=0.004)
    d = env.diagnostics()
    assert d["hammer_held"] and d["head_on_cap"] and d["press_depth"] < d["threshold"], d
    assert not env.success()


def test_released_hammer_on_pressed_button_fails(env: SimEnvironment) -> None:
    _hammer_on_button(env, depth=0.008, held=False)
    d = env.diagnostics()
    assert d["head_on_cap"] and d["press_depth"] >= d["threshold"] and not d["hammer_held"], d
    assert not env.success()


def test_pressed_by_handle_not_head_fails(env: SimEnvironment) -> None:
    head_length = env.scene.params["hammer"]["head_length"]
    cap_radius = env.scene.params["button"]["cap_radius"]
    # the handle over the cap instead of the head (the handle's bottom is flush with the face)
    _hammer_on_button(env, depth=0.008, slide=head_length / 2.0 + cap_radius + 0.004)
    d = env.diagnostics()
    assert not d["head_on_cap"] and d["press_depth"] >= d["threshold"] and d["hammer_held"], d
    state = env.state
    assert state.touching(state.geoms_named("hammer/handle"), state.object_geoms("button/cap"))
    assert not env.success()


def test_scene_is_seeded(env: SimEnvironment) -> None:
    again = get_task("hammer_button").build(np.random.default_rng(SEED))
    assert again.params == env.scene.params
    other = get_task("hammer_button").build(np.random.default_rng(SEED + 1))
    assert other.params != env.scene.params


def test_oracle_succeeds_on_one_seed(env: SimEnvironment) -> None:
    env.task.oracle(env, env.ground_truth())
    env.step(env.scene.episode_seconds)
    assert env.success(), env.diagnostics()
