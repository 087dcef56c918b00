"""The execute stage on a hand-made planned run: the python backend, exit codes, kept records, rerun log."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import omnimanip_cli
from omnimanip_cli import runner
from omnimanip_cli.artifacts.io import write_ply_atomic
from omnimanip_cli.artifacts.models import (
    ExecutionArtifact,
    InstancesArtifact,
    ManifestArtifact,
    ObjectPose,
    PlanArtifact,
    PlanObject,
    PlanStage,
    PosesArtifact,
    StageRecord,
    SupportPlane,
    TaskPlanArtifact,
)
from omnimanip_cli.artifacts.observation import write_observation
from omnimanip_cli.artifacts.rundir import RunDir
from omnimanip_cli.artifacts.store import read_artifact, write_artifact
from omnimanip_cli.artifacts.trajectory import write_trajectory
from omnimanip_cli.config import resolve_config
from omnimanip_cli.environment.protocol import Observation
from omnimanip_cli.errors import BadInputError
from omnimanip_cli.stages.execute import STAGE
from tests.conftest import synthetic_frame
from tests.environment.fakes import FakeEnvironment, block_mesh, pad_mesh, pick_and_place_plan


def planned_run(root: Path) -> RunDir:
    """A run whose stages up to solve are recorded as done, with the fakes' pick-and-place plan."""
    write_observation(root, Observation("put the block on the tray", {"front": synthetic_frame()}))
    run = RunDir(root)
    plan = pick_and_place_plan()
    seg, canon, solve = run.stage_dir("segment"), run.stage_dir("canonicalize"), run.stage_dir("solve")
    write_artifact(seg / "instances.json", InstancesArtifact(
        backend="test", plane=SupportPlane(normal=[0.0, 0.0, 1.0], offset=0.0, inliers=100), instances=[]))
    write_artifact(seg / "task_plan.json", TaskPlanArtifact(
        instruction="put the block on the tray", reasoner="test",
        objects=[PlanObject(instance_id=1, label="block", role="active"),
                 PlanObject(instance_id=2, label="pad", role="passive")],
        stages=[PlanStage(index=0, action="grasp", active=None, passive="block"),
                PlanStage(index=1, action="place", active="block", passive="pad")]))
    poses = []
    for i, (label, mesh, xy) in enumerate((("block", block_mesh(), (0.5, 0.0)), ("pad", pad_mesh(), (0.5, 0.2)),
                                           ("instance_3", block_mesh(), (0.3, -0.2)))):  # a distractor
        write_ply_atomic(canon / f"{label}_canonical.ply", mesh.vertices, mesh.faces)
        T = np.eye(4)
        T[:2, 3] = xy
        poses.append(ObjectPose(instance_id=i + 1, label=label, T_world_canon=T.tolist(), extents=[0.05, 0.03, 0.04],
                                symmetry="none", up_axis=[0.0, 0.0, 1.0], file=f"canonicalize/{label}_canonical.ply"))
    write_artifact(canon / "poses.json", PosesArtifact(backend="test", objects=poses))
    write_artifact(solve / "plan.json", PlanArtifact(optimizer="test", stages=plan.steps))
    write_trajectory(solve / "trajectory.npz", plan.trajectory)
    manifest = ManifestArtifact(stages={name: StageRecord(status="done", params_hash="test", started_at="now")
                                        for name in ("segment", "mesh", "canonicalize", "primitives", "rrc", "solve")})
    for name in ("mesh", "primitives", "rrc"):
        run.stage_dir(name).mkdir(parents=True, exist_ok=True)
    run.write_manifest(manifest)
    return run


class JudgedFake(FakeEnvironment):
    def success(self) -> bool:
        return True


FAST = ["execute.settle_seconds=0", "execute.tracking.rate_hz=2"]


def test_the_python_api_executes_in_a_handed_in_environment(tmp_path: Path) -> None:
    run = planned_run(tmp_path / "run")
    env = JudgedFake()
    result = omnimanip_cli.execute(run.root, env, overrides=FAST)
    assert result.success is True and result.judged_by == "environment" and result.backend == "python"
    assert [s.outcome for s in result.stages] == ["success", "success"]
    assert not env.closed  # the caller's environment stays open
    assert run.read_manifest().stages["execute"].status == "done"
    with np.load(run.stage_dir("execute") / "log.npz") as z:
        assert z["T_tcp"].shape[1:] == (4, 4) and len(z["time"]) == len(env.commands)


