"""Test helpers for the stage tests: a synthetic run directory, segmented, copied per test."""

from __future__ import annotations

import shutil
from pathlib import Path

from omnimanip_cli.artifacts.observation import write_observation
from omnimanip_cli.artifacts.rundir import RunDir
from omnimanip_cli.config import RunConfig
from omnimanip_cli.perception.synthetic import demo_observation
from omnimanip_cli.stages.base import StageContext
from omnimanip_cli.stages.segment import STAGE as SEGMENT


def synthetic_run(root: Path, seed: int = 0) -> RunDir:
    obs, _, _ = demo_observation(seed)
    write_observation(root, obs)
    return RunDir(root)


def segmented_run(root: Path, seed: int = 0) -> RunDir:
    """A synthetic run whose segment stage has run (instances, masks, marks, task plan)."""
    run = synthetic_run(root, seed)
    SEGMENT.run(StageContext(run=run, config=RunConfig(), out=run.stage_dir("segment")))
    return run


def copy_run(run: RunDir, dest: Path) -> RunDir:
    shutil.copytree(run.root, dest)
    return RunDir(dest)
