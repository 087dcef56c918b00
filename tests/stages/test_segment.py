"""The segment stage on a synthetic capture: artifacts written, plan from the reasoner, bad input."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from omnimanip_cli.artifacts.io import read_image, read_npz
from omnimanip_cli.artifacts.models import InstancesArtifact, TaskPlanArtifact
from omnimanip_cli.artifacts.observation import write_observation
from omnimanip_cli.artifacts.rundir import RunDir
from omnimanip_cli.artifacts.store import read_artifact
from omnimanip_cli.config import RunConfig
from omnimanip_cli.environment.protocol import Observation
from omnimanip_cli.errors import StageFailed
from omnimanip_cli.perception.synthetic import SyntheticScene, render_views
from omnimanip_cli.stages.base import StageContext
from omnimanip_cli.stages.segment import STAGE
from tests.stages.runs import synthetic_run


def run_segment(run: RunDir, out: Path, config: RunConfig | None = None) -> None:
    out.mkdir(parents=True, exist_ok=True)
    STAGE.run(StageContext(run=run, config=config or RunConfig(), out=out))


def test_segment_writes_instances_masks_marks_and_plan(tmp_path: Path) -> None:
    run = synthetic_run(tmp_path / "run")
    out = tmp_path / "run" / "segment"
    run_segment(run, out)
    plan = read_artifact(out / "task_plan.json", TaskPlanArtifact)
    assert any(o.label == "cup" for o in plan.objects)
    inst = read_artifact(out / "instances.json", InstancesArtifact)
    assert inst.backend == "geometric" and len(inst.instances) == 3 and inst.plane is not None
    for cam in ("cam0", "cam1"):
        labels = read_npz(out / f"masks_{cam}.npz", "labels", ndim=2, dtype=np.int32)
        assert set(np.unique(labels).tolist()) <= {0, 1, 2, 3}
        assert read_image(out / f"marked_{cam}.png").shape == (120, 160, 3)
    for i in inst.instances:
        assert i.masks and i.point_count > 0 and i.color_name
        assert all(a <= b for a, b in zip(i.bbox_min, i.bbox_max, strict=True))


def test_nothing_on_the_table_fails_the_stage(tmp_path: Path) -> None:
    frames, _ = render_views(SyntheticScene(objects=[]), 80, 60)
    write_observation(tmp_path / "run", Observation("pick up the cup", {f.name: f for f in frames}))
    with pytest.raises(StageFailed, match="nothing stands on the support plane"):
        run_segment(RunDir(tmp_path / "run"), tmp_path / "out")


def test_oracle_without_sim_ground_truth_is_bad_input(tmp_path: Path) -> None:
    from omnimanip_cli.errors import BadInputError

    run = synthetic_run(tmp_path / "run")
    config = RunConfig.model_validate({"segment": {"backend": "oracle"}})
    with pytest.raises(BadInputError, match="ground_truth.json"):
        run_segment(run, tmp_path / "out", config)


def test_log_writes_masks_and_marks(tmp_path: Path) -> None:
    from omnimanip_cli.viz.recorder import Recorder, recording_entity_paths

    run = synthetic_run(tmp_path / "run")
    run_segment(run, run.stage_dir("segment"))
    rec = Recorder(tmp_path / "rec.rrd")
    STAGE.log(run, rec)
    rec.close()
    paths = recording_entity_paths(tmp_path / "rec.rrd")
    assert any(p.startswith("/segment/cam0/masks") for p in paths)
    assert any("/segment/instances/1" in p for p in paths)


def test_readings_on_the_robot_model_are_no_instance(tmp_path: Path) -> None:
    """An object whose pixels the robot's model depth covers (as if it were the arm) is filtered out
    before segmentation; off, or without a model depth, it stays."""
    from omnimanip_cli.perception.synthetic import demo_observation

    obs, labels, _ = demo_observation(0)
    first = min(int(v) for lab in labels.values() for v in np.unique(lab) if v > 0)
    for name, frame in obs.cameras.items():
        frame.robot_depth = np.where(labels[name] == first, frame.depth, 0.0).astype(np.float32)
    write_observation(tmp_path / "run", obs)
    run = RunDir(tmp_path / "run")
    run_segment(run, tmp_path / "on")
    off = RunConfig.model_validate({"segment": {"self_filter": {"enabled": False}}})
    run_segment(run, tmp_path / "off", off)
    counts = {k: len(read_artifact(tmp_path / k / "instances.json", InstancesArtifact).instances)
              for k in ("on", "off")}
    assert counts == {"on": 2, "off": 3}
