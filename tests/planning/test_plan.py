"""The planner's trajectory end: a last retreat that IK cannot follow is cut short, nothing else is."""

from __future__ import annotations

import numpy as np

from omnimanip_cli.artifacts.trajectory import PHASES, Trajectory
from omnimanip_cli.planning.plan import cut_final_retreat


def trajectory(stages: list[int], phases: list[str]) -> Trajectory:
    n = len(stages)
    return Trajectory(times=np.arange(n) * 0.02, T_world_tcp=np.repeat(np.eye(4)[None], n, axis=0),
                      gripper=np.ones(n), stage=np.array(stages), phase=np.array([PHASES.index(p) for p in phases]))


def test_the_last_stages_retreat_is_cut_before_the_first_unreachable_waypoint() -> None:
    traj = trajectory([0, 0, 1, 1, 1, 1], ["grasp", "lift", "target", "release", "retreat", "retreat"])
    cut = cut_final_retreat(traj, 5)
    assert cut is not None and len(cut) == 5
    assert cut.phase[-1] == PHASES.index("retreat") and cut.validate() is cut


def test_an_unreachable_waypoint_before_or_between_the_retreats_is_not_cut() -> None:
    traj = trajectory([0, 0, 1, 1, 1, 1], ["grasp", "retreat", "target", "release", "retreat", "retreat"])
    assert cut_final_retreat(traj, 1) is None  # stage 0's retreat: stage 1 still has to start from there
    assert cut_final_retreat(traj, 2) is None  # the target itself
    held = trajectory([0, 0, 1, 1, 2, 2], ["grasp", "lift", "retreat", "retreat", "motion", "retreat"])
    assert cut_final_retreat(held, 3) is None  # a motion follows
    assert cut_final_retreat(held, 0) is None
