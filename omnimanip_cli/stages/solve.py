"""Stage `solve`: a grasp per grasp stage, the end-effector target of each object stage, the articulated
motions, and the trajectory (paper Sec. 3.3).

Reads rrc/rrc.json (the accepted constraint and outcome pose per stage), primitives/constraints.json (the
stages' actions) and points.json (the interaction-point heatmap), canonicalize/poses.json with the
canonical meshes, segment/instances.json (the table plane), and the observation with segment's masks when
present (the observed points of the task objects). Writes solve/plan.json and solve/trajectory.npz.
When a stage cannot be planned it writes plan.json with the failed stage and the reason, and nothing else,
and fails (exit 1). Backends (``solve.backend``, the grasp source): ``antipodal``; ``oracle`` is not built.
"""

from __future__ import annotations

import numpy as np

from omnimanip_cli.artifacts.models import (
    ConstraintsArtifact,
    PlanArtifact,
    PlanFailure,
    PointsArtifact,
    RRCArtifact,
)
from omnimanip_cli.artifacts.rundir import RunDir
from omnimanip_cli.artifacts.store import read_artifact, write_artifact
from omnimanip_cli.artifacts.trajectory import PHASES, read_trajectory, write_trajectory
from omnimanip_cli.backends import get_backend, register
from omnimanip_cli.errors import BadInputError, NotBuiltError, StageFailed
from omnimanip_cli.planning.config import SDFParams
from omnimanip_cli.planning.grasps import HeatPoint
from omnimanip_cli.planning.plan import Plan, PlanFailed, Planner, StageTask
from omnimanip_cli.planning.scene import PlanningScene, Table, scene_object
from omnimanip_cli.stages.base import Stage, StageContext
from omnimanip_cli.stages.perceived import load_perceived, read_plan
from omnimanip_cli.viz.recorder import Recorder


@register("solve", "antipodal")
def antipodal_backend(ctx: StageContext, scene: PlanningScene, heat: dict[str, list[HeatPoint]],
                      stages: list[StageTask]) -> Plan:
    return Planner(scene, ctx.config.solve, heat).plan(stages)


@register("solve", "oracle")
def oracle_backend(ctx: StageContext, scene: PlanningScene, heat: dict[str, list[HeatPoint]],
                   stages: list[StageTask]) -> Plan:
    raise NotBuiltError("solve: the oracle grasp backend is not built: grasps from the simulator's part frames "
                        "(RUN/sim/) are not wired in; use solve.backend=antipodal")


def read_scene(run: RunDir, sdf: SDFParams) -> PlanningScene:
    """Every posed object (named as the task plan names it, stages/perceived.py) with its SDF, and the table;
    the task objects with the points the cameras saw of them where the run has its observation (grasps where
    the mesh is smeared; a run made from artifacts alone plans on the meshes)."""
    observed = (run.observation / "task.json").is_file()
    perceived = load_perceived(run, read_plan(run), with_observation=observed)
    objects = {}
    for name, o in {**perceived.objects, **perceived.obstacles}.items():
        if len(o.faces) == 0 or not np.all(np.isfinite(o.vertices)):
            raise BadInputError(run.stage_dir("canonicalize") / "poses.json",
                                f"the canonical mesh of {name} has no faces or non-finite vertices", field="objects")
        objects[name] = scene_object(name, o.instance_id, o.T_world_canon, o.vertices, o.faces, sdf, o.observed)
    return PlanningScene(objects, Table(np.asarray(perceived.plane_normal, float), float(perceived.plane_offset)))


def read_stages(run: RunDir) -> list[StageTask]:
    rrc_path = run.stage_dir("rrc") / "rrc.json"
    rrc = read_artifact(rrc_path, RRCArtifact)
    cons_path = run.stage_dir("primitives") / "constraints.json"
    constraints = read_artifact(cons_path, ConstraintsArtifact)
    by_index = {s.stage_index: s for s in constraints.stages}
    out = []
    for k, s in enumerate(sorted(rrc.stages, key=lambda s: s.stage_index)):
        spec = by_index.get(s.stage_index)
        if spec is None:
            raise BadInputError(cons_path, f"no stage {s.stage_index} (rrc.json has it)", field="stages")
        if s.action != spec.action:
            raise BadInputError(rrc_path, f"stage {s.stage_index} is {s.action!r} here but {spec.action!r} in "
                                "constraints.json", field=f"stages.{k}.action")
        T = np.asarray(s.T_world_active, float) if s.T_world_active is not None else None
        out.append(StageTask(s.stage_index, s.action, spec.active, spec.passive, None if s.failed else s.accepted,
                             T, s.reason))
    if not out:
        raise BadInputError(rrc_path, "no stages", field="stages")
    return out


def read_heat(run: RunDir, stages: list[StageTask]) -> dict[str, list[HeatPoint]]:
    """Interaction points per object: the grasp points of the stages weigh 1, the others their score."""
    points = read_artifact(run.stage_dir("primitives") / "points.json", PointsArtifact)
    chosen = {s.constraint.passive.point for s in stages if s.constraint is not None and s.constraint.passive.point}
    heat: dict[str, list[HeatPoint]] = {}
    for p in points.points:
        w = 1.0 if p.id in chosen else float(p.score)
        if w > 0:
            heat.setdefault(p.object, []).append(HeatPoint(np.asarray(p.p_world, float), w))
    return heat


class SolveStage(Stage):
    name = "solve"
    requires = ("segment", "mesh", "canonicalize", "primitives", "rrc")
    sections = ("solve",)

    def run(self, ctx: StageContext) -> None:
        cfg = ctx.config.solve
        backend = get_backend("solve", cfg.backend)
        stages = read_stages(ctx.run)
        scene = read_scene(ctx.run, cfg.sdf)
        heat = read_heat(ctx.run, stages)
        try:
            plan = backend(ctx, scene, heat, stages)
        except PlanFailed as e:
            failure = PlanArtifact(optimizer=cfg.optimizer, stages=[],
                                   failure=PlanFailure(stage_index=e.stage_index, reason=e.reason))
            write_artifact(ctx.out / "plan.json", failure)
            raise StageFailed(f"solve: stage {e.stage_index}: {e.reason}", keep_outputs=True) from e
        write_trajectory(ctx.out / "trajectory.npz", plan.trajectory)
        write_artifact(ctx.out / "plan.json", PlanArtifact(optimizer=cfg.optimizer, stages=plan.steps,
                                                           seconds=round(plan.seconds, 4)))
        for step in plan.steps:
            ctx.progress(f"solve: stage {step.stage_index} {step.action}: waypoints {step.waypoints}, "
                         f"{step.optimizer} {step.seconds * 1000:.0f} ms")

    def log(self, run: RunDir, rec: Recorder) -> None:
        out = run.stage_dir(self.name)
        plan = read_artifact(out / "plan.json", PlanArtifact)
        if plan.failure is not None or not (out / "trajectory.npz").is_file():
            rec.text("/solve/failure", plan.failure.reason if plan.failure else "no trajectory")
            return
        traj = read_trajectory(out / "trajectory.npz")
        rec.points("/solve/trajectory", traj.T_world_tcp[:, :3, 3], radius=0.002)
        for step in plan.stages:
            rec.frame(f"/solve/stage_{step.stage_index}/target", np.asarray(step.target), length=0.04)
            if step.grasp is not None:
                rec.frame(f"/solve/stage_{step.stage_index}/grasp", np.asarray(step.grasp.T_world_tcp), length=0.04)
        rec.text("/solve/phases", ", ".join(sorted({PHASES[int(p)] for p in traj.phase})))


STAGE = SolveStage()
