"""Stage `canonicalize`: each object's canonical frame, extents and symmetry class (paper 3.2).

Backends (``canonicalize.backend``): ``geometric`` (support-plane up axis, footprint axes, sign from
shape asymmetry), ``oracle`` (the simulator's canonical frames), ``genpose`` (learned estimator,
needs local weights). Writes poses.json and <object>_canonical.ply (mesh in its canonical frame).
A task-plan object that gets no pose fails the stage (exit 1), naming the object and why.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from omnimanip_cli.artifacts.io import read_ply, write_ply_atomic
from omnimanip_cli.artifacts.models import InstancesArtifact, MeshEntry, MeshesArtifact, ObjectPose, PosesArtifact
from omnimanip_cli.artifacts.rundir import RunDir
from omnimanip_cli.artifacts.store import read_artifact, write_artifact
from omnimanip_cli.backends import get_backend, register
from omnimanip_cli.errors import NotBuiltError, StageFailed
from omnimanip_cli.perception.canonical import CanonicalFrame, canonical_frame
from omnimanip_cli.perception.errors import PerceptionError
from omnimanip_cli.perception.plane import Plane
from omnimanip_cli.stages.base import Stage, StageContext
from omnimanip_cli.stages.mesh import lost_plan_objects, plan_objects, plane_of
from omnimanip_cli.viz.recorder import Recorder


@register("canonicalize", "geometric")
def geometric_backend(ctx: StageContext, entry: MeshEntry, vertices: np.ndarray, faces: np.ndarray,
                      plane: Plane) -> CanonicalFrame:
    p = ctx.config.canonicalize.geometric
    return canonical_frame(vertices, faces, plane, samples=p.surface_samples,
                           rotational_tolerance=p.rotational_tolerance, bilateral_tolerance=p.bilateral_tolerance)


@register("canonicalize", "oracle", reads_sim=True)
def oracle_backend(ctx: StageContext, entry: MeshEntry, vertices: np.ndarray, faces: np.ndarray,
                   plane: Plane) -> CanonicalFrame:
    from omnimanip_cli.perception.oracle import oracle_canonical_frame

    masks_dir = ctx.run.stage_dir("segment")
    return oracle_canonical_frame(ctx.run.sim_dir, masks_dir, entry.instance_id)


@register("canonicalize", "genpose")
def genpose_backend(ctx: StageContext, entry: MeshEntry, vertices: np.ndarray, faces: np.ndarray,
                    plane: Plane) -> CanonicalFrame:
    raise NotBuiltError(
        "canonicalize: the genpose backend is not built: no GenPose++-style estimator is wired in yet "
        "(canonicalize.genpose.weights_path is reserved for its local checkpoint); use "
        "canonicalize.backend=geometric or oracle")


class CanonicalizeStage(Stage):
    name = "canonicalize"
    requires = ("segment", "mesh")
    sections = ("canonicalize",)

    def run(self, ctx: StageContext) -> None:
        seg_dir, mesh_dir = ctx.run.stage_dir("segment"), ctx.run.stage_dir("mesh")
        instances = read_artifact(seg_dir / "instances.json", InstancesArtifact)
        plane = plane_of(instances, seg_dir / "instances.json")
        meshes = read_artifact(mesh_dir / "meshes.json", MeshesArtifact)
        backend_name = ctx.config.canonicalize.backend
        backend = get_backend("canonicalize", backend_name)
        plan = plan_objects(ctx.run)
        poses: list[ObjectPose] = []
        why: dict[int, str] = {}
        for entry in meshes.meshes:
            if not entry.file or entry.flagged:
                why[entry.instance_id] = f"no mesh ({entry.flagged})"
                ctx.progress(f"canonicalize: skipping {entry.label} ({entry.flagged})")
                continue
            vertices, faces = read_ply(ctx.run.root / entry.file)
            try:
                frame = backend(ctx, entry, vertices, faces, plane)
            except PerceptionError as e:
                why[entry.instance_id] = str(e)
                ctx.progress(f"canonicalize: skipping {entry.label}: {e}")
                continue
            T = frame.T_world_canon
            canon = (vertices - T[:3, 3]) @ T[:3, :3]
            name = Path(entry.file).stem
            write_ply_atomic(ctx.out / f"{name}_canonical.ply", canon, faces)
            z = T[:3, 2] / np.linalg.norm(T[:3, 2])
            poses.append(ObjectPose(instance_id=entry.instance_id, label=entry.label, role=entry.role,
                                    T_world_canon=np.round(T, 7).tolist(),
                                    extents=[round(float(e), 5) for e in frame.extents], symmetry=frame.symmetry,
                                    up_axis=z.tolist(), file=f"canonicalize/{name}_canonical.ply"))
        lost = lost_plan_objects(plan, {p.instance_id for p in poses}, why, "pose")
        if lost:
            raise StageFailed(f"canonicalize: {lost}")
        if not poses:
            raise StageFailed("canonicalize: no object got a canonical frame (every mesh flagged or degenerate)")
        write_artifact(ctx.out / "poses.json", PosesArtifact(backend=backend_name, objects=poses))

    def log(self, run: RunDir, rec: Recorder) -> None:
        poses = read_artifact(run.stage_dir(self.name) / "poses.json", PosesArtifact)
        for pose in poses.objects:
            T = np.asarray(pose.T_world_canon)
            name = Path(pose.file).stem
            length = max(0.03, 0.6 * max(pose.extents))
            rec.frame(f"/canonicalize/{name}/axes", T, length=length)
            v, f = read_ply(run.root / pose.file)
            rec.mesh(f"/canonicalize/{name}/canonical_mesh", v, f)


STAGE = CanonicalizeStage()
