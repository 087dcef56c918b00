"""Antipodal grasps on hand-made meshes: through the cup from above, ranked by the heatmap; none on a box
wider than the stroke; none that meets an impossible grasp constraint; across a smeared handle from its observed
points."""

from __future__ import annotations

import numpy as np
import pytest

from omnimanip_cli.geometry.transforms import apply, pose, rot_z
from omnimanip_cli.planning.config import SolveConfig
from omnimanip_cli.planning.grasps import HeatPoint, NoGraspError, rank_grasps
from tests.planning.scenes import Obj, box_mesh, cup_mesh, grasp_constraint, planning_scene

CFG = SolveConfig()


def _rank(objs: list[Obj], name: str, constraint, heat: list[HeatPoint] | None = None):
    scene = planning_scene(objs)
    return rank_grasps(scene, scene.objects[name], constraint, heat or [], CFG.grasp, CFG.optimize,
                       np.random.default_rng(0), keep=20)


def test_a_cup_is_grasped_from_above_across_its_body() -> None:
    T_cup = pose(rot_z(0.3), (0.5, 0.0, 0.0))
    c = grasp_constraint(0, "cup", "centroid", [0.0, 0.0, 0.04], [0.0, 0.0, -1.0], angle_tol=30.0)
    ranked = _rank([Obj("cup", cup_mesh(0.032, 0.08), T_cup)], "cup", c)
    best = ranked[0]
    assert best.width == pytest.approx(0.064, abs=0.004)
    assert np.degrees(np.arccos(-best.approach[2])) <= 30.0
    assert np.linalg.norm(best.T_world_tcp[:3, 3] - apply(T_cup, np.array([0.0, 0.0, 0.04]))) < 0.02
    # the closing axis runs through the cup's axis (both contacts on the outer wall, opposite)
    y = best.T_world_tcp[:3, 1]
    assert abs(y[2]) < 0.2
    assert np.allclose(best.T_tcp_object(T_cup), np.linalg.inv(best.T_world_tcp) @ T_cup)


def test_the_heatmap_picks_the_grasp_near_the_weighted_point() -> None:
    bar = Obj("bar", box_mesh((0.20, 0.03, 0.03)), pose(None, (0.5, 0.0, 0.0)))
    c = grasp_constraint(0, "bar", "part", [0.0, 0.0, 0.015], [0.0, 0.0, -1.0], distance_tol=0.12, angle_tol=40.0)
    left, right = np.array([0.43, 0.0, 0.015]), np.array([0.57, 0.0, 0.015])
    ranked = _rank([bar], "bar", c, [HeatPoint(left, 0.2), HeatPoint(right, 1.0)])
    assert np.linalg.norm(ranked[0].T_world_tcp[:3, 3] - right) < 0.03


def test_a_box_wider_than_the_stroke_has_no_antipodal_grasp() -> None:
    big = Obj("crate", box_mesh((0.15, 0.15, 0.12)), pose(None, (0.5, 0.0, 0.0)))
    c = grasp_constraint(0, "crate", "centroid", [0.0, 0.0, 0.06], [0.0, 0.0, -1.0])
    with pytest.raises(NoGraspError, match="stroke"):
        _rank([big], "crate", c)


def test_a_grasp_constraint_no_grasp_meets_names_the_term() -> None:
    cup = Obj("cup", cup_mesh(0.032, 0.08), pose(None, (0.5, 0.0, 0.0)))
    # the TCP 10 cm below the cup's bottom: no grasp gets within 1 cm of it
    c = grasp_constraint(0, "cup", "centroid", [0.0, 0.0, -0.10], [0.0, 0.0, -1.0], distance_tol=0.01)
    with pytest.raises(NoGraspError, match="L_C distance"):
        _rank([cup], "cup", c)


def test_a_handle_smeared_in_the_mesh_is_grasped_across_its_observed_points() -> None:
    # the reconstruction smeared a 2.2 cm handle as wide as a 10 cm head: no antipodal pair fits the stroke,
    # but the cameras saw the handle's top and sides
    T = pose(rot_z(0.4), (0.5, 0.0, 0.0))
    smeared = Obj("hammer", box_mesh((0.20, 0.10, 0.016)), T)
    scene = planning_scene([smeared])
    rng = np.random.default_rng(1)
    top = np.column_stack([rng.uniform(-0.1, 0.1, 400), rng.uniform(-0.011, 0.011, 400), np.full(400, 0.016)])
    sides = np.column_stack([rng.uniform(-0.1, 0.1, 200), np.repeat([-0.011, 0.011], 100), rng.uniform(0.0, 0.016,
                                                                                                     200)])
    scene.objects["hammer"].observed = np.concatenate([top, sides]) + rng.normal(0.0, 0.001, (600, 3))
    c = grasp_constraint(0, "hammer", "handle", [0.0, 0.0, 0.016], [0.0, 0.0, -1.0], angle_tol=30.0)
    best = rank_grasps(scene, scene.objects["hammer"], c, [], CFG.grasp, CFG.optimize, rng, keep=5)[0]
    assert best.width == pytest.approx(0.022, abs=0.005)
    across = T[:3, 1]  # the handle's width axis in the world
    assert abs(best.T_world_tcp[:3, 1] @ across) > np.cos(np.radians(20.0))
    assert np.linalg.norm(best.T_world_tcp[:2, 3] - T[:2, 3]) < 0.015


def test_without_observed_points_the_smeared_handle_has_no_grasp() -> None:
    smeared = Obj("hammer", box_mesh((0.20, 0.10, 0.016)), pose(rot_z(0.4), (0.5, 0.0, 0.0)))
    c = grasp_constraint(0, "hammer", "handle", [0.0, 0.0, 0.008], [0.0, 0.0, -1.0], angle_tol=30.0)
    with pytest.raises(NoGraspError):
        _rank([smeared], "hammer", c)
