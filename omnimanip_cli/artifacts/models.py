"""Typed models of every JSON artifact of the run directory (contract version 1).

Each model carries ``schema`` ("omnimanip/<name>") and ``version``; ``schemas/<name>.v1.json`` is
generated from these classes (``omnimanip schemas --write``) and a test fails when they drift.
Poses are 4x4 row-major homogeneous matrices in metres; directions are unit 3-vectors.
"""

from __future__ import annotations

from typing import Annotated, ClassVar, Literal

import numpy as np
from pydantic import AfterValidator, BaseModel, ConfigDict, Field, model_validator

CONTRACT_VERSION = 1


def _finite(values: list[float]) -> list[float]:
    if not np.all(np.isfinite(np.asarray(values, dtype=float))):
        raise ValueError("values must be finite (no NaN or inf)")
    return values


def _mat(rows: int, cols: int):
    def check(m: list[list[float]]) -> list[list[float]]:
        a = np.asarray(m, dtype=float)
        if a.shape != (rows, cols):
            raise ValueError(f"expected a {rows}x{cols} matrix, got shape {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError("matrix must be finite (no NaN or inf)")
        return m

    return check


def _unit(v: list[float]) -> list[float]:
    n = float(np.linalg.norm(v))
    if not np.isfinite(n) or abs(n - 1.0) > 1e-3:
        raise ValueError(f"expected a unit vector, norm is {n:.4f}")
    return v


Vec3 = Annotated[list[float], Field(min_length=3, max_length=3), AfterValidator(_finite)]
Unit3 = Annotated[list[float], Field(min_length=3, max_length=3), AfterValidator(_finite), AfterValidator(_unit)]
Color = Annotated[list[float], Field(min_length=3, max_length=3), AfterValidator(_finite)]
Mat3 = Annotated[list[list[float]], AfterValidator(_mat(3, 3))]
Mat4 = Annotated[list[list[float]], AfterValidator(_mat(4, 4))]

# What a stage does; solve and execute switch on it. Actions with the gripper as the active object:
# grasp, press, push, pull, rotate; with a held object: lift, place, fit, insert, pour, hammer.
Action = Literal["grasp", "lift", "place", "fit", "insert", "pour", "press", "hammer", "push", "pull", "rotate"]
ACTIONS: tuple[str, ...] = Action.__args__  # type: ignore[attr-defined]

# Kinds of interaction point candidates computed on a canonical mesh (perception of primitives).
PointKind = Literal["centroid", "opening_center", "rim", "bottom_center", "top_center", "axis_end", "tip",
                    "handle", "button_top", "front_face", "part"]


class Artifact(BaseModel):
    """Base of every JSON artifact: a schema name and a major version."""

    model_config = ConfigDict(populate_by_name=True, extra="forbid")
    name: ClassVar[str] = ""

    schema_name: str = Field(alias="schema")
    version: int = Field(1, description="major version of the artifact contract")

    def to_json_dict(self) -> dict:
        return self.model_dump(mode="json", by_alias=True)


# ---------------------------------------------------------------- observation


class TaskArtifact(Artifact):
    """observation/task.json: the instruction and the cameras of the observation."""

    name: ClassVar[str] = "task"
    schema_name: Literal["omnimanip/task"] = Field("omnimanip/task", alias="schema")
    version: Literal[1] = 1
    instruction: str = Field(min_length=1)
    cameras: list[str] = Field(min_length=1, description="camera names; files are camera_<name>.json etc.")
    source: str = Field("capture", description="where the observation came from: capture, sim, ...")
    depth_units: Literal["m"] = "m"


class CameraArtifact(Artifact):
    """observation/camera_<cam>.json: pinhole intrinsics and the camera pose (OpenCV axes)."""

    name: ClassVar[str] = "camera"
    schema_name: Literal["omnimanip/camera"] = Field("omnimanip/camera", alias="schema")
    version: Literal[1] = 1
    camera: str
    K: Mat3
    T_world_cam: Mat4
    width: int = Field(gt=0)
    height: int = Field(gt=0)


# ---------------------------------------------------------------- segment


class InstanceMask(BaseModel):
    model_config = ConfigDict(extra="forbid")
    camera: str
    pixels: int = Field(ge=0, description="pixels of the instance visible in this camera")
    bbox_xyxy: list[int] | None = Field(None, description="pixel bounding box, inclusive")


class Instance(BaseModel):
    """A foreground object found by segment, with descriptors a reasoner can match nouns to."""

    model_config = ConfigDict(extra="forbid")
    id: int = Field(ge=1, description="instance id; label value in masks_<cam>.npz")
    label: str | None = Field(None, description="a name when the backend knows one (oracle, grounded_sam)")
    point_count: int = Field(ge=0)
    center: Vec3
    bbox_min: Vec3
    bbox_max: Vec3
    extents: Vec3 = Field(description="size along the gravity-aligned principal axes (long, short, height), m")
    height: float = Field(ge=0)
    aspect: float = Field(ge=0, description="height / largest horizontal extent")
    open_top: bool | None = Field(description="a cavity open at the top (cup, bin, vase); null: not observable "
                                  "(no camera looked down into the object's top steeply enough to see one)")
    depth_estimated: bool = Field(False, description="seen from one level side only: the extent away from the "
                                  "camera is bounded by free space, not observed")
    mean_color: Color = Field(description="mean RGB in 0..1")
    color_name: str
    masks: list[InstanceMask] = Field(default_factory=list)
    flagged: str | None = Field(None, description="why this instance is unreliable (too few points...)")


class SupportPlane(BaseModel):
    model_config = ConfigDict(extra="forbid")
    normal: Unit3
    offset: float = Field(description="plane n.x + offset = 0")
    inliers: int = Field(ge=0)


class InstancesArtifact(Artifact):
    """segment/instances.json."""

    name: ClassVar[str] = "instances"
    schema_name: Literal["omnimanip/instances"] = Field("omnimanip/instances", alias="schema")
    version: Literal[1] = 1
    backend: str
    plane: SupportPlane | None = None
    instances: list[Instance]
    skipped: list[str] = Field(default_factory=list, description="clusters dropped and why")


PlanRole = Literal["active", "passive", "both"]


class PlanObject(BaseModel):
    model_config = ConfigDict(extra="forbid")
    instance_id: int = Field(ge=1)
    label: str = Field(min_length=1)
    role: PlanRole
    unverified: str | None = Field(None, description="why this match was not checked against what the reasoner "
                                   "knows (a word it lacks, matched by elimination); null: a checked match")


class PlanLocation(BaseModel):
    """A place a stage acts towards (the instruction's target or goal), not an object to manipulate."""

    model_config = ConfigDict(extra="forbid")
    name: str = Field(min_length=1, description="the instruction's word for it (target, goal)")
    instance_id: int | None = Field(None, ge=1, description="the marker instance that shows it; null: no marker "
                                    "seen in the scene")
    position: Vec3 | None = Field(None, description="world position of the marker (its centre), m; null: unknown")


class PlanStage(BaseModel):
    """One stage S_i = {action, active, passive}; active None means the robot's gripper."""

    model_config = ConfigDict(extra="forbid")
    index: int = Field(ge=0)
    action: Action
    active: str | None = Field(description="label of the active object; null = the gripper itself")
    passive: str | None = Field(description="label of the passive object; null when there is none")
    part: str | None = Field(None, description="named part the stage acts on (handle, lid, knob...); "
                             "null = the object as a whole")
    location: PlanLocation | None = Field(None, description="the place the stage takes its active object to "
                                          "(place on the target); null: the stage has no place")


class TaskPlanArtifact(Artifact):
    """segment/task_plan.json: the task's objects and its ordered stages."""

    name: ClassVar[str] = "task_plan"
    schema_name: Literal["omnimanip/task_plan"] = Field("omnimanip/task_plan", alias="schema")
    version: Literal[1] = 1
    instruction: str
    reasoner: str
    objects: list[PlanObject] = Field(min_length=1)
    stages: list[PlanStage] = Field(min_length=1)
    obstacles: list[int] = Field(default_factory=list, description="instance ids that are not task objects")


# ---------------------------------------------------------------- mesh


class MeshEntry(BaseModel):
    model_config = ConfigDict(extra="forbid")
    instance_id: int = Field(ge=1)
    label: str | None = Field(None, description="the object's label, spelled as in task_plan.json (a plan "
                              "object) or as the segment backend named it")
    role: PlanRole | None = Field(None, description="the object's role in task_plan.json; null: not a task object")
    file: str = Field(description="PLY path relative to the run directory, world frame")
    vertices: int = Field(ge=0)
    faces: int = Field(ge=0)
    watertight: bool
    method: str
    completion: Literal["rotational", "mirror", "none"] = "none"
    flagged: str | None = None


class MeshesArtifact(Artifact):
    """mesh/meshes.json."""

    name: ClassVar[str] = "meshes"
    schema_name: Literal["omnimanip/meshes"] = Field("omnimanip/meshes", alias="schema")
    version: Literal[1] = 1
    backend: str
    meshes: list[MeshEntry]


# ---------------------------------------------------------------- canonicalize


class ObjectPose(BaseModel):
    model_config = ConfigDict(extra="forbid")
    instance_id: int = Field(ge=1)
    label: str | None = Field(None, description="spelled as in task_plan.json (a plan object) or as the "
                              "segment backend named it")
    role: PlanRole | None = Field(None, description="the object's role in task_plan.json; null: not a task object")
    T_world_canon: Mat4
    extents: Vec3 = Field(description="size along canonical x, y, z (z up), m")
    symmetry: Literal["rotational", "bilateral", "none"]
    up_axis: Unit3 = Field(description="canonical z in the world frame")
    file: str = Field(description="mesh in the canonical frame, relative path")


class PosesArtifact(Artifact):
    """canonicalize/poses.json."""

    name: ClassVar[str] = "poses"
    schema_name: Literal["omnimanip/poses"] = Field("omnimanip/poses", alias="schema")
    version: Literal[1] = 1
    backend: str
    objects: list[ObjectPose]


# ---------------------------------------------------------------- primitives


class InteractionPoint(BaseModel):
    """A candidate interaction point of one object, in its canonical frame (and the world, as perceived)."""

    model_config = ConfigDict(extra="forbid")
    id: str = Field(description="unique id, '<object>/<kind>' (numbered when repeated), referenced by constraints")
    object: str = Field(description="label of the object the point belongs to (as in task_plan.json)")
    instance_id: int = Field(ge=1)
    kind: PointKind
    p_canon: Vec3
    p_world: Vec3
    visible: bool = Field(description="visible and tangible in some camera (image grounded) or invisible "
                          "(reasoned on canonical renders)")
    visible_in: list[str] = Field(default_factory=list, description="cameras that see the point (projection "
                                  "plus depth test)")
    why: str = Field("", description="the geometric evidence behind the point (which end, why)")
    caption: str = ""
    score: float = Field(0.0, description="relevance to the stage it was chosen for, 0..1 (0: not chosen)")
    source: str = Field("", description="how it was grounded: geometry, rules, a grid cell and view")
    flagged: str | None = Field(None, description="why this point is unreliable (ambiguous ends, off the object)")


class PointsArtifact(Artifact):
    """primitives/points.json."""

    name: ClassVar[str] = "points"
    schema_name: Literal["omnimanip/points"] = Field("omnimanip/points", alias="schema")
    version: Literal[1] = 1
    points: list[InteractionPoint]


class InteractionDirection(BaseModel):
    """A candidate interaction direction of one object: a signed canonical axis (or a sampled one)."""

    model_config = ConfigDict(extra="forbid")
    id: str = Field(description="'<object>/<axis>' e.g. 'teapot/+z', or '<object>/u<k>' for uniform samples")
    object: str
    instance_id: int = Field(ge=1)
    v_canon: Unit3
    v_world: Unit3
    caption: str = ""
    score: float = Field(0.0, description="relevance of the caption to the task, 0..1")
    source: Literal["principal_axes", "uniform", "part", "refine"] = "principal_axes"


class DirectionsArtifact(Artifact):
    """primitives/directions.json."""

    name: ClassVar[str] = "directions"
    schema_name: Literal["omnimanip/directions"] = Field("omnimanip/directions", alias="schema")
    version: Literal[1] = 1
    sampling: Literal["principal_axes", "uniform"] = "principal_axes"
    directions: list[InteractionDirection]


class Primitive(BaseModel):
    """O = {p, v} in the object's canonical frame; object None = the gripper (p = its TCP, v = its approach
    axis, both in the TCP frame). ``point`` and ``direction`` name entries of points.json and
    directions.json (null for the gripper's own, or a direction resampled by RRC)."""

    model_config = ConfigDict(extra="forbid")
    object: str | None
    point: str | None = Field(None, description="id in points.json")
    direction: str | None = Field(None, description="id in directions.json")
    p: Vec3 = Field(description="the point in the object's canonical frame (TCP frame for the gripper)")
    v: Unit3 = Field(description="the direction in the object's canonical frame (TCP frame for the gripper)")


class DistanceTerm(BaseModel):
    """|p_active - p_passive| (or the signed offset along ``along``) should be ``target`` within ``tolerance``."""

    model_config = ConfigDict(extra="forbid")
    target: float = Field(description="m; negative only along the passive direction (inside an opening)")
    tolerance: float = Field(gt=0, description="m")
    along: Literal["distance", "passive_direction"] = Field(
        "distance", description="distance: Euclidean; passive_direction: the active point sits ``target`` "
        "along the passive direction from the passive point (above an opening, in front of a handle)")

    @model_validator(mode="after")
    def _euclidean_is_not_negative(self) -> DistanceTerm:
        if self.along == "distance" and self.target < 0:
            raise ValueError("a Euclidean distance target cannot be negative")
        return self


class AngleTerm(BaseModel):
    """The angle between v_active and v_passive (world) should be ``target_deg`` within ``tolerance_deg``."""

    model_config = ConfigDict(extra="forbid")
    target_deg: float = Field(ge=0, le=180)
    tolerance_deg: float = Field(gt=0, le=180)


class MotionTerm(BaseModel):
    """An articulated stage's motion: along a line, or about an axis (a hinge or a turn), in the world."""

    model_config = ConfigDict(extra="forbid")
    type: Literal["line", "hinge", "turn"]
    origin: Vec3 = Field(description="a point on the line or the axis, world")
    axis: Unit3 = Field(description="line direction (positive = the motion's sense) or rotation axis (right hand)")
    travel: float = Field(description="m along a line, degrees about an axis; sign = sense")
    estimated_from: str = Field("", description="the perceived geometry the motion was estimated from")


ConstraintKind = Literal["grasp", "point_to_point", "axis_alignment", "line_motion", "hinge_arc", "axis_turn",
                         "release"]


class Constraint(BaseModel):
    """C = {O_active, O_passive, d, theta} of one stage, with its kind and optional terms."""

    model_config = ConfigDict(extra="forbid")
    id: str
    stage_index: int = Field(ge=0)
    kind: ConstraintKind
    active: Primitive
    passive: Primitive
    distance: DistanceTerm | None = None
    angle: AngleTerm | None = None
    motion: MotionTerm | None = None
    score: float = 0.0
    provenance: str = Field("", description="how it was made: the template, the reasoner, an RRC resample")


class StageConstraints(BaseModel):
    model_config = ConfigDict(extra="forbid")
    stage_index: int = Field(ge=0)
    action: Action
    active: str | None
    passive: str | None
    candidates: list[Constraint] = Field(min_length=1, description="ordered list K_i, best first")


class ConstraintsArtifact(Artifact):
    """primitives/constraints.json."""

    name: ClassVar[str] = "constraints"
    schema_name: Literal["omnimanip/constraints"] = Field("omnimanip/constraints", alias="schema")
    version: Literal[1] = 1
    reasoner: str
    stages: list[StageConstraints]


# ---------------------------------------------------------------- rrc


class RRCIteration(BaseModel):
    model_config = ConfigDict(extra="forbid")
    k: int = Field(ge=1)
    phase: Literal["initial", "refine", "alternatives"]
    candidate: Constraint
    renders: list[str] = Field(default_factory=list, description="rendered outcome images, relative paths")
    verdict: Literal["success", "failure", "refine"]
    reason: str
    seconds: float = Field(0.0, ge=0)
    measured: dict[str, float] = Field(default_factory=dict, description="what the checker measured "
                                       "(distance error, angle error, penetration, reach)")


class RRCStage(BaseModel):
    model_config = ConfigDict(extra="forbid")
    stage_index: int = Field(ge=0)
    action: Action
    iterations: list[RRCIteration]
    accepted: Constraint | None
    T_world_active: Mat4 | None = Field(None, description="the accepted outcome pose of the active object")
    failed: bool
    reason: str = ""


class RRCArtifact(Artifact):
    """rrc/rrc.json: every Resample-Render-Check iteration per stage."""

    name: ClassVar[str] = "rrc"
    schema_name: Literal["omnimanip/rrc"] = Field("omnimanip/rrc", alias="schema")
    version: Literal[1] = 1
    checker: str
    enabled: bool = Field(True, description="false: open-loop planning, the top candidate taken unchecked")
    stages: list[RRCStage]


# ---------------------------------------------------------------- solve


class Grasp(BaseModel):
    """A grasp of one object: the TCP pose in the world and the object in the TCP frame."""

    model_config = ConfigDict(extra="forbid")
    object: str
    instance_id: int = Field(ge=1)
    T_world_tcp: Mat4
    T_tcp_object: Mat4 = Field(description="the object's canonical frame in the TCP frame while held")
    width: float = Field(ge=0, description="gripper opening across the grasp, m")
    approach: Unit3 = Field(description="approach direction (TCP z) in the world")
    score: float
    point: str | None = Field(None, description="the interaction point (points.json id) the grasp serves")


class Violation(BaseModel):
    model_config = ConfigDict(extra="forbid")
    distance_cm: float | None = None
    angle_deg: float | None = None


class PlanStep(BaseModel):
    """One stage's solution: what the TCP does and with which object in hand."""

    model_config = ConfigDict(extra="forbid")
    stage_index: int = Field(ge=0)
    action: Action
    constraint_id: str | None = None
    grasp: Grasp | None = Field(None, description="the grasp this stage makes or keeps")
    T_tcp_object: Mat4 | None = Field(None, description="the held object in the TCP frame (a tracked object "
                                      "pose re-targets the TCP through it); null when nothing is held")
    held_object: str | None = None
    held_point: Vec3 | None = Field(None, description="the held object's interaction point (the constraint's "
                                    "active point, object frame): a position-only re-target on the tracked "
                                    "in-hand pose keeps this point where the plan put it")
    target: Mat4 = Field(description="the stage's final TCP pose, world")
    T_world_object_target: Mat4 | None = Field(None, description="the held object's pose at the target")
    gripper: Literal["open", "close", "keep"]
    waypoints: list[int] = Field(description="[first, last] waypoint indices of the stage in trajectory.npz")
    losses: dict[str, float] = Field(default_factory=dict)
    violation: Violation = Field(default_factory=Violation)
    optimizer: str = ""
    iterations: int = Field(0, ge=0)
    seconds: float = Field(0.0, ge=0)
    notes: list[str] = Field(default_factory=list, description="what the planner gave up to make the stage "
                             "feasible (a retreat cut short)")


class PlanFailure(BaseModel):
    model_config = ConfigDict(extra="forbid")
    stage_index: int = Field(ge=0)
    reason: str


class PlanArtifact(Artifact):
    """solve/plan.json; the waypoints (times, TCP poses, gripper) are in trajectory.npz."""

    name: ClassVar[str] = "plan"
    schema_name: Literal["omnimanip/plan"] = Field("omnimanip/plan", alias="schema")
    version: Literal[1] = 1
    optimizer: str
    stages: list[PlanStep]
    failure: PlanFailure | None = None
    seconds: float = Field(0.0, ge=0)


# ---------------------------------------------------------------- execute


class StageOutcome(BaseModel):
    model_config = ConfigDict(extra="forbid")
    stage_index: int = Field(ge=0)
    action: Action
    outcome: Literal["success", "failure", "skipped"]
    replans: int = Field(0, ge=0)
    resolves: int = Field(0, ge=0, description="target re-solves after a tracked pose moved")
    tracking_error_mm: float | None = None
    duration_s: float = Field(ge=0)
    message: str = ""


class ExecutionArtifact(Artifact):
    """execute/execution.json."""

    name: ClassVar[str] = "execution"
    schema_name: Literal["omnimanip/execution"] = Field("omnimanip/execution", alias="schema")
    version: Literal[1] = 1
    backend: str
    closed_loop: bool
    success: bool | None = Field(description="null when nobody judged (judged_by 'none')")
    judged_by: Literal["simulator", "environment", "none"]
    stages: list[StageOutcome]
    replans: int = Field(ge=0)
    resolves: int = Field(0, ge=0)
    tracking_error_mm: float | None = None
    tracking_hz: float | None = None
    sim_seconds: float | None = None
    seconds: float = Field(0.0, ge=0)
    message: str = ""


# ---------------------------------------------------------------- manifest


class StageRecord(BaseModel):
    model_config = ConfigDict(extra="forbid")
    status: Literal["done", "failed", "running"]
    backend: str | None = None
    params_hash: str
    inputs: dict[str, str] = Field(default_factory=dict, description="relative path -> sha256")
    outputs: dict[str, str] = Field(default_factory=dict, description="relative path -> sha256")
    started_at: str
    duration_s: float | None = None
    error: str | None = None
    pid: int | None = None


class ManifestArtifact(Artifact):
    """manifest.json: the state of every stage that has run."""

    name: ClassVar[str] = "manifest"
    schema_name: Literal["omnimanip/manifest"] = Field("omnimanip/manifest", alias="schema")
    version: Literal[1] = 1
    stages: dict[str, StageRecord] = Field(default_factory=dict)


ARTIFACT_MODELS: dict[str, type[Artifact]] = {
    m.name: m
    for m in (
        TaskArtifact, CameraArtifact, InstancesArtifact, TaskPlanArtifact, MeshesArtifact, PosesArtifact,
        PointsArtifact, DirectionsArtifact, ConstraintsArtifact, RRCArtifact, PlanArtifact,
        ExecutionArtifact, ManifestArtifact,
    )
}
