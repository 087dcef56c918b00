import numpy as np
import pytest

from omnimanip_cli.perception.config import GeometricSegmentParams
from omnimanip_cli.perception.errors import NothingOnPlaneError
from omnimanip_cli.perception.segmentation import attached_beside, join_collinear, join_fragments, segment_scene
from omnimanip_cli.perception.synthetic import SyntheticScene, render_views


def test_three_objects_found_with_masks_in_both_cameras(segmentation):
    assert len(segmentation.instances) == 3
    assert [i.id for i in segmentation.instances] == [1, 2, 3]
    assert segmentation.plane.normal[2] > 0.999
    for inst in segmentation.instances:
        assert inst.flagged is None
        assert all(p > 50 for p in inst.pixels.values())
        assert np.all(np.isfinite(inst.shape.center))
    for lab in segmentation.labels.values():
        assert lab.dtype == np.int32 and set(np.unique(lab).tolist()) <= {0, 1, 2, 3}


def test_empty_table_is_a_clear_error():
    frames, _ = render_views(SyntheticScene(objects=[]), 80, 60)
    with pytest.raises(NothingOnPlaneError, match="nothing stands on the support plane"):
        segment_scene(frames, GeometricSegmentParams())


def test_an_instance_seen_by_few_pixels_is_flagged(views):
    frames, _ = views
    seg = segment_scene(frames, GeometricSegmentParams(min_mask_pixels=100000))
    assert seg.instances and all(i.flagged and "pixels" in i.flagged for i in seg.instances)


def _top_down(objects):
    from omnimanip_cli.perception.synthetic import SceneObject, box, yaw_pose  # noqa: F401

    return render_views(SyntheticScene(objects=objects), 120, 90, elevations=(89.0, 88.0), azimuths=(180.0, 0.0),
                        distance=0.9)


def test_a_box_seen_only_from_above_still_stands_on_the_plane():
    from omnimanip_cli.perception.synthetic import SceneObject, box, yaw_pose

    frames, _ = _top_down([SceneObject("cabinet", box(0.2, 0.16, 0.2), yaw_pose(0.55, 0.0, 0.3), (0.9, 0.9, 0.9))])
    seg = segment_scene(frames, GeometricSegmentParams())
    assert len(seg.instances) == 1, seg.skipped  # its walls are hidden by its top, not missing
    assert seg.instances[0].shape.height > 0.18


def test_a_plate_floating_over_a_visible_table_is_flagged_or_skipped():
    # no robot part (it neither reaches in from a border nor rises to the height limit): a held or
    # hanging object or a marker, kept and flagged; keep_floating=False skips it
    from omnimanip_cli.perception.synthetic import SceneObject, box, cylinder, yaw_pose

    plate = SceneObject("gripper", box(0.05, 0.04, 0.02), yaw_pose(0.5, 0.05, 0.0, z=0.25), (0.3, 0.3, 0.3))
    can = SceneObject("can", cylinder(0.03, 0.1), yaw_pose(0.6, -0.05, 0.0), (0.15, 0.35, 0.85))
    frames, _ = render_views(SyntheticScene(objects=[plate, can]), 160, 120)
    seg = segment_scene(frames, GeometricSegmentParams())
    assert len(seg.instances) == 2
    floating = [i for i in seg.instances if i.flagged and "floats" in i.flagged]
    assert len(floating) == 1 and floating[0].points[:, 2].min() > 0.2
    seg = segment_scene(frames, GeometricSegmentParams(keep_floating=False))
    assert len(seg.instances) == 1 and any("seen through" in s for s in seg.skipped), seg.skipped


def test_a_side_seen_at_a_grazing_angle_stays_one_object():
    # a level camera sees the box's side edge-on: one pixel column every few centimetres, further
    # apart than the clustering radius, with nothing seen through between them
    from omnimanip_cli.perception.config import GeometricSegmentParams
    from omnimanip_cli.perception.segmentation import segment_scene
    from omnimanip_cli.perception.synthetic import SceneObject, SyntheticScene, box, render_views, yaw_pose

    cab = SceneObject("cabinet", box(0.3, 0.26, 0.17), yaw_pose(0.7, 0.05, 0.1), (0.6, 0.6, 0.62))
    frames, _ = render_views(SyntheticScene(objects=[cab]), 320, 240, elevations=(1.0,), azimuths=(165.0,),
                             distance=0.9)
    assert len(segment_scene(frames, GeometricSegmentParams(merge_gap=0.0)).instances) > 3  # the slivers
    assert len(segment_scene(frames, GeometricSegmentParams()).instances) == 1


