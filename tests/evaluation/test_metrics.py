import numpy as np
import pytest
import trimesh

from omnimanip_cli.evaluation.metrics import (
    angle_deg,
    axis_error_deg,
    best_instance,
    chamfer_cm,
    mask_iou,
    median,
    obb_center,
)

UP = np.array([0.0, 0.0, 1.0])


def test_mask_iou_pools_cameras():
    a = {"c": np.array([[1, 1, 0, 0]], bool), "d": np.array([[1, 0]], bool)}
    b = {"c": np.array([[1, 0, 0, 0]], bool), "d": np.array([[1, 0]], bool)}
    assert mask_iou(a, b) == pytest.approx(2 / 3)


def test_best_instance_by_overlap():
    pred = {"c": np.array([[1, 1, 2, 2, 2]])}
    truth = {"c": np.array([[5, 0, 5, 5, 0]])}
    assert best_instance(pred, truth, 5) == 2
    assert best_instance(pred, truth, 7) is None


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
