import numpy as np
import pytest

from omnimanip_cli.perception.canonical import canonical_frame, side_imbalance
from omnimanip_cli.perception.errors import TooSparseError
from omnimanip_cli.perception.plane import Plane
from omnimanip_cli.perception.synthetic import box, cup, cylinder, yaw_pose

TABLE = Plane(np.array([0.0, 0.0, 1.0]), 0.0, 0)


def _placed(mesh, yaw):
    m = mesh.copy()
    m.apply_transform(yaw_pose(0.5, -0.1, yaw))
    return m


@pytest.mark.parametrize("yaw", [0.3, 2.0, -2.5])
def test_cup_x_points_to_the_handle(yaw):
    m = _placed(cup(), yaw)
    f = canonical_frame(np.asarray(m.vertices), np.asarray(m.faces), TABLE)
    assert f.T_world_canon[:3, 0] @ np.array([np.cos(yaw), np.sin(yaw), 0]) > 0.98
    assert np.allclose(f.T_world_canon[:3, 3], [0.5, -0.1, 0], atol=0.004)
    assert f.symmetry == "bilateral"


def test_box_long_axis_is_x_and_can_is_rotational():
    m = _placed(box(0.08, 0.04, 0.05), 0.7)
    f = canonical_frame(np.asarray(m.vertices), np.asarray(m.faces), TABLE)
    assert abs(f.T_world_canon[:3, 0] @ np.array([np.cos(0.7), np.sin(0.7), 0])) > 0.99
    assert np.allclose(f.extents, [0.08, 0.04, 0.05], atol=0.003)
    c = _placed(cylinder(0.03, 0.1), 0.0)
    assert canonical_frame(np.asarray(c.vertices), np.asarray(c.faces), TABLE).symmetry == "rotational"


def test_frames_are_right_handed_and_up():
    m = _placed(cup(), 1.0)
    T = canonical_frame(np.asarray(m.vertices), np.asarray(m.faces), TABLE).T_world_canon
    assert np.allclose(T[:3, 2], [0, 0, 1]) and np.linalg.det(T[:3, :3]) > 0.999


def test_side_imbalance_sign():
    assert side_imbalance(np.array([-1.0, 0.0, 1.0, 4.0]), 1.0) > 0
    assert side_imbalance(np.array([1.0, 1.0]), 1.0) == 0.0


def test_degenerate_mesh_is_a_clear_error():
    with pytest.raises(TooSparseError):
        canonical_frame(np.zeros((3, 3)), np.array([[0, 1, 2]]), TABLE)


def test_a_round_body_takes_its_x_from_a_bar_on_top():
    # a jar: a body of revolution whose only direction is the lid's knob bar (here along 30 deg)
    import trimesh

    yaw = np.radians(30.0)
    knob = box(0.06, 0.012, 0.012)
    knob.apply_transform(trimesh.transformations.rotation_matrix(yaw, [0, 0, 1]))
    knob.apply_translation([0.0, 0.0, 0.15])
    jar = trimesh.util.concatenate([cylinder(0.047, 0.15), knob])
    jar.apply_translation([0.5, 0.1, 0.0])
    plane = Plane(normal=np.array([0.0, 0.0, 1.0]), offset=0.0, inliers=100)
    frame = canonical_frame(np.asarray(jar.vertices), np.asarray(jar.faces), plane)
    x = frame.T_world_canon[:3, 0]
    angle = np.degrees(np.arccos(min(1.0, abs(x[0] * np.cos(yaw) + x[1] * np.sin(yaw)))))
    assert angle < 5.0, angle
