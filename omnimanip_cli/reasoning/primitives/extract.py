"""From task plan and perceived objects to points, directions and an ordered constraint list K_i per stage.

Per task object: geometric point candidates on its canonical mesh (tagged visible per camera) and candidate
directions. Per stage: the reasoner grounds the points of each object it involves (ground_points, on the
labelled-grid crop and two canonical renders), captions and scores its directions (caption_directions, arrows
drawn on a render), then pairs them into constraints (propose_constraints); motions of articulated stages are
estimated from the geometry. Nothing here reads simulator ground truth.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from omnimanip_cli.artifacts.models import (
    AngleTerm,
    Constraint,
    ConstraintsArtifact,
    DirectionsArtifact,
    DistanceTerm,
    InteractionDirection,
    InteractionPoint,
    PlanStage,
    PointsArtifact,
    Primitive,
    StageConstraints,
    TaskPlanArtifact,
)
from omnimanip_cli.errors import StageFailed
from omnimanip_cli.geometry.primitives import PointCandidate
from omnimanip_cli.reasoning.base import Reasoner
from omnimanip_cli.reasoning.primitives.candidates import WorldCandidate, object_candidates
from omnimanip_cli.reasoning.primitives.directions import DirectionCandidate, direction_candidates
from omnimanip_cli.reasoning.primitives.motions import MotionUnknown, motion_term
from omnimanip_cli.reasoning.primitives.scene import PerceivedObject, PerceivedScene
from omnimanip_cli.reasoning.primitives.views import GroundingView, canonical_views, grid_view
from omnimanip_cli.reasoning.rules.affordances import Affordances, load_affordances
from omnimanip_cli.reasoning.types import (
    AxisRef,
    CaptionDirectionsRequest,
    GridSpec,
    GroundPointsRequest,
    PointCandidateRef,
    PrimitiveRef,
    ProposeConstraintsRequest,
    StageRef,
)
from omnimanip_cli.reasoning.visual.arrows import AXIS_COLORS, draw_axis_arrows
from omnimanip_cli.robot.panda import PAD_HALF_SIZE

KINDS_BY_ACTION: dict[str, list[str]] = {
    "grasp": ["grasp"],
    "lift": ["point_to_point", "axis_alignment"], "place": ["point_to_point", "axis_alignment"],
    "fit": ["point_to_point", "axis_alignment"], "insert": ["axis_alignment", "point_to_point"],
    "pour": ["point_to_point", "axis_alignment"], "hammer": ["point_to_point", "axis_alignment"],
    "press": ["line_motion"], "push": ["hinge_arc", "line_motion"], "pull": ["line_motion", "hinge_arc"],
    "rotate": ["axis_turn", "hinge_arc"],
}
GRIPPER_POINTS = {"tcp": [0.0, 0.0, 0.0], "fingertip": [0.0, 0.0, PAD_HALF_SIZE[2]]}
GRIPPER_APPROACH = [0.0, 0.0, 1.0]


@dataclass
class ObjectPrimitives:
    obj: PerceivedObject
    candidates: list[WorldCandidate]
    views: list[GroundingView]
    directions: list[DirectionCandidate]
    lifted: list[WorldCandidate] = field(default_factory=list)  # points located by a cell, not a candidate
    point_scores: dict[str, float] = field(default_factory=dict)
    point_sources: dict[str, list[str]] = field(default_factory=dict)
    direction_scores: dict[str, float] = field(default_factory=dict)
    direction_captions: dict[str, str] = field(default_factory=dict)

    def point(self, pid: str) -> WorldCandidate:
        for c in (*self.candidates, *self.lifted):
            if c.id == pid:
                return c
        raise KeyError(pid)

    def direction(self, did: str) -> DirectionCandidate:
        key = did.split("/", 1)[1]
        for d in self.directions:
            if d.key == key:
                return d
        raise KeyError(did)


@dataclass
class PrimitivesResult:
    points: PointsArtifact
    directions: DirectionsArtifact
    constraints: ConstraintsArtifact
    images: dict[str, np.ndarray]


def _stage_ref(s: PlanStage) -> StageRef:
    return StageRef(index=s.index, action=s.action, active=s.active, passive=s.passive, part=s.part)


def _candidate_refs(op: ObjectPrimitives) -> list[PointCandidateRef]:
    refs = []
    for c in op.candidates:
        cells = {}
        for view in op.views:
            cell = view.cell_of(c.c.p if view.in_canonical else c.p_world)
            if cell is not None:
                cells[view.name] = cell
        refs.append(PointCandidateRef(id=c.id, kind=c.c.kind, name=c.c.name, tags=sorted(c.c.tags),
                                      why=c.c.why[:160], visible=c.visible, cells=cells))
    return refs


def _lift(op: ObjectPrimitives, view_name: str, cell: str, name: str) -> WorldCandidate | None:
    view = next((v for v in op.views if v.name == view_name), None)
    if view is None:
        return None
    p = view.lift(cell)
    if p is None:
        return None
    obj = op.obj
    if view.in_canonical:
        p_canon, p_world = p, obj.to_world(p)
    else:
        p_world = p
        p_canon = obj.T_world_canon[:3, :3].T @ (p - obj.T_world_canon[:3, 3])
    key = f"{name.replace(' ', '_')}_{view_name}_{cell}"
    c = PointCandidate("part", key, p_canon, f"located by the reasoner on the {view_name} view, cell {cell}")
    wc = WorldCandidate(f"{obj.label}/{key}", obj.label, obj.instance_id, c, p_world,
                        [] if view.in_canonical else [view_name])
    if all(x.id != wc.id for x in op.lifted):
        op.lifted.append(wc)
    return wc


def _images_for(op: ObjectPrimitives) -> dict[str, np.ndarray]:
    return {v.name: v.image for v in op.views}


def _ground(reasoner: Reasoner, instruction: str, stage: PlanStage, role: str, op: ObjectPrimitives,
            grid_rows: int) -> list[str]:
    """Point ids of ``op``'s object for ``stage``, best first (candidates, or cells lifted to 3D)."""
    request = GroundPointsRequest(
        instruction=instruction, stage=_stage_ref(stage), object=op.obj.label, role=role,  # type: ignore[arg-type]
        part=stage.part if role == "passive" else None, grid=GridSpec(rows=grid_rows, cols=grid_rows),
        views=[v.name for v in op.views], candidates=_candidate_refs(op), images=_images_for(op))
    answer = reasoner.ground_points(request)
    ids: list[str] = []
    for p in answer.points:
        if p.candidate is not None:
            pid = p.candidate
        else:
            wc = _lift(op, p.view, p.cell, p.name)
            if wc is None:
                continue  # a cell off the object: never an invented point
            pid = wc.id
        if pid not in ids:
            ids.append(pid)
    for rank, pid in enumerate(ids):
        score = round(1.0 - 0.15 * rank, 3) if rank < 6 else 0.1
        op.point_scores[pid] = max(op.point_scores.get(pid, 0.0), score)
        op.point_sources.setdefault(pid, []).append(f"stage {stage.index} {stage.action} ({role}) rank {rank + 1}")
    return ids


