"""The VLM checker: the rendered outcome and the constraint in words, asked as the reasoner's check_constraint
question (answer success, failure or refine with a reason), through the configured backend and its cache."""

from __future__ import annotations

import numpy as np

from omnimanip_cli.artifacts.models import Constraint, StageConstraints, TaskPlanArtifact
from omnimanip_cli.geometry.constraints import describe
from omnimanip_cli.reasoning.base import Reasoner
from omnimanip_cli.reasoning.types import CheckConstraintRequest, StageRef
from omnimanip_cli.rrc.algorithm import Check


class VlmJudge:
    def __init__(self, reasoner: Reasoner, plan: TaskPlanArtifact) -> None:
        self.reasoner = reasoner
        self.plan = plan

    def __call__(self, sc: StageConstraints, c: Constraint, views: dict[str, np.ndarray], refining: bool) -> Check:
        stage = next(s for s in self.plan.stages if s.index == sc.stage_index)
        request = CheckConstraintRequest(
            instruction=self.plan.instruction,
            stage=StageRef(index=stage.index, action=stage.action, active=stage.active, passive=stage.passive,
                           part=stage.part),
            constraint=describe(c), refine=refining, images=dict(views))
        answer = self.reasoner.check_constraint(request)
        return Check(answer.verdict, f"vlm: {answer.reason}")
