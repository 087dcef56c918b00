"""The end-to-end trial loop: per-stage failure counts with reasons, groups, one real trial, the CLI."""

from __future__ import annotations

import json
from pathlib import Path

from typer.testing import CliRunner

from omnimanip_cli.artifacts.rundir import RunDir
from omnimanip_cli.bench.trials import TrialResult, report, run_trial, summarise
from omnimanip_cli.cli import app
from omnimanip_cli.config import RunConfig
from omnimanip_cli.stages.registry import STAGE_ORDER


def trial(task: str, seed: int, success: bool, stage: str | None = None, reason: str = "",
          plan: float = 2.0, exe: float = 5.0) -> TrialResult:
    return TrialResult(task=task, seed=seed, run_dir="x", success=success, failed_stage=stage, reason=reason,
                       planning_seconds=plan, execution_seconds=exe)


def test_failures_are_counted_per_stage_with_their_reasons() -> None:
    results = [trial("insert_pen", 0, True), trial("insert_pen", 1, False, "rrc", "no constraint passed"),
               trial("insert_pen", 2, False, "rrc", "no constraint passed"),
               trial("insert_pen", 3, False, "execute stage 1 (insert)", "pen left the gripper", exe=7.0)]
    s = summarise(results)
    assert s["trials"] == 4 and s["successes"] == 1 and s["success_rate"] == 0.25
    assert s["failures"]["rrc"] == {"count": 2, "reasons": {"no constraint passed": 2}}
    assert list(s["failures"]) == ["rrc", "execute stage 1 (insert)"]  # most frequent first
    assert s["execution_seconds"]["max"] == 7.0 and s["planning_seconds"]["median"] == 2.0


def test_the_report_groups_rigid_and_articulated_tasks() -> None:
    out = report([trial("pour_tea", 0, True), trial("open_jar", 0, False, "solve", "unreachable"),
                  trial("open_jar", 1, True)], {"seeds": [0, 1]})
    assert out["groups"]["rigid"]["success_rate"] == 1.0 and out["groups"]["articulated"]["success_rate"] == 0.5
    assert out["overall"]["successes"] == 2 and len(out["trials"]) == 3
    json.dumps(out)  # JSON as it is


def test_a_trial_captures_runs_every_stage_and_says_where_it_stopped(tmp_path: Path) -> None:
    r = run_trial("press_red_button", 3, tmp_path / "t", RunConfig.model_validate({"viz": {"enabled": False}}),
                  elevation=45.0, image_size=(160, 120))
    run = RunDir(tmp_path / "t")
    manifest = run.read_manifest()
    assert (run.sim_dir / "scene.json").is_file() and "segment" in r.stage_seconds
    if r.success:
        assert manifest.stages["execute"].status == "done"
    else:
        stage = r.failed_stage.split()[0] if r.failed_stage else None
        assert stage in STAGE_ORDER and manifest.stages[stage].status == "failed"
        assert r.reason and r.reason.split(":")[0] in (manifest.stages[stage].error or "")


def test_the_cli_refuses_an_unknown_task() -> None:
    res = CliRunner().invoke(app, ["bench", "--tasks", "make_coffee", "--trials", "1"])
    assert res.exit_code == 2 and "make_coffee" in res.output
