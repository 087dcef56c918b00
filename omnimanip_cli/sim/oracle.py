"""Run a task's scripted oracle over seeds and judge each episode with the task predicate."""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any

from omnimanip_cli.environment.protocol import EnvironmentError_
from omnimanip_cli.sim.environment import SimEnvironment
from omnimanip_cli.sim.errors import SimError


@dataclass
class TrialResult:
    seed: int
    success: bool
    seconds: float
    error: str | None = None
    diagnostics: dict[str, Any] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {"seed": self.seed, "success": self.success}
        if self.error:
            out["error"] = self.error
        return out


def run_trial(env: SimEnvironment, seed: int) -> TrialResult:
    """One episode: build the seeded scene (no rendering), run the oracle, settle, judge."""
    start = time.perf_counter()
    env.build(seed)
    error = None
    try:
        env.task.oracle(env, env.ground_truth())
        env.step(env.scene.episode_seconds)
    except (EnvironmentError_, SimError) as exc:  # an IK failure or a diverged episode is a failed trial
        error = f"{type(exc).__name__}: {exc}"
    success = error is None and env.success()
    return TrialResult(seed, bool(success), time.perf_counter() - start, error, env.diagnostics())


def run_oracle(
    task_id: str,
    seeds: Iterable[int],
    on_trial: Callable[[TrialResult], None] | None = None,
) -> list[TrialResult]:
    env = SimEnvironment(task_id, image_size=(64, 64), cameras=())
    results = []
    for seed in seeds:
        result = run_trial(env, seed)
        results.append(result)
        if on_trial is not None:
            on_trial(result)
    env.close()
    return results


def oracle_report(task_id: str, results: list[TrialResult]) -> dict[str, Any]:
    """The JSON of ``sim oracle --json``: task, trials [{seed, success}], success_rate."""
    rate = sum(r.success for r in results) / len(results) if results else 0.0
    return {"task": task_id, "trials": [r.to_json() for r in results], "success_rate": rate}
