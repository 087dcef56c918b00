"""Typed requests and answers of the four questions.

Requests carry their images as numpy arrays (RGB uint8); everything else is JSON. Answers are what a
model must return: their JSON schemas are sent as structured output, so every field is required and
extra keys are forbidden (the subset OpenAI's strict mode accepts). Checks a schema cannot express
(ids that exist, labels that are listed) live in ``check_against``, which the backends run so that a
bad answer gets the repair request like a malformed one.
"""

from __future__ import annotations

from typing import Any, ClassVar, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field
from pydantic.json_schema import SkipJsonSchema

from omnimanip_cli.artifacts.models import Action

Question = Literal["decompose", "ground_points", "caption_directions", "check_constraint"]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


# ---------------------------------------------------------------- requests


class ReasonerRequest(_Strict):
    """Base of every request: JSON fields plus named images (not part of ``payload``)."""

    model_config = ConfigDict(extra="forbid", arbitrary_types_allowed=True)
    question: ClassVar[Question]
    images: dict[str, np.ndarray] = Field(default_factory=dict, exclude=True,
                                          description="name -> RGB uint8 image (H, W, 3)")

    def payload(self) -> dict[str, Any]:
        """The JSON part of the request (images excluded; they are hashed separately)."""
        return self.model_dump(mode="json")


class ObjectCandidate(_Strict):
    """An instance as the reasoner sees it: its Set-of-Mark number and segment's descriptors."""

    mark: int = Field(ge=1, description="the number drawn on the marked image (= instance id)")
    center: list[float] = Field(description="world position of the centre, m (z up)")
    bbox_min: list[float]
    bbox_max: list[float]
    extents: list[float] = Field(description="long, short, height in metres")
    height: float
    aspect: float
    open_top: bool | None = Field(description="null: not observable (no camera looked into the top)")
    color_name: str
    label: str | None = None
    flagged: str | None = None
    depth_estimated: bool = Field(False, description="seen from one level side: the extent away from the "
                                  "camera is an estimate, not observed")


class StageRef(_Strict):
    """The stage a question is about: S_i = {action, active, passive}."""

    index: int = 0
    action: Action
    active: str | None
    passive: str | None
    part: str | None = None


class DecomposeRequest(ReasonerRequest):
    question: ClassVar[Question] = "decompose"
    instruction: str = Field(min_length=1)
    objects: list[ObjectCandidate]


class GridSpec(_Strict):
    rows: int = Field(ge=1)
    cols: int = Field(ge=1)


class GroundPointsRequest(ReasonerRequest):
    """Interaction points of one object. Visible points: on ``images['grid']``, the observation with a
    labelled Cartesian grid. Invisible points: on ``images['primary']`` then ``images['orthogonal']``,
    canonical renders of the object with the same grid."""

    question: ClassVar[Question] = "ground_points"
    instruction: str
    stage: StageRef
    object: str = Field(description="label of the object whose points are asked for")
    grid: GridSpec
    views: list[str] = Field(description="image names, in the order to reason over them")


class AxisRef(_Strict):
    axis_id: str = Field(description="the label drawn at the arrow tip")
    color: str = Field(description="the arrow's colour name")


class CaptionDirectionsRequest(ReasonerRequest):
    """Caption each principal axis (arrows drawn on ``images``), then score each caption's relevance."""

    question: ClassVar[Question] = "caption_directions"
    instruction: str
    stage: StageRef
    object: str
    axes: list[AxisRef] = Field(min_length=1)


class CheckConstraintRequest(ReasonerRequest):
    """A rendered outcome of one candidate constraint (``images``), to be judged."""

    question: ClassVar[Question] = "check_constraint"
    instruction: str
    stage: StageRef
    constraint: str = Field(description="the constraint in words (points, directions, distance, angle)")
    refine: bool = Field(False, description="already in the refinement phase (no second 'refine')")


# ---------------------------------------------------------------- answers


class ReasonerAnswer(_Strict):
    def check_against(self, request: ReasonerRequest) -> None:
        """Raise ValueError when the answer does not fit the request (checked after the schema)."""


class ChosenObject(_Strict):
    mark: int = Field(description="the mark number of a task-relevant object")
    label: str = Field(description="a short unique name for it, used by the stages")


class AnswerStage(_Strict):
    action: Action = Field(description="what the stage does: grasp (close the gripper on the passive object), "
                           "lift, place, fit, insert, pour, hammer (with the held active object), press, push, "
                           "pull, rotate (with the gripper)")
    active: str | None = Field(description="label of the object that moves; null = the robot's gripper")
    passive: str | None = Field(description="label of the object acted upon; null when there is none")
    part: str | None = Field(description="part of the passive object acted on (handle, lid, ...), or null")


