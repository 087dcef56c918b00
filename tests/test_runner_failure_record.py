"""A failed stage may leave a failure record (StageFailed.record): the runner keeps those files, and only
those, as the stage's folder; without a record the last good outputs stay."""

from __future__ import annotations

from pathlib import Path

from omnimanip_cli.artifacts.rundir import RunDir
from omnimanip_cli.config import RunConfig
from omnimanip_cli.errors import StageFailed
from omnimanip_cli.runner import execute_stage
from omnimanip_cli.stages.base import Stage, StageContext
from omnimanip_cli.viz.recorder import Recorder


class Flaky(Stage):
    name = "solve"
    requires = ("observation",)
    sections = ("solve",)

    def __init__(self, mode: str) -> None:
        self.mode = mode

    def run(self, ctx: StageContext) -> None:
        (ctx.out / "result.txt").write_text(self.mode)
        (ctx.out / "sub").mkdir()
        (ctx.out / "sub" / "part.txt").write_text("partial")
        if self.mode == "ok":
            return
        (ctx.out / "record.json").write_text('{"failure": "why"}')
        raise StageFailed("it failed", record=("record.json",) if self.mode == "record" else ())

    def log(self, run: RunDir, rec: Recorder) -> None:
        return None


def test_a_failure_record_replaces_the_outputs_and_nothing_else_is_kept(run_dir: Path) -> None:
    run = RunDir(run_dir)
    assert execute_stage(run, Flaky("ok"), RunConfig()).outcome == "ran"
    plain = execute_stage(run, Flaky("plain"), RunConfig())
    assert plain.outcome == "failed" and plain.exit_code == 1
    assert (run.stage_dir("solve") / "result.txt").read_text() == "ok"  # the last good outputs stay
    recorded = execute_stage(run, Flaky("record"), RunConfig())
    assert recorded.outcome == "failed" and "it failed" in recorded.error
    assert sorted(p.name for p in run.stage_dir("solve").rglob("*")) == ["record.json"]
    assert run.read_manifest().stages["solve"].status == "failed"
    assert not run.staging_dir("solve").exists()
