import numpy as np

from omnimanip_cli.sim import scripted


def test_down_pose_axes() -> None:
    T = scripted.down_pose((0.5, 0.1, 0.2), yaw=np.pi / 2)
    np.testing.assert_allclose(T[:3, 2], [0, 0, -1], atol=1e-12)  # approach straight down
    np.testing.assert_allclose(T[:3, 0], [0, 1, 0], atol=1e-12)  # TCP x along the yaw
    np.testing.assert_allclose(T[:3, 1], [1, 0, 0], atol=1e-12)  # fingers close across it
    np.testing.assert_allclose(np.linalg.det(T[:3, :3]), 1.0)
    np.testing.assert_allclose(T[:3, 3], [0.5, 0.1, 0.2])


def test_slerp_endpoints() -> None:
    q0 = np.array([1.0, 0, 0, 0])
    q1 = np.array([np.cos(0.5), 0, 0, np.sin(0.5)])
    np.testing.assert_allclose(scripted._slerp(q0, q1, 0.0), q0, atol=1e-12)
    np.testing.assert_allclose(scripted._slerp(q0, q1, 1.0), q1, atol=1e-12)
    mid = scripted._slerp(q0, q1, 0.5)
    np.testing.assert_allclose(mid, [np.cos(0.25), 0, 0, np.sin(0.25)], atol=1e-12)