def test_a_top_too_large_for_the_view_is_kept_and_flagged():
    # a cabinet seen from straight above runs off the image: its top stands on hidden support
    # inside the workspace, so it is an object partly out of view, not the robot base
    from omnimanip_cli.perception.config import GeometricSegmentParams
    from omnimanip_cli.perception.segmentation import segment_scene
    from omnimanip_cli.perception.synthetic import SceneObject, SyntheticScene, box, render_views, yaw_pose

    cab = SceneObject("cabinet", box(0.4, 0.32, 0.23), yaw_pose(0.78, 0.0, 0.0), (0.9, 0.9, 0.9))
    frames, _ = render_views(SyntheticScene(objects=[cab]), 160, 120, elevations=(89.9,), azimuths=(180.0,),
                             distance=0.6)
    tall = [i for i in segment_scene(frames, GeometricSegmentParams()).instances if i.shape.height > 0.2]
    assert len(tall) == 1 and "out of view" in (tall[0].flagged or "")


def test_an_object_standing_at_the_edge_of_every_view_is_kept_and_flagged():
    # a cabinet whose front corner runs off the only camera's image is still an object on the table;
    # with drop_cut_by_border it is skipped instead
    from omnimanip_cli.perception.synthetic import SceneObject, box, cylinder, yaw_pose

    cab = SceneObject("cabinet", box(0.3, 0.26, 0.2), yaw_pose(0.62, -0.12, 0.3), (0.55, 0.55, 0.58))
    can = SceneObject("can", cylinder(0.03, 0.1), yaw_pose(0.55, 0.05, 0.0), (0.15, 0.35, 0.85))
    frames, _ = render_views(SyntheticScene(objects=[cab, can]), 160, 120, elevations=(45.0,), azimuths=(180.0,),
                             distance=0.6)
    seg = segment_scene(frames, GeometricSegmentParams())
    tall = [i for i in seg.instances if i.shape.height > 0.15]
    assert len(tall) == 1 and "out of view" in (tall[0].flagged or ""), seg.skipped
    dropped = segment_scene(frames, GeometricSegmentParams(drop_cut_by_border=True))
    assert not [i for i in dropped.instances if i.shape.height > 0.15]
    assert any("drop_cut_by_border" in s for s in dropped.skipped)


def _wall_scene(extra=()):
    """A cabinet standing against a wall along the table's far edge (the table ends there: seen beyond)."""
    from omnimanip_cli.perception.synthetic import SceneObject, box, yaw_pose

    wall = SceneObject("wall", box(0.02, 1.0, 0.12), yaw_pose(0.99, 0.0, 0.0), (0.6, 0.6, 0.62))
    cab = SceneObject("cabinet", box(0.2, 0.24, 0.17), yaw_pose(0.88, 0.3, 0.0), (0.3, 0.7, 0.3))
    frames, labels = render_views(SyntheticScene(objects=[wall, cab, *extra]), 200, 150, elevations=(40.0, 60.0),
                                  azimuths=(180.0, 200.0), distance=1.1)
    return frames, labels


def test_an_object_against_a_wall_is_split_from_it_and_the_wall_listed():
    frames, _ = _wall_scene()
    seg = segment_scene(frames, GeometricSegmentParams())
    tall = [i for i in seg.instances if i.shape.height > 0.15]
    assert len(seg.instances) == 1 and len(tall) == 1 and abs(tall[0].shape.center[0] - 0.88) < 0.04, seg.skipped
    assert tall[0].shape.extents[0] < 0.3  # the cabinet alone, not cabinet and wall
    assert any("structure" in s and "border" in s for s in seg.skipped), seg.skipped
    # the old fixed box (still an option) keeps everything beyond x = 0.95 out, the cabinet's back too
    boxed = segment_scene(frames, GeometricSegmentParams(workspace_from_plane=False, workspace_min=[0.2, -1, -1],
                                                         workspace_max=[0.95, 1, 1]))
    assert all(i.points[:, 0].max() <= 0.95 + 0.03 for i in boxed.instances)


