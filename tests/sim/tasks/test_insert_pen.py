import numpy as np
import pytest

from omnimanip_cli.geometry.transforms import pose, rot_x, rot_y
from omnimanip_cli.sim.environment import SimEnvironment
from omnimanip_cli.sim.tasks import get_task
from tests.sim.tasks.holding import hold_upright_stick

SEED = 3


@pytest.fixture()
def env() -> SimEnvironment:
    env = SimEnvironment("insert_pen", image_size=(96, 72))
    env.build(seed=SEED)
    return env


def _stand_pen(env: SimEnvironment, end_at: np.ndarray, tilt_deg: float = 0.0) -> None:
    """Teleport the pen so its tip is at ``end_at`` and its axis points up, tilted by ``tilt_deg``."""
    r = env.scene.params["pen"]["radius"]
    half = env.scene.params["pen"]["length"] / 2.0
    # canonical x (towards the tip) points down, tilted about world x
    R = rot_x(np.radians(tilt_deg)) @ rot_y(np.pi / 2.0)
    centre = np.asarray(end_at) - R @ np.array([half, 0.0, 0.0])  # axis midpoint
    T = pose(R, centre - R @ np.array([0.0, 0.0, r]))  # the frame origin is r below the axis
    env.state.set_object_pose("pen", T)
    env.state.forward()


def _holder_floor(env: SimEnvironment) -> np.ndarray:
    return env.ground_truth().part_position("holder", "bottom")


def test_registered_with_instruction_and_stages() -> None:
    task = get_task("insert_pen")
    assert task.instruction == "insert the pen into the holder"
    assert task.expected_stages == (("grasp", None, "pen"), ("insert", "pen", "holder"))


def test_pen_lying_on_table_fails(env: SimEnvironment) -> None:
    d = env.diagnostics()
    assert not env.success()
    assert not d["end_inside"] and d["tilt_deg"] > 80


def test_pen_standing_in_holder_passes(env: SimEnvironment) -> None:
    _stand_pen(env, _holder_floor(env) + [0.0, 0.0, 0.004], tilt_deg=3.0)
    env.step(0.5)  # let it settle against the wall
    d = env.diagnostics()
    assert env.success(), d


def test_pen_upright_beside_holder_fails(env: SimEnvironment) -> None:
    _stand_pen(env, _holder_floor(env) + [0.06, 0.0, 0.0])
    d = env.diagnostics()
    assert not d["end_inside"] and d["tilt_deg"] < 1.0
    assert not env.success()


def test_pen_in_holder_tilted_too_far_fails(env: SimEnvironment) -> None:
    _stand_pen(env, _holder_floor(env) + [0.0, 0.0, 0.004], tilt_deg=30.0)
    d = env.diagnostics()
    assert d["end_inside"] and 29.0 < d["tilt_deg"] < 31.0
    assert not env.success()


def test_pen_end_above_rim_fails(env: SimEnvironment) -> None:
    rim = env.ground_truth().part_position("holder", "rim")
    _stand_pen(env, rim + [0.0, 0.0, 0.005])
    d = env.diagnostics()
    assert not d["end_inside"] and d["end_radial"] < 0.002
    assert not env.success()


def test_pen_still_held_fails(env: SimEnvironment) -> None:
    _stand_pen(env, _holder_floor(env) + [0.0, 0.0, 0.004])
    hold_upright_stick(env, env.ground_truth().part_position("pen", "grasp_back"), env.scene.params["pen"]["radius"])
    d = env.diagnostics()
    assert d["end_inside"] and not d["released"], d
    assert not env.success()


def test_scene_is_seeded(env: SimEnvironment) -> None:
    again = get_task("insert_pen").build(np.random.default_rng(SEED))
    assert again.params == env.scene.params
    other = get_task("insert_pen").build(np.random.default_rng(SEED + 1))
    assert other.params != env.scene.params


def test_oracle_succeeds_on_one_seed(env: SimEnvironment) -> None:
    env.task.oracle(env, env.ground_truth())
    env.step(env.scene.episode_seconds)
    assert env.success(), env.diagnostics()