def _arrow_image(op: ObjectPrimitives) -> np.ndarray | None:
    view = next((v for v in op.views if v.name == "primary"), None)
    if view is None:
        return None
    v = op.obj.vertices
    centre = 0.5 * (v.min(axis=0) + v.max(axis=0))
    length = 0.6 * float(np.max(np.ptp(v, axis=0)))
    colours = list(AXIS_COLORS)
    axes = np.array([d.v for d in op.directions])
    labels = [d.key for d in op.directions]
    try:
        image, _ = draw_axis_arrows(view.plain, view.K, view.T_world_cam, centre, axes, length=length,
                                    labels=labels, colors=[colours[i % len(colours)] for i in range(len(labels))])
    except ValueError:
        return None
    return image


def _caption(reasoner: Reasoner, instruction: str, stage: PlanStage, op: ObjectPrimitives,
             arrows: np.ndarray | None) -> dict[str, float]:
    """This stage's score of each direction of ``op``'s object, best first."""
    colours = list(AXIS_COLORS)
    request = CaptionDirectionsRequest(
        instruction=instruction, stage=_stage_ref(stage), object=op.obj.label,
        axes=[AxisRef(axis_id=d.key, color=colours[i % len(colours)], towards=d.facts)
              for i, d in enumerate(op.directions)],
        images={"arrows": arrows} if arrows is not None else {})
    answer = reasoner.caption_directions(request)
    order = []
    for a in sorted(answer.directions, key=lambda a: -a.score):
        did = f"{op.obj.label}/{a.axis_id}"
        op.direction_scores[did] = max(op.direction_scores.get(did, 0.0), a.score)
        op.direction_captions.setdefault(did, a.caption)
        order.append((did, a.score))
    return dict(order)


