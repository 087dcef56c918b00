"""Hand-made scenes for the solve tests: small trimesh objects, constraints built by hand, and the upstream
artifacts (instances, poses + canonical meshes, points, constraints, rrc) written with the real writers."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import trimesh

from omnimanip_cli.artifacts.io import write_ply_atomic
from omnimanip_cli.artifacts.models import (
    AngleTerm,
    Constraint,
    ConstraintsArtifact,
    DistanceTerm,
    Instance,
    InstancesArtifact,
    InteractionPoint,
    MotionTerm,
    ObjectPose,
    PlanObject,
    PlanStage,
    PointsArtifact,
    PosesArtifact,
    Primitive,
    RRCArtifact,
    RRCStage,
    StageConstraints,
    SupportPlane,
    TaskPlanArtifact,
)
from omnimanip_cli.artifacts.rundir import RunDir
from omnimanip_cli.artifacts.store import write_artifact
from omnimanip_cli.geometry.transforms import apply, pose, rot_z
from omnimanip_cli.planning.config import SolveConfig
from omnimanip_cli.planning.scene import PlanningScene, Table, scene_object

GRIPPER = Primitive(object=None, p=[0.0, 0.0, 0.0], v=[0.0, 0.0, 1.0])


def cup_mesh(radius: float = 0.032, height: float = 0.08) -> trimesh.Trimesh:
    m = trimesh.creation.cylinder(radius=radius, height=height, sections=24)
    m.apply_translation([0, 0, height / 2])
    return m


def box_mesh(extents: tuple[float, float, float]) -> trimesh.Trimesh:
    m = trimesh.creation.box(extents=extents)
    m.apply_translation([0, 0, extents[2] / 2])
    return m


def pen_mesh(length: float = 0.14, radius: float = 0.006) -> trimesh.Trimesh:
    """A pen lying along its canonical x."""
    m = trimesh.creation.cylinder(radius=radius, height=length, sections=16)
    m.apply_transform(pose(np.array([[0, 0, 1.0], [0, 1.0, 0], [-1.0, 0, 0]]), (0, 0, radius)))
    return m


def holder_mesh(radius: float = 0.022, height: float = 0.08, wall: float = 0.004) -> trimesh.Trimesh:
    """An open cylinder (a pen holder) with a floor: closed shells that touch but do not overlap (the signed
    distance's inside test counts crossings)."""
    ring = trimesh.creation.annulus(r_min=radius - wall, r_max=radius, height=height, sections=24)
    ring.apply_translation([0, 0, height / 2])
    floor = trimesh.creation.cylinder(radius=radius - wall, height=0.006, sections=24)
    floor.apply_translation([0, 0, 0.003])
    return trimesh.util.concatenate([ring, floor])


def drawer_mesh() -> trimesh.Trimesh:
    """A cabinet (canonical +x out of the front) 16 cm tall with a horizontal bar handle along y, 5 cm in front
    of the front and 2.5 cm below the top (the simulator's cabinet), on two posts at its ends."""
    body = box_mesh((0.20, 0.26, 0.16))
    bar = trimesh.creation.cylinder(radius=0.008, height=0.11, sections=12)
    bar.apply_transform(pose(np.array([[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0]]), (0.10 + 0.05, 0.0, 0.135)))
    posts = [trimesh.creation.box(extents=(0.042, 0.01, 0.01)) for _ in range(2)]  # front to bar, no overlap
    posts[0].apply_translation([0.121, 0.05, 0.135])
    posts[1].apply_translation([0.121, -0.05, 0.135])
    return trimesh.util.concatenate([body, bar, *posts])


@dataclass
class Obj:
    name: str
    mesh: trimesh.Trimesh
    T_world_canon: np.ndarray
    points: dict[str, list[float]] = field(default_factory=dict)  # kind -> p_canon


@dataclass
class StageSpec:
    action: str
    active: str | None
    passive: str | None
    constraint: Constraint | None
    T_world_active: np.ndarray | None = None


def grasp_constraint(stage: int, obj: str, point: str, p: list[float], approach: list[float],
                     distance_tol: float = 0.02, angle_tol: float = 40.0) -> Constraint:
    return Constraint(id=f"s{stage}/grasp", stage_index=stage, kind="grasp", active=GRIPPER,
                      passive=Primitive(object=obj, point=f"{obj}/{point}", p=p, v=approach),
                      distance=DistanceTerm(target=0.0, tolerance=distance_tol),
                      angle=AngleTerm(target_deg=0.0, tolerance_deg=angle_tol))


def object_constraint(stage: int, kind: str, active: str, p_a: list[float], v_a: list[float], passive: str,
                      p_p: list[float], v_p: list[float], d: float, d_tol: float, theta: float | None = None,
                      theta_tol: float = 10.0) -> Constraint:
    return Constraint(id=f"s{stage}/{kind}", stage_index=stage, kind=kind,  # type: ignore[arg-type]
                      active=Primitive(object=active, p=p_a, v=v_a), passive=Primitive(object=passive, p=p_p, v=v_p),
                      distance=DistanceTerm(target=d, tolerance=d_tol, along="passive_direction"),
                      angle=None if theta is None else AngleTerm(target_deg=theta, tolerance_deg=theta_tol))


def motion_constraint(stage: int, kind: str, passive: str, p_p: list[float], v_p: list[float], offset: float,
                      motion: MotionTerm, active_p: list[float] | None = None) -> Constraint:
    active = GRIPPER if active_p is None else Primitive(object=None, p=active_p, v=[0.0, 0.0, 1.0])
    return Constraint(id=f"s{stage}/{kind}", stage_index=stage, kind=kind,  # type: ignore[arg-type]
                      active=active, passive=Primitive(object=passive, p=p_p, v=v_p),
                      distance=DistanceTerm(target=offset, tolerance=0.01, along="passive_direction"),
                      motion=motion)


def planning_scene(objects: list[Obj], config: SolveConfig | None = None) -> PlanningScene:
    cfg = config or SolveConfig()
    return PlanningScene({o.name: scene_object(o.name, i + 1, o.T_world_canon, o.mesh.vertices, o.mesh.faces,
                                               cfg.sdf) for i, o in enumerate(objects)},
                         Table(np.array([0.0, 0.0, 1.0]), 0.0))


def write_upstream(root: Path, objects: list[Obj], stages: list[StageSpec]) -> RunDir:
    """The artifacts solve reads, for these objects and stages (the stages' folders created directly)."""
    run = RunDir(root)
    for d in ("segment", "mesh", "canonicalize", "primitives", "rrc"):
        run.stage_dir(d).mkdir(parents=True, exist_ok=True)
    insts, poses, points = [], [], []
    for i, o in enumerate(objects, start=1):
        v = apply(o.T_world_canon, o.mesh.vertices)
        insts.append(Instance(id=i, label=o.name, point_count=100, center=v.mean(0).tolist(),
                              bbox_min=v.min(0).tolist(), bbox_max=v.max(0).tolist(),
                              extents=np.ptp(o.mesh.vertices, 0).tolist(), height=float(v[:, 2].max()), aspect=1.0,
                              open_top=None, mean_color=[0.5, 0.5, 0.5], color_name="grey"))
        write_ply_atomic(run.stage_dir("canonicalize") / f"{o.name}_canonical.ply", o.mesh.vertices, o.mesh.faces)
        write_ply_atomic(run.stage_dir("mesh") / f"{o.name}.ply", v, o.mesh.faces)
        R = o.T_world_canon[:3, :3]
        poses.append(ObjectPose(instance_id=i, label=o.name, T_world_canon=o.T_world_canon.tolist(),
                                extents=np.ptp(o.mesh.vertices, 0).tolist(), symmetry="none",
                                up_axis=R[:, 2].tolist(), file=f"canonicalize/{o.name}_canonical.ply"))
        for kind, p in o.points.items():
            points.append(InteractionPoint(id=f"{o.name}/{kind}", object=o.name, instance_id=i, kind=kind, p_canon=p,
                                           p_world=apply(o.T_world_canon, np.asarray(p)).tolist(), visible=True,
                                           score=0.5))
    write_artifact(run.stage_dir("segment") / "instances.json", InstancesArtifact(
        backend="test", plane=SupportPlane(normal=[0.0, 0.0, 1.0], offset=0.0, inliers=1000), instances=insts))
    write_artifact(run.stage_dir("canonicalize") / "poses.json", PosesArtifact(backend="test", objects=poses))
    ids = {o.name: i for i, o in enumerate(objects, start=1)}
    roles: dict[str, set[str]] = {}
    for s in stages:
        for who, role in ((s.active, "active"), (s.passive, "passive")):
            if who in ids:
                roles.setdefault(who, set()).add(role)
    plan_objects = [PlanObject(instance_id=ids[n], label=n, role="both" if len(r) > 1 else next(iter(r)))
                    for n, r in roles.items()]
    write_artifact(run.stage_dir("segment") / "task_plan.json", TaskPlanArtifact(
        instruction="test", reasoner="test", objects=plan_objects or [PlanObject(instance_id=1, label=objects[0].name,
                                                                                 role="passive")],
        stages=[PlanStage(index=i, action=s.action, active=s.active, passive=s.passive) for i, s in
                enumerate(stages)], obstacles=[i for n, i in ids.items() if n not in roles]))
    write_artifact(run.stage_dir("primitives") / "points.json", PointsArtifact(points=points))
    cons, rrc = [], []
    for i, s in enumerate(stages):
        c = s.constraint
        cons.append(StageConstraints(stage_index=i, action=s.action, active=s.active, passive=s.passive,
                                     candidates=[c] if c is not None else [_placeholder(i)]))
        rrc.append(RRCStage(stage_index=i, action=s.action, iterations=[], accepted=c,
                            T_world_active=None if s.T_world_active is None else s.T_world_active.tolist(),
                            failed=c is None, reason="" if c is not None else "no candidate passed"))
    write_artifact(run.stage_dir("primitives") / "constraints.json", ConstraintsArtifact(reasoner="test",
                                                                                        stages=cons))
    write_artifact(run.stage_dir("rrc") / "rrc.json", RRCArtifact(checker="test", stages=rrc))
    return run


def _placeholder(i: int) -> Constraint:
    return grasp_constraint(i, "none", "none", [0, 0, 0], [0, 0, -1])


def cup_and_dish() -> tuple[list[Obj], list[StageSpec]]:
    """pick_cup_on_dish: grasp the cup from above at its middle, lift its bottom 15 cm above the dish top."""
    dish = Obj("dish", box_mesh((0.15, 0.15, 0.012)), pose(None, (0.5, 0.05, 0.0)))
    cup = Obj("cup", cup_mesh(), pose(rot_z(0.4), (0.5, 0.05, 0.012)), {"centroid": [0.0, 0.0, 0.045]})
    g = grasp_constraint(0, "cup", "centroid", [0.0, 0.0, 0.045], [0.0, 0.0, -1.0])
    lift = object_constraint(1, "point_to_point", "cup", [0.0, 0.0, 0.0], [0.0, 0.0, 1.0], "dish", [0.0, 0.0, 0.012],
                             [0.0, 0.0, 1.0], 0.15, 0.02)
    return [cup, dish], [StageSpec("grasp", None, "cup", g), StageSpec("lift", "cup", "dish", lift)]


def pen_and_holder() -> tuple[list[Obj], list[StageSpec]]:
    """insert_pen: grasp the lying pen at its middle from above; its tip end 2 cm above the holder's floor
    centre, along the holder's up axis, pen axis vertical (the tip end down)."""
    pen = Obj("pen", pen_mesh(), pose(rot_z(0.3), (0.45, -0.12, 0.0)), {"centroid": [0.0, 0.0, 0.006]})
    holder = Obj("holder", holder_mesh(), pose(None, (0.55, 0.12, 0.0)), {"opening_center": [0.0, 0.0, 0.08]})
    g = grasp_constraint(0, "pen", "centroid", [0.0, 0.0, 0.006], [0.0, 0.0, -1.0])
    ins = object_constraint(1, "axis_alignment", "pen", [-0.07, 0.0, 0.006], [-1.0, 0.0, 0.0], "holder",
                            [0.0, 0.0, 0.006], [0.0, 0.0, 1.0], 0.02, 0.01, theta=180.0, theta_tol=15.0)
    return [pen, holder], [StageSpec("grasp", None, "pen", g), StageSpec("insert", "pen", "holder", ins)]


def drawer() -> tuple[list[Obj], list[StageSpec]]:
    """open_drawer: grasp the bar handle from above, pull 12 cm along the cabinet's +x (out of the front)."""
    yaw = np.pi + 0.2  # the front (canonical +x) faces the robot
    T = pose(rot_z(yaw), (0.75, 0.05, 0.0))
    cab = Obj("drawer", drawer_mesh(), T, {"handle": [0.15, 0.0, 0.135]})
    g = grasp_constraint(0, "drawer", "handle", [0.15, 0.0, 0.135], [0.0, 0.0, -1.0], angle_tol=30.0)
    front = T[:3, :3] @ np.array([1.0, 0.0, 0.0])
    pull = motion_constraint(1, "line_motion", "drawer", [0.15, 0.0, 0.135], [1.0, 0.0, 0.0], 0.0,
                             MotionTerm(type="line", origin=apply(T, np.array([0.15, 0.0, 0.135])).tolist(),
                                        axis=front.tolist(), travel=0.12))
    return [cab], [StageSpec("grasp", None, "drawer", g), StageSpec("pull", None, "drawer", pull)]


def button() -> tuple[list[Obj], list[StageSpec]]:
    """press_red_button: closed fingertips on the cap top, press 8 mm down."""
    btn = Obj("red_button", cup_mesh(0.03, 0.04), pose(None, (0.5, -0.1, 0.0)), {"button_top": [0.0, 0.0, 0.04]})
    top = [0.5, -0.1, 0.04]
    press = motion_constraint(0, "line_motion", "red_button", [0.0, 0.0, 0.04], [0.0, 0.0, 1.0], 0.0,
                              MotionTerm(type="line", origin=top, axis=[0.0, 0.0, -1.0], travel=0.008),
                              active_p=[0.0, 0.0, 0.011])
    return [btn], [StageSpec("press", None, "red_button", press)]


def lid_on_hinge() -> tuple[list[Obj], list[StageSpec]]:
    """close_laptop: closed fingers behind a lid standing up on a hinge along world y, pushed 80 degrees down
    about the hinge (towards -x, away from the robot)."""
    lid = Obj("laptop", box_mesh((0.008, 0.26, 0.18)), pose(None, (0.58, 0.0, 0.02)), {"part": [0.008, 0.0, 0.15]})
    base = Obj("laptop_base", box_mesh((0.2, 0.26, 0.02)), pose(None, (0.48, 0.0, 0.0)))
    hinge = [0.58, 0.0, 0.02]
    push = motion_constraint(0, "hinge_arc", "laptop", [0.004, 0.0, 0.15], [1.0, 0.0, 0.0], 0.02,
                             MotionTerm(type="hinge", origin=hinge, axis=[0.0, 1.0, 0.0], travel=-80.0))
    return [lid, base], [StageSpec("push", None, "laptop", push)]


def jar() -> tuple[list[Obj], list[StageSpec]]:
    """open_jar: grasp the knob bar on the lid from above, turn 120 degrees counter-clockwise about +z."""
    body = cup_mesh(0.04, 0.11)
    knob = trimesh.creation.box(extents=(0.05, 0.012, 0.015))
    knob.apply_translation([0, 0, 0.1175])
    T = pose(rot_z(0.5), (0.5, 0.1, 0.0))
    j = Obj("jar", trimesh.util.concatenate([body, knob]), T, {"top_center": [0.0, 0.0, 0.118]})
    g = grasp_constraint(0, "jar", "top_center", [0.0, 0.0, 0.118], [0.0, 0.0, -1.0], angle_tol=20.0)
    axis_point = apply(T, np.array([0.0, 0.0, 0.118])).tolist()
    turn = motion_constraint(1, "axis_turn", "jar", [0.0, 0.0, 0.118], [0.0, 0.0, 1.0], 0.0,
                             MotionTerm(type="turn", origin=axis_point, axis=[0.0, 0.0, 1.0], travel=120.0))
    return [j], [StageSpec("grasp", None, "jar", g), StageSpec("rotate", None, "jar", turn)]


def teapot_and_cup() -> tuple[list[Obj], list[StageSpec]]:
    """pour_tea: grasp the handle (canonical +x) tilted from above; the spout tip 4 cm above the cup's opening,
    the pot's up axis 110 degrees from the cup's."""
    body = cup_mesh(0.05, 0.10)
    handle = trimesh.creation.box(extents=(0.012, 0.014, 0.06))
    handle.apply_translation([0.075, 0.0, 0.06])
    spout = trimesh.creation.box(extents=(0.05, 0.02, 0.02))
    spout.apply_translation([-0.075, 0.0, 0.08])
    pot = Obj("teapot", trimesh.util.concatenate([body, handle, spout]), pose(rot_z(np.pi / 2), (0.5, 0.2, 0.0)),
              {"handle": [0.075, 0.0, 0.06], "tip": [-0.1, 0.0, 0.085]})
    cup = Obj("cup", cup_mesh(0.045, 0.07), pose(None, (0.5, -0.02, 0.0)), {"opening_center": [0.0, 0.0, 0.07]})
    g = grasp_constraint(0, "teapot", "handle", [0.075, 0.0, 0.06], [-0.6, 0.0, -0.8], angle_tol=45.0)
    pour = object_constraint(1, "point_to_point", "teapot", [-0.1, 0.0, 0.085], [0.0, 0.0, 1.0], "cup",
                             [0.0, 0.0, 0.07], [0.0, 0.0, 1.0], 0.04, 0.01, theta=110.0, theta_tol=10.0)
    return [pot, cup], [StageSpec("grasp", None, "teapot", g), StageSpec("pour", "teapot", "cup", pour)]


SCENES = {"cup_and_dish": cup_and_dish, "pen_and_holder": pen_and_holder, "drawer": drawer, "button": button,
          "lid_on_hinge": lid_on_hinge, "jar": jar, "teapot_and_cup": teapot_and_cup}
