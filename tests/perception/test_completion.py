import numpy as np

from omnimanip_cli.environment.protocol import CameraFrame
from omnimanip_cli.perception.completion import complete, free_space_violations, mirror_copies, support_fill


def test_points_in_front_of_the_observed_surface_violate_free_space(views):
    frames, _ = views
    frame = frames[0]
    eye = frame.T_world_cam[:3, 3]
    table_point = np.array([0.55, 0.0, 0.0])
    in_front = eye + 0.5 * (table_point - eye)  # between the camera and the table it sees
    behind = table_point - np.array([0, 0, 0.05])  # under the table: hidden
    bad = free_space_violations(np.stack([in_front, behind]), [frame], margin=0.005)
    assert bad.tolist() == [True, False]


def test_mirror_copies_put_the_hidden_faces_of_a_box_opposite_the_seen_ones():
    rng = np.random.default_rng(0)
    z = rng.uniform(0, 0.05, 400)
    face_x = np.column_stack([np.full(400, -0.03), rng.uniform(-0.02, 0.02, 400), z])  # seen faces: an L
    face_y = np.column_stack([rng.uniform(-0.03, 0.03, 400), np.full(400, -0.02), z])
    copies = mirror_copies(np.concatenate([face_x, face_y]))
    assert copies.shape == (3 * 800, 3)
    assert np.isclose(copies[:, 0].max(), 0.03, atol=1e-3) and np.isclose(copies[:, 1].max(), 0.02, atol=1e-3)


def test_cup_completion_is_rotational_and_adds_the_hidden_side(segmentation, views, scene):
    frames, labels = views
    from .conftest import gt_label_of

    cup = next(i for i in segmentation.instances if scene.objects[gt_label_of(segmentation, labels, i.id) - 1].name
               == "cup")
    T = segmentation.plane.frame(cup.points.mean(axis=0))
    local = (cup.points - T[:3, 3]) @ T[:3, :3]
    out = complete(local, None, T, frames, tolerance=0.08, voxel=0.003, margin=0.006)
    assert out.completion == "rotational" and len(out.local) > len(local)


def _top_down(top_depth: float | None, width: int = 100, height: int = 60) -> CameraFrame:
    """A camera 1 m above the table looking straight down: it reads the table (1 m), and ``top_depth`` on the
    pixels of the slab x 0..6 cm, y -3..3 cm at 12 cm high (None: it read the table there too)."""
    K = np.array([[100.0, 0.0, width / 2], [0.0, 100.0, height / 2], [0.0, 0.0, 1.0]])
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])
    T[2, 3] = 1.0
    depth = np.full((height, width), 1.0, np.float32)
    if top_depth is not None:
        depth[26:35, 50:58] = top_depth
    return CameraFrame("top", np.zeros((height, width, 3), np.uint8), depth, K, T)


def _slab(x0: float, x1: float, y0: float, y1: float, z: float, step: float = 0.003) -> np.ndarray:
    xs, ys = np.meshgrid(np.arange(x0, x1, step), np.arange(y0, y1, step))
    return np.column_stack([xs.ravel(), ys.ravel(), np.full(xs.size, z)])


def test_a_box_seen_only_from_above_is_filled_down_to_the_support() -> None:
    top = _slab(-0.05, 0.05, -0.04, 0.04, 0.12)
    fill = support_fill(top, np.eye(4), [], voxel=0.003, margin=0.006, gap=0.03)
    assert len(fill) > 0 and fill[:, 2].min() == 0.0 and fill[:, 2].max() < 0.12
    assert np.allclose(fill[:, :2].min(axis=0), [-0.05, -0.04], atol=0.004)
    assert np.allclose(fill[:, :2].max(axis=0), [0.05, 0.04], atol=0.004)


def test_a_cloud_seen_down_to_the_support_gets_no_fill() -> None:
    cloud = np.concatenate([_slab(-0.05, 0.05, -0.04, 0.04, 0.12), _slab(-0.05, 0.05, -0.04, -0.037, 0.01)])
    assert len(support_fill(cloud, np.eye(4), [], voxel=0.003, margin=0.006, gap=0.03)) == 0


