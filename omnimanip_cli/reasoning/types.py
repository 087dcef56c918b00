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

Question = Literal["decompose", "ground_points", "caption_directions", "propose_constraints", "check_constraint"]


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


class PointCandidateRef(_Strict):
    """A geometric point candidate as the reasoner sees it: what it is and which grid cell holds it per view."""

    id: str
    kind: str
    name: str
    tags: list[str] = Field(default_factory=list)
    why: str = ""
    visible: bool
    cells: dict[str, str] = Field(default_factory=dict, description="view name -> grid cell holding the point")


class GroundPointsRequest(ReasonerRequest):
    """Interaction points of one object. Visible points: on ``images['grid']``, the observation with a
    labelled Cartesian grid. Invisible points: on ``images['primary']`` then ``images['orthogonal']``,
    canonical renders of the object with the same grid. ``candidates`` are the geometric candidates
    (with their cells): a point may be one of them, or any cell on the object."""

    question: ClassVar[Question] = "ground_points"
    instruction: str
    stage: StageRef
    object: str = Field(description="label of the object whose points are asked for")
    role: Literal["active", "passive"] = Field("passive", description="the object's role in the stage")
    part: str | None = Field(None, description="the part the stage names (handle, lid, ...), if any")
    grid: GridSpec
    views: list[str] = Field(description="image names, in the order to reason over them")
    candidates: list[PointCandidateRef] = Field(default_factory=list)


class AxisRef(_Strict):
    axis_id: str = Field(description="the label drawn at the arrow tip")
    color: str = Field(description="the arrow's colour name")
    towards: list[str] = Field(default_factory=list, description="geometric facts: the point candidates the "
                               "axis points towards from the object's centre (e.g. 'handle', 'tip_thin', 'up')")


class CaptionDirectionsRequest(ReasonerRequest):
    """Caption each principal axis (arrows drawn on ``images``), then score each caption's relevance."""

    question: ClassVar[Question] = "caption_directions"
    instruction: str
    stage: StageRef
    object: str
    axes: list[AxisRef] = Field(min_length=1)


class PrimitiveRef(_Strict):
    """A grounded point or a scored direction offered for pairing into constraints."""

    id: str
    object: str
    name: str = Field(description="the point's kind and name, or the direction's caption")
    score: float = 0.0


class ProposeConstraintsRequest(ReasonerRequest):
    """Pair the stage's primitives into an ordered list of constraints, choosing each distance and angle."""

    question: ClassVar[Question] = "propose_constraints"
    instruction: str
    stage: StageRef
    active_points: list[PrimitiveRef] = Field(description="points of the active object (the gripper: none)")
    active_directions: list[PrimitiveRef]
    passive_points: list[PrimitiveRef]
    passive_directions: list[PrimitiveRef]
    kinds: list[str] = Field(description="constraint kinds to choose from")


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
    candidate: str | None = Field(description="the id of the listed candidate this point is, or null for a "
                                  "point located by its cell alone")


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
            ids = {c.id for c in request.candidates}
            if p.candidate is not None and p.candidate not in ids:
                raise ValueError(f"point {p.name!r}: candidate {p.candidate!r} is not listed ({sorted(ids)})")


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


class ProposedConstraint(_Strict):
    kind: Literal["grasp", "point_to_point", "axis_alignment", "line_motion", "hinge_arc", "axis_turn"]
    active_point: str | None = Field(description="id of an active point; null = the gripper's TCP")
    active_direction: str | None = Field(description="id of an active direction; null = the gripper's approach")
    passive_point: str = Field(description="id of a passive point")
    passive_direction: str | None = Field(description="id of a passive direction, or null")
    distance_m: float | None = Field(description="target distance (m), or null for no distance term")
    distance_along: Literal["distance", "passive_direction"] = Field(
        description="distance: Euclidean; passive_direction: the active point sits distance_m along the passive "
        "direction from the passive point (negative: against it, e.g. inside an opening)")
    distance_tolerance_m: float = Field(description="tolerance of the distance, m (> 0)")
    angle_deg: float | None = Field(description="target angle between the two directions, or null")
    angle_tolerance_deg: float = Field(description="tolerance of the angle, degrees (> 0)")
    reason: str


class ProposeConstraintsAnswer(ReasonerAnswer):
    constraints: list[ProposedConstraint]

    def check_against(self, request: ReasonerRequest) -> None:
        assert isinstance(request, ProposeConstraintsRequest)
        if not self.constraints:
            raise ValueError("propose at least one constraint")
        ap = {p.id for p in request.active_points}
        ad = {d.id for d in request.active_directions}
        pp = {p.id for p in request.passive_points}
        pd = {d.id for d in request.passive_directions}
        for i, c in enumerate(self.constraints):
            if c.kind not in request.kinds:
                raise ValueError(f"constraint {i}: kind {c.kind!r} is not one of {request.kinds}")
            for value, allowed, what in ((c.active_point, ap, "active_point"), (c.active_direction, ad,
                                          "active_direction"), (c.passive_direction, pd, "passive_direction")):
                if value is not None and value not in allowed:
                    raise ValueError(f"constraint {i}: {what} {value!r} is not listed ({sorted(allowed)})")
            if c.passive_point not in pp:
                raise ValueError(f"constraint {i}: passive_point {c.passive_point!r} is not listed ({sorted(pp)})")
            if c.distance_tolerance_m <= 0 or c.angle_tolerance_deg <= 0:
                raise ValueError(f"constraint {i}: tolerances must be positive")
            if c.angle_deg is not None and not 0 <= c.angle_deg <= 180:
                raise ValueError(f"constraint {i}: angle {c.angle_deg} is outside 0..180")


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
    "propose_constraints": ProposeConstraintsAnswer,
    "check_constraint": CheckConstraintAnswer,
}


def answer_schema(question: str) -> dict[str, Any]:
    """The JSON schema of an answer, as sent to the endpoint."""
    return ANSWER_TYPES[question].model_json_schema()
