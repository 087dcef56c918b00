"""Task decomposition for the segment stage: instances + marked images -> ``TaskPlanArtifact`` (paper 3.1)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from omnimanip_cli.artifacts.models import (
    Instance,
    InstancesArtifact,
    PlanLocation,
    PlanObject,
    PlanStage,
    TaskPlanArtifact,
)
from omnimanip_cli.reasoning.config import ReasonerConfig
from omnimanip_cli.reasoning.errors import ReasonerError
from omnimanip_cli.reasoning.factory import make_reasoner
from omnimanip_cli.reasoning.types import DecomposeAnswer, DecomposeRequest, ObjectCandidate


def _r(values: list[float]) -> list[float]:
    return [round(float(v), 4) for v in values]  # mm precision keeps prompts short and keys stable


def candidate_from_instance(inst: Instance) -> ObjectCandidate:
    return ObjectCandidate(
        mark=inst.id, center=_r(inst.center), bbox_min=_r(inst.bbox_min), bbox_max=_r(inst.bbox_max),
        extents=_r(inst.extents), height=round(inst.height, 4), aspect=round(inst.aspect, 3),
        open_top=inst.open_top, color_name=inst.color_name, label=inst.label, flagged=inst.flagged,
        depth_estimated=inst.depth_estimated,
    )


def plan_from_answer(instruction: str, reasoner_name: str, answer: DecomposeAnswer,
                     instances: InstancesArtifact) -> TaskPlanArtifact:
    """Roles from the stages: an object that moves in one stage and is acted on in another is 'both'."""
    actives = {s.active for s in answer.stages if s.active}
    passives = {s.passive for s in answer.stages if s.passive}
    unverified = {u.label: u.reason for u in answer.unverified}
    objects = []
    for o in answer.objects:
        if o.label not in actives | passives:
            continue  # chosen but in no stage: an obstacle like any other
        role = "both" if o.label in actives and o.label in passives else ("active" if o.label in actives
                                                                           else "passive")
        objects.append(PlanObject(instance_id=o.mark, label=o.label, role=role, unverified=unverified.get(o.label)))
    places = {loc.stage: PlanLocation(name=loc.name, instance_id=loc.mark, position=loc.position)
              for loc in answer.locations}
    task_ids = {o.instance_id for o in objects} | {p.instance_id for p in places.values() if p.instance_id}
    return TaskPlanArtifact(
        instruction=instruction, reasoner=reasoner_name, objects=objects,
        stages=[PlanStage(index=i, action=s.action, active=s.active, passive=s.passive, part=s.part,
                          location=places.get(i))
                for i, s in enumerate(answer.stages)],
        obstacles=sorted(inst.id for inst in instances.instances if inst.id not in task_ids),
    )


def plan_task(config: ReasonerConfig, cache_dir: Path, instruction: str, instances: InstancesArtifact,
              marked_images: dict[str, np.ndarray]) -> TaskPlanArtifact:
    """Ask the configured reasoner which objects matter and the ordered stages; cache under ``cache_dir``."""
    if not instances.instances:
        raise ReasonerError(f"cannot decompose {instruction!r}: segment found no objects in the scene")
    reasoner = make_reasoner(config, cache_dir)
    request = DecomposeRequest(
        instruction=instruction,
        objects=[candidate_from_instance(i) for i in instances.instances],
        images={(cam if cam.startswith("marked_") else f"marked_{cam}"): img
                for cam, img in sorted(marked_images.items())},
    )
    answer = reasoner.decompose(request)
    return plan_from_answer(instruction, config.backend, answer, instances)
