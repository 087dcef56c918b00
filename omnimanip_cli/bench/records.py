"""One trial as the benchmark records it, run where a worker runs it.

``run_spec`` is the default trial function of every executor: it runs ``trials.run_trial`` for a
``TrialSpec`` and reads back from the run directory what the report needs beyond the trial's verdict
(per pipeline stage: outcome and seconds; per task stage of the execution: outcome and seconds; RRC
iterations per task stage), then prunes the run directory as ``--keep`` says. It returns a JSON-able
dict: workers never write the benchmark's report (the driver does), so a worker lost mid-trial costs only
that trial.

Statuses: ``done`` (a measured trial, success or failure: it counts), ``not_applicable`` (the condition
cannot be applied to this task, e.g. a displacement when the target cannot move: it is listed, not counted).
An exception the pipeline did not turn into a stage failure is a failed trial at stage ``crash``: it counts.
"""

from __future__ import annotations

import shutil
import time
import traceback
from pathlib import Path
from typing import Any

from omnimanip_cli.artifacts.io import read_json
from omnimanip_cli.artifacts.rundir import RunDir
from omnimanip_cli.bench.conditions import TrialSpec
from omnimanip_cli.bench.trials import REASON_CHARS, TrialResult, run_trial
from omnimanip_cli.stages.registry import STAGE_ORDER

KEEP = ("failed", "all", "none")


def base_record(spec: TrialSpec) -> dict[str, Any]:
    return {**spec.describe(), "key": spec.key, "status": "done", "run_dir": spec.run_dir, "kept": False}


def crash_record(spec: TrialSpec, error: BaseException, seconds: float = 0.0) -> dict[str, Any]:
    """The record of a trial whose code raised: a failure at ``crash`` with the exception (it counts)."""
    where = traceback.extract_tb(error.__traceback__)[-1] if error.__traceback__ else None
    at = f" at {Path(where.filename).name}:{where.lineno}" if where else ""
    reason = f"{type(error).__name__}: {str(error).strip().splitlines()[0] if str(error).strip() else ''}"
    return {**base_record(spec), **TrialResult(spec.task, spec.seed, spec.run_dir, False, "crash",
                                               (reason + at)[:REASON_CHARS]).to_json(),
            "wall_seconds": round(seconds, 3), "stages": {}, "execution_stages": [], "rrc_iterations": None}


def _perturb_not_applicable(spec: TrialSpec) -> str | None:
    """Why the displacement device cannot act on this task's last-stage target, or None when it can."""
    if spec.condition.perturb_cm <= 0:
        return None
    cfg = spec.run_config().execute.sim.displace
    import numpy as np

    from omnimanip_cli.sim.tasks import get_task

    task = get_task(spec.task)
    name = cfg.object or task.expected_stages[-1][2]
    if name is None:
        return f"the last stage of {spec.task} has no passive object to displace"
    scene = task.build(np.random.default_rng(spec.seed))
    try:
        obj = scene.object(name)
    except KeyError:
        return f"{spec.task} has no object {name!r}"
    if not obj.body.free:
        return f"{name} is fixed or articulated (no free joint): it cannot be displaced"
    return None


def stage_outcomes(run: RunDir) -> dict[str, dict[str, Any]]:
    """Per pipeline stage: done / failed / not run, and its seconds (from the manifest)."""
    try:
        stages = run.read_manifest().stages
    except Exception:  # a trial that stopped before its manifest was written
        stages = {}
    out: dict[str, dict[str, Any]] = {}
    for name in STAGE_ORDER:
        rec = stages.get(name)
        out[name] = {"outcome": "not run" if rec is None else rec.status,
                     "seconds": None if rec is None or rec.duration_s is None else round(rec.duration_s, 3)}
    return out


def execution_stages(run: RunDir) -> list[dict[str, Any]]:
    path = run.stage_dir("execute") / "execution.json"
    if not path.is_file():
        return []
    return [{"index": s["stage_index"], "action": s["action"], "outcome": s["outcome"],
             "seconds": round(float(s["duration_s"]), 3), "replans": s.get("replans", 0),
             "message": (s.get("message") or "")[:REASON_CHARS]} for s in read_json(path).get("stages", [])]


def rrc_iterations(run: RunDir) -> list[int] | None:
    """RRC iterations per task stage (len(iterations) in rrc/rrc.json), None when rrc did not finish."""
    path = run.stage_dir("rrc") / "rrc.json"
    if not path.is_file():
        return None
    return [len(s.get("iterations", [])) for s in read_json(path).get("stages", [])]


def keep_run(keep: str, success: bool) -> bool:
    if keep not in KEEP:
        raise ValueError(f"--keep must be one of {', '.join(KEEP)}, got {keep!r}")
    return keep == "all" or (keep == "failed" and not success)


def run_spec(spec: TrialSpec) -> dict[str, Any]:
    """Run one trial and return its record (never raises for what the trial itself did)."""
    t0 = time.perf_counter()
    record = base_record(spec)
    try:
        why = _perturb_not_applicable(spec)
        if why is not None:
            return {**record, "status": "not_applicable", "success": False, "reason": why, "wall_seconds": 0.0}
        c = spec.condition
        result = run_trial(spec.task, spec.seed, Path(spec.run_dir), spec.run_config(), elevation=c.elevation,
                           image_size=spec.image_size, depth_noise=c.depth_noise, wrist=c.wrist)
        run = RunDir(Path(spec.run_dir))
        record.update(result.to_json())
        record.update(stages=stage_outcomes(run), execution_stages=execution_stages(run),
                      rrc_iterations=rrc_iterations(run), wall_seconds=round(time.perf_counter() - t0, 3))
    except Exception as e:  # noqa: BLE001 -- an unforeseen error is this trial's failure, not the benchmark's
        record = crash_record(spec, e, time.perf_counter() - t0)
    record["kept"] = keep_run(spec.keep, bool(record.get("success")))
    if not record["kept"]:
        shutil.rmtree(spec.run_dir, ignore_errors=True)
    return record
