"""End-to-end trials in the simulated suite: per trial a capture, all seven stages, the execution.

Each trial captures ``task`` at ``seed`` into a fresh run directory, runs every stage with the given
config (the same runner as ``omnimanip run``) and reads the outcome: success as judged by the
simulator's task predicate (execute/execution.json), or the stage that failed and why. The report
counts, per task, successes, failures per stage with their reasons, and planning and execution
seconds; per group (the paper's rigid and articulated tasks) and overall, the success rate.
"""

from __future__ import annotations

import shutil
import statistics
import time
from collections.abc import Callable, Iterable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from omnimanip_cli.artifacts.io import dumps_json, write_text_atomic
from omnimanip_cli.artifacts.models import ExecutionArtifact
from omnimanip_cli.artifacts.rundir import RunDir
from omnimanip_cli.artifacts.store import read_artifact
from omnimanip_cli.config import RunConfig, dump_config
from omnimanip_cli.errors import ArtifactError
from omnimanip_cli.stages.registry import STAGE_ORDER

# The paper's Table 1 groups (TASKS.md): rigid-object tasks and articulated-object tasks.
RIGID = ("pour_tea", "insert_flower", "insert_pen", "recycle_battery", "pick_cup_on_dish", "fit_lid")
ARTICULATED = ("open_drawer", "close_drawer", "hammer_button", "press_red_button", "close_laptop", "open_jar")
PLANNING = tuple(s for s in STAGE_ORDER if s != "execute")
REASON_CHARS = 200


@dataclass
class TrialResult:
    task: str
    seed: int
    run_dir: str
    success: bool
    failed_stage: str | None = None  # "segment" ... "solve", "execute", or "execute stage 1 (lift)"
    reason: str = ""
    planning_seconds: float = 0.0
    execution_seconds: float = 0.0
    replans: int = 0
    resolves: int = 0
    tracking_error_mm: float | None = None
    tracking_hz: float | None = None
    stage_seconds: dict[str, float] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


def _first_line(text: str | None) -> str:
    line = (text or "").strip().splitlines()[0] if (text or "").strip() else ""
    return line[:REASON_CHARS]


def _execution_failure(ex: ExecutionArtifact) -> tuple[str, str]:
    """Which part of the execution failed and why (the reason without the trial's own numbers)."""
    for s in ex.stages:
        if s.outcome == "failure":
            return f"execute stage {s.stage_index} ({s.action})", _first_line(s.message) or "failed"
    return "execute", ex.message.split(";")[0][:REASON_CHARS] or "the task is not done"


def run_trial(task: str, seed: int, run_dir: Path, config: RunConfig, *, elevation: float,
              image_size: tuple[int, int], depth_noise: str = "realsense", wrist: str = "look",
              progress: Callable[[str], None] = lambda m: None) -> TrialResult:
    """Capture, all stages, execution; never raises for a failed stage (that is the trial's result)."""
    from omnimanip_cli import runner
    from omnimanip_cli.sim.capture import capture

    if run_dir.exists():
        shutil.rmtree(run_dir)
    capture(task, seed, run_dir, elevation=elevation, image_size=image_size, depth_noise=depth_noise, wrist=wrist)
    run = RunDir(run_dir)
    write_text_atomic(run.config_path, dump_config(config))
    result = TrialResult(task=task, seed=seed, run_dir=str(run_dir), success=False)
    try:
        with runner.locked(run):
            stages = runner.run_pipeline(run, config, list(STAGE_ORDER), force=True, progress=progress)
    except ArtifactError as e:  # bad input before any stage ran
        result.failed_stage, result.reason = "input", _first_line(str(e))
        return result
    for r in stages:
        result.stage_seconds[r.stage] = round(r.duration_s, 3)
    result.planning_seconds = round(sum(v for k, v in result.stage_seconds.items() if k in PLANNING), 3)
    result.execution_seconds = round(result.stage_seconds.get("execute", 0.0), 3)
    failed = next((r for r in stages if r.outcome == "failed"), None)
    execution = run.stage_dir("execute") / "execution.json"
    record = run.read_manifest().stages.get("execute")
    if failed is not None and failed.stage != "execute":
        result.failed_stage, result.reason = failed.stage, _first_line(failed.error)
        return result
    if record is not None and execution.is_file():
        ex = read_artifact(execution, ExecutionArtifact)
        result.success = bool(ex.success)
        result.replans, result.resolves = ex.replans, ex.resolves
        result.tracking_error_mm, result.tracking_hz = ex.tracking_error_mm, ex.tracking_hz
        if not result.success:
            result.failed_stage, result.reason = _execution_failure(ex)
    elif failed is not None:  # execute failed before it recorded anything
        result.failed_stage, result.reason = "execute", _first_line(failed.error)
    return result


