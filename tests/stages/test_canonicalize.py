"""The canonicalize stage on a synthetic capture: frames, extents, canonical meshes, log."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from omnimanip_cli.artifacts.io import read_ply
from omnimanip_cli.artifacts.models import MeshesArtifact, PosesArtifact
from omnimanip_cli.artifacts.rundir import RunDir
from omnimanip_cli.artifacts.store import read_artifact
from omnimanip_cli.config import RunConfig
from omnimanip_cli.errors import NotBuiltError
from omnimanip_cli.stages.base import StageContext
from omnimanip_cli.stages.canonicalize import STAGE as CANON
from omnimanip_cli.stages.mesh import STAGE as MESH
from tests.stages.runs import copy_run, segmented_run


@pytest.fixture(scope="module")
def segmented(tmp_path_factory: pytest.TempPathFactory) -> RunDir:
    return segmented_run(tmp_path_factory.mktemp("canon") / "run", seed=1)


def run_mesh(run: RunDir) -> MeshesArtifact:
    out = run.stage_dir("mesh")
    out.mkdir(exist_ok=True)
    MESH.run(StageContext(run=run, config=RunConfig(), out=out))
    return read_artifact(out / "meshes.json", MeshesArtifact)


def run_canon(run: RunDir, config: RunConfig | None = None) -> PosesArtifact:
    out = run.stage_dir("canonicalize")
    out.mkdir(exist_ok=True)
    CANON.run(StageContext(run=run, config=config or RunConfig(), out=out))
    return read_artifact(out / "poses.json", PosesArtifact)


def test_poses_are_upright_rigid_and_match_the_canonical_meshes(segmented: RunDir, tmp_path: Path) -> None:
    run = copy_run(segmented, tmp_path / "run")
    run_mesh(run)
    poses = run_canon(run)
    assert len(poses.objects) == 3
    for pose in poses.objects:
        T = np.asarray(pose.T_world_canon)
        assert np.allclose(T[:3, :3].T @ T[:3, :3], np.eye(3), atol=1e-6)
        assert np.linalg.det(T[:3, :3]) > 0.99 and T[2, 2] > 0.999
        v, _ = read_ply(run.root / pose.file)
        assert np.allclose(np.ptp(v, axis=0), pose.extents, atol=0.01)
        assert abs(v[:, 2].min()) < 0.01  # origin on the support plane
    assert {p.symmetry for p in poses.objects} <= {"rotational", "bilateral", "none"}
    assert "rotational" in {p.symmetry for p in poses.objects}  # the can


def test_poses_carry_label_and_role_and_a_lost_task_object_fails(segmented: RunDir, tmp_path: Path) -> None:
    from omnimanip_cli.artifacts.store import write_artifact
    from omnimanip_cli.errors import StageFailed

    run = copy_run(segmented, tmp_path / "run")
    meshes = run_mesh(run)
    poses = {p.instance_id: p for p in run_canon(run).objects}
    assert poses[2].label == "cup" and poses[2].role == "both" and poses[1].role is None
    plan_entry = next(m for m in meshes.meshes if m.instance_id == 2)
    plan_entry.file, plan_entry.flagged = "", "too few points"
    write_artifact(run.stage_dir("mesh") / "meshes.json", meshes)
    with pytest.raises(StageFailed, match=r"without a pose: 'cup' \(instance 2, both\): no mesh \(too few points\)"):
        run_canon(run)


def test_genpose_is_not_built_and_says_so(segmented: RunDir, tmp_path: Path) -> None:
    run = copy_run(segmented, tmp_path / "run")
    run_mesh(run)
    with pytest.raises(NotBuiltError, match="genpose backend is not built"):
        run_canon(run, RunConfig.model_validate({"canonicalize": {"backend": "genpose"}}))


def test_log_draws_axes_and_meshes(segmented: RunDir, tmp_path: Path) -> None:
    from omnimanip_cli.viz.recorder import Recorder, recording_entity_paths

    run = copy_run(segmented, tmp_path / "run")
    run_mesh(run)
    run_canon(run)
    rec = Recorder(tmp_path / "rec.rrd")
    MESH.log(run, rec)
    CANON.log(run, rec)
    rec.close()
    paths = recording_entity_paths(tmp_path / "rec.rrd")
    assert any(p.startswith("/canonicalize/") and p.endswith("/axes") for p in paths)
    assert any(p.startswith("/mesh/") for p in paths)