def test_a_structure_rising_above_the_height_limit_is_a_robot_not_an_object():
    from omnimanip_cli.perception.synthetic import SceneObject, cylinder, yaw_pose

    column = SceneObject("robot base", cylinder(0.05, 0.5), yaw_pose(0.4, -0.15, 0.0), (0.8, 0.8, 0.8))
    can = SceneObject("can", cylinder(0.03, 0.1), yaw_pose(0.6, 0.05, 0.0), (0.15, 0.35, 0.85))
    frames, _ = render_views(SyntheticScene(objects=[column, can]), 160, 120, distance=1.0)
    seg = segment_scene(frames, GeometricSegmentParams(max_height=0.3))
    assert len(seg.instances) == 1 and seg.instances[0].shape.height < 0.12
    assert any(s.startswith("robot:") for s in seg.skipped), seg.skipped
    kept = segment_scene(frames, GeometricSegmentParams(max_height=0.3, exclude_robot=False))
    assert len(kept.instances) == 2


def test_a_column_whose_dome_the_border_cuts_is_a_robot_not_an_object():
    # a robot's base with its shoulder dome, from 25 deg: the image's top border cuts the dome, whose normals
    # lie 30-60 deg off up; it rises out of view all the same (a flat top cut there would be an object's)
    import trimesh

    from omnimanip_cli.perception.synthetic import SceneObject, cylinder, yaw_pose

    dome = trimesh.creation.capsule(height=0.3, radius=0.06)
    dome.apply_translation((0, 0, 0.21))
    column = SceneObject("robot base", dome, yaw_pose(0.3, 0.0, 0.0), (0.7, 0.7, 0.7))
    can = SceneObject("can", cylinder(0.03, 0.1), yaw_pose(0.6, 0.1, 0.0), (0.15, 0.35, 0.85))
    frames, _ = render_views(SyntheticScene(objects=[column, can]), 160, 120, elevations=(25.0,), azimuths=(180.0,),
                             distance=0.9)
    seg = segment_scene(frames, GeometricSegmentParams())
    assert [round(i.shape.height, 1) for i in seg.instances] == [0.1], seg.skipped
    assert any(s.startswith("robot:") for s in seg.skipped)


def test_an_arm_floating_in_from_the_image_border_is_removed():
    from omnimanip_cli.perception.synthetic import SceneObject, box, cylinder, yaw_pose

    arm = SceneObject("arm", box(1.2, 0.05, 0.05), yaw_pose(0.5, 0.0, 0.3, z=0.2), (0.8, 0.1, 0.1))
    can = SceneObject("can", cylinder(0.03, 0.1), yaw_pose(0.6, -0.1, 0.0), (0.15, 0.35, 0.85))
    frames, _ = render_views(SyntheticScene(objects=[arm, can]), 160, 120, distance=0.6)
    seg = segment_scene(frames, GeometricSegmentParams())
    assert [round(i.shape.height, 1) for i in seg.instances] == [0.1], seg.skipped
    assert any(s.startswith("robot:") for s in seg.skipped)


def test_a_cluster_too_large_is_split_by_colour_before_it_is_skipped():
    from omnimanip_cli.perception.synthetic import SceneObject, box, yaw_pose

    # touching end to end, the two are one cluster longer than max_extent; each alone fits
    board = SceneObject("board", box(0.26, 0.1, 0.04), yaw_pose(0.45, 0.0, 0.0), (0.8, 0.7, 0.2))
    crate = SceneObject("crate", box(0.16, 0.16, 0.1), yaw_pose(0.66, 0.0, 0.0), (0.2, 0.3, 0.8))
    frames, _ = render_views(SyntheticScene(objects=[board, crate]), 200, 150, distance=0.9)
    seg = segment_scene(frames, GeometricSegmentParams(max_extent=0.3, merge_gap=0.0))
    assert sorted(i.color_name for i in seg.instances) == ["blue", "yellow"], seg.skipped


def _flower(stem_rgb: tuple[float, float, float]):
    # a head 4 cm cube and a stem 16 cm long, 8 mm wide and 5 mm tall lying on the table: the stem stands
    # below min_height (8 mm), as a real stem's far end does within the depth noise
    from omnimanip_cli.perception.synthetic import SceneObject, box, yaw_pose

    head = SceneObject("head", box(0.04, 0.04, 0.04), yaw_pose(0.62, 0.0, 0.0), (0.95, 0.8, 0.15))
    stem = SceneObject("stem", box(0.16, 0.008, 0.005), yaw_pose(0.52, 0.0, 0.0), stem_rgb)
    return render_views(SyntheticScene(objects=[head, stem]), 320, 240)[0]


