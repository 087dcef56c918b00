"""Stage `mesh`: a closed world-frame mesh per instance (paper 3.2).

Backends (``mesh.backend``): ``completion`` (symmetry completion of the fused partial cloud and a
closed iso-surface), ``oracle`` (the simulator's meshes from RUN/sim/), ``triposr`` (single-view
generator adapter, needs local weights). Writes meshes.json and <object>.ply (world frame).
A task-plan object that gets no mesh fails the stage (exit 1), naming the object and why; other
instances (obstacles) may be skipped and are listed with the reason.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from omnimanip_cli.artifacts.io import read_npz, read_ply, write_ply_atomic
from omnimanip_cli.artifacts.models import InstancesArtifact, MeshEntry, MeshesArtifact, PlanObject, TaskPlanArtifact
from omnimanip_cli.artifacts.observation import read_observation
from omnimanip_cli.artifacts.rundir import RunDir
from omnimanip_cli.artifacts.store import read_artifact, write_artifact
from omnimanip_cli.backends import get_backend, register
from omnimanip_cli.environment.protocol import CameraFrame
from omnimanip_cli.errors import StageFailed
from omnimanip_cli.perception.errors import PerceptionError
from omnimanip_cli.perception.naming import object_names
from omnimanip_cli.perception.plane import Plane
from omnimanip_cli.perception.pointcloud import CameraCloud, camera_cloud
from omnimanip_cli.perception.reconstruction import ReconstructedMesh, reconstruct
from omnimanip_cli.reasoning.visual.marks import mark_color
from omnimanip_cli.stages.base import Stage, StageContext
from omnimanip_cli.viz.recorder import Recorder


@dataclass
class MeshJob:
    """One instance to mesh: its fused points (with the eye that saw each) and the scene's cameras."""

    instance_id: int
    name: str
    points: np.ndarray
    viewpoints: np.ndarray
    masks: dict[str, np.ndarray]
    frames: Sequence[CameraFrame]
    plane: Plane
    others: np.ndarray | None = None  # the other instances' points (world): nothing unseen is filled above them


@register("mesh", "completion")
def completion_backend(ctx: StageContext, job: MeshJob) -> ReconstructedMesh:
    return reconstruct(job.points, job.viewpoints, job.plane, job.frames, ctx.config.mesh.completion,
                       others=job.others)


@register("mesh", "oracle", reads_sim=True)
def oracle_backend(ctx: StageContext, job: MeshJob) -> ReconstructedMesh:
    from omnimanip_cli.perception.oracle import oracle_mesh

    return oracle_mesh(ctx.run.sim_dir, job.masks)


@register("mesh", "triposr")
def triposr_backend(ctx: StageContext, job: MeshJob) -> ReconstructedMesh:
    from omnimanip_cli.perception.generator import generate_mesh

    return generate_mesh(job.frames, job.masks, job.points, ctx.config.mesh.triposr)


def plane_of(instances: InstancesArtifact, path: object) -> Plane:
    if instances.plane is None:
        raise StageFailed(f"{path}: no support plane in instances.json; mesh needs one (gravity direction)")
    return Plane(np.asarray(instances.plane.normal, float), float(instances.plane.offset), instances.plane.inliers)


def plan_objects(run: RunDir) -> dict[int, PlanObject]:
    """Instance id -> the task plan's object (empty when segment wrote no plan)."""
    path = run.stage_dir("segment") / "task_plan.json"
    if not path.is_file():
        return {}
    return {o.instance_id: o for o in read_artifact(path, TaskPlanArtifact).objects}


def instance_labels(run: RunDir) -> dict[int, str | None]:
    """Instance id -> label: the task plan's label (spelled as there), else the segment backend's."""
    instances = read_artifact(run.stage_dir("segment") / "instances.json", InstancesArtifact)
    labels: dict[int, str | None] = {i.id: i.label for i in instances.instances}
    for iid, obj in plan_objects(run).items():
        if iid in labels:
            labels[iid] = obj.label
    return labels


def lost_plan_objects(plan: dict[int, PlanObject], done: set[int], why: dict[int, str], what: str) -> str | None:
    """The failure message when a task-plan object got no ``what``, naming each one and why; else None."""
    lost = [f"{o.label!r} (instance {iid}, {o.role}): {why.get(iid, 'not among the instances')}"
            for iid, o in sorted(plan.items()) if iid not in done]
    return f"task object(s) without a {what}: " + "; ".join(lost) if lost else None