class UnverifiedObject(_Strict):
    """A chosen object the reasoner could not check against what it knows (a match by elimination)."""

    label: str
    reason: str


class StageLocation(_Strict):
    """The place a stage acts towards (a target, a goal): a marker's mark and position when one was seen."""

    stage: int = Field(ge=0)
    name: str
    mark: int | None = None
    position: list[float] | None = None


class DecomposeAnswer(ReasonerAnswer):
    reasoning: str = Field(description="one or two sentences")
    objects: list[ChosenObject]
    stages: list[AnswerStage]
    # filled by the rules backend only; not part of the schema a model is asked to answer in
    unverified: SkipJsonSchema[list[UnverifiedObject]] = Field(default_factory=list)
    locations: SkipJsonSchema[list[StageLocation]] = Field(default_factory=list)

    def check_against(self, request: ReasonerRequest) -> None:
        assert isinstance(request, DecomposeRequest)
        marks = {o.mark for o in request.objects}
        labels = [o.label for o in self.objects]
        if not self.objects or not self.stages:
            raise ValueError("objects and stages must both be non-empty")
        for o in self.objects:
            if o.mark not in marks:
                raise ValueError(f"mark {o.mark} is not in the image (marks: {sorted(marks)})")
        if len(set(labels)) != len(labels):
            raise ValueError(f"object labels must be unique, got {labels}")
        if len({o.mark for o in self.objects}) != len(self.objects):
            raise ValueError("each mark may be chosen once")
        for i, s in enumerate(self.stages):
            if s.active is None and s.passive is None:
                raise ValueError(f"stage {i} ({s.action}) names no object: give its passive object")
            for role in ("active", "passive"):
                name = getattr(s, role)
                if name is not None and name not in labels:
                    raise ValueError(f"stage {i} {role} {name!r} is not a listed object label {labels}")


class GroundedPoint(_Strict):
    name: str = Field(description="what the point is, e.g. 'handle', 'spout tip', 'opening centre'")
    view: str = Field(description="the image it was located on")
    cell: str = Field(description="grid label of the cell holding the point, e.g. 'C4'")
    visible: bool = Field(description="visible and tangible (true) or reasoned on canonical views (false)")


class GroundPointsAnswer(ReasonerAnswer):
    reasoning: str
    points: list[GroundedPoint]

    def check_against(self, request: ReasonerRequest) -> None:
        assert isinstance(request, GroundPointsRequest)
        from omnimanip_cli.reasoning.visual.grid import cell_label_valid

        if not self.points:
            raise ValueError("at least one point is required")
        for p in self.points:
            if p.view not in request.views:
                raise ValueError(f"point {p.name!r}: view {p.view!r} is not one of {request.views}")
            if not cell_label_valid(p.cell, request.grid.rows, request.grid.cols):
                raise ValueError(f"point {p.name!r}: {p.cell!r} is not a cell of the "
                                 f"{request.grid.rows}x{request.grid.cols} grid")


class AxisCaption(_Strict):
    axis_id: str
    caption: str = Field(description="what the axis is, in the object's terms")
    score: float = Field(description="relevance of the caption to the stage, 0..1")


class CaptionDirectionsAnswer(ReasonerAnswer):
    directions: list[AxisCaption]

    def check_against(self, request: ReasonerRequest) -> None:
        assert isinstance(request, CaptionDirectionsRequest)
        asked = {a.axis_id for a in request.axes}
        got = [d.axis_id for d in self.directions]
        if set(got) != asked or len(got) != len(asked):
            raise ValueError(f"caption every axis exactly once: asked {sorted(asked)}, got {got}")
        for d in self.directions:
            if not 0.0 <= d.score <= 1.0:
                raise ValueError(f"axis {d.axis_id}: score {d.score} is outside 0..1")


class CheckConstraintAnswer(ReasonerAnswer):
    verdict: Literal["success", "failure", "refine"]
    reason: str

    def check_against(self, request: ReasonerRequest) -> None:
        assert isinstance(request, CheckConstraintRequest)
        if request.refine and self.verdict == "refine":
            raise ValueError("already refining: answer success or failure")


ANSWER_TYPES: dict[str, type[ReasonerAnswer]] = {
    "decompose": DecomposeAnswer,
    "ground_points": GroundPointsAnswer,
    "caption_directions": CaptionDirectionsAnswer,
    "check_constraint": CheckConstraintAnswer,
}


def answer_schema(question: str) -> dict[str, Any]:
    """The JSON schema of an answer, as sent to the endpoint."""
    return ANSWER_TYPES[question].model_json_schema()