@pytest.mark.parametrize(("stem_rgb", "colour_gate", "joins"), [
    ((0.15, 0.65, 0.25), True, True),  # a green stem continues the head's instance
    ((0.15, 0.65, 0.25), False, False),  # by height alone it is the table
    ((0.55, 0.45, 0.35), True, False),  # a stem of the table's own colour stays the table
])
def test_a_thin_part_below_min_height_joins_its_object_by_colour(stem_rgb, colour_gate: bool, joins: bool) -> None:
    frames = _flower(stem_rgb)
    params = GeometricSegmentParams() if colour_gate else GeometricSegmentParams(colour_min_height=1.0)
    seg = segment_scene(frames, params)
    assert len(seg.instances) == 1, seg.skipped
    length = float(np.ptp(seg.instances[0].points[:, 0]))
    assert (length > 0.17) == joins, length
    # the masks take the stem's pixels in too
    head_only = segment_scene(frames, GeometricSegmentParams(colour_min_height=1.0)).instances[0].pixels
    assert (sum(seg.instances[0].pixels.values()) > 1.3 * sum(head_only.values())) == joins


def test_low_readings_join_by_colour_only_off_far_edges() -> None:
    from omnimanip_cli.perception.segmentation import _low_readings
    from omnimanip_cli.perception.table_colour import TableColour

    table = TableColour(np.array([0.38, 0.34]), 0.02, 0.03)
    green, beige = [0.22, 0.54, 0.26], [0.67, 0.60, 0.50]
    colors = np.array([green, green, beige, green, beige, green])
    h = np.array([0.004, 0.004, 0.004, 0.007, 0.007, 0.001])
    far = np.array([False, True, False, False, False, False])
    low = _low_readings(colors, h, np.ones(6, bool), far, table, GeometricSegmentParams())
    # green at 4 mm joins; on a far edge, table-coloured or under colour_min_height it does not; above
    # mask_min_height (and under min_height) any reading but a table-coloured one may: that is the table
    # lifted by depth noise
    assert low.tolist() == [True, False, False, True, False, False]
    assert _low_readings(colors, h, np.ones(6, bool), far, None, GeometricSegmentParams()).tolist() == \
        [False, False, False, True, True, False]


def _box_points(lo: tuple[float, float, float], hi: tuple[float, float, float], n: int = 400) -> np.ndarray:
    return np.random.default_rng(0).uniform(lo, hi, (n, 3))


def test_a_floating_piece_beside_an_object_within_its_height_is_attached_to_it() -> None:
    cabinet = _box_points((0.0, -0.15, 0.0), (0.3, 0.15, 0.22))
    handle = _box_points((-0.045, -0.06, 0.185), (-0.025, 0.06, 0.205))  # 2.5 cm off the front, gap seen through
    open_drawer = _box_points((-0.28, -0.13, 0.11), (-0.02, 0.13, 0.22))
    lid_above = _box_points((0.05, -0.05, 0.24), (0.15, 0.05, 0.26))  # over the top: held, apart
    big = _box_points((-0.6, -0.3, 0.05), (-0.03, 0.3, 0.2))  # larger than the object beside it
    assert attached_beside(handle, cabinet)
    assert attached_beside(open_drawer, cabinet)
    assert not attached_beside(lid_above, cabinet)
    assert not attached_beside(big, cabinet)


def test_pieces_below_min_points_linked_by_readings_unlike_the_table_join() -> None:
    # a pen lying on the table in two pieces of 20 readings, 3 cm apart; its middle read under min_height
    rng = np.random.default_rng(0)
    left = rng.uniform((0.50, -0.005, 0.009), (0.54, 0.005, 0.012), (20, 3))
    right = rng.uniform((0.57, -0.005, 0.009), (0.61, 0.005, 0.012), (20, 3))
    middle = np.column_stack([np.linspace(0.54, 0.57, 8), np.zeros(8), np.full(8, 0.005)])
    speck = rng.uniform((0.80, 0.2, 0.009), (0.81, 0.21, 0.010), (12, 3))  # table noise, far off
    cup = rng.uniform((0.30, 0.1, 0.0), (0.38, 0.18, 0.1), (200, 3))
    foot = np.column_stack([np.linspace(0.385, 0.42, 25), np.full(25, 0.14), np.full(25, 0.005)])  # the cup's
    crumb = rng.uniform((0.425, 0.135, 0.009), (0.43, 0.145, 0.010), (6, 3))  # a speck at the foot's end
    points = np.concatenate([left, right, middle, speck, cup, foot, crumb])
    parts = [np.arange(20), np.arange(20, 40), np.arange(48, 60), np.arange(60, 260), np.arange(285, 291)]
    bridge = np.zeros(len(points), bool)
    bridge[40:48] = True  # the middle's readings have the pen's colour
    bridge[260:285] = True  # so has the cup's foot
    joined = join_fragments(parts, points, bridge, eps=0.022, min_points=30)
    # the pen's pieces and middle are one part; the speck stays; the crumb takes none of the cup's foot
    assert sorted(len(p) for p in joined) == [6, 12, 48, 200]
    # table-coloured middle readings link nothing; nor do pieces too small together
    assert join_fragments(parts, points, np.zeros(len(points), bool), eps=0.022, min_points=30) == parts
    assert len(join_fragments(parts, points, bridge, eps=0.022, min_points=49)) == 5
    # one piece left with its coloured readings under min_height counts them
    one = join_fragments([np.arange(20)], points[:48], np.arange(48) >= 40, eps=0.03, min_points=25)
    assert [len(p) for p in one] == [28]


