import numpy as np

from omnimanip_cli.perception.completion import complete, free_space_violations, mirror_copies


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