class MeshStage(Stage):
    name = "mesh"
    requires = ("observation", "segment")
    sections = ("mesh",)

    def run(self, ctx: StageContext) -> None:
        obs = read_observation(ctx.run.root)
        seg_dir = ctx.run.stage_dir("segment")
        instances = read_artifact(seg_dir / "instances.json", InstancesArtifact)
        plane = plane_of(instances, seg_dir / "instances.json")
        frames = list(obs.cameras.values())
        masks = {cam: read_npz(seg_dir / f"masks_{cam}.npz", "labels", ndim=2,
                               shape=(f.height, f.width)) for cam, f in obs.cameras.items()}
        clouds = {f.name: camera_cloud(f) for f in frames}
        labels = instance_labels(ctx.run)
        files = object_names(labels)
        plan = plan_objects(ctx.run)
        backend_name = ctx.config.mesh.backend
        backend = get_backend("mesh", backend_name)
        entries: list[MeshEntry] = []
        seen = {inst.id: self._points_of(inst.id, frames, clouds, masks) for inst in instances.instances}
        every_point = np.concatenate([p for p, _ in seen.values()]) if seen else np.zeros((0, 3))
        owner = np.concatenate([np.full(len(p), iid) for iid, (p, _) in seen.items()]) if seen else np.zeros(0, int)
        for inst in instances.instances:
            name = files[inst.id]
            role = plan[inst.id].role if inst.id in plan else None
            base = dict(instance_id=inst.id, label=labels[inst.id], role=role)
            if inst.flagged:
                entries.append(MeshEntry(**base, file="", vertices=0, faces=0, watertight=False, method="none",
                                         flagged=f"segment flagged it: {inst.flagged}"))
                continue
            points, eyes = seen[inst.id]
            others = every_point[owner != inst.id]
            job = MeshJob(inst.id, name, points, eyes, {cam: m == inst.id for cam, m in masks.items()}, frames,
                          plane, others=others if len(others) else None)
            ctx.progress(f"mesh: {name} ({len(job.points)} points)")
            try:
                mesh = backend(ctx, job)
            except PerceptionError as e:
                entries.append(MeshEntry(**base, file="", vertices=0, faces=0, watertight=False, method="none",
                                         flagged=str(e)))
                continue
            write_ply_atomic(ctx.out / f"{name}.ply", mesh.vertices, mesh.faces)
            entries.append(MeshEntry(**base, file=f"mesh/{name}.ply", vertices=len(mesh.vertices),
                                     faces=len(mesh.faces), watertight=mesh.watertight, method=mesh.method,
                                     completion=mesh.completion))
        lost = lost_plan_objects(plan, {e.instance_id for e in entries if e.file},
                                 {e.instance_id: e.flagged or "no mesh" for e in entries}, "mesh")
        if lost:
            raise StageFailed(f"mesh: {lost}")
        if not any(e.file for e in entries):
            reasons = "; ".join(f"{e.label}: {e.flagged}" for e in entries) or "no instances"
            raise StageFailed(f"mesh: no instance could be meshed ({reasons})")
        write_artifact(ctx.out / "meshes.json", MeshesArtifact(backend=backend_name, meshes=entries))

    @staticmethod
    def _points_of(instance_id: int, frames: Sequence[CameraFrame], clouds: dict[str, CameraCloud],
                   masks: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        """An instance's fused points (world) and the eye that saw each."""
        pts, eyes = [], []
        for f in frames:
            c = clouds[f.name]
            hit = masks[f.name].reshape(-1)[c.pixels] == instance_id
            pts.append(c.points[hit])
            eyes.append(np.repeat(np.asarray(f.T_world_cam, float)[None, :3, 3], int(hit.sum()), axis=0))
        return np.concatenate(pts), np.concatenate(eyes)

    def log(self, run: RunDir, rec: Recorder) -> None:
        meshes = read_artifact(run.stage_dir(self.name) / "meshes.json", MeshesArtifact)
        for entry in meshes.meshes:
            if not entry.file:
                continue
            v, f = read_ply(run.root / entry.file)
            rec.mesh(f"/mesh/{Path(entry.file).stem}", v, f, color=mark_color(entry.instance_id))


STAGE = MeshStage()
