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


def test_a_grasp_whose_next_stage_fails_gives_way_to_the_next_reachable_one(monkeypatch) -> None:
    import pytest

    from omnimanip_cli.planning.config import SolveConfig
    from omnimanip_cli.planning.plan import PlanFailed, Planner, StageTask
    from tests.planning.scenes import pen_and_holder, planning_scene

    objs, stages = pen_and_holder()
    tasks = [StageTask(i, s.action, s.active, s.passive, s.constraint) for i, s in enumerate(stages)]
    first = Planner(planning_scene(objs), SolveConfig(), {}).plan(tasks).steps[0].grasp
    assert first is not None

    real = Planner._object_stage
    tried: list[list[list[float]]] = []

    def fails_with_the_first_grasp(self, stage, state):  # the insertion is unreachable from the first grasp
        tried.append(state.held.grasp.T_world_tcp)
        if state.held.grasp.T_world_tcp == first.T_world_tcp:
            raise PlanFailed(stage.index, "insert: unreachable target (test)")
        return real(self, stage, state)

    monkeypatch.setattr(Planner, "_object_stage", fails_with_the_first_grasp)
    plan = Planner(planning_scene(objs), SolveConfig(), {}).plan(tasks)
    assert plan.steps[0].grasp is not None and plan.steps[0].grasp.T_world_tcp != first.T_world_tcp
    # the first grasp and any others the insertion cannot be planned from are passed over, in rank order
    assert tried[0] == first.T_world_tcp and plan.steps[0].grasp.T_world_tcp == tried[-1]
    assert 2 <= len(tried) <= 1 + SolveConfig().grasp.next_stage_retries
    assert [s.stage_index for s in plan.steps] == [0, 1]
    no_retry = SolveConfig().model_copy(deep=True)
    no_retry.grasp.next_stage_retries = 0
    with pytest.raises(PlanFailed, match="unreachable target \\(test\\)"):
        Planner(planning_scene(objs), no_retry, {}).plan(tasks)
