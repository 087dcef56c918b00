import numpy as np
import pytest

from omnimanip_cli.perception.descriptors import color_name, robust_color

from .conftest import gt_label_of


@pytest.mark.parametrize("rgb,name", [((0.85, 0.12, 0.10), "red"), ((0.15, 0.35, 0.85), "blue"),
                                      ((0.92, 0.92, 0.90), "white"), ((0.55, 0.55, 0.58), "grey"),
                                      ((0.15, 0.65, 0.25), "green"), ((0.95, 0.80, 0.15), "yellow"),
                                      ((0.10, 0.10, 0.12), "dark"), ((0.50, 0.32, 0.18), "brown")])
def test_color_names(rgb, name):
    assert color_name(np.array(rgb)) == name


def test_robust_color_ignores_the_shaded_half():
    colors = np.array([[0.8, 0.1, 0.1]] * 5 + [[0.2, 0.02, 0.02]] * 5)
    assert np.allclose(robust_color(colors), [0.8, 0.1, 0.1])


def test_shape_descriptors_of_the_demo_objects(segmentation, views, scene):
    _, labels = views
    by_name = {scene.objects[gt_label_of(segmentation, labels, i.id) - 1].name: i for i in segmentation.instances}
    cup, block, can = by_name["cup"], by_name["block"], by_name["can"]
    assert cup.shape.open_top and not block.shape.open_top and not can.shape.open_top
    assert np.allclose(block.shape.extents, [0.06, 0.04, 0.05], atol=0.006)
    assert np.allclose(can.shape.extents, [0.06, 0.06, 0.10], atol=0.006)
    assert abs(can.shape.aspect - 0.10 / 0.06) < 0.15
    assert (block.color_name, can.color_name) == ("red", "blue")


def test_a_box_seen_from_one_level_side_gets_a_depth_not_its_front_shell():
    from omnimanip_cli.perception.config import GeometricSegmentParams
    from omnimanip_cli.perception.segmentation import segment_scene
    from omnimanip_cli.perception.synthetic import SceneObject, SyntheticScene, box, cylinder, render_views, yaw_pose

    cab = SceneObject("cabinet", box(0.2, 0.2, 0.2), yaw_pose(0.65, 0.0, 0.0), (0.9, 0.9, 0.9))
    can = SceneObject("can", cylinder(0.03, 0.1), yaw_pose(0.45, -0.15, 0.0), (0.15, 0.35, 0.85))
    frames, _ = render_views(SyntheticScene(objects=[cab, can]), 200, 150, elevations=(8.0,), azimuths=(180.0,),
                             distance=0.9)  # the camera is lower than the box: its front only
    seg = segment_scene(frames, GeometricSegmentParams())
    cabinet = max(seg.instances, key=lambda i: i.shape.height)
    assert cabinet.shape.one_sided and 0.15 <= cabinet.shape.extents[1] <= 0.21, cabinet.shape.extents
    assert abs(cabinet.shape.center[0] - 0.65) < 0.04  # the box is centred behind its front, not on it


@pytest.mark.parametrize("elevation,expected", [(45.0, True), (3.0, None)])
def test_open_top_is_not_claimed_where_no_camera_looks_into_the_top(elevation, expected):
    from omnimanip_cli.perception.config import GeometricSegmentParams
    from omnimanip_cli.perception.segmentation import segment_scene
    from omnimanip_cli.perception.synthetic import SceneObject, SyntheticScene, cup, render_views, yaw_pose

    scene = SyntheticScene(objects=[SceneObject("bin", cup(0.05, 0.1, handle=False), yaw_pose(0.55, 0.0, 0.0),
                                                (0.2, 0.6, 0.3))])
    frames, _ = render_views(scene, 160, 120, elevations=(elevation, elevation), azimuths=(180.0, 210.0))
    seg = segment_scene(frames, GeometricSegmentParams())
    container = max(seg.instances, key=lambda i: len(i.points))
    assert container.shape.open_top is expected


