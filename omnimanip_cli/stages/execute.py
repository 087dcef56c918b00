"""Stage `execute`: follow the plan in an environment, closed loop on 6D pose tracking (paper 3.3).

Backends (``execute.backend``): ``sim`` rebuilds the captured scene from RUN/sim/scene.json (the
pipeline reads only observations from it; the task predicate judges success, for evaluation);
``python`` runs in an Environment handed in by the caller (``omnimanip_cli.execute(run_dir, env)``).
The executor (environment/executor.py) is the same for both. A failed stage is re-planned from a fresh
observation by running segment..solve again in ``execute/replans/<k>/``.

Writes execution.json and log.npz (poses over time). An execution that did not succeed (a stage
failed, or the judge says the task is not done) exits 1 and keeps both files.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from omnimanip_cli.artifacts.io import read_ply, write_npz_atomic
from omnimanip_cli.artifacts.models import (
    ExecutionArtifact,
    InstancesArtifact,
    PlanArtifact,
    PlanStep,
    PosesArtifact,
    TaskPlanArtifact,
)
from omnimanip_cli.artifacts.observation import write_observation
from omnimanip_cli.artifacts.rundir import RunDir
from omnimanip_cli.artifacts.store import read_artifact, write_artifact
from omnimanip_cli.artifacts.trajectory import read_trajectory
from omnimanip_cli.backends import get_backend, register
from omnimanip_cli.environment.episode import ExecutionPlan, ObjectSpec
from omnimanip_cli.environment.executor import Executor, ReplanFn
from omnimanip_cli.environment.protocol import Observation
from omnimanip_cli.environment.session import EnvironmentSession, python_session
from omnimanip_cli.errors import BadInputError, StageFailed
from omnimanip_cli.stages.base import Stage, StageContext
from omnimanip_cli.stages.registry import STAGE_ORDER, get_stage
from omnimanip_cli.viz.recorder import Recorder


def load_execution_plan(run: RunDir) -> ExecutionPlan:
    """The plan, its trajectory, each stage's passive object and the task objects as perceived."""
    solve, seg, canon = run.stage_dir("solve"), run.stage_dir("segment"), run.stage_dir("canonicalize")
    plan_path = solve / "plan.json"
    plan = read_artifact(plan_path, PlanArtifact)
    if plan.failure is not None:
        raise StageFailed(f"{plan_path}: solve failed at stage {plan.failure.stage_index}: {plan.failure.reason}")
    for i, step in enumerate(plan.stages):
        if step.stage_index != i:
            raise BadInputError(plan_path, f"stage {i} has stage_index {step.stage_index}", field=f"stages.{i}")
    if not plan.stages:
        raise BadInputError(plan_path, "the plan has no stages", field="stages")
    trajectory = read_trajectory(solve / "trajectory.npz")
    task_plan = read_artifact(seg / "task_plan.json", TaskPlanArtifact)
    passive = {s.index: s.passive for s in task_plan.stages}
    # objects go by the task plan's labels; poses.json names files after them ("recycling bin" ->
    # "recycling_bin"): match by instance id and accept either name in the plan
    label_of = {o.instance_id: o.label for o in task_plan.objects}
    alias = {o.label: o.label for o in task_plan.objects}
    poses = read_artifact(canon / "poses.json", PosesArtifact)
    objects: dict[str, ObjectSpec] = {}
    others: dict[str, ObjectSpec] = {}  # what no task stage names: not tracked, its box kept out of searches
    for p in poses.objects:
        label = label_of.get(p.instance_id)
        if label is not None and p.label:
            alias[p.label] = label
        name = label if label is not None else f"instance_{p.instance_id}"
        vertices, faces = read_ply(run.root / p.file)
        (objects if label is not None else others)[name] = ObjectSpec(name, vertices, faces, p.symmetry,
                                                                      np.asarray(p.T_world_canon, float))
    steps = [_with_labels(step, alias) for step in plan.stages]
    instances = read_artifact(seg / "instances.json", InstancesArtifact)
    plane = (np.asarray(instances.plane.normal, float), float(instances.plane.offset)) if instances.plane else None
    try:
        return ExecutionPlan(steps=steps, trajectory=trajectory,
                             passive=[passive.get(s.stage_index) for s in plan.stages], objects=objects, plane=plane,
                             others=others)
    except ValueError as e:
        raise BadInputError(solve / "trajectory.npz", str(e), field="stage") from e


