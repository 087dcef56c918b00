"""Loading the perceived scene from a run's artifacts (observation, segment, mesh, canonicalize): the task
objects' canonical meshes and poses, the other objects as posed obstacles, cameras, masks and the plane.
Shared by the stages after canonicalize (primitives, rrc, solve, execute)."""

from __future__ import annotations

import numpy as np

from omnimanip_cli.artifacts.io import read_npz, read_ply
from omnimanip_cli.artifacts.models import InstancesArtifact, PosesArtifact, TaskPlanArtifact
from omnimanip_cli.artifacts.observation import read_observation
from omnimanip_cli.artifacts.rundir import RunDir
from omnimanip_cli.artifacts.store import read_artifact
from omnimanip_cli.errors import StageFailed
from omnimanip_cli.perception.pointcloud import camera_cloud, far_edge_pixels
from omnimanip_cli.reasoning.primitives.scene import PerceivedObject, PerceivedScene


def _attach_observed(objects: dict[str, PerceivedObject], frames: dict, masks: dict[str, np.ndarray]) -> None:
    """Each task object's observed points (every camera, its mask), in its canonical frame, without the
    readings on the far side of a depth edge: flying pixels between a thin part and what lies behind it
    stand beyond and below the part (a teapot's handle bar measured down to the table and 3 cm further
    out), and these points place its grasp point and the pads."""
    clouds = {cam: camera_cloud(f) for cam, f in frames.items()}
    far = {cam: far_edge_pixels(np.asarray(f.depth)).reshape(-1) for cam, f in frames.items()}
    for obj in objects.values():
        pts = [c.points[(masks[cam].reshape(-1)[c.pixels] == obj.instance_id) & ~far[cam][c.pixels]]
               for cam, c in clouds.items()]
        world = np.concatenate(pts) if pts else np.zeros((0, 3))
        T = obj.T_world_canon
        obj.observed = (world - T[:3, 3]) @ T[:3, :3]


def read_plan(run: RunDir) -> TaskPlanArtifact:
    return read_artifact(run.stage_dir("segment") / "task_plan.json", TaskPlanArtifact)


def load_perceived(run: RunDir, plan: TaskPlanArtifact, *, with_observation: bool = True) -> PerceivedScene:
    """Every posed object; a task object of the plan without a canonical pose fails the stage, naming it."""
    seg = run.stage_dir("segment")
    instances = read_artifact(seg / "instances.json", InstancesArtifact)
    if instances.plane is None:
        raise StageFailed(f"{seg / 'instances.json'}: no support plane; the stages after canonicalize need one")
    by_id = {i.id: i for i in instances.instances}
    poses = read_artifact(run.stage_dir("canonicalize") / "poses.json", PosesArtifact)
    pose_by_id = {p.instance_id: p for p in poses.objects}
    task_ids = {o.instance_id: o.label for o in plan.objects}
    objects: dict[str, PerceivedObject] = {}
    obstacles: dict[str, PerceivedObject] = {}
    for pose in poses.objects:
        v, f = read_ply(run.root / pose.file)
        inst = by_id.get(pose.instance_id)
        label = task_ids.get(pose.instance_id) or pose.label or f"instance_{pose.instance_id}"
        rgb = tuple(float(c) for c in inst.mean_color) if inst is not None else (0.6, 0.6, 0.6)
        obj = PerceivedObject(label=label, instance_id=pose.instance_id, vertices=v, faces=f,
                              T_world_canon=np.asarray(pose.T_world_canon, float),
                              extents=np.asarray(pose.extents, float), symmetry=pose.symmetry,
                              open_top=inst.open_top if inst is not None else None, rgb=rgb)  # type: ignore[arg-type]
        (objects if pose.instance_id in task_ids else obstacles)[label] = obj
    missing = [f"{label} (instance {iid})" for iid, label in task_ids.items() if iid not in pose_by_id]
    if missing:
        raise StageFailed(f"{run.stage_dir('canonicalize') / 'poses.json'}: task object(s) {', '.join(missing)} "
                          "have no canonical pose")
    frames, masks = {}, {}
    if with_observation:
        obs = read_observation(run.root)
        frames = dict(obs.cameras)
        for cam, fr in frames.items():
            masks[cam] = read_npz(seg / f"masks_{cam}.npz", "labels", ndim=2, shape=(fr.height, fr.width))
        _attach_observed(objects, frames, masks)
    return PerceivedScene(objects=objects, frames=frames, masks=masks,
                          plane_normal=np.asarray(instances.plane.normal, float),
                          plane_offset=float(instances.plane.offset), obstacles=obstacles)
