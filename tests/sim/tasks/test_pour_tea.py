import numpy as np
import pytest

from omnimanip_cli.geometry.transforms import pose
from omnimanip_cli.sim.environment import SimEnvironment
from omnimanip_cli.sim.tasks import get_task

ORACLE_SEED = 9  # a scene with 13 balls: the quickest pour


@pytest.fixture(scope="module")
def env() -> SimEnvironment:
    env = SimEnvironment("pour_tea", image_size=(96, 72))
    env.build(seed=1)
    return env


def _balls_into_cup(env: SimEnvironment, count: int, above_rim: bool = False) -> None:
    """Rebuild the scene, then write ``count`` balls into the cup (in a column on its axis, or
    stacked just above the rim); the others stay in the pot."""
    env.build(seed=1)
    gt = env.ground_truth()
    T_cup = gt.object_pose("cup")
    cup = env.scene.params["cup"]
    radius = env.scene.params["tea"]["radius"]
    spots = [(dx, dy) for dx in (-0.012, 0.012) for dy in (-0.012, 0.012)]
    z0 = cup["height"] + radius + 0.002 if above_rim else cup["base"] + radius + 0.001
    for i, name in enumerate(env.scene.params["tea"]["names"][:count]):
        dx, dy = spots[i % 4]
        local = np.array([dx, dy, z0 + (i // 4) * (2 * radius + 0.001)])
        env.state.set_object_pose(name, pose(T_cup[:3, :3], T_cup[:3, :3] @ local + T_cup[:3, 3]))
    env.state.forward()


def test_instruction_roles_and_stages() -> None:
    task = get_task("pour_tea")
    assert task.instruction == "pour tea into the cup"
    assert task.expected_stages == (("grasp", None, "teapot"), ("pour", "teapot", "cup"))
    scene = task.build(np.random.default_rng(0))
    roles = {o.name: o.role for o in scene.objects}
    assert roles["teapot"] == roles["cup"] == "task"
    assert 1 <= sum(r == "distractor" for r in roles.values()) <= 3
    assert 10 <= scene.params["tea"]["count"] <= 20


def test_tea_starts_in_the_pot_and_fails(env: SimEnvironment) -> None:
    env.build(seed=1)
    env.step(0.5)  # the balls rest inside the pot: none leaks out
    d = env.diagnostics()
    assert d["balls_in_cup"] == 0 and not env.success()
    T_pot = env.state.object_pose("teapot")
    for name in env.scene.params["tea"]["names"]:
        local = T_pot[:3, :3].T @ (env.state.body_pose(name)[:3, 3] - T_pot[:3, 3])
        assert np.hypot(local[0], local[1]) < env.scene.params["teapot"]["radius"] and local[2] > 0


def test_half_the_tea_in_cup_passes(env: SimEnvironment) -> None:
    n = env.scene.params["tea"]["count"]
    _balls_into_cup(env, (n + 1) // 2)
    assert env.success(), env.diagnostics()
    env.step(0.5)  # and they stay there
    assert env.success(), env.diagnostics()


def test_less_than_half_in_cup_fails(env: SimEnvironment) -> None:
    n = env.scene.params["tea"]["count"]
    _balls_into_cup(env, (n - 1) // 2)
    d = env.diagnostics()
    assert d["balls_in_cup"] == (n - 1) // 2 and not env.success()


def test_tea_above_the_rim_fails(env: SimEnvironment) -> None:
    n = env.scene.params["tea"]["count"]
    _balls_into_cup(env, n, above_rim=True)
    assert env.diagnostics()["balls_in_cup"] == 0 and not env.success()


def test_scene_is_seeded() -> None:
    task = get_task("pour_tea")
    assert task.build(np.random.default_rng(3)).params == task.build(np.random.default_rng(3)).params
    assert task.build(np.random.default_rng(4)).params != task.build(np.random.default_rng(3)).params


def test_oracle_succeeds_on_one_seed(env: SimEnvironment) -> None:
    env.build(seed=ORACLE_SEED)
    env.task.oracle(env, env.ground_truth())
    env.step(env.scene.episode_seconds)
    assert env.success(), env.diagnostics()