def _with_labels(step: PlanStep, alias: dict[str, str]) -> PlanStep:
    update: dict[str, object] = {}
    if step.held_object is not None:
        update["held_object"] = alias.get(step.held_object, step.held_object)
    if step.grasp is not None:
        update["grasp"] = step.grasp.model_copy(update={"object": alias.get(step.grasp.object, step.grasp.object)})
    return step.model_copy(update=update)


def object_centres(plan: ExecutionPlan) -> dict[str, np.ndarray]:
    """World bounding-box centre of each perceived object."""
    out = {}
    for label, o in plan.objects.items():
        T = o.T_world_object
        world = o.vertices @ T[:3, :3].T + T[:3, 3]
        out[label] = 0.5 * (world.min(axis=0) + world.max(axis=0))
    return out


@register("execute", "sim", reads_sim=True)
def sim_backend(ctx: StageContext, plan: ExecutionPlan) -> EnvironmentSession:
    scene = ctx.run.sim_dir / "scene.json"
    if not scene.is_file():
        raise BadInputError(scene, "execute.backend=sim rebuilds the scene `omnimanip sim capture` wrote; this run "
                            "has none (bring an environment with execute.backend=python)", field="execute.backend")
    from omnimanip_cli.sim.execution import sim_session

    return sim_session(ctx.run.sim_dir, ctx.config.execute.sim, object_centres(plan))


@register("execute", "python")
def python_backend(ctx: StageContext, plan: ExecutionPlan) -> EnvironmentSession:
    if ctx.environment is None:
        raise BadInputError(None, "execute.backend=python runs in an Environment handed in by the caller: use "
                            "omnimanip_cli.execute(run_dir, env) from Python", field="execute.backend")
    return python_session(ctx.environment())


def replanner(ctx: StageContext, session: EnvironmentSession) -> ReplanFn:
    """Re-plan from a fresh observation: segment..solve in execute/replans/<attempt>/."""

    def replan(obs: Observation, attempt: int) -> ExecutionPlan:
        sub = RunDir(ctx.out / "replans" / str(attempt))
        if session.capture is not None:
            session.capture(sub.root, obs)
        else:
            write_observation(sub.root, obs, source="replan")
        for name in STAGE_ORDER[:STAGE_ORDER.index("execute")]:
            out = sub.stage_dir(name)
            out.mkdir(parents=True, exist_ok=True)
            ctx.progress(f"execute: re-plan {attempt}: {name}")
            get_stage(name).run(StageContext(run=sub, config=ctx.config, out=out, progress=ctx.progress))
        return load_execution_plan(sub)

    return replan


