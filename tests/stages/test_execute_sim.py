"""The sim backend on a plan built by hand from the simulator's ground truth (as the oracle grasps the cup).

This proves the executor and the sim backend (the rebuilt scene, the predicate, true poses for the
tracking error), never the pipeline: the plan and the perceived objects here come from ground truth.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from omnimanip_cli import runner
from omnimanip_cli.artifacts.io import read_ply, write_ply_atomic
from omnimanip_cli.artifacts.models import (
    ExecutionArtifact,
    Grasp,
    InstancesArtifact,
    ManifestArtifact,
    ObjectPose,
    PlanArtifact,
    PlanObject,
    PlanStage,
    PlanStep,
    PosesArtifact,
    StageRecord,
    SupportPlane,
    TaskPlanArtifact,
)
from omnimanip_cli.artifacts.rundir import RunDir
from omnimanip_cli.artifacts.store import read_artifact, write_artifact
from omnimanip_cli.artifacts.trajectory import PHASES, Trajectory, write_trajectory
from omnimanip_cli.config import resolve_config
from omnimanip_cli.geometry.transforms import invert
from omnimanip_cli.sim.capture import capture
from omnimanip_cli.sim.scripted import down_pose
from omnimanip_cli.stages.execute import STAGE


def ground_truth_cup_run(root: Path, seed: int = 3) -> RunDir:
    capture("pick_cup_on_dish", seed, root, image_size=(320, 240))
    run = RunDir(root)
    gt = json.loads((run.sim_dir / "ground_truth.json").read_text())
    objects = {o["name"]: o for o in gt["objects"]}
    poses = []
    for i, name in enumerate(("cup", "dish")):
        T = np.asarray(objects[name]["T_world_object"])
        v, f = read_ply(run.sim_dir / f"{name}.ply")
        write_ply_atomic(run.stage_dir("canonicalize") / f"{name}_canonical.ply", (v - T[:3, 3]) @ T[:3, :3], f)
        poses.append(ObjectPose(instance_id=i + 1, label=name, T_world_canon=T.tolist(), extents=[0.1, 0.1, 0.1],
                                symmetry="none", up_axis=[0.0, 0.0, 1.0], file=f"canonicalize/{name}_canonical.ply"))
    write_artifact(run.stage_dir("canonicalize") / "poses.json", PosesArtifact(backend="test", objects=poses))
    write_artifact(run.stage_dir("segment") / "instances.json", InstancesArtifact(
        backend="test", plane=SupportPlane(normal=[0.0, 0.0, 1.0], offset=0.0, inliers=1), instances=[]))
    write_artifact(run.stage_dir("segment") / "task_plan.json", TaskPlanArtifact(
        instruction="pick up the cup on the dish", reasoner="test",
        objects=[PlanObject(instance_id=1, label="cup", role="both"),
                 PlanObject(instance_id=2, label="dish", role="passive")],
        stages=[PlanStage(index=0, action="grasp", active=None, passive="cup"),
                PlanStage(index=1, action="lift", active="cup", passive="dish")]))
    # the oracle's grasp: around the cup body 2.5 cm below the rim, fingers across the handle axis
    T_cup = np.asarray(objects["cup"]["T_world_object"])
    rim = np.asarray(objects["cup"]["parts"]["rim"]["T_world_part"])[:3, 3]
    home = np.asarray(gt["robot"]["T_world_tcp"])
    yaw = float(np.arctan2(T_cup[1, 0], T_cup[0, 0]))
    yaw += np.round((np.arctan2(home[1, 0], home[0, 0]) - yaw) / np.pi) * np.pi
    g = np.array([T_cup[0, 3], T_cup[1, 3], rim[2] - 0.025])
    rows = [(0.0, 0, "approach", g + [0, 0, 0.12], 1.0), (1.0, 0, "grasp", g, 1.0), (1.5, 0, "close", g, 0.0),
            (2.7, 1, "lift", g + [0, 0, 0.17], 0.0), (3.0, 1, "hold", g + [0, 0, 0.17], 0.0)]
    traj = Trajectory(times=np.array([r[0] for r in rows]), T_world_tcp=np.stack([down_pose(r[3], yaw) for r in rows]),
                      gripper=np.array([r[4] for r in rows]), stage=np.array([r[1] for r in rows]),
                      phase=np.array([PHASES.index(r[2]) for r in rows]))
    P = (invert(traj.T_world_tcp[1]) @ T_cup).tolist()
    grasp = Grasp(object="cup", instance_id=1, T_world_tcp=traj.T_world_tcp[1].tolist(), T_tcp_object=P, width=0.07,
                  approach=[0.0, 0.0, -1.0], score=1.0)
    steps = [PlanStep(stage_index=0, action="grasp", grasp=grasp, T_tcp_object=P, held_object="cup",
                      target=traj.T_world_tcp[2].tolist(), gripper="close", waypoints=[0, 2]),
             PlanStep(stage_index=1, action="lift", grasp=grasp, T_tcp_object=P, held_object="cup",
                      target=traj.T_world_tcp[4].tolist(), gripper="keep", waypoints=[3, 4])]
    write_artifact(run.stage_dir("solve") / "plan.json", PlanArtifact(optimizer="test-ground-truth", stages=steps))
    write_trajectory(run.stage_dir("solve") / "trajectory.npz", traj)
    run.write_manifest(ManifestArtifact(stages={n: StageRecord(status="done", params_hash="t", started_at="t") for n in
                                                ("segment", "mesh", "canonicalize", "primitives", "rrc", "solve")}))
    return run


@pytest.mark.parametrize("closed_loop", [True, False])
def test_the_sim_backend_runs_the_scene_and_the_simulator_judges(tmp_path: Path, closed_loop: bool) -> None:
    run = ground_truth_cup_run(tmp_path / "run")
    config = resolve_config(None, [f"execute.closed_loop={str(closed_loop).lower()}"])
    result = runner.execute_stage(run, STAGE, config)
    ex = read_artifact(run.stage_dir("execute") / "execution.json", ExecutionArtifact)
    assert result.outcome == "ran", result.error
    assert ex.success is True and ex.judged_by == "simulator" and ex.backend == "sim"
    assert [s.outcome for s in ex.stages] == ["success", "success"]
    assert "height_above_dish" in ex.message
    if closed_loop:  # the tracker followed the cup up, measured against the simulator's poses
        assert ex.tracking_error_mm is not None and ex.tracking_error_mm < 5.0
        assert ex.resolves == 0  # nothing moved but the held cup
    else:
        assert ex.tracking_error_mm is None and ex.tracking_hz is None
