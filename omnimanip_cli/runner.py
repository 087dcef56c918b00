"""The stage runner: runs stages in their fixed order, skipping those that are up to date.

A stage is up to date when its manifest record says ``done`` and its params hash, input hashes and
output hashes all match what is on disk now. Outputs are written into a staging folder and swapped
into place only when the stage succeeds, so a killed stage leaves the last good artifacts.
"""

from __future__ import annotations

import datetime as _dt
import os
import shutil
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from omnimanip_cli.artifacts.io import sha256_json, write_text_atomic
from omnimanip_cli.artifacts.lock import RunLock
from omnimanip_cli.artifacts.models import ManifestArtifact, StageRecord
from omnimanip_cli.artifacts.rundir import RunDir
from omnimanip_cli.config import RunConfig
from omnimanip_cli.errors import ArtifactError, BadInputError, StageFailed
from omnimanip_cli.stages.base import Stage, StageContext
from omnimanip_cli.stages.registry import STAGE_ORDER, get_stage

Outcome = Literal["ran", "up_to_date", "failed"]


@dataclass
class Staleness:
    stale: bool
    reason: str


@dataclass
class StageRun:
    stage: str
    outcome: Outcome
    duration_s: float = 0.0
    error: str | None = None
    exit_code: int = 0


def params_hash(stage: Stage, config: RunConfig) -> str:
    return sha256_json({s: config.section(s) for s in stage.sections})


def input_hashes(run: RunDir, stage: Stage, config: RunConfig) -> dict[str, str]:
    out: dict[str, str] = {}
    for req in stage.reads(config):
        folder = run.observation if req == "observation" else run.root / req
        out.update(run.hash_tree(folder))
    return out


def check_stage(run: RunDir, stage: Stage, config: RunConfig, manifest: ManifestArtifact) -> Staleness:
    rec = manifest.stages.get(stage.name)
    if rec is None:
        return Staleness(True, "never ran")
    if rec.status == "running":
        return Staleness(True, f"interrupted (was running as pid {rec.pid})")
    if rec.status == "failed":
        return Staleness(True, "failed last time")
    if rec.params_hash != params_hash(stage, config):
        return Staleness(True, f"config changed ({', '.join(stage.sections)})")
    now_inputs = input_hashes(run, stage, config)
    if rec.inputs != now_inputs:
        changed = sorted(k for k in rec.inputs.keys() | now_inputs.keys() if rec.inputs.get(k) != now_inputs.get(k))
        more = f" and {len(changed) - 1} more" if len(changed) > 1 else ""
        return Staleness(True, f"inputs changed ({changed[0]}{more})")
    if rec.outputs != run.hash_tree(run.stage_dir(stage.name)):
        return Staleness(True, "outputs changed or missing")
    return Staleness(False, "up to date")


def _now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")


def _update_stamp(run: RunDir, stage: str, outputs: dict[str, str]) -> None:
    """RUN/.stamps/<stage> changes (content and mtime) only when the stage's outputs change: make's view."""
    path = run.stamps_dir / stage
    content = sha256_json(outputs) + "\n"
    if not path.exists() or path.read_text() != content:
        write_text_atomic(path, content)


def refresh_stamps(run: RunDir, config: RunConfig) -> None:
    """Make stamps for the observation and for each stage's params, so make sees what changed."""
    _update_stamp(run, "observation", run.hash_tree(run.observation))
    for name in STAGE_ORDER:
        stage = get_stage(name)
        path = run.stamps_dir / f"{name}.params"
        content = params_hash(stage, config) + "\n"
        if not path.exists() or path.read_text() != content:
            write_text_atomic(path, content)


def _swap_in(run: RunDir, stage: str) -> None:
    staging, final = run.staging_dir(stage), run.stage_dir(stage)
    trash = run.root / f".trash-{stage}"
    shutil.rmtree(trash, ignore_errors=True)
    if final.exists():
        os.replace(final, trash)
    os.replace(staging, final)
    shutil.rmtree(trash, ignore_errors=True)


