"""The primitives stage on a simulated capture (rules reasoner): points, directions, K_i per stage."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from omnimanip_cli.artifacts.models import ConstraintsArtifact, DirectionsArtifact, PointsArtifact, TaskPlanArtifact
from omnimanip_cli.artifacts.store import read_artifact, write_artifact
from omnimanip_cli.config import RunConfig
from omnimanip_cli.errors import StageFailed
from omnimanip_cli.runner import execute_stage
from omnimanip_cli.stages.base import StageContext
from omnimanip_cli.stages.primitives import STAGE
from tests.stages.perceived_runs import copy_run


@pytest.fixture
def base_run(cup_run):  # type: ignore[no-untyped-def]
    return cup_run


def test_constraints_per_stage_from_the_rules_reasoner(base_run, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    run = copy_run(base_run, tmp_path / "run")
    assert execute_stage(run, STAGE, RunConfig()).outcome == "ran"
    out = run.stage_dir("primitives")
    plan = read_artifact(run.stage_dir("segment") / "task_plan.json", TaskPlanArtifact)
    cons = read_artifact(out / "constraints.json", ConstraintsArtifact)
    points = read_artifact(out / "points.json", PointsArtifact)
    dirs = read_artifact(out / "directions.json", DirectionsArtifact)
    assert [s.action for s in cons.stages] == [s.action for s in plan.stages] == ["grasp", "lift"]
    grasp, lift = cons.stages
    assert grasp.candidates[0].kind == "grasp" and grasp.candidates[0].active.object is None
    top = lift.candidates[0]
    assert top.active.object == "cup" and top.passive.object == "dish"
    assert top.active.point == "cup/bottom_center" and top.passive.point == "dish/top_center"
    assert top.distance is not None and top.distance.along == "passive_direction" and top.distance.target > 0.1
    ids = {p.id for p in points.points}
    for st in cons.stages:
        for c in st.candidates:
            for prim in (c.active, c.passive):
                assert prim.point is None or prim.point in ids
    # every task object got the six signed axes, up first
    cup_dirs = [d for d in dirs.directions if d.object == "cup"]
    assert [d.id for d in cup_dirs][:6] == [f"cup/{a}" for a in ("+z", "-z", "+x", "-x", "+y", "-y")]
    assert (out / "images" / "cup_grid.png").is_file() and (out / "images" / "cup_arrows.png").is_file()
    assert all(np.isfinite(p.p_world).all() for p in points.points)


def test_a_cached_rerun_asks_nothing_twice(base_run, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    run = copy_run(base_run, tmp_path / "run")
    STAGE.run(StageContext(run=run, config=RunConfig(), out=tmp_path / "a"))
    before = sorted(p.name for p in run.reasoner_dir.glob("*.json"))
    STAGE.run(StageContext(run=run, config=RunConfig(), out=tmp_path / "b"))
    after = sorted(p.name for p in run.reasoner_dir.glob("*.json"))
    assert before == after and len(before) >= 4  # decompose + points, directions and constraints per stage
    a = (tmp_path / "a" / "constraints.json").read_text()
    assert a == (tmp_path / "b" / "constraints.json").read_text()


def test_uniform_sampling_gives_n_directions_per_object(base_run, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    run = copy_run(base_run, tmp_path / "run")
    config = RunConfig.model_validate({"primitives": {"direction_sampling": "uniform", "uniform_directions": 10}})
    STAGE.run(StageContext(run=run, config=config, out=tmp_path / "u"))
    dirs = read_artifact(tmp_path / "u" / "directions.json", DirectionsArtifact)
    assert dirs.sampling == "uniform"
    assert sum(d.object == "dish" and d.source == "uniform" for d in dirs.directions) == 10


def test_a_plan_object_without_a_pose_fails_naming_it(base_run, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    run = copy_run(base_run, tmp_path / "run")
    plan_path = run.stage_dir("segment") / "task_plan.json"
    plan = read_artifact(plan_path, TaskPlanArtifact)
    plan.objects[0].instance_id = 99
    write_artifact(plan_path, plan)
    with pytest.raises(StageFailed, match="instance 99"):
        STAGE.run(StageContext(run=run, config=RunConfig(), out=tmp_path / "x"))
