"""follow: joint angles along a trajectory, and the part it could follow when a waypoint is unreachable."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from omnimanip_cli.artifacts.trajectory import PHASES, Trajectory
from omnimanip_cli.geometry.transforms import matrix_from_quat, pose
from omnimanip_cli.planning.reach import Reach, follow, follow_with_fallbacks
from omnimanip_cli.robot import panda
from omnimanip_cli.robot.ik import TcpIK


class LineReach:
    """Joint angles proportional to the TCP's x; nothing beyond ``limit`` is reachable."""

    def __init__(self, limit: float) -> None:
        self.limit = limit

    def pose(self, T: np.ndarray, q_start: np.ndarray) -> np.ndarray | None:
        return None if T[0, 3] > self.limit else np.full(7, T[0, 3])


def line(n: int) -> Trajectory:
    return Trajectory(times=np.arange(n) * 0.02,
                      T_world_tcp=np.stack([pose(np.eye(3), [0.001 * k, 0.0, 0.0]) for k in range(n)]),
                      gripper=np.ones(n), stage=np.zeros(n, np.int64),
                      phase=np.full(n, PHASES.index("retreat"), np.int64))


def test_a_reachable_trajectory_is_followed_to_its_end() -> None:
    timed, bad = follow(LineReach(1.0), line(6), np.zeros(7), max_speed=1.5, max_jump=0.15)  # type: ignore[arg-type]
    assert bad == -1 and timed is not None and len(timed) == 6 and timed.q is not None


def test_an_unreachable_waypoint_gives_the_part_followed_before_it() -> None:
    timed, bad = follow(LineReach(0.0045), line(6), np.zeros(7), max_speed=1.5, max_jump=0.15)  # type: ignore[arg-type]
    assert bad == 5
    assert timed is not None and len(timed) == 5 and timed.validate() is timed
    assert np.allclose(timed.T_world_tcp[-1][:3, 3], [0.004, 0.0, 0.0])


def test_nothing_followed_is_none() -> None:
    assert follow(LineReach(-1.0), line(3), np.zeros(7), max_speed=1.5, max_jump=0.15) == (None, 0)  # type: ignore[arg-type]


def drift_path() -> Trajectory:
    """A recorded approach-grasp-transport path (fixtures/ik_drift_path) on which the default IK drifts."""
    rows = np.load(Path(__file__).resolve().parents[2] / "fixtures" / "ik_drift_path" / "poses.npy").astype(float)
    Ts = np.stack([pose(matrix_from_quat(r[3:] / np.linalg.norm(r[3:])), r[:3]) for r in rows])
    n = len(Ts)
    return Trajectory(times=np.arange(n) * 0.06, T_world_tcp=Ts, gripper=np.ones(n), stage=np.zeros(n, np.int64),
                      phase=np.full(n, PHASES.index("transport"), np.int64))


def test_ik_that_drifts_into_a_limit_is_followed_again_with_a_stronger_posture_pull() -> None:
    traj = drift_path()
    _, bad = follow(Reach(), traj, panda.HOME_Q, max_speed=1.5, max_jump=0.15)
    assert bad > 0  # the default IK walks a joint into its limit before the end
    timed, bad = follow_with_fallbacks(Reach(), traj, panda.HOME_Q, 1.5, 0.15, [3e-3])
    assert bad == -1 and timed is not None and timed.q is not None
    ik = TcpIK()
    lo, hi = ik.model.jnt_range[:, 0], ik.model.jnt_range[:, 1]
    assert np.all(timed.q >= lo - 1e-9) and np.all(timed.q <= hi + 1e-9)
    for q, T in zip(timed.q[::25], timed.T_world_tcp[::25], strict=True):
        assert np.linalg.norm(ik.forward(q)[:3, 3] - T[:3, 3]) < 1e-3
    assert np.abs(np.diff(timed.q, axis=0)).max() <= 0.15
    # no fallback: the first attempt's result, the part followed and where it stopped
    part, where = follow_with_fallbacks(Reach(), traj, panda.HOME_Q, 1.5, 0.15, [])
    assert where > 0 and part is not None and len(part) >= 1
