"""The mesh stage on a synthetic capture: closed PLYs in the world frame, flags instead of crashes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import trimesh

from omnimanip_cli.artifacts.io import read_ply
from omnimanip_cli.artifacts.models import InstancesArtifact, MeshesArtifact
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


def test_sparse_instance_is_flagged_not_fatal(segmented: RunDir, tmp_path: Path) -> None:
    run = copy_run(segmented, tmp_path / "run")
    config = RunConfig.model_validate({"mesh": {"completion": {"min_points": 400}}})
    meshes = run_mesh(run, config)
    flagged = [m for m in meshes.meshes if m.flagged]
    assert flagged and all(m.file == "" and "min_points" in m.flagged for m in flagged)
    assert any(m.file for m in meshes.meshes)


def test_all_instances_too_sparse_fails_the_stage(segmented: RunDir, tmp_path: Path) -> None:
    run = copy_run(segmented, tmp_path / "run")
    config = RunConfig.model_validate({"mesh": {"completion": {"min_points": 10 ** 7}}})
    with pytest.raises(StageFailed, match="no instance could be meshed"):
        run_mesh(run, config)


def test_segment_flag_is_carried(segmented: RunDir, tmp_path: Path) -> None:
    run = copy_run(segmented, tmp_path / "run")
    path = run.stage_dir("segment") / "instances.json"
    inst = read_artifact(path, InstancesArtifact)
    inst.instances[0].flagged = "seen by 1 pixel"
    write_artifact(path, inst)
    meshes = run_mesh(run)
    assert meshes.meshes[0].flagged and "1 pixel" in meshes.meshes[0].flagged


def test_triposr_without_weights_names_what_to_download(segmented: RunDir, tmp_path: Path) -> None:
    run = copy_run(segmented, tmp_path / "run")
    config = RunConfig.model_validate({"mesh": {"backend": "triposr"}})
    with pytest.raises(NotBuiltError, match="mesh.triposr.weights_path"):
        run_mesh(run, config)