def _join_collinear(parts: list[np.ndarray], points: np.ndarray, bridge: np.ndarray) -> list[np.ndarray]:
    params = GeometricSegmentParams()
    return join_collinear(parts, points, points[:, :2], points[:, 2], bridge, eps=params.cluster_eps,
                          min_points=params.min_points, thin_width=params.collinear_thin_width,
                          max_width=params.collinear_max_width)


def test_a_lying_flower_split_where_its_stem_sank_joins_across_the_gap() -> None:
    rng = np.random.default_rng(1)
    stem = rng.uniform((0.40, -0.005, 0.008), (0.50, 0.005, 0.011), (50, 3))  # the stem's end, 10 cm
    gap = np.column_stack([np.linspace(0.505, 0.52, 6), np.zeros(6), np.full(6, 0.005)])  # read under min_height
    head = np.concatenate([rng.uniform((0.525, -0.005, 0.008), (0.60, 0.005, 0.011), (60, 3)),  # stem top
                           rng.uniform((0.60, -0.02, 0.0), (0.66, 0.02, 0.04), (150, 3))])  # the head
    points = np.concatenate([stem, gap, head])
    parts = [np.arange(50), np.arange(56, 266)]
    bridge = np.zeros(len(points), bool)
    bridge[50:56] = True  # coloured like the stem, not the table
    joined = _join_collinear(parts, points, bridge)
    assert [len(p) for p in joined] == [260]
    # table-coloured readings in the gap link nothing
    assert _join_collinear(parts, points, np.zeros(len(points), bool)) == parts


def test_a_noisy_stem_joins_its_head() -> None:
    # a 1 cm stem read with 5.5 mm of noise across (the wrist camera's depth noise): 2.3 cm wide by 4 sigma
    rng = np.random.default_rng(3)
    stem = rng.uniform((0.40, -0.005, 0.008), (0.50, 0.005, 0.011), (40, 3))
    stem[:, 1] += rng.normal(0.0, 0.0055, len(stem))
    gap = np.column_stack([np.linspace(0.505, 0.52, 6), np.zeros(6), np.full(6, 0.005)])
    head = rng.uniform((0.525, -0.02, 0.0), (0.59, 0.02, 0.035), (100, 3))
    points = np.concatenate([stem, gap, head])
    parts = [np.arange(40), np.arange(46, 146)]
    bridge = np.zeros(len(points), bool)
    bridge[40:46] = True
    assert 0.02 < 4.0 * float(np.std(stem[:, 1])) < GeometricSegmentParams().collinear_thin_width
    assert [len(p) for p in _join_collinear(parts, points, bridge)] == [140]


def test_a_lying_pen_stays_apart_from_a_holder_past_its_end_and_from_a_pen_beside_it() -> None:
    rng = np.random.default_rng(2)
    pen = rng.uniform((0.40, -0.005, 0.008), (0.50, 0.005, 0.012), (50, 3))
    gap = np.column_stack([np.linspace(0.505, 0.52, 6), np.zeros(6), np.full(6, 0.005)])
    holder = rng.uniform((0.525, -0.035, 0.0), (0.595, 0.035, 0.12), (300, 3))  # round, 7 cm: too wide a line
    beside = rng.uniform((0.40, 0.018, 0.008), (0.50, 0.028, 0.012), (50, 3))  # a second pen 2.3 cm aside
    points = np.concatenate([pen, gap, holder, beside])
    parts = [np.arange(50), np.arange(56, 356), np.arange(356, 406)]
    bridge = np.zeros(len(points), bool)
    bridge[50:56] = True
    assert _join_collinear(parts, points, bridge) == parts