def test_no_fill_under_a_thin_part_nor_above_another_instance() -> None:
    body = _slab(-0.05, 0.05, -0.04, 0.04, 0.12)
    bar = _slab(0.05, 0.09, -0.004, 0.004, 0.12)  # a handle 8 mm wide standing 4 cm out: its underside is open
    fill = support_fill(np.concatenate([body, bar]), np.eye(4), [], voxel=0.003, margin=0.006, gap=0.03)
    assert fill[:, 0].max() < 0.055
    dish = _slab(-0.05, 0.0, -0.04, 0.04, 0.02)  # another instance under the left half: the box rests on it
    fill = support_fill(body, np.eye(4), [], voxel=0.003, margin=0.006, gap=0.03, others_local=dish)
    assert fill[:, 0].min() > 0.0


def test_no_fill_where_a_camera_saw_through() -> None:
    top = _slab(0.0, 0.06, -0.03, 0.03, 0.12)
    hidden = support_fill(top, np.eye(4), [_top_down(0.88)], voxel=0.003, margin=0.006, gap=0.03)
    assert hidden[:, 2].max() > 0.1  # from above, the space under the top is hidden: filled
    seen_through = support_fill(top, np.eye(4), [_top_down(None)], voxel=0.003, margin=0.006, gap=0.03)
    assert len(seen_through) < len(hidden) and seen_through[:, 2].max() <= 0.006  # only what lies on the table


def _no_reading_over(depth: float) -> CameraFrame:
    """A camera 1 m above the table looking down over a wide field, reading ``depth`` everywhere (0: nothing)."""
    K = np.array([[60.0, 0.0, 50.0], [0.0, 60.0, 30.0], [0.0, 0.0, 1.0]])
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])
    T[2, 3] = 1.0
    return CameraFrame("top", np.zeros((60, 100, 3), np.uint8), np.full((60, 100), depth, np.float32), K, T)


def _half_jar(rng: np.random.Generator) -> np.ndarray:
    """The side of a jar (radius 4 cm, 10 cm tall, axis on z) facing +x: what one camera sees of it."""
    phi, z = rng.uniform(-np.pi / 2, np.pi / 2, 3000), rng.uniform(0.0, 0.10, 3000)
    return np.column_stack([0.04 * np.cos(phi), 0.04 * np.sin(phi), z])


def test_a_pixel_without_a_reading_does_not_carve_the_completed_side() -> None:
    # a stereo camera loses the side it sees at grazing angles: no reading there is no sight of free space
    local = _half_jar(np.random.default_rng(7))
    blind = [_no_reading_over(0.0)]
    kept = complete(local, None, np.eye(4), blind, tolerance=0.08, voxel=0.003, margin=0.006)
    assert kept.completion == "rotational" and (kept.local[:, 0] < -0.03).sum() > 100
    carved = complete(local, None, np.eye(4), blind, tolerance=0.08, voxel=0.003, margin=0.006,
                      sweep_missing_is_free=True)
    assert (carved.local[:, 0] < -0.03).sum() == 0
    # a camera that read the table behind where the hidden side would stand saw through it, either way
    seen_through = complete(local, None, np.eye(4), [_no_reading_over(1.0)], tolerance=0.08, voxel=0.003,
                            margin=0.006)
    # mirror copies, which can land in a handle's shadow, are dropped where a camera read nothing
    rng = np.random.default_rng(8)
    z = rng.uniform(0, 0.05, 400)
    box_faces = np.concatenate([np.column_stack([np.full(400, -0.03), rng.uniform(-0.02, 0.02, 400), z]),
                                np.column_stack([rng.uniform(-0.03, 0.03, 400), np.full(400, -0.02), z])])
    mirrored = complete(box_faces, None, np.eye(4), blind, tolerance=0.08, voxel=0.003, margin=0.006)
    assert mirrored.completion == "none" and len(mirrored.local) == len(box_faces)
    hidden = seen_through.local[seen_through.local[:, 0] < -0.03]
    assert (hidden[:, 2] > 0.006).sum() == 0  # what stays lies within the margin of the table's reading
