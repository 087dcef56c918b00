import numpy as np
import pytest

from omnimanip_cli.geometry.transforms import pose, rot_x
from omnimanip_cli.sim.environment import SimEnvironment
from omnimanip_cli.sim.tasks import get_task

PENETRATION = 0.0005  # written states sink this far into the rim, so forward() reports the contact


@pytest.fixture(scope="module")
def env() -> SimEnvironment:
    env = SimEnvironment("fit_lid", image_size=(96, 72))
    env.build(seed=0)
    return env


def _put_lid(env: SimEnvironment, shift_xy: float = 0.0, raise_z: float = 0.0, tilt_deg: float = 0.0) -> dict:
    """Write the lid seated on the rim (then shifted sideways in the teapot frame, raised, tilted)."""
    env.build(seed=0)
    rim = env.ground_truth().part_pose("teapot", "rim")
    seat = env.scene.params["lid"]["plug_depth"]  # seat height in the lid frame
    R = rim[:3, :3] @ rot_x(np.radians(tilt_deg))
    origin = rim[:3, 3] + rim[:3, :3] @ [0.0, shift_xy, raise_z - PENETRATION] - R @ [0.0, 0.0, seat]
    env.state.set_object_pose("lid", pose(R, origin))
    env.state.forward()
    return env.diagnostics()


def test_instruction_roles_and_stages() -> None:
    task = get_task("fit_lid")
    assert task.instruction == "fit the lid onto the teapot"
    assert task.expected_stages == (("grasp", None, "lid"), ("fit", "lid", "teapot"))
    roles = {o.name: o.role for o in task.build(np.random.default_rng(0)).objects}
    assert roles["teapot"] == roles["lid"] == "task"
    assert 1 <= sum(r == "distractor" for r in roles.values()) <= 3


def test_lid_on_table_fails(env: SimEnvironment) -> None:
    env.build(seed=0)
    d = env.diagnostics()
    assert not d["touching_teapot"] and not env.success()


def test_seated_lid_passes_and_stays(env: SimEnvironment) -> None:
    d = _put_lid(env)
    assert env.success(), d
    env.step(0.5)  # it really rests there
    assert env.success(), env.diagnostics()


def test_lid_off_axis_fails(env: SimEnvironment) -> None:
    # plug standing on the rim 2 cm off the axis: touching, near the rim plane, level, but off-centre
    d = _put_lid(env, shift_xy=0.02, raise_z=env.scene.params["lid"]["plug_depth"])
    assert d["touching_teapot"] and d["tilt_deg"] < 1.0 and d["off_axis"] > 0.015
    assert not env.success()


def test_lid_tilted_20_degrees_fails(env: SimEnvironment) -> None:
    d = _put_lid(env, tilt_deg=20.0)
    assert d["touching_teapot"] and d["off_axis"] < 0.015 and 19.0 < d["tilt_deg"] < 21.0
    assert not env.success()


def test_lid_floating_above_fails(env: SimEnvironment) -> None:
    d = _put_lid(env, raise_z=0.03)
    assert not d["touching_teapot"] and not env.success()


def test_scene_is_seeded() -> None:
    task = get_task("fit_lid")
    assert task.build(np.random.default_rng(3)).params == task.build(np.random.default_rng(3)).params
    assert task.build(np.random.default_rng(4)).params != task.build(np.random.default_rng(3)).params


def test_oracle_succeeds_on_one_seed(env: SimEnvironment) -> None:
    env.build(seed=0)
    env.task.oracle(env, env.ground_truth())
    env.step(env.scene.episode_seconds)
    assert env.success(), env.diagnostics()
