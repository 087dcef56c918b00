"""The solve stage on hand-made upstream artifacts: plan.json and trajectory.npz on success; on failure
exit 1 and plan.json alone, naming the stage and the loss or test that failed; bad input is exit 2."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from omnimanip_cli.artifacts.models import PlanArtifact
from omnimanip_cli.artifacts.rundir import RunDir
from omnimanip_cli.artifacts.store import read_artifact
from omnimanip_cli.artifacts.trajectory import PHASES, read_trajectory
from omnimanip_cli.config import RunConfig, resolve_config
from omnimanip_cli.errors import BadInputError
from omnimanip_cli.geometry.transforms import apply, pose
from omnimanip_cli.runner import execute_stage
from omnimanip_cli.stages.solve import STAGE as SOLVE
from tests.planning.scenes import (
    Obj,
    StageSpec,
    box_mesh,
    cup_and_dish,
    grasp_constraint,
    object_constraint,
    write_upstream,
)


def _solve(run: RunDir, config: RunConfig | None = None):
    return execute_stage(run, SOLVE, config or RunConfig())


def _failure(run: RunDir) -> PlanArtifact:
    files = sorted(p.name for p in run.stage_dir("solve").iterdir())
    assert files == ["plan.json"], files  # nothing else written
    plan = read_artifact(run.stage_dir("solve") / "plan.json", PlanArtifact)
    assert plan.failure is not None and plan.stages == []
    assert run.read_manifest().stages["solve"].status == "failed"
    return plan


@pytest.fixture(scope="module")
def solved(tmp_path_factory: pytest.TempPathFactory) -> RunDir:
    """pick_cup_on_dish solved once for the tests that only read the result."""
    run = write_upstream(tmp_path_factory.mktemp("solve") / "run", *cup_and_dish())
    result = _solve(run)
    assert result.outcome == "ran", result.error
    return run


def test_cup_on_dish_is_grasped_and_lifted(solved: RunDir) -> None:
    run = solved
    plan = read_artifact(run.stage_dir("solve") / "plan.json", PlanArtifact)
    traj = read_trajectory(run.stage_dir("solve") / "trajectory.npz")
    grasp, lift = plan.stages
    assert grasp.grasp is not None and grasp.held_object == "cup" and grasp.gripper == "close"
    assert grasp.violation.distance_cm is not None and grasp.violation.distance_cm <= 2.0
    # the stages' waypoint ranges tile the trajectory in order
    assert grasp.waypoints[0] == 0 and lift.waypoints[0] == grasp.waypoints[1] + 1
    assert lift.waypoints[1] == len(traj) - 1
    # the cup's bottom ends 15 cm above the dish top, within the 2 cm tolerance
    T_cup = np.asarray(lift.T_world_object_target)
    assert abs(T_cup[2, 3] - (0.012 + 0.15)) < 0.02 and lift.violation.distance_cm < 2.0
    assert np.allclose(T_cup, np.asarray(lift.target) @ np.asarray(lift.T_tcp_object), atol=1e-6)
    # the gripper opens on the approach, closes (ramped) at the grasp and stays closed
    phases = [PHASES[p] for p in traj.phase]
    close = [i for i, p in enumerate(phases) if p == "close"]
    assert traj.gripper[close[0] - 1] > 0.5 and traj.gripper[close[-1]] == 0.0
    assert np.all(traj.gripper[close[-1]:] == 0.0) and len(set(np.round(traj.gripper[close], 3))) > 5
    assert lift.losses["L_C"] < 1.0 and "L_collision" in lift.losses and "L_path" in lift.losses
    assert lift.optimizer == "torch" and lift.seconds > 0 and plan.seconds > 0
    assert traj.q is not None


def test_an_unreachable_grasp_fails_with_plan_json_only(tmp_path: Path) -> None:
    objs, stages = cup_and_dish()
    for o in objs:  # the dish and the cup 1.3 m away from the robot
        o.T_world_canon = o.T_world_canon.copy()
        o.T_world_canon[0, 3] += 0.8
    run = write_upstream(tmp_path / "run", objs, stages)
    result = _solve(run)
    assert result.outcome == "failed" and result.exit_code == 1
    plan = _failure(run)
    assert plan.failure.stage_index == 0 and "unreachable" in plan.failure.reason


def test_a_constraint_no_pose_satisfies_names_the_loss(tmp_path: Path) -> None:
    objs, stages = cup_and_dish()
    # the cup's bottom 5 cm under the dish: inside the table
    stages[1].constraint = object_constraint(1, "point_to_point", "cup", [0.0, 0.0, 0.0], [0.0, 0.0, 1.0], "dish",
                                             [0.0, 0.0, -0.05], [0.0, 0.0, 1.0], 0.0, 0.01)
    run = write_upstream(tmp_path / "run", objs, stages)
    result = _solve(run)
    assert result.outcome == "failed" and result.exit_code == 1
    plan = _failure(run)
    assert plan.failure.stage_index == 1
    assert "within tolerance" in plan.failure.reason and "L_collision" in plan.failure.reason


def test_an_object_without_antipodal_grasp_fails(tmp_path: Path) -> None:
    crate = Obj("crate", box_mesh((0.15, 0.15, 0.10)), pose(None, (0.5, 0.0, 0.0)))
    g = grasp_constraint(0, "crate", "centroid", [0.0, 0.0, 0.05], [0.0, 0.0, -1.0])
    run = write_upstream(tmp_path / "run", [crate], [StageSpec("grasp", None, "crate", g)])
    result = _solve(run)
    assert result.outcome == "failed" and result.exit_code == 1
    assert "antipodal" in _failure(run).failure.reason


def test_a_failure_replaces_earlier_outputs(solved: RunDir, tmp_path: Path) -> None:
    shutil.copytree(solved.root, tmp_path / "run")
    run = RunDir(tmp_path / "run")
    objs, stages = cup_and_dish()
    assert (run.stage_dir("solve") / "trajectory.npz").is_file()
    stages[1].constraint = object_constraint(1, "point_to_point", "cup", [0.0, 0.0, 0.0], [0.0, 0.0, 1.0], "dish",
                                             [0.0, 0.0, -0.05], [0.0, 0.0, 1.0], 0.0, 0.01)
    write_upstream(tmp_path / "run", objs, stages)
    assert _solve(run).outcome == "failed"
    _failure(run)  # the old trajectory is gone: it answered other inputs


def test_a_stage_rrc_failed_is_a_stage_failure(tmp_path: Path) -> None:
    objs, stages = cup_and_dish()
    stages[1].constraint = None
    run = write_upstream(tmp_path / "run", objs, stages)
    assert _solve(run).exit_code == 1
    assert "rrc accepted no constraint" in _failure(run).failure.reason


def test_missing_or_inconsistent_inputs_are_bad_input(tmp_path: Path) -> None:
    objs, stages = cup_and_dish()
    run = write_upstream(tmp_path / "run", objs, stages)
    (run.stage_dir("rrc") / "rrc.json").unlink()
    result = _solve(run)
    assert result.exit_code == 2 and "rrc.json" in result.error
    run2 = write_upstream(tmp_path / "run2", objs, stages)
    cons = run2.stage_dir("primitives") / "constraints.json"
    cons.write_text(cons.read_text().replace('"action": "lift"', '"action": "place"'))
    with pytest.raises(BadInputError, match="constraints.json"):
        from omnimanip_cli.stages.base import StageContext

        SOLVE.run(StageContext(run=run2, config=RunConfig(), out=tmp_path / "out"))


def test_heat_points_come_from_points_json(solved: RunDir) -> None:
    from omnimanip_cli.stages.solve import read_heat, read_stages

    objs, _ = cup_and_dish()
    heat = read_heat(solved, read_stages(solved))
    (point,) = heat["cup"]
    assert point.weight == 1.0  # the grasp stage's point
    assert np.allclose(point.position, apply(objs[0].T_world_canon, np.array([0.0, 0.0, 0.045])))


@pytest.mark.parametrize("optimizer", ["slsqp", "dual_annealing"])
def test_the_rekep_style_baselines_plan_the_same_stage(tmp_path: Path, optimizer: str) -> None:
    objs, stages = cup_and_dish()
    run = write_upstream(tmp_path / "run", objs, stages)
    config = resolve_config(None, [f"solve.optimizer={optimizer}", "solve.baseline.annealing_maxiter=5",
                                   "solve.baseline.annealing_maxfun=200"])
    assert _solve(run, config).outcome == "ran"
    lift = read_artifact(run.stage_dir("solve") / "plan.json", PlanArtifact).stages[1]
    assert lift.optimizer == optimizer and lift.violation.distance_cm < 2.0


def test_the_plan_is_logged(solved: RunDir, tmp_path: Path) -> None:
    from omnimanip_cli.viz.recorder import Recorder

    rec = Recorder(tmp_path / "rec.rrd")
    SOLVE.log(solved, rec)
    rec.close()
    assert (tmp_path / "rec.rrd").stat().st_size > 0
