import numpy as np
import pytest
import trimesh

from omnimanip_cli.evaluation.metrics import (
    angle_deg,
    axis_error_deg,
    chamfer_cm,
    mask_iou,
    match_one_to_one,
    median,
    mirror_symmetric,
    obb_center,
    p90,
    rotation_error_deg,
    true_symmetry_class,
)

UP = np.array([0.0, 0.0, 1.0])


def test_mask_iou_pools_cameras():
    a = {"c": np.array([[1, 1, 0, 0]], bool), "d": np.array([[1, 0]], bool)}
    b = {"c": np.array([[1, 0, 0, 0]], bool), "d": np.array([[1, 0]], bool)}
    assert mask_iou(a, b) == pytest.approx(2 / 3)


def test_matching_is_one_to_one_not_first_come():
    # instance 1 covers object 5 a little and object 6 well; instance 2 covers object 5 well. First come
    # (object 5 takes its largest overlap) would be right here, but object 6 must not take instance 2 too.
    pred = {"c": np.array([[1, 1, 1, 1, 2, 2, 2, 0]])}
    truth = {"c": np.array([[6, 6, 6, 5, 5, 5, 5, 0]])}
    assert match_one_to_one(pred, truth, [5, 6, 7], [1, 2]) == {5: (2, pytest.approx(0.75)),
                                                                 6: (1, pytest.approx(0.75))}
    # one instance over two objects serves only the one it overlaps more
    pred = {"c": np.array([[1, 1, 1, 1, 1, 0]])}
    truth = {"c": np.array([[5, 5, 5, 6, 6, 0]])}
    assert match_one_to_one(pred, truth, [5, 6], [1]) == {5: (1, pytest.approx(0.6))}
    assert match_one_to_one(pred, truth, [5], []) == {}


def test_chamfer_of_a_shifted_box_is_the_shift():
    a = trimesh.creation.box((0.1, 0.1, 0.1))
    b = a.copy()
    b.apply_translation((0.01, 0, 0))
    assert chamfer_cm(a, a) < 0.2
    assert 0.2 < chamfer_cm(a, b) < 1.0


@pytest.mark.parametrize("symmetry,directed,expected", [("none", True, 180.0), ("none", False, 0.0),
                                                         ("z2", True, 0.0), ("z", True, 0.0)])
def test_axis_error_modulo_symmetry(symmetry, directed, expected):
    assert axis_error_deg(np.array([-1.0, 0, 0]), np.array([1.0, 0, 0]), UP, symmetry, directed) == pytest.approx(
        expected, abs=1e-6)


def test_axis_error_ignores_tilt_and_z4():
    x = np.array([np.cos(0.3), np.sin(0.3), 0.2])
    assert axis_error_deg(x, np.array([1.0, 0, 0]), UP, "none") == pytest.approx(np.degrees(0.3), abs=1e-6)
    assert axis_error_deg(np.array([0, 1.0, 0]), np.array([1.0, 0, 0]), UP, "z4", True) == pytest.approx(0, abs=1e-6)
    assert angle_deg(np.array([1, 0, 0]), np.array([0, 1, 0])) == pytest.approx(90)


def test_obb_center_and_median():
    T = np.eye(4)
    T[:3, 3] = [1, 0, 0]
    assert np.allclose(obb_center(T, np.array([[0, 0, 0], [2, 2, 2.0]])), [1, 1, 1])
    assert median([1.0, None, 3.0, float("nan")]) == 2.0 and median([None]) is None


def _rz(deg: float) -> np.ndarray:
    a = np.radians(deg)
    return np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1.0]])


def _rx(deg: float) -> np.ndarray:
    a = np.radians(deg)
    return np.array([[1.0, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])


def test_rotation_error_modulo_symmetry():
    assert rotation_error_deg(_rz(180), np.eye(3), "none") == pytest.approx(180)
    assert rotation_error_deg(_rz(180), np.eye(3), "z2") == pytest.approx(0, abs=1e-6)
    assert rotation_error_deg(_rz(100), np.eye(3), "z4") == pytest.approx(10, abs=1e-6)
    assert rotation_error_deg(_rz(77) @ _rx(30), np.eye(3), "z") == pytest.approx(30, abs=1e-6)
    # a tilt is not hidden by a symmetry about z
    assert rotation_error_deg(_rx(20), np.eye(3), "z2") == pytest.approx(20, abs=1e-6)


def test_true_symmetry_class_from_the_mesh():
    box = trimesh.creation.box((0.1, 0.06, 0.04))
    assert mirror_symmetric(box)
    lopsided = trimesh.util.concatenate([box, trimesh.creation.box((0.02, 0.02, 0.02),
                                                                   transform=trimesh.transformations.translation_matrix(
                                                                       (0.0, 0.04, 0.0)))])
    assert not mirror_symmetric(lopsided)
    assert true_symmetry_class("z", None) == "rotational"
    assert true_symmetry_class("none", box) == "bilateral" and true_symmetry_class("none", lopsided) == "none"
    assert true_symmetry_class("none", None) is None


def test_p90_is_the_worse_tail():
    values = list(range(1, 11))
    assert p90(values) == pytest.approx(9.1)
    assert p90([v / 10 for v in values], higher_is_better=True) == pytest.approx(0.19)
    assert p90([None]) is None
