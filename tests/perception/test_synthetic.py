import numpy as np

from omnimanip_cli.geometry.camera import look_at
from omnimanip_cli.perception.synthetic import demo_observation


def test_look_at_uses_opencv_axes():
    T = look_at(np.array([1.0, 0, 1.0]), np.array([0.0, 0, 0]))
    assert np.allclose(T[:3, 2], np.array([-1, 0, -1]) / np.sqrt(2))
    assert T[:3, 1] @ np.array([0, 0, 1.0]) < 0  # image y points down in the world
    assert np.linalg.det(T[:3, :3]) > 0.999


def test_demo_observation_renders_every_object():
    obs, labels, scene = demo_observation(0, 80, 60)
    assert set(obs.cameras) == {"cam0", "cam1"}
    for cam, frame in obs.cameras.items():
        assert frame.rgb.shape == (60, 80, 3) and frame.depth.dtype == np.float32
        assert set(np.unique(labels[cam]).tolist()) >= {0, 1, 2, 3}
