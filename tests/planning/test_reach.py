"""follow: joint angles along a trajectory, and the part it could follow when a waypoint is unreachable."""

from __future__ import annotations

import numpy as np

from omnimanip_cli.artifacts.trajectory import PHASES, Trajectory
from omnimanip_cli.geometry.transforms import pose
from omnimanip_cli.planning.reach import follow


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
