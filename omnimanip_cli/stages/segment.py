"""Stage `segment`: mark every foreground object, then let the reasoner pick the task's objects and stages.

Backends (``segment.backend``): ``geometric`` (support plane + clustering of the fused cloud),
``oracle`` (the simulator's masks and names from RUN/sim/), ``grounded_sam`` (GroundingDINO + SAM).
Before any backend, the readings on the robot's own body are removed where the observation carries the
robot's model depth (``segment.self_filter``, ``perception.self_filter``).
Writes instances.json, masks_<cam>.npz (key ``labels``), marked_<cam>.png and task_plan.json.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from omnimanip_cli.artifacts.io import read_image, read_npz, write_npz_atomic, write_png_atomic
from omnimanip_cli.artifacts.models import Instance, InstanceMask, InstancesArtifact, SupportPlane, TaskPlanArtifact
from omnimanip_cli.artifacts.observation import read_observation
from omnimanip_cli.artifacts.rundir import RunDir
from omnimanip_cli.artifacts.store import read_artifact, write_artifact
from omnimanip_cli.backends import get_backend, register
from omnimanip_cli.environment.protocol import Observation
from omnimanip_cli.errors import StageFailed
from omnimanip_cli.perception.config import SelfFilterParams
from omnimanip_cli.perception.errors import PerceptionError
from omnimanip_cli.perception.masks import bbox_xyxy
from omnimanip_cli.perception.segmentation import SceneSegmentation, segment_scene
from omnimanip_cli.perception.self_filter import without_robot
from omnimanip_cli.reasoning.decompose import plan_task
from omnimanip_cli.reasoning.visual.marks import draw_set_of_marks, mark_color
from omnimanip_cli.stages.base import Stage, StageContext
from omnimanip_cli.viz.recorder import Recorder


@register("segment", "geometric")
def geometric_backend(ctx: StageContext, obs: Observation) -> SceneSegmentation:
    return segment_scene(list(obs.cameras.values()), ctx.config.segment.geometric)


@register("segment", "oracle", reads_sim=True)
def oracle_backend(ctx: StageContext, obs: Observation) -> SceneSegmentation:
    from omnimanip_cli.perception.oracle import oracle_segmentation

    return oracle_segmentation(ctx.run.sim_dir, list(obs.cameras.values()), ctx.config.segment.geometric)


@register("segment", "grounded_sam")
def grounded_sam_backend(ctx: StageContext, obs: Observation) -> SceneSegmentation:
    from omnimanip_cli.perception.grounded_sam import grounded_sam_segmentation

    return grounded_sam_segmentation(list(obs.cameras.values()), ctx.config.segment.grounded_sam,
                                     ctx.config.segment.geometric)


def robot_filtered(obs: Observation, params: SelfFilterParams) -> Observation:
    """The observation less the readings on the robot's body, where it carries the robot's model depth."""
    if not params.enabled:
        return obs
    frames = without_robot(list(obs.cameras.values()), tolerance=params.tolerance, window_px=params.window_px)
    return replace(obs, cameras={f.name: f for f in frames})


def _round(v: np.ndarray, nd: int = 5) -> list[float]:
    return [round(float(x), nd) for x in v]


def instances_artifact(seg: SceneSegmentation, backend: str) -> InstancesArtifact:
    instances = []
    for inst in seg.instances:
        s = inst.shape
        lo = inst.points.min(axis=0) if len(inst.points) else s.center
        hi = inst.points.max(axis=0) if len(inst.points) else s.center
        masks = [InstanceMask(camera=cam, pixels=int((lab == inst.id).sum()), bbox_xyxy=bbox_xyxy(lab == inst.id))
                 for cam, lab in seg.labels.items()]
        instances.append(Instance(
            id=inst.id, label=inst.label, point_count=int(len(inst.points)), center=_round(s.center),
            bbox_min=_round(lo), bbox_max=_round(hi), extents=_round(s.extents), height=round(s.height, 5),
            aspect=round(s.aspect, 4), open_top=s.open_top, depth_estimated=s.one_sided,
            mean_color=_round(inst.mean_color, 4), color_name=inst.color_name, masks=masks, flagged=inst.flagged))
    plane = SupportPlane(normal=_round(seg.plane.normal, 7), offset=round(float(seg.plane.offset), 6),
                         inliers=seg.plane.inliers)
    return InstancesArtifact(backend=backend, plane=plane, instances=instances, skipped=seg.skipped)


def decompose(ctx: StageContext, instruction: str, instances: InstancesArtifact,
              marked: dict[str, np.ndarray]) -> TaskPlanArtifact:
    """Ask the configured reasoner for the task's objects and stages (paper 3.1)."""
    return plan_task(ctx.config.reasoner, ctx.run.reasoner_dir, instruction, instances, marked)


