"""Antipodal grasps on hand-made meshes: through the cup from above, ranked by the heatmap; none on a box
wider than the stroke; none that meets an impossible grasp constraint; across a smeared handle from its observed
points."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from omnimanip_cli.geometry.transforms import apply, pose, rot_z
from omnimanip_cli.planning.config import SolveConfig
from omnimanip_cli.planning.grasps import HeatPoint, NoGraspError, part_axis, rank_grasps, turned_part_axis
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


def _stem_points(rng: np.random.Generator, T: np.ndarray, length: float = 0.16, radius: float = 0.004) -> np.ndarray:
    """What the cameras see of a thin stem lying along T's x: its upper half, with 1 mm noise."""
    s = rng.uniform(-length / 2, length / 2, 600)
    phi = rng.uniform(0.0, np.pi, 600)
    local = np.column_stack([s, radius * np.cos(phi), radius + radius * np.sin(phi)])
    return apply(T, local + rng.normal(0.0, 0.001, local.shape))


def test_part_axis_finds_a_thin_part_and_nothing_on_a_wide_one() -> None:
    rng = np.random.default_rng(3)
    T = pose(rot_z(0.7), (0.5, 0.1, 0.0))
    down = np.array([0.0, 0.0, -1.0])
    axis = part_axis(_stem_points(rng, T), T[:3, 3] + [0.0, 0.0, 0.006], down)
    assert axis is not None and abs(axis @ T[:3, 0]) > np.cos(np.radians(3.0))
    wide = np.column_stack([rng.uniform(-0.1, 0.1, 800), rng.uniform(-0.02, 0.02, 800), np.full(800, 0.03)])
    assert part_axis(wide, np.array([0.0, 0.0, 0.03]), down) is None  # 4 cm across: wider than the pads
    square = np.column_stack([rng.uniform(-0.008, 0.008, 300), rng.uniform(-0.008, 0.008, 300), np.full(300, 0.02)])
    assert part_axis(square, np.array([0.0, 0.0, 0.02]), down) is None  # no longer than wide
    # a teapot's handle bar is thin and long, but the pot it hangs on is no long, thin object
    body = np.column_stack([rng.uniform(-0.05, 0.05, 3000), rng.uniform(-0.05, 0.05, 3000), np.full(3000, 0.1)])
    bar = np.column_stack([rng.uniform(0.06, 0.1, 300), rng.uniform(-0.004, 0.004, 300), np.full(300, 0.1)])
    assert part_axis(np.concatenate([body, bar]), np.array([0.08, 0.0, 0.1]), down) is None
    assert part_axis(bar, np.array([0.08, 0.0, 0.1]), down) is not None


def test_part_axis_is_the_whole_stems_though_the_points_at_the_grasp_are_skewed() -> None:
    # depth noise on the few points of 4 cm of an 8 mm stem sways their own principal axis by 10 degrees and
    # more (insert_flower: the pads then squared the stem on closing and its end missed the vase)
    rng = np.random.default_rng(5)
    T = pose(rot_z(0.4), (0.5, 0.0, 0.0))
    down = np.array([0.0, 0.0, -1.0])
    points = _stem_points(rng, T, length=0.2)
    local = np.linalg.norm(points[:, :2] - T[:2, 3], axis=1) < 0.02
    # the points at the grasp point smeared along a line 12 degrees off the stem
    skew = rot_z(np.radians(12.0))
    points[local] = T[:3, 3] + (points[local] - T[:3, 3]) @ skew.T
    axis = part_axis(points, T[:3, 3] + [0.0, 0.0, 0.006], down)
    assert axis is not None and abs(axis @ T[:3, 0]) > np.cos(np.radians(2.0))


def test_a_thin_stem_is_grasped_square_though_its_mesh_is_skewed() -> None:
    # the reconstruction turned the stem 15 degrees: the mesh's antipodal pairs close 15 degrees off square
    # across the stem the cameras saw, and the pads would turn it by that much on closing (the stem rests
    # 7 mm up, on its head, as the suite's flower does near its head)
    rng = np.random.default_rng(4)
    T_seen = pose(rot_z(0.3), (0.5, 0.0, 0.007))
    T_mesh = pose(rot_z(0.3 + np.radians(15.0)), (0.5, 0.0, 0.007))
    stem = Obj("flower", box_mesh((0.16, 0.009, 0.009)), T_mesh)
    scene = planning_scene([stem])
    scene.objects["flower"].observed = (_stem_points(rng, T_seen) - T_mesh[:3, 3]) @ T_mesh[:3, :3]
    c = grasp_constraint(0, "flower", "handle", [0.03, 0.0, 0.004], [0.0, 0.0, -1.0], angle_tol=60.0)
    best = rank_grasps(scene, scene.objects["flower"], c, [], CFG.grasp, CFG.optimize, rng, keep=10)[0]
    assert abs(best.T_world_tcp[:3, 1] @ T_seen[:3, 0]) <= np.sin(np.radians(CFG.grasp.max_skew_deg))
    assert best.terms["square"] == 1.0
    off = CFG.grasp.model_copy(update={"weights": {**CFG.grasp.weights, "square": 0.0}})
    skewed = rank_grasps(scene, scene.objects["flower"], c, [], off, CFG.optimize, rng, keep=10)[0]
    assert abs(skewed.T_world_tcp[:3, 1] @ T_seen[:3, 0]) > np.sin(np.radians(CFG.grasp.max_skew_deg))


