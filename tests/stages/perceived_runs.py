"""Test helper: the committed simulated capture run through segment, mesh and canonicalize once per session,
copied per test (the stages after canonicalize start from it)."""

from __future__ import annotations

import shutil
from pathlib import Path

from omnimanip_cli.artifacts.rundir import RunDir
from omnimanip_cli.config import RunConfig
from omnimanip_cli.runner import run_pipeline

FIXTURES = Path(__file__).resolve().parents[2] / "fixtures"


def canonicalized_run(root: Path, fixture: str = "sim_pick_cup_on_dish_s0", to: str = "canonicalize") -> RunDir:
    shutil.copytree(FIXTURES / fixture / "observation", root / "observation")
    run = RunDir(root)
    stages = ["segment", "mesh", "canonicalize", "primitives", "rrc", "solve", "execute"]
    results = run_pipeline(run, RunConfig(), stages[: stages.index(to) + 1])
    assert all(r.outcome == "ran" for r in results), [(r.stage, r.error) for r in results]
    return run


def copy_run(run: RunDir, dest: Path) -> RunDir:
    shutil.copytree(run.root, dest)
    return RunDir(dest)
