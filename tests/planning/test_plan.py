"""The planner's trajectory end: only a last retreat that IK cannot follow may be cut short."""

from __future__ import annotations

import numpy as np

from omnimanip_cli.artifacts.trajectory import PHASES, Trajectory
from omnimanip_cli.planning.plan import only_final_retreat_from


def trajectory(stages: list[int], phases: list[str]) -> Trajectory:
    n = len(stages)
    return Trajectory(times=np.arange(n) * 0.02, T_world_tcp=np.repeat(np.eye(4)[None], n, axis=0),
                      gripper=np.ones(n), stage=np.array(stages), phase=np.array([PHASES.index(p) for p in phases]))


def test_the_last_stages_retreat_may_be_cut_before_the_first_unreachable_waypoint() -> None:
    traj = trajectory([0, 0, 1, 1, 1, 1], ["grasp", "lift", "target", "release", "retreat", "retreat"])
    assert only_final_retreat_from(traj, 5) and only_final_retreat_from(traj, 4)


def test_an_unreachable_waypoint_before_or_between_the_retreats_is_not_cut() -> None:
    traj = trajectory([0, 0, 1, 1, 1, 1], ["grasp", "retreat", "target", "release", "retreat", "retreat"])
    assert not only_final_retreat_from(traj, 1)  # stage 0's retreat: stage 1 still has to start from there
    assert not only_final_retreat_from(traj, 2)  # the target itself
    held = trajectory([0, 0, 1, 1, 2, 2], ["grasp", "lift", "retreat", "retreat", "motion", "retreat"])
    assert not only_final_retreat_from(held, 3)  # a motion follows
    assert not only_final_retreat_from(held, 0)
    assert not only_final_retreat_from(held, -1)  # followed to the end: nothing to cut