def test_an_unreachable_command_fails_the_stage_with_exit_1_and_keeps_the_record(tmp_path: Path) -> None:
    run = planned_run(tmp_path / "run")
    env = FakeEnvironment(unreachable=lambda T: T[1, 3] > 0.1)
    config = resolve_config(None, ["execute.backend=python", *FAST])
    r = runner.execute_stage(run, STAGE, config, environment=lambda: env)
    assert r.outcome == "failed" and r.exit_code == 1
    assert "refused a command" in (r.error or "") and "out of reach" in (r.error or "")
    record = run.read_manifest().stages["execute"]
    assert record.status == "failed" and "execute/execution.json" in record.outputs
    ex = read_artifact(run.stage_dir("execute") / "execution.json", ExecutionArtifact)
    assert ex.success is None and ex.judged_by == "none"
    assert [s.outcome for s in ex.stages] == ["success", "failure"]
    # the API hands back the same record
    again = omnimanip_cli.execute(run.root, FakeEnvironment(unreachable=lambda T: T[1, 3] > 0.1), overrides=FAST)
    assert again.stages[1].outcome == "failure"


def test_the_python_backend_needs_an_environment(tmp_path: Path) -> None:
    run = planned_run(tmp_path / "run")
    config = resolve_config(None, ["execute.backend=python"])
    r = runner.execute_stage(run, STAGE, config)
    assert r.outcome == "failed" and r.exit_code == 2 and "omnimanip_cli.execute" in (r.error or "")


def test_the_sim_backend_needs_a_captured_scene(tmp_path: Path) -> None:
    run = planned_run(tmp_path / "run")
    r = runner.execute_stage(run, STAGE, resolve_config(None, []))
    assert r.exit_code == 2 and "scene.json" in (r.error or "")


def test_the_plan_holds_the_task_objects_to_track_and_the_others_apart(tmp_path: Path) -> None:
    from omnimanip_cli.stages.execute import load_execution_plan

    plan = load_execution_plan(planned_run(tmp_path / "run"))
    assert sorted(plan.objects) == ["block", "pad"] and sorted(plan.others) == ["instance_3"]
    assert np.allclose(plan.others["instance_3"].T_world_object[:2, 3], [0.3, -0.2])


def test_a_failed_solve_is_reported_not_executed(tmp_path: Path) -> None:
    from omnimanip_cli.artifacts.models import PlanFailure
    from omnimanip_cli.errors import StageFailed
    from omnimanip_cli.stages.execute import load_execution_plan

    run = planned_run(tmp_path / "run")
    write_artifact(run.stage_dir("solve") / "plan.json", PlanArtifact(
        optimizer="test", stages=[], failure=PlanFailure(stage_index=1, reason="no collision-free pose")))
    with pytest.raises(StageFailed, match="no collision-free pose"):
        load_execution_plan(run)


def test_a_trajectory_with_stages_the_plan_lacks_is_bad_input(tmp_path: Path) -> None:
    from omnimanip_cli.stages.execute import load_execution_plan

    run = planned_run(tmp_path / "run")
    plan = read_artifact(run.stage_dir("solve") / "plan.json", PlanArtifact)
    write_artifact(run.stage_dir("solve") / "plan.json", plan.model_copy(update={"stages": plan.stages[:1]}))
    with pytest.raises(BadInputError, match="trajectory"):
        load_execution_plan(run)


def test_the_episode_is_logged_on_a_timeline(tmp_path: Path) -> None:
    from omnimanip_cli.viz.recorder import Recorder, recording_entity_paths

    run = planned_run(tmp_path / "run")
    omnimanip_cli.execute(run.root, JudgedFake(), overrides=FAST)
    path = tmp_path / "execute.rrd"
    rec = Recorder(path)
    STAGE.log(run, rec)
    rec.close()
    entities = set(recording_entity_paths(path))
    assert {"/execute/tcp", "/execute/target", "/execute/summary", "/execute/gripper/opening",
            "/execute/objects/block/mesh"} <= entities