def _prim_refs(op: ObjectPrimitives, point_ids: list[str], dir_scores: dict[str, float]
               ) -> tuple[list[PrimitiveRef], list[PrimitiveRef]]:
    points = [PrimitiveRef(id=pid, object=op.obj.label, name=op.point(pid).c.name,
                           score=round(1.0 - 0.15 * rank, 3)) for rank, pid in enumerate(point_ids)]
    dirs = []
    for did, score in dir_scores.items():
        d = op.direction(did)
        dirs.append(PrimitiveRef(id=did, object=op.obj.label, name=",".join([d.key, *d.facts]), score=score))
    return points, dirs


def _constraints(stage: PlanStage, answer_constraints: list, active: ObjectPrimitives | None,
                 passive: ObjectPrimitives, aff: Affordances, reasoner_name: str) -> list[Constraint]:
    out: list[Constraint] = []
    contact = aff.gripper_contact(stage.action)
    problems = []
    for k, pc in enumerate(answer_constraints):
        if active is None:
            a_prim = Primitive(object=None, point=None, direction=None, p=GRIPPER_POINTS[contact],
                               v=GRIPPER_APPROACH)
        else:
            if pc.active_point is None or pc.active_direction is None:
                problems.append(f"constraint {k}: a held object needs an active point and direction")
                continue
            ap, ad = active.point(pc.active_point), active.direction(pc.active_direction)
            a_prim = Primitive(object=active.obj.label, point=ap.id, direction=f"{active.obj.label}/{ad.key}",
                               p=np.round(ap.c.p, 5).tolist(), v=np.round(ad.v / np.linalg.norm(ad.v), 6).tolist())
        pp = passive.point(pc.passive_point)
        if pc.passive_direction is not None:
            pd = passive.direction(pc.passive_direction)
            pv, pdid = pd.v / np.linalg.norm(pd.v), f"{passive.obj.label}/{pd.key}"
        else:
            pv, pdid = np.array([0.0, 0.0, 1.0]), None
        p_prim = Primitive(object=passive.obj.label, point=pp.id, direction=pdid, p=np.round(pp.c.p, 5).tolist(),
                           v=np.round(pv, 6).tolist())
        distance = None
        if pc.distance_m is not None:
            distance = DistanceTerm(target=float(pc.distance_m), tolerance=float(pc.distance_tolerance_m),
                                    along=pc.distance_along)
        angle = None
        if pc.angle_deg is not None and (pc.passive_direction is not None):
            angle = AngleTerm(target_deg=float(pc.angle_deg), tolerance_deg=float(pc.angle_tolerance_deg))
        try:
            motion = motion_term(pc.kind, aff.motion(stage.action, _motion_type(pc.kind)), passive.obj,
                                 pp.p_world)
        except MotionUnknown as e:
            problems.append(f"constraint {k} ({pc.kind}): {e}")
            continue
        score = round(max(0.05, 1.0 - 0.1 * len(out)), 3)
        out.append(Constraint(id=f"s{stage.index}-c{len(out)}", stage_index=stage.index, kind=pc.kind,
                              active=a_prim, passive=p_prim, distance=distance, angle=angle, motion=motion,
                              score=score, provenance=f"{reasoner_name}: {pc.reason}"))
    if not out:
        raise StageFailed(f"primitives: stage {stage.index} ({stage.action} {stage.passive}): no usable constraint "
                          f"({'; '.join(problems) or 'the reasoner proposed none'})")
    return out


def _motion_type(kind: str) -> str:
    return {"line_motion": "line", "hinge_arc": "hinge", "axis_turn": "turn"}.get(kind, "")


