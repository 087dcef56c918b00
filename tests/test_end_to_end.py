"""One short end-to-end episode: a simulated capture, all seven stages, the robot executing in MuJoCo."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from omnimanip_cli import runner
from omnimanip_cli.artifacts.models import ExecutionArtifact
from omnimanip_cli.artifacts.rundir import RunDir
from omnimanip_cli.artifacts.store import read_artifact
from omnimanip_cli.artifacts.validation import validate_run
from omnimanip_cli.config import RunConfig
from omnimanip_cli.sim.capture import capture
from omnimanip_cli.stages.registry import STAGE_ORDER


def test_pick_cup_on_dish_from_an_rgbd_capture_to_the_cup_in_the_air(tmp_path: Path) -> None:
    capture("pick_cup_on_dish", 0, tmp_path / "run", image_size=(320, 240))  # realsense depth noise
    run = RunDir(tmp_path / "run")
    results = runner.run_pipeline(run, RunConfig.model_validate({"viz": {"enabled": False}}), list(STAGE_ORDER))
    assert [r.outcome for r in results] == ["ran"] * len(STAGE_ORDER), [(r.stage, r.error) for r in results]
    ex = read_artifact(run.stage_dir("execute") / "execution.json", ExecutionArtifact)
    assert ex.success is True and ex.judged_by == "simulator" and ex.closed_loop
    assert [s.outcome for s in ex.stages] == ["success", "success"] and ex.replans == 0
    assert ex.tracking_error_mm is not None and ex.tracking_error_mm < 15.0
    with np.load(run.stage_dir("execute") / "log.npz") as log:
        assert set(log["objects"]) == {"cup", "dish"} and len(log["time"]) > 100
    assert "execute/execution.json" in validate_run(run)
