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
    PointsArtifact,
    PosesArtifact,
    Primitive,
    RRCArtifact,
    RRCStage,
    StageConstraints,
    SupportPlane,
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
    """An open cylinder (a pen holder) with a floor: a closed surface with a cavity."""
    outer = trimesh.creation.cylinder(radius=radius, height=height, sections=24)
    outer.apply_translation([0, 0, height / 2])
    inner = trimesh.creation.cylinder(radius=radius - wall, height=height, sections=24)
    inner.apply_translation([0, 0, height / 2 + 0.006])
    return outer.difference(inner)


def drawer_mesh() -> trimesh.Trimesh:
    """A cabinet front (canonical +x towards the robot) with a vertical bar handle 4 cm in front of it."""
    body = box_mesh((0.20, 0.26, 0.16))
    bar = trimesh.creation.cylinder(radius=0.006, height=0.07, sections=12)
    bar.apply_translation([0.10 + 0.04, 0.0, 0.09])
    posts = [trimesh.creation.box(extents=(0.04, 0.01, 0.01)) for _ in range(2)]
    posts[0].apply_translation([0.12, 0.0, 0.06])
    posts[1].apply_translation([0.12, 0.0, 0.12])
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
