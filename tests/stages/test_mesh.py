"""The mesh stage on a synthetic capture: closed PLYs in the world frame, flags instead of crashes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import trimesh

from omnimanip_cli.artifacts.io import read_ply
from omnimanip_cli.artifacts.models import InstancesArtifact, MeshesArtifact, TaskPlanArtifact
from omnimanip_cli.artifacts.rundir import RunDir
from omnimanip_cli.artifacts.store import read_artifact, write_artifact
from omnimanip_cli.config import RunConfig
from omnimanip_cli.errors import NotBuiltError, StageFailed
from omnimanip_cli.stages.base import StageContext
from omnimanip_cli.stages.mesh import STAGE as MESH
from tests.stages.runs import copy_run, segmented_run


@pytest.fixture(scope="module")
def segmented(tmp_path_factory: pytest.TempPathFactory) -> RunDir:
    return segmented_run(tmp_path_factory.mktemp("mesh") / "run")


def run_mesh(run: RunDir, config: RunConfig | None = None) -> MeshesArtifact:
    out = run.stage_dir("mesh")
    out.mkdir(exist_ok=True)
    MESH.run(StageContext(run=run, config=config or RunConfig(), out=out))
    return read_artifact(out / "meshes.json", MeshesArtifact)


def test_every_instance_gets_a_closed_world_mesh(segmented: RunDir, tmp_path: Path) -> None:
    run = copy_run(segmented, tmp_path / "run")
    meshes = run_mesh(run)
    assert meshes.backend == "completion" and len(meshes.meshes) == 3
    inst = {i.id: i for i in read_artifact(run.stage_dir("segment") / "instances.json", InstancesArtifact).instances}
    for entry in meshes.meshes:
        assert entry.flagged is None and entry.watertight and entry.completion in ("rotational", "mirror")
        v, f = read_ply(run.root / entry.file)
        assert trimesh.Trimesh(v, f).is_watertight
        centre = np.asarray(inst[entry.instance_id].center)
        assert np.linalg.norm(v.mean(axis=0)[:2] - centre[:2]) < 0.03  # world frame, where the object is


def _flag(run: RunDir, instance_id: int, why: str) -> None:
    path = run.stage_dir("segment") / "instances.json"
    inst = read_artifact(path, InstancesArtifact)
    next(i for i in inst.instances if i.id == instance_id).flagged = why
    write_artifact(path, inst)


def _cup_id(run: RunDir) -> int:
    plan = read_artifact(run.stage_dir("segment") / "task_plan.json", TaskPlanArtifact)
    return next(o.instance_id for o in plan.objects if o.label == "cup")


def test_entries_carry_the_plan_label_and_role(segmented: RunDir, tmp_path: Path) -> None:
    run = copy_run(segmented, tmp_path / "run")
    meshes = run_mesh(run)
    by_id = {m.instance_id: m for m in meshes.meshes}
    cup = _cup_id(run)
    other = next(i for i in by_id if i != cup)
    assert by_id[cup].label == "cup" and by_id[cup].role == "both" and by_id[cup].file == "mesh/cup.ply"
    assert by_id[other].role is None and by_id[other].file == f"mesh/instance_{other}.ply"


def test_plan_labels_are_spelled_as_in_the_plan_and_files_are_safe(segmented: RunDir, tmp_path: Path) -> None:
    run = copy_run(segmented, tmp_path / "run")
    path = run.stage_dir("segment") / "task_plan.json"
    plan = read_artifact(path, TaskPlanArtifact)
    plan.objects[0].label = "recycling bin"
    write_artifact(path, plan)
    entry = next(m for m in run_mesh(run).meshes if m.instance_id == plan.objects[0].instance_id)
    assert entry.label == "recycling bin" and entry.file == "mesh/recycling_bin.ply"


def test_a_flagged_obstacle_is_listed_not_fatal(segmented: RunDir, tmp_path: Path) -> None:
    run = copy_run(segmented, tmp_path / "run")
    obstacle = max(i for i in (1, 2, 3) if i != _cup_id(run))
    _flag(run, obstacle, "seen by 1 pixel")
    entry = next(m for m in run_mesh(run).meshes if m.instance_id == obstacle)
    assert entry.file == "" and "1 pixel" in entry.flagged


def test_a_task_object_without_a_mesh_fails_the_stage_naming_it(segmented: RunDir, tmp_path: Path) -> None:
    run = copy_run(segmented, tmp_path / "run")
    cup = _cup_id(run)
    _flag(run, cup, "cut by the image border in every camera that sees it: partly out of view")
    with pytest.raises(StageFailed, match=rf"'cup' \(instance {cup}, both\): segment flagged it: cut by the image"):
        run_mesh(run)
    config = RunConfig.model_validate({"mesh": {"completion": {"min_points": 10 ** 7}}})
    with pytest.raises(StageFailed, match="'cup'.*fewer than min_points"):
        run_mesh(copy_run(segmented, tmp_path / "run2"), config)


def test_triposr_without_weights_names_what_to_download(segmented: RunDir, tmp_path: Path) -> None:
    run = copy_run(segmented, tmp_path / "run")
    config = RunConfig.model_validate({"mesh": {"backend": "triposr"}})
    with pytest.raises(NotBuiltError, match="mesh.triposr.weights_path"):
        run_mesh(run, config)
