import numpy as np
import pytest

from omnimanip_cli.perception.errors import NoSupportPlaneError
from omnimanip_cli.perception.plane import fit_support_plane


def _table_and_wall(rng):
    table = np.column_stack([rng.uniform(0, 1, 3000), rng.uniform(-0.5, 0.5, 3000), np.full(3000, 0.02)])
    wall = np.column_stack([np.full(5000, 1.2), rng.uniform(-1, 1, 5000), rng.uniform(0, 1, 5000)])
    return table, wall


def test_prefers_the_horizontal_plane_over_a_larger_wall():
    table, wall = _table_and_wall(np.random.default_rng(0))
    plane = fit_support_plane(np.concatenate([table, wall]), distance=0.005, up_prior=np.array([0, 0, 1.0]))
    assert plane.normal[2] > 0.999
    assert abs(plane.offset + 0.02) < 1e-4
    assert plane.inliers >= 3000
    assert np.allclose(plane.height(np.array([[0.3, 0.1, 0.12]])), [0.1])


def test_no_horizontal_plane_is_a_clear_error():
    _, wall = _table_and_wall(np.random.default_rng(1))
    with pytest.raises(NoSupportPlaneError, match="no support plane"):
        fit_support_plane(wall, distance=0.005, up_prior=np.array([0, 0, 1.0]))


def test_frame_has_z_along_the_normal(segmentation):
    T = segmentation.plane.frame(np.array([0.5, 0.1, 0.3]))
    assert np.allclose(T[:3, 2], segmentation.plane.normal)
    assert np.allclose(T[:3, :3].T @ T[:3, :3], np.eye(3), atol=1e-9)
    assert abs(segmentation.plane.height(T[:3, 3][None])[0]) < 1e-9
