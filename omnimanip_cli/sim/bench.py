"""``sim bench``: physics real-time factor, one RGB-D capture, and an oracle run over 10 seeds."""

from __future__ import annotations

import time
from typing import Any

from omnimanip_cli.sim.cameras import THIRD_PERSON
from omnimanip_cli.sim.environment import SimEnvironment
from omnimanip_cli.sim.oracle import run_oracle


def physics_real_time_factor(task_id: str, sim_seconds: float = 5.0) -> float:
    """Simulated over wall seconds with the Panda holding still among resting objects, no rendering."""
    env = SimEnvironment(task_id, image_size=(64, 64), cameras=())
    env.build(0)
    start = time.perf_counter()
    env.step(sim_seconds)
    return sim_seconds / (time.perf_counter() - start)


def rgbd_capture_seconds(task_id: str, size: tuple[int, int] = (640, 480)) -> dict[str, float]:
    """Seconds for one RGB + depth frame of the third-person camera: first (with renderer set-up) and warm."""
    env = SimEnvironment(task_id, image_size=size, cameras=(THIRD_PERSON,))
    env.build(0)
    start = time.perf_counter()
    env.rig.frame(env.data, THIRD_PERSON)
    first = time.perf_counter() - start
    start = time.perf_counter()
    for _ in range(5):
        env.rig.frame(env.data, THIRD_PERSON)
    warm = (time.perf_counter() - start) / 5
    env.close()
    return {"first": first, "warm": warm}


def run_bench(task_id: str = "pick_cup_on_dish", trials: int = 10) -> dict[str, Any]:
    rtf = physics_real_time_factor(task_id)
    capture = rgbd_capture_seconds(task_id)
    start = time.perf_counter()
    results = run_oracle(task_id, range(trials))
    oracle_seconds = time.perf_counter() - start
    return {
        "task": task_id,
        "physics_real_time_factor": rtf,
        "rgbd_capture_640x480_seconds": capture,
        "oracle_trials": trials,
        "oracle_seconds": oracle_seconds,
        "oracle_success_rate": sum(r.success for r in results) / max(1, len(results)),
    }