def _hammer_seen(rng: np.random.Generator, T: np.ndarray, obstacles: list[Obj]):
    smeared = Obj("hammer", box_mesh((0.20, 0.10, 0.016)), T)
    scene = planning_scene([smeared, *obstacles])
    top = np.column_stack([rng.uniform(-0.1, 0.1, 400), rng.uniform(-0.011, 0.011, 400), np.full(400, 0.016)])
    sides = np.column_stack([rng.uniform(-0.1, 0.1, 200), np.repeat([-0.011, 0.011], 100),
                             rng.uniform(0.0, 0.016, 200)])
    scene.objects["hammer"].observed = np.concatenate([top, sides]) + rng.normal(0.0, 0.001, (600, 3))
    return scene


@pytest.mark.parametrize("crowded", [False, True])
def test_an_observed_grasp_opens_wider_only_where_the_hand_clears(crowded: bool) -> None:
    # a part measured on the observed points may run past what the cameras saw: the hand opens by
    # observed_extra_opening more each side, unless that hits a neighbour (a block 4.8 cm beside the handle's
    # axis, within the wide fingers' reach but clear of the plain opening's)
    rng = np.random.default_rng(1)
    T = pose(None, (0.5, 0.0, 0.0))
    block = Obj("block", box_mesh((0.2, 0.02, 0.03)), pose(None, (0.5, 0.058, 0.0)))
    scene = _hammer_seen(rng, T, [block] if crowded else [])
    c = grasp_constraint(0, "hammer", "handle", [0.0, 0.0, 0.016], [0.0, 0.0, -1.0], angle_tol=30.0)
    best = rank_grasps(scene, scene.objects["hammer"], c, [], CFG.grasp, CFG.optimize, rng, keep=5)[0]
    g = CFG.grasp
    extra = 0.0 if crowded else g.observed_extra_opening
    assert best.width == pytest.approx(0.022, abs=0.005)
    assert best.opening == pytest.approx(best.width + 2 * (g.finger_clearance + extra), abs=1e-6)


def _knob_seen(rng: np.random.Generator, T: np.ndarray, lid_top: float = 0.12, knob=(0.056, 0.024, 0.024)
               ) -> np.ndarray:
    """What the cameras see of a lid (radius 4 cm, its top at ``lid_top``) and a bar knob along T's x on it:
    the top faces and the knob's sides, with 1.5 mm of noise."""
    n = 1500
    r, phi = 0.04 * np.sqrt(rng.uniform(0, 1, n)), rng.uniform(0, 2 * np.pi, n)
    lid = np.column_stack([r * np.cos(phi), r * np.sin(phi), np.full(n, lid_top)])
    lid = lid[(np.abs(lid[:, 0]) > knob[0] / 2) | (np.abs(lid[:, 1]) > knob[1] / 2)]
    top = np.column_stack([rng.uniform(-knob[0] / 2, knob[0] / 2, 400), rng.uniform(-knob[1] / 2, knob[1] / 2, 400),
                           np.full(400, lid_top + knob[2])])
    side = np.column_stack([rng.uniform(-knob[0] / 2, knob[0] / 2, 300), np.full(300, -knob[1] / 2),
                            rng.uniform(lid_top, lid_top + knob[2], 300)])
    local = np.concatenate([lid, top, side])
    return apply(T, local + rng.normal(0.0, 0.0015, local.shape))


def test_turned_part_axis_finds_a_knob_bar_and_nothing_on_a_round_one() -> None:
    rng = np.random.default_rng(5)
    T = pose(rot_z(0.9), (0.5, -0.1, 0.0))
    down = np.array([0.0, 0.0, -1.0])
    focus = apply(T, np.array([0.0, 0.0, 0.133]))
    axis = turned_part_axis(_knob_seen(rng, T), focus, down)
    assert axis is not None and abs(axis @ T[:3, 0]) > np.cos(np.radians(4.0))
    round_knob = _knob_seen(rng, T, knob=(0.024, 0.024, 0.024))
    assert turned_part_axis(round_knob, focus, down) is None
    assert turned_part_axis(_knob_seen(rng, T)[:5], focus, down) is None  # too few points


def test_a_knob_the_hand_turns_is_grasped_square_across_its_bar() -> None:
    # the reconstruction turned the knob 30 degrees: the mesh's antipodal pairs close 30 degrees off square
    # across the knob the cameras saw; turning the lid by it, the bar would turn that much between the pads
    rng = np.random.default_rng(6)
    T = pose(rot_z(0.4), (0.5, 0.05, 0.0))
    body = cup_mesh(0.04, 0.12)
    knob = trimesh.creation.box(extents=(0.056, 0.024, 0.024))
    knob.apply_transform(pose(rot_z(np.radians(30.0)), (0.0, 0.0, 0.132)))
    jar = Obj("jar", trimesh.util.concatenate([body, knob]), T)
    scene = planning_scene([jar])
    scene.objects["jar"].observed = (_knob_seen(rng, T) - T[:3, 3]) @ T[:3, :3]
    c = grasp_constraint(0, "jar", "top_part", [0.0, 0.0, 0.133], [0.0, 0.0, -1.0], angle_tol=20.0)
    up = np.array([0.0, 0.0, 1.0])
    best = rank_grasps(scene, scene.objects["jar"], c, [], CFG.grasp, CFG.optimize, rng, keep=10, turn_axis=up)[0]
    assert abs(best.T_world_tcp[:3, 1] @ T[:3, 0]) <= np.sin(np.radians(2 * CFG.grasp.max_skew_deg))
    assert best.terms["square"] == 1.0
    # the same grasp before a motion that does not turn the hand about its approach: no square term
    side = np.array([1.0, 0.0, 0.0])
    other = rank_grasps(scene, scene.objects["jar"], c, [], CFG.grasp, CFG.optimize, rng, keep=10, turn_axis=side)[0]
    assert abs(other.T_world_tcp[:3, 1] @ T[:3, 0]) > np.sin(np.radians(2 * CFG.grasp.max_skew_deg))