def test_a_deep_narrow_opening_seen_from_straight_above_is_open():
    # from above, a vase's inner wall runs along the rays; its floor far below the rim shows the opening
    from omnimanip_cli.perception.config import GeometricSegmentParams
    from omnimanip_cli.perception.segmentation import segment_scene
    from omnimanip_cli.perception.synthetic import SceneObject, SyntheticScene, cup, cylinder, render_views, yaw_pose

    scene = SyntheticScene(objects=[
        SceneObject("vase", cup(0.032, 0.12, handle=False), yaw_pose(0.5, -0.08, 0.0), (0.5, 0.5, 0.55)),
        SceneObject("can", cylinder(0.03, 0.12), yaw_pose(0.6, 0.08, 0.0), (0.15, 0.35, 0.85))])
    frames, _ = render_views(scene, 160, 120, elevations=(89.9,), azimuths=(180.0,), distance=0.6)
    seg = segment_scene(frames, GeometricSegmentParams())
    by_y = sorted(seg.instances, key=lambda i: i.shape.center[1])
    assert [i.shape.open_top for i in by_y] == [True, False]


@pytest.mark.parametrize("width,expected", [(640, False), (160, None)])
def test_a_closed_top_is_claimed_only_where_its_width_spans_enough_pixels(width, expected):
    # a narrow closed tube: 3 cm across spans ~24 pixels at 640x480 (closed, seen) and ~6 at 160x120, too few
    # to show an inner wall were there one (no claim)
    from omnimanip_cli.perception.config import GeometricSegmentParams
    from omnimanip_cli.perception.segmentation import segment_scene
    from omnimanip_cli.perception.synthetic import SceneObject, SyntheticScene, cylinder, render_views, yaw_pose

    scene = SyntheticScene(objects=[SceneObject("tube", cylinder(0.016, 0.09), yaw_pose(0.55, 0.0, 0.0),
                                                (0.2, 0.3, 0.7))])
    frames, _ = render_views(scene, width, width * 3 // 4, elevations=(50.0,), azimuths=(180.0,), distance=0.7)
    seg = segment_scene(frames, GeometricSegmentParams())
    tube = max(seg.instances, key=lambda i: len(i.points))
    assert tube.shape.open_top is expected, tube.shape.extents


@pytest.mark.parametrize("elevation,expected", [(55.0, False), (35.0, None)])
def test_a_closed_top_is_claimed_only_where_an_open_one_would_show_enough_inner_wall(elevation, expected):
    # a 6 cm closed can at 320x240 spans ~17 pixels from either camera; from 35 deg the ray to its top
    # descends ~31 deg, so the far inner wall an open top would show is ~17 * tan(31 deg) = 10 pixels
    # tall, too thin to tell (no claim); from 55 deg it is over 20
    from omnimanip_cli.perception.config import GeometricSegmentParams
    from omnimanip_cli.perception.segmentation import segment_scene
    from omnimanip_cli.perception.synthetic import SceneObject, SyntheticScene, cylinder, render_views, yaw_pose

    scene = SyntheticScene(objects=[SceneObject("can", cylinder(0.03, 0.11), yaw_pose(0.55, 0.0, 0.0),
                                                (0.2, 0.3, 0.7))])
    frames, _ = render_views(scene, 320, 240, elevations=(elevation,), azimuths=(180.0,), distance=0.9)
    seg = segment_scene(frames, GeometricSegmentParams())
    can = max(seg.instances, key=lambda i: len(i.points))
    assert can.shape.open_top is expected, can.shape.extents


def test_floor_inside_rim_needs_a_deep_floor_and_a_rim_all_round():
    from omnimanip_cli.perception.descriptors import floor_inside_rim

    up, a = np.array([0.0, 0.0, 1.0]), np.linspace(-np.pi, np.pi, 60, endpoint=False)
    ring = np.column_stack([0.03 * np.cos(a), 0.03 * np.sin(a), np.full(60, 0.12)])
    floor = np.column_stack([0.004 * np.cos(a), 0.004 * np.sin(a), np.full(60, 0.01)])
    top = np.column_stack([0.004 * np.cos(a), 0.004 * np.sin(a), np.full(60, 0.12)])
    base = np.array([[0.0, 0.0, 0.0], [0.03, 0.0, 0.0]])
    centre = np.array([0.0, 0.0, 0.06])
    assert floor_inside_rim(np.concatenate([ring, floor, base]), centre, up)  # a vase from above
    assert not floor_inside_rim(np.concatenate([ring, top, base]), centre, up)  # a can's lid
    half = ring[ring[:, 0] > 0]
    assert not floor_inside_rim(np.concatenate([half, floor, base]), centre, up)  # a laptop's screen


def test_a_front_shell_too_thin_for_the_cavity_test_claims_no_closed_top():
    # a narrow vase seen from one level side: its visible shell is too thin to test for a cavity, and
    # nothing looked into its top: the top is unobserved (None), not closed
    from omnimanip_cli.perception.config import GeometricSegmentParams
    from omnimanip_cli.perception.segmentation import segment_scene
    from omnimanip_cli.perception.synthetic import SceneObject, SyntheticScene, cup, render_views, yaw_pose

    scene = SyntheticScene(objects=[SceneObject("vase", cup(0.018, 0.11, handle=False), yaw_pose(0.55, 0.0, 0.0),
                                                (0.2, 0.6, 0.6))])
    frames, _ = render_views(scene, 200, 150, elevations=(2.0,), azimuths=(180.0,), distance=0.9)
    seg = segment_scene(frames, GeometricSegmentParams())
    vase = max(seg.instances, key=lambda i: len(i.points))
    assert vase.shape.one_sided and vase.shape.open_top is None, (vase.shape.extents, vase.shape.open_top)


def test_a_lid_with_a_knob_bar_seen_from_straight_above_is_no_opening():
    # a jar from above: the knob bar's sides and the grazing outer wall may face the axis, but neither
    # lies inside the outer wall and below its rim, where an inner wall would be
    import trimesh

    from omnimanip_cli.perception.config import GeometricSegmentParams
    from omnimanip_cli.perception.segmentation import segment_scene
    from omnimanip_cli.perception.synthetic import (
        SceneObject,
        SyntheticScene,
        box,
        cup,
        cylinder,
        render_views,
        yaw_pose,
    )

    body = cylinder(0.047, 0.14)
    lid = cylinder(0.047, 0.012)
    lid.apply_translation([0.0, 0.0, 0.14])
    knob = box(0.06, 0.012, 0.012)
    knob.apply_translation([0.0, 0.0, 0.152])
    jar = trimesh.util.concatenate([body, lid, knob])
    scene = SyntheticScene(objects=[
        SceneObject("jar", jar, yaw_pose(0.5, -0.08, 0.0), (0.9, 0.9, 0.85)),
        SceneObject("holder", cup(0.02, 0.085, handle=False), yaw_pose(0.55, 0.1, 0.0), (0.5, 0.3, 0.2))])
    frames, _ = render_views(scene, 200, 150, elevations=(89.9,), azimuths=(180.0,), distance=0.6)
    seg = segment_scene(frames, GeometricSegmentParams())
    by_y = sorted(seg.instances, key=lambda i: i.shape.center[1])
    assert [i.shape.open_top for i in by_y] == [False, True]


def test_a_cups_inside_read_on_the_far_side_of_its_rim_still_shows_its_open_top(segmentation, views, scene):
    # looking into a cup, the readings inside lie on the far side of the rim's depth edge: they stay out of
    # the box but not out of the cavity test
    from omnimanip_cli.perception.segmentation import describe

    frames, labels = views
    cup = next(i for i in segmentation.instances
               if scene.objects[gt_label_of(segmentation, labels, i.id) - 1].name == "cup")
    centre = cup.shape.center
    radial = np.linalg.norm(cup.points[:, :2] - centre[:2], axis=1)
    inside = (radial < 0.029) & (cup.points[:, 2] < cup.shape.height - 0.003)  # inner wall and floor
    assert inside.sum() > 20
    again = describe(cup.id, cup.points, cup.colors, cup.viewpoints, segmentation.plane, cup.pixels, 0.004,
                     frames=frames, far_edge=inside)
    assert again.shape.open_top
    assert np.allclose(again.shape.extents, cup.shape.extents, atol=0.01)


def _lying_bar(rng: np.random.Generator) -> np.ndarray:
    """Points on the top and sides of a 14 x 1.4 x 1.4 cm bar lying along x on the plane z = 0, 2 mm apart."""
    x, y = np.meshgrid(np.arange(-0.07, 0.07, 0.002), np.arange(-0.007, 0.007, 0.002))
    top = np.c_[x.ravel(), y.ravel(), np.full(x.size, 0.014)]
    xs, zs = np.meshgrid(np.arange(-0.07, 0.07, 0.002), np.arange(0.0, 0.014, 0.002))
    sides = [np.c_[xs.ravel(), np.full(xs.size, s), zs.ravel()] for s in (-0.007, 0.007)]
    return np.vstack([top, *sides]) + rng.normal(0.0, 0.0003, (len(top) + 2 * xs.size, 3))


def test_a_patch_of_raised_table_readings_stays_out_of_a_lying_bars_mask_and_box() -> None:
    # correlated depth noise lifts a patch of the table 6-8 mm beside a thin object: coloured like the table
    # and under the table threshold, it stays out of the mask even where it lies among the instance's points,
    # and so out of the box (with it: over 3 cm wide, not 1.4)
    from omnimanip_cli.perception.masks import label_image
    from omnimanip_cli.perception.plane import Plane
    from omnimanip_cli.perception.pointcloud import CameraCloud
    from omnimanip_cli.perception.segmentation import describe
    from omnimanip_cli.perception.table_colour import TableColour

    rng = np.random.default_rng(0)
    bar = _lying_bar(rng)
    px, py = np.meshgrid(np.arange(0.0, 0.02, 0.002), np.arange(0.009, 0.027, 0.002))
    patch = np.c_[px.ravel(), py.ravel(), rng.uniform(0.0065, 0.008, px.size)]
    points = np.vstack([bar, patch])
    beige = [0.75, 0.67, 0.56]
    colors = np.vstack([np.tile([0.8, 0.15, 0.12], (len(bar), 1)), np.tile(beige, (len(patch), 1))])
    eyes = np.tile([0.3, 0.0, 0.8], (len(points), 1))
    plane = Plane(np.array([0.0, 0.0, 1.0]), 0.0, len(points))
    table = TableColour(np.array(beige[:2]) / sum(beige), 0.02, 0.03)
    cloud = CameraCloud("cam", points, colors, np.arange(len(points)))
    ids = np.ones(len(points), np.int32)
    widths = []
    for table_max_height in (None, 0.008):
        labels = label_image(cloud, (1, len(points)), plane, points, ids, eps=0.006, min_height=0.006, table=table,
                             table_max_height=table_max_height).reshape(-1)
        keep = labels == 1
        inst = describe(1, points[keep], colors[keep], eyes[keep], plane, {"cam": int(keep.sum())}, 0.004)
        widths.append(float(inst.shape.extents[1]))
        if table_max_height is not None:
            assert abs(inst.shape.extents[0] - 0.14) < 0.005
    assert widths[0] > 0.03  # the patch is dense: the footprint filter alone keeps it
    assert abs(widths[1] - 0.014) < 0.003, widths


def test_a_sparse_streak_of_flying_pixels_does_not_raise_an_objects_top() -> None:
    from omnimanip_cli.perception.descriptors import shape_descriptors
    from omnimanip_cli.perception.plane import Plane

    rng = np.random.default_rng(0)
    bar = _lying_bar(rng)
    streak = np.c_[np.full(6, 0.03), np.full(6, 0.0), np.linspace(0.025, 0.05, 6)]  # 5 mm apart, up to 5 cm
    plane = Plane(np.array([0.0, 0.0, 1.0]), 0.0, len(bar))
    shape = shape_descriptors(np.vstack([bar, streak]), plane)
    assert abs(shape.extents[2] - 0.014) < 0.002, shape.extents