class ExecuteStage(Stage):
    name = "execute"
    requires = ("observation", "segment", "mesh", "canonicalize", "rrc", "solve")
    sections = ("execute",)

    def run(self, ctx: StageContext) -> None:
        cfg = ctx.config.execute
        plan = load_execution_plan(ctx.run)
        session = get_backend("execute", cfg.backend)(ctx, plan)
        t0 = time.perf_counter()
        try:
            executor = Executor(session.env, plan, cfg, replan=replanner(ctx, session), truth=session.truth,
                                listeners=session.listeners, progress=ctx.progress)
            result = executor.run()
            success = bool(session.judge()) if session.judge is not None else None
            diagnostics = session.diagnostics() if session.diagnostics is not None else {}
            events = session.events() if session.events is not None else []
        finally:
            session.close()
        for t, text in events:
            result.log.note(t, text)
        message = result.message
        if success is False and not result.aborted:
            message = f"the task is not done (judged by the {session.judged_by})"
        if diagnostics:
            message += ("; " if message else "") + ", ".join(f"{k}={_short(v)}" for k, v in diagnostics.items())
        artifact = ExecutionArtifact(
            backend=cfg.backend, closed_loop=cfg.closed_loop, success=success, judged_by=session.judged_by,
            stages=result.stages, replans=result.replans, resolves=result.resolves,
            tracking_error_mm=result.tracking_error_mm, tracking_hz=result.tracking_hz,
            sim_seconds=result.sim_seconds, seconds=round(time.perf_counter() - t0, 3), message=message)
        write_artifact(ctx.out / "execution.json", artifact)
        write_npz_atomic(ctx.out / "log.npz", **result.log.arrays())
        if result.aborted or success is False:
            raise StageFailed(f"execute: {message}", keep_outputs=True)
        ctx.progress(f"execute: {'success' if success else 'done'} (judged by {session.judged_by})")

    def log(self, run: RunDir, rec: Recorder) -> None:
        folder = run.stage_dir(self.name)
        ex = read_artifact(folder / "execution.json", ExecutionArtifact)
        verdict = {True: "success", False: "failure", None: "not judged"}[ex.success]
        lines = [f"**{verdict}** (judged by {ex.judged_by}), {ex.replans} re-plans, {ex.resolves} re-targets",
                 *(f"- stage {s.stage_index} {s.action}: {s.outcome} {s.message}" for s in ex.stages)]
        rec.text("/execute/summary", "\n".join(lines))
        _log_episode(run, folder / "log.npz", rec)


def _short(value: object) -> str:
    return f"{value:.3f}" if isinstance(value, float) else str(value)


def _log_episode(run: RunDir, path: Path, rec: Recorder, rate_hz: float = 10.0) -> None:
    """The episode on the ``sim_time`` timeline: TCP, target, tracked objects, gripper, camera images."""
    with np.load(path, allow_pickle=False) as z:
        log = {k: z[k] for k in z.files}
    objects = [str(o) for o in log["objects"]]
    canon = run.stage_dir("canonicalize") / "poses.json"
    if canon.is_file():
        for p in read_artifact(canon, PosesArtifact).objects:
            if p.label in objects:
                v, f = read_ply(run.root / p.file)
                rec.mesh(f"/execute/objects/{p.label}/mesh", v, f)
    rec.frame("/execute/tcp/axes", np.eye(4), length=0.06)
    rec.frame("/execute/target/axes", np.eye(4), length=0.04)
    last = -np.inf
    for i, t in enumerate(log["time"]):
        if t - last < 1.0 / rate_hz:
            continue
        last = t
        rec.set_time(t)
        rec.transform("/execute/tcp", log["T_tcp"][i])
        rec.transform("/execute/target", log["T_target"][i])
        rec.scalar("/execute/gripper/opening", log["gripper_state"][i])
        rec.scalar("/execute/gripper/command", log["gripper_command"][i])
    for i, t in enumerate(log["track_time"]):
        rec.set_time(t)
        for j, name in enumerate(objects):
            T = log["track_pose"][i, j]
            if np.all(np.isfinite(T)):
                rec.transform(f"/execute/objects/{name}", T)
    cams = [k[len("frame_"):] for k in log if k.startswith("frame_") and k != "frame_time"]
    for i, t in enumerate(log["frame_time"]):
        rec.set_time(t)
        for cam in cams:
            rec.image(f"/execute/cameras/{cam}", log[f"frame_{cam}"][i], static=False)
    for t, text in zip(log["event_time"], log["event"]):
        rec.set_time(t)
        rec.text("/execute/events", str(text), static=False)


STAGE = ExecuteStage()
