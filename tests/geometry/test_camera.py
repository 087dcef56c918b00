import numpy as np

from omnimanip_cli.geometry.camera import backproject, backproject_pixels, project, to_world
from tests.conftest import synthetic_frame


def test_zero_and_nan_depth_are_no_reading() -> None:
    depth = np.zeros((4, 5), np.float32)
    depth[1, 2] = 1.0
    depth[3, 3] = np.nan
    K = np.array([[10.0, 0, 2], [0, 10.0, 1.5], [0, 0, 1]])
    pts, flat = backproject_pixels(depth, K)
    assert flat.tolist() == [1 * 5 + 2]
    assert np.allclose(pts[0], [0.0, -0.05, 1.0])


def test_world_backprojection_lands_on_the_table_and_projects_back() -> None:
    frame = synthetic_frame(width=64, height=48)
    for stride in (1, 3):
        world, pixels = backproject(frame.depth, frame.K, frame.T_world_cam, stride=stride)
        on_table = frame.rgb[pixels[:, 0], pixels[:, 1], 0] == 180
        assert np.allclose(world[on_table, 2], 0.0, atol=1e-5)  # the synthetic table is the plane z = 0
        uv, z = project(world, frame.K, frame.T_world_cam)
        assert np.allclose(uv[:, ::-1], pixels, atol=1e-6)
        assert np.allclose(z, frame.depth[pixels[:, 0], pixels[:, 1]], atol=1e-5)


def test_to_world_applies_the_pose() -> None:
    T = np.eye(4)
    T[:3, :3] = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
    T[:3, 3] = [1, 2, 3]
    assert np.allclose(to_world(np.array([[1.0, 0, 0]]), T), [[1, 3, 3]])