class SegmentStage(Stage):
    name = "segment"
    requires = ("observation",)
    sections = ("segment", "reasoner")

    def run(self, ctx: StageContext) -> None:
        obs = robot_filtered(read_observation(ctx.run.root), ctx.config.segment.self_filter)
        backend = ctx.config.segment.backend
        ctx.progress(f"segment: {backend} backend on {len(obs.cameras)} camera(s)")
        try:
            seg = get_backend("segment", backend)(ctx, obs)
        except PerceptionError as e:
            raise StageFailed(f"segment: {e}") from e
        artifact = instances_artifact(seg, backend)
        ids = [i.id for i in seg.instances]
        marked: dict[str, np.ndarray] = {}
        for cam, frame in obs.cameras.items():
            labels = seg.labels[cam].astype(np.int32)
            write_npz_atomic(ctx.out / f"masks_{cam}.npz", labels=labels)
            marked[cam] = draw_set_of_marks(frame.rgb, labels, ids)[0]
            write_png_atomic(ctx.out / f"marked_{cam}.png", marked[cam])
        write_artifact(ctx.out / "instances.json", artifact)
        ctx.progress(f"segment: {len(ids)} instance(s); asking the {ctx.config.reasoner.backend} reasoner")
        plan = decompose(ctx, obs.instruction, artifact, marked)
        write_artifact(ctx.out / "task_plan.json", plan)

    def log(self, run: RunDir, rec: Recorder) -> None:
        folder = run.stage_dir(self.name)
        instances = read_artifact(folder / "instances.json", InstancesArtifact)
        for mask_file in sorted(folder.glob("masks_*.npz")):
            cam = mask_file.stem[len("masks_"):]
            rgb_path = run.observation / f"rgb_{cam}.png"
            if rgb_path.is_file():
                rec.image(f"/segment/{cam}/rgb", read_image(rgb_path))
            rec.segmentation(f"/segment/{cam}/masks", read_npz(mask_file, "labels", ndim=2))
            marked = folder / f"marked_{cam}.png"
            if marked.is_file():
                rec.image(f"/segment/{cam}/marked", read_image(marked))
        for inst in instances.instances:
            lo, hi = np.asarray(inst.bbox_min), np.asarray(inst.bbox_max)
            rec.points(f"/segment/instances/{inst.id}/center", np.asarray([inst.center]),
                       colors=np.asarray([mark_color(inst.id)], np.uint8), radius=0.006)
            corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
            rec.points(f"/segment/instances/{inst.id}/bbox", corners,
                       colors=np.repeat([mark_color(inst.id)], 8, axis=0).astype(np.uint8), radius=0.002)
            rec.text(f"/segment/instances/{inst.id}/descriptors",
                     f"**{inst.id}** {inst.label or ''} {inst.color_name}, extents {inst.extents}, "
                     f"open top {inst.open_top}" + (f", flagged: {inst.flagged}" if inst.flagged else ""))
        plan_path = folder / "task_plan.json"
        if plan_path.is_file():
            rec.text("/segment/task_plan", Path(plan_path).read_text())


STAGE = SegmentStage()
