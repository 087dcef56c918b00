import numpy as np
import pytest

from omnimanip_cli.geometry.transforms import pose, rot_x, rot_y
from omnimanip_cli.sim.environment import SimEnvironment
from omnimanip_cli.sim.tasks import get_task
from tests.sim.tasks.holding import hold_upright_stick

SEED = 4


@pytest.fixture()
def env() -> SimEnvironment:
    env = SimEnvironment("insert_flower", image_size=(96, 72))
    env.build(seed=SEED)
    return env


def _stand_flower(env: SimEnvironment, end_at: np.ndarray, tilt_deg: float = 0.0) -> None:
    """Teleport the flower so its stem's lower end is at ``end_at`` and the stem points up,
    tilted by ``tilt_deg`` about world x (180 = head down)."""
    p = env.scene.params["flower"]
    R = rot_x(np.radians(tilt_deg)) @ rot_y(-np.pi / 2.0 + p["pitch"])  # stem axis onto world z
    stem_end_local = np.array([0.0, 0.0, p["stem_radius"]])
    env.state.set_object_pose("flower", pose(R, np.asarray(end_at) - R @ stem_end_local))
    env.state.forward()


def _vase_floor(env: SimEnvironment) -> np.ndarray:
    return env.ground_truth().part_position("vase", "bottom")


def test_registered_with_instruction_and_stages() -> None:
    task = get_task("insert_flower")
    assert task.instruction == "insert the flower into the vase"
    assert task.expected_stages == (("grasp", None, "flower"), ("insert", "flower", "vase"))


def test_flower_lying_on_table_fails(env: SimEnvironment) -> None:
    d = env.diagnostics()
    assert not env.success()
    assert not d["end_inside"] and d["tilt_deg"] > 80


def test_flower_standing_in_vase_passes(env: SimEnvironment) -> None:
    _stand_flower(env, _vase_floor(env) + [0.0, 0.0, 0.004], tilt_deg=3.0)
    env.step(0.5)  # let it settle against the wall
    d = env.diagnostics()
    assert env.success(), d


def test_flower_upright_beside_vase_fails(env: SimEnvironment) -> None:
    _stand_flower(env, _vase_floor(env) + [0.08, 0.0, 0.0])
    d = env.diagnostics()
    assert not d["end_inside"] and d["tilt_deg"] < 1.0
    assert not env.success()


def test_flower_in_vase_tilted_too_far_fails(env: SimEnvironment) -> None:
    _stand_flower(env, _vase_floor(env) + [0.0, 0.0, 0.004], tilt_deg=35.0)
    d = env.diagnostics()
    assert d["end_inside"] and 34.0 < d["tilt_deg"] < 36.0
    assert not env.success()


def test_flower_head_down_in_vase_fails(env: SimEnvironment) -> None:
    head_r = env.scene.params["flower"]["head_radius"]
    head_to_end = env.scene.params["flower"]["stem_length"] + 0.6 * head_r
    _stand_flower(env, _vase_floor(env) + [0.0, 0.0, head_r + head_to_end], tilt_deg=180.0)
    d = env.diagnostics()
    assert not d["end_inside"] and d["tilt_deg"] > 170.0
    assert not env.success()


def test_stem_end_above_rim_fails(env: SimEnvironment) -> None:
    rim = env.ground_truth().part_position("vase", "rim")
    _stand_flower(env, rim + [0.0, 0.0, 0.005])
    d = env.diagnostics()
    assert not d["end_inside"] and d["end_radial"] < 0.002
    assert not env.success()


def test_flower_still_held_fails(env: SimEnvironment) -> None:
    _stand_flower(env, _vase_floor(env) + [0.0, 0.0, 0.004])
    stem_radius = env.scene.params["flower"]["stem_radius"]
    hold_upright_stick(env, env.ground_truth().part_position("flower", "grasp"), stem_radius)
    d = env.diagnostics()
    assert d["end_inside"] and not d["released"], d
    assert not env.success()


def test_scene_is_seeded(env: SimEnvironment) -> None:
    again = get_task("insert_flower").build(np.random.default_rng(SEED))
    assert again.params == env.scene.params
    other = get_task("insert_flower").build(np.random.default_rng(SEED + 1))
    assert other.params != env.scene.params


def test_oracle_succeeds_on_one_seed(env: SimEnvironment) -> None:
    env.task.oracle(env, env.ground_truth())
    env.step(env.scene.episode_seconds)
    assert env.success(), env.diagnostics()