def execute_stage(run: RunDir, stage: Stage, config: RunConfig,
                  progress: Callable[[str], None] = lambda m: None) -> StageRun:
    """Run one stage unconditionally and record it in the manifest (the caller holds the lock)."""
    manifest = run.read_manifest()
    inputs = input_hashes(run, stage, config)
    rec = StageRecord(status="running", backend=stage.backend(config), params_hash=params_hash(stage, config),
                      inputs=inputs, outputs={}, started_at=_now(), pid=os.getpid())
    manifest.stages[stage.name] = rec
    run.write_manifest(manifest)
    staging = run.staging_dir(stage.name)
    shutil.rmtree(staging, ignore_errors=True)
    staging.mkdir(parents=True)
    t0 = time.perf_counter()
    error: str | None = None
    code = 0
    try:
        stage.run(StageContext(run=run, config=config, out=staging, progress=progress))
        _swap_in(run, stage.name)
    except StageFailed as e:
        error, code = str(e), e.exit_code
        if e.keep_outputs:
            _swap_in(run, stage.name)
    except ArtifactError as e:
        error, code = str(e), e.exit_code
    except Exception as e:  # an algorithm bug: record it, fail the stage, keep the old outputs
        error, code = f"{type(e).__name__}: {e}\n{traceback.format_exc(limit=6)}", 1
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    duration = time.perf_counter() - t0
    manifest = run.read_manifest()
    if error is None:
        outputs = run.hash_tree(run.stage_dir(stage.name))
        manifest.stages[stage.name] = rec.model_copy(update=dict(status="done", outputs=outputs,
                                                                 duration_s=round(duration, 3), pid=None))
        run.write_manifest(manifest)
        _update_stamp(run, stage.name, outputs)
        return StageRun(stage.name, "ran", duration)
    manifest.stages[stage.name] = rec.model_copy(update=dict(status="failed", duration_s=round(duration, 3),
                                                             error=error.strip(), pid=None))
    run.write_manifest(manifest)
    return StageRun(stage.name, "failed", duration, error=error.strip(), exit_code=code)


def select_stages(from_stage: str | None, to_stage: str | None) -> list[str]:
    for name, flag in ((from_stage, "--from"), (to_stage, "--to")):
        if name is not None and name not in STAGE_ORDER:
            raise BadInputError(None, f"unknown stage {name!r} (stages: {', '.join(STAGE_ORDER)})", field=flag)
    lo = STAGE_ORDER.index(from_stage) if from_stage else 0
    hi = STAGE_ORDER.index(to_stage) if to_stage else len(STAGE_ORDER) - 1
    if lo > hi:
        raise BadInputError(None, f"--from {from_stage} comes after --to {to_stage}", field="--from")
    return list(STAGE_ORDER[lo:hi + 1])


def require_upstream(run: RunDir, stage: Stage, manifest: ManifestArtifact) -> None:
    """A single stage needs the stages it reads to have run successfully."""
    for req in stage.requires:
        if req in STAGE_ORDER:
            rec = manifest.stages.get(req)
            if rec is None or rec.status != "done" or not run.stage_dir(req).is_dir():
                raise BadInputError(run.stage_dir(req), f"stage {req!r} has not run successfully; run "
                                    f"`omnimanip run {run.root} --to {req}` first", field=req)


def run_pipeline(run: RunDir, config: RunConfig, stages: list[str], *, force_from: str | None = None,
                 force: bool = False, progress: Callable[[str], None] = lambda m: None,
                 on_stage: Callable[[StageRun, str], None] = lambda r, why: None,
                 record: Callable[[RunDir, RunConfig], None] | None = None) -> list[StageRun]:
    """Run ``stages`` in order; stop at the first failure. The caller holds the lock."""
    run.require_observation()
    results: list[StageRun] = []
    forced = False
    for name in stages:
        stage = get_stage(name)
        forced = forced or force or (force_from == name)
        manifest = run.read_manifest()
        require_upstream(run, stage, manifest)
        state = check_stage(run, stage, config, manifest)
        if not forced and not state.stale:
            r = StageRun(name, "up_to_date")
            results.append(r)
            on_stage(r, state.reason)
            continue
        why = "forced" if forced else state.reason
        r = execute_stage(run, stage, config, progress)
        results.append(r)
        on_stage(r, why)
        if record is not None and r.outcome == "ran":
            record(run, config)
        if r.outcome == "failed":
            break
    return results


def locked(run: RunDir) -> RunLock:
    return RunLock(run.root)


def config_for_run(run: RunDir, config_file: Path | None, overrides: list[str]) -> RunConfig:
    """The config a command uses: --config FILE, else the run's config.yaml, else defaults; then --set."""
    from omnimanip_cli.config import resolve_config

    base = config_file if config_file is not None else (run.config_path if run.config_path.exists() else None)
    return resolve_config(base, overrides)