def _seconds(values: list[float]) -> dict[str, float] | None:
    if not values:
        return None
    return {"mean": round(statistics.fmean(values), 3), "median": round(statistics.median(values), 3),
            "max": round(max(values), 3)}


def summarise(results: list[TrialResult]) -> dict[str, Any]:
    """Successes, failures per stage with reasons, seconds."""
    failures: dict[str, dict[str, Any]] = {}
    for r in results:
        if r.success or r.failed_stage is None:
            continue
        entry = failures.setdefault(r.failed_stage, {"count": 0, "reasons": {}})
        entry["count"] += 1
        entry["reasons"][r.reason] = entry["reasons"].get(r.reason, 0) + 1
    n, k = len(results), sum(r.success for r in results)
    errors = [r.tracking_error_mm for r in results if r.tracking_error_mm is not None]
    hz = [r.tracking_hz for r in results if r.tracking_hz is not None]
    return {
        "trials": n, "successes": k, "success_rate": round(k / n, 4) if n else None,
        "failures": dict(sorted(failures.items(), key=lambda kv: -kv[1]["count"])),
        "planning_seconds": _seconds([r.planning_seconds for r in results]),
        "execution_seconds": _seconds([r.execution_seconds for r in results if r.execution_seconds > 0]),
        "replans": sum(r.replans for r in results), "resolves": sum(r.resolves for r in results),
        "tracking_error_mm": round(statistics.median(errors), 3) if errors else None,
        "tracking_hz": round(statistics.median(hz), 2) if hz else None,
    }


def report(results: list[TrialResult], settings: dict[str, Any]) -> dict[str, Any]:
    tasks = list(dict.fromkeys(r.task for r in results))
    groups = {"rigid": [r for r in results if r.task in RIGID],
              "articulated": [r for r in results if r.task in ARTICULATED]}
    return {
        "settings": settings,
        "per_task": {t: summarise([r for r in results if r.task == t]) for t in tasks},
        "groups": {g: summarise(rs) for g, rs in groups.items() if rs},
        "overall": summarise(results),
        "trials": [r.to_json() for r in results],
    }


def run_bench(tasks: Iterable[str], seeds: Iterable[int], out_dir: Path, config: RunConfig, *, elevation: float,
              image_size: tuple[int, int], depth_noise: str = "realsense", json_path: Path | None = None,
              on_trial: Callable[[TrialResult], None] = lambda r: None,
              progress: Callable[[str], None] = lambda m: None) -> dict[str, Any]:
    """Every task at every seed; the report is rewritten after each trial (a long run can be read while it goes)."""
    seeds = list(seeds)
    settings = {"tasks": list(tasks), "seeds": seeds, "elevation": elevation, "image_size": list(image_size),
                "depth_noise": depth_noise,
                "out": str(out_dir), "config": config.model_dump(mode="json")}
    results: list[TrialResult] = []
    t0 = time.perf_counter()
    for task in settings["tasks"]:
        for seed in seeds:
            r = run_trial(task, seed, Path(out_dir) / task / f"seed_{seed}", config, elevation=elevation,
                          image_size=image_size, depth_noise=depth_noise, progress=progress)
            results.append(r)
            on_trial(r)
            if json_path is not None:
                out = report(results, {**settings, "seconds": round(time.perf_counter() - t0, 1)})
                write_text_atomic(json_path, dumps_json(out))
    return report(results, {**settings, "seconds": round(time.perf_counter() - t0, 1)})