def extract_primitives(reasoner: Reasoner, reasoner_name: str, plan: TaskPlanArtifact, scene: PerceivedScene, *,
                       grid_rows: int = 8, sampling: str = "principal_axes", n_uniform: int = 14,
                       affordances: Affordances | None = None) -> PrimitivesResult:
    aff = affordances or load_affordances()
    per: dict[str, ObjectPrimitives] = {}
    for po in plan.objects:
        obj = scene.objects.get(po.label)
        if obj is None:
            raise StageFailed(f"primitives: task object {po.label!r} (instance {po.instance_id}) has no canonical "
                              "pose and mesh: it cannot get interaction primitives")
        cands = object_candidates(obj, scene.frames, scene.masks)
        views = [v for v in [grid_view(obj, scene, grid_rows)] if v is not None] + canonical_views(obj, scene,
                                                                                                   grid_rows)
        assert obj.parts is not None
        per[po.label] = ObjectPrimitives(obj, cands, views, direction_candidates(obj.parts, sampling, n_uniform))
    images: dict[str, np.ndarray] = {}
    arrows = {label: _arrow_image(op) for label, op in per.items()}
    for label, op in per.items():
        for v in op.views:
            images[f"{label}_{v.name}"] = v.image
        if arrows[label] is not None:
            images[f"{label}_arrows"] = arrows[label]  # type: ignore[assignment]
    stages: list[StageConstraints] = []
    for stage in plan.stages:
        if stage.passive is None or stage.passive not in per:
            raise StageFailed(f"primitives: stage {stage.index} ({stage.action}) has no passive object with "
                              f"primitives (passive: {stage.passive!r})")
        passive = per[stage.passive]
        active = per.get(stage.active) if stage.active is not None else None
        if stage.active is not None and active is None:
            raise StageFailed(f"primitives: stage {stage.index} ({stage.action}): active object {stage.active!r} "
                              "has no primitives")
        p_ids = _ground(reasoner, plan.instruction, stage, "passive", passive, grid_rows)
        if not p_ids:
            raise StageFailed(f"primitives: stage {stage.index} ({stage.action} {stage.passive}"
                              f"{' ' + stage.part if stage.part else ''}): no usable interaction point on "
                              f"{stage.passive!r} (candidates: {', '.join(c.c.name for c in passive.candidates)})")
        p_dirs = _caption(reasoner, plan.instruction, stage, passive, arrows[passive.obj.label])
        a_pts, a_dirs = [], []
        if active is not None:
            a_ids = _ground(reasoner, plan.instruction, stage, "active", active, grid_rows)
            if not a_ids:
                raise StageFailed(f"primitives: stage {stage.index} ({stage.action}): no usable interaction point on "
                                  f"{stage.active!r} (candidates: {', '.join(c.c.name for c in active.candidates)})")
            a_dir_ids = _caption(reasoner, plan.instruction, stage, active, arrows[active.obj.label])
            a_pts, a_dirs = _prim_refs(active, a_ids, a_dir_ids)
        pp, pd = _prim_refs(passive, p_ids, p_dirs)
        request = ProposeConstraintsRequest(
            instruction=plan.instruction, stage=_stage_ref(stage), active_points=a_pts, active_directions=a_dirs,
            passive_points=pp, passive_directions=pd, kinds=KINDS_BY_ACTION.get(stage.action, ["point_to_point"]))
        answer = reasoner.propose_constraints(request)
        candidates = _constraints(stage, answer.constraints, active, passive, aff, reasoner_name)
        stages.append(StageConstraints(stage_index=stage.index, action=stage.action, active=stage.active,
                                       passive=stage.passive, candidates=candidates))
    return PrimitivesResult(_points_artifact(per), _directions_artifact(per, sampling),
                            ConstraintsArtifact(reasoner=reasoner_name, stages=stages), images)


def _points_artifact(per: dict[str, ObjectPrimitives]) -> PointsArtifact:
    points = []
    for op in per.values():
        for c in (*op.candidates, *op.lifted):
            chosen = op.point_sources.get(c.id, [])
            points.append(InteractionPoint(
                id=c.id, object=c.object, instance_id=c.instance_id, kind=c.c.kind,  # type: ignore[arg-type]
                p_canon=np.round(c.c.p, 5).tolist(), p_world=np.round(c.p_world, 5).tolist(), visible=c.visible,
                visible_in=c.visible_in, why=c.c.why, caption=c.c.name.replace("_", " "),
                score=op.point_scores.get(c.id, 0.0),
                source="geometry" + (f"; chosen for {', '.join(chosen)}" if chosen else ""), flagged=c.c.flagged))
    return PointsArtifact(points=points)


def _directions_artifact(per: dict[str, ObjectPrimitives], sampling: str) -> DirectionsArtifact:
    out = []
    for op in per.values():
        for d in op.directions:
            did = f"{op.obj.label}/{d.key}"
            v = d.v / np.linalg.norm(d.v)
            out.append(InteractionDirection(
                id=did, object=op.obj.label, instance_id=op.obj.instance_id, v_canon=np.round(v, 6).tolist(),
                v_world=np.round(op.obj.dir_to_world(v), 6).tolist(),
                caption=op.direction_captions.get(did, ", ".join(d.facts)), score=op.direction_scores.get(did, 0.0),
                source=d.source))  # type: ignore[arg-type]
    return DirectionsArtifact(sampling=sampling, directions=out)  # type: ignore[arg-type]
