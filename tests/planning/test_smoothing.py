"""The trajectory QP keeps its fixed ends, the bounds and the keep-out half-spaces; assembly times and
interpolates waypoints."""

from __future__ import annotations

import numpy as np

from omnimanip_cli.artifacts.trajectory import PHASES
from omnimanip_cli.geometry.transforms import pose, rot_z, rotation_angle
from omnimanip_cli.planning.config import TrajectoryParams
from omnimanip_cli.planning.smoothing import HalfSpaces, smooth_positions
from omnimanip_cli.planning.trajectory import Segment, assemble, hold, keepout_halfspaces


def _corner_path() -> np.ndarray:
    up = np.linspace([0.4, 0.0, 0.05], [0.4, 0.0, 0.30], 26)
    across = np.linspace([0.4, 0.0, 0.30], [0.6, 0.2, 0.30], 29)[1:]
    down = np.linspace([0.6, 0.2, 0.30], [0.6, 0.2, 0.10], 21)[1:]
    return np.concatenate([up, across, down])


def test_qp_keeps_ends_bounds_and_tolerance_and_rounds_the_corners() -> None:
    ref = _corner_path()
    lower, upper = np.array([0.4, -0.7, 0.0]), np.array([0.6, 0.7, 0.30])  # the path runs along the bounds
    out = smooth_positions(ref, np.full(len(ref), 0.03), lower, upper, HalfSpaces.none())
    assert np.allclose(out[0], ref[0], atol=1e-9) and np.allclose(out[-1], ref[-1], atol=1e-9)
    assert np.all(np.abs(out - ref) <= 0.03 + 1e-6)
    assert np.all(out >= lower - 1e-6) and np.all(out <= upper + 1e-6)
    # a reference outside the bounds is not made worse
    high = smooth_positions(ref, np.full(len(ref), 0.03), lower, np.array([0.6, 0.7, 0.29]), HalfSpaces.none())
    assert np.all(high[:, 2] <= 0.30 + 1e-6)
    acc = lambda p: np.linalg.norm(p[2:] - 2 * p[1:-1] + p[:-2], axis=1).max()  # noqa: E731
    assert acc(out) < 0.5 * acc(ref)


def test_qp_respects_keep_out_half_spaces() -> None:
    ref = np.linspace([0.4, -0.2, 0.2], [0.4, 0.2, 0.2], 41)
    obstacle = np.array([0.4, 0.0, 0.17])  # a point obstacle 3 cm under the middle of the path

    def closest(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        c = np.repeat(obstacle[None], len(points), 0)
        return c, np.linalg.norm(points - c, axis=1)

    keep = keepout_halfspaces(ref, closest, 0.05)
    out = smooth_positions(ref, np.full(len(ref), 0.04), [0.05, -0.7, 0.0], [0.9, 0.7, 0.8], keep)
    n_dot = np.einsum("ij,ij->i", keep.normal, out[keep.index])
    assert len(keep.index) > 0 and np.all(n_dot >= keep.offset - 1e-6)
    assert np.linalg.norm(out[20] - obstacle) > 0.045  # pushed away from the obstacle
    assert np.allclose(out[[0, -1]], ref[[0, -1]])


def test_assembly_times_gripper_ramps_and_slerps() -> None:
    T0 = pose(np.diag([1.0, -1.0, -1.0]), (0.3, 0.0, 0.4))
    T1 = pose(rot_z(np.pi / 2) @ np.diag([1.0, -1.0, -1.0]), (0.5, 0.1, 0.2))
    segs = [Segment([T0, T1], "approach", 0, (1.0, 1.0), speed=0.2, turn_speed=0.8, tolerance=0.02),
            hold(T1, "close", 0, 0.5, (1.0, 0.0))]
    params = TrajectoryParams()
    traj = assemble(segs, params, 0.0).validate()
    assert np.allclose(np.diff(traj.times), params.dt)
    assert np.allclose(traj.T_world_tcp[0], T0) and np.allclose(traj.T_world_tcp[-1], T1, atol=1e-9)
    close = traj.phase == PHASES.index("close")
    assert traj.gripper[close][-1] == 0.0 and np.all(np.diff(traj.gripper[close]) <= 0)
    # orientations turn monotonically from T0 to T1 and every step is small
    angles = [rotation_angle(T0[:3, :3], T[:3, :3]) for T in traj.T_world_tcp[~close]]
    assert np.all(np.diff(angles) >= -1e-9) and angles[-1] == np.pi / 2 or abs(angles[-1] - np.pi / 2) < 1e-6
    steps = np.linalg.norm(np.diff(traj.T_world_tcp[:, :3, 3], axis=0), axis=1)
    assert steps.max() < 0.2 * params.dt * 2  # never faster than twice the segment speed
