import numpy as np

from omnimanip_cli.environment.protocol import CameraFrame
from omnimanip_cli.perception.self_filter import robot_pixels, without_robot


def _scene() -> tuple[np.ndarray, np.ndarray]:
    """A table at 1.0 m, the robot's link at 0.6 m over columns 10-19, an object at 0.5 m in front of
    the link's rows 0-4; the readings carry 4 mm noise."""
    rng = np.random.default_rng(0)
    depth = np.full((20, 40), 1.0)
    robot = np.zeros_like(depth)
    robot[:, 10:20] = 0.6
    depth[:, 10:20] = 0.6
    depth[:5, 10:20] = 0.5  # the object, between the camera and the link
    return (depth + rng.normal(0, 0.004, depth.shape)).astype(np.float32), robot.astype(np.float32)


def test_robot_readings_go_and_what_stands_in_front_stays() -> None:
    depth, robot = _scene()
    mask = robot_pixels(depth, robot, tolerance=0.02, window_px=2)
    assert mask[5:, 10:20].all()  # the link's own readings
    assert not mask[:5].any()  # the object in front of it
    assert not mask[:, :8].any() and not mask[:, 22:].any()  # the table beyond the window


def test_silhouette_pixels_within_the_window_at_the_robot_depth_go() -> None:
    depth, robot = _scene()
    depth[10, 9] = depth[10, 8] = 0.61  # the link's edge a pixel or two wider than its model
    depth[12, 9] = 1.0  # the table just beside it
    mask = robot_pixels(depth, robot, tolerance=0.02, window_px=2)
    assert mask[10, 9] and mask[10, 8] and not mask[12, 9]
    assert not robot_pixels(depth, robot, tolerance=0.02, window_px=0)[10, 9]


def test_without_robot_zeroes_robot_readings_only_where_a_model_depth_comes() -> None:
    depth, robot = _scene()
    K, T = np.array([[30.0, 0, 20], [0, 30, 10], [0, 0, 1]]), np.eye(4)
    rgb = np.zeros((20, 40, 3), np.uint8)
    with_model = CameraFrame("a", rgb, depth.copy(), K, T, robot_depth=robot)
    without_model = CameraFrame("b", rgb, depth.copy(), K, T)
    a, b = without_robot([with_model, without_model], tolerance=0.02, window_px=2)
    assert (a.depth[5:, 10:20] == 0).all() and (a.depth[:5] > 0).all() and (a.depth[:, :8] > 0).all()
    np.testing.assert_array_equal(with_model.depth, depth)  # the input frame is left as it was
    assert b is without_model
