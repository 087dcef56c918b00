"""Closed-loop planning over every stage of a task: Algorithm 1 per stage with a checker, stages in order
(a grasp's outcome says how the object is held in the stages after it)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from omnimanip_cli.artifacts.models import (
    ConstraintsArtifact,
    RRCArtifact,
    RRCIteration,
    RRCStage,
    StageConstraints,
    TaskPlanArtifact,
)
from omnimanip_cli.geometry.constraints import to_world
from omnimanip_cli.geometry.transforms import invert
from omnimanip_cli.reasoning.primitives.scene import PerceivedScene
from omnimanip_cli.reasoning.rules.affordances import Affordances
from omnimanip_cli.rrc.algorithm import Check, run_rrc
from omnimanip_cli.rrc.alternatives import DirectionOption, primitive_alternatives
from omnimanip_cli.rrc.geometric import GeometricChecker, StageSituation
from omnimanip_cli.rrc.outcome import HeldGrasp, candidate_outcome
from omnimanip_cli.rrc.renders import OutcomeRenderer

RELEASING = {"place", "fit", "insert", "pull", "rotate", "press", "push"}  # the hand is empty after these
JudgeImages = Callable[[StageConstraints, object, dict[str, np.ndarray], bool], Check]


@dataclass
class PlanningSettings:
    enabled: bool = True
    max_initial: int = 6
    max_refine: int = 6
    refine_samples: int = 6
    cone_deg: float = 20.0
    seed: int = 0
    resample_primitives: bool = True  # our extension: one primitive swapped once K_i is exhausted
    max_alternatives: int = 8


@dataclass
class StagePlan:
    record: RRCStage
    images: dict[str, np.ndarray] = field(default_factory=dict)


def plan_stages(plan: TaskPlanArtifact, constraints: ConstraintsArtifact, scene: PerceivedScene,
                checker: GeometricChecker, renderer: OutcomeRenderer | None, settings: PlanningSettings,
                prefer: Callable[[str], str], judge: JudgeImages | None = None,
                affordances: Affordances | None = None, point_scores: dict[str, float] | None = None,
                directions: dict[str, list[DirectionOption]] | None = None,
                ) -> tuple[list[RRCStage], dict[str, np.ndarray], str | None]:
    """Per stage the accepted constraint and outcome; images by relative name; the failure reason (or None).

    ``judge`` (the VLM checker) sees the renders after the geometric checker accepted the placement as
    physically possible; without it the geometric verdict stands. With ``affordances`` (and
    ``settings.resample_primitives``) an exhausted K_i is retried with one primitive swapped: the stage's other
    usable points ranked by ``point_scores`` (points.json), the objects' other ``directions``."""
    held: HeldGrasp | None = None
    records: list[RRCStage] = []
    images: dict[str, np.ndarray] = {}
    rng = np.random.default_rng(settings.seed)
    for sc in constraints.stages:
        stage = next(s for s in plan.stages if s.index == sc.stage_index)
        passive = scene.objects[sc.passive] if sc.passive else None
        if passive is None:
            return records, images, f"stage {sc.stage_index} ({sc.action}) has no passive object"
        active = scene.objects.get(sc.active) if sc.active else None
        situation = StageSituation(stage.action, passive, active, held, prefer(stage.action), stage.part)

        def check(c, refining, k, phase, _s=situation, _sc=sc):  # type: ignore[no-untyped-def]
            result = checker.check(c, _s)
            if renderer is not None and result.outcome is not None:
                focus = to_world(c.passive, _s.passive.T_world_canon).point
                views = renderer.render(_sc.active, result.outcome, focus)
                for view, img in views.items():
                    rel = f"renders/s{_sc.stage_index}_k{k:02d}_{view}.png"
                    images[rel] = img
                    result.renders.append(f"rrc/{rel}")
                if judge is not None and result.verdict == "success":
                    verdict = judge(_sc, c, views, refining)
                    verdict.measured = {**result.measured, **verdict.measured}
                    verdict.renders, verdict.outcome = result.renders, result.outcome
                    result = verdict
            return result

        alternatives = None
        if affordances is not None and settings.resample_primitives:
            def alternatives(c, _s=situation, _a=affordances):  # type: ignore[no-untyped-def]
                return primitive_alternatives(c, _s.action, _s.part, _s.passive, _s.active, _a, point_scores or {},
                                              directions or {})

        if settings.enabled:
            res = run_rrc(sc.candidates, check, max_initial=settings.max_initial, max_refine=settings.max_refine,
                          refine_samples=settings.refine_samples, cone_deg=settings.cone_deg, rng=rng,
                          alternatives=alternatives, max_alternatives=settings.max_alternatives)
            iterations = [RRCIteration(k=it.k, phase=it.phase, candidate=it.candidate, renders=it.check.renders,
                                       verdict=it.check.verdict, reason=it.check.reason, seconds=round(it.seconds, 4),
                                       measured=it.check.measured) for it in res.iterations]
            accepted, outcome, reason = res.accepted, res.outcome, res.reason
        else:  # open-loop planning: the top candidate, unchecked; its outcome still placed for solve
            top = sc.candidates[0]
            out = candidate_outcome(top, passive, active, held, situation.prefer)  # type: ignore[arg-type]
            accepted, outcome, reason, iterations = top, out.T_active, "rrc disabled: top candidate taken", []
        failed = accepted is None
        records.append(RRCStage(stage_index=sc.stage_index, action=sc.action, iterations=iterations,
                                accepted=accepted, T_world_active=None if outcome is None else
                                np.round(outcome, 7).tolist(), failed=failed, reason=reason))
        if failed:
            return records, images, f"stage {sc.stage_index} ({sc.action} {sc.passive}): {reason}"
        assert outcome is not None
        if stage.action == "grasp":
            held = HeldGrasp(passive.label, invert(outcome) @ passive.T_world_canon, outcome)
        elif stage.action in RELEASING:
            held = None
    return records, images, None


def rrc_artifact(records: list[RRCStage], checker: str, enabled: bool) -> RRCArtifact:
    return RRCArtifact(checker=checker, enabled=enabled, stages=records)
