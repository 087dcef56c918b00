"""Letting go after an insertion: the hand opens its full stroke where the open hand stays clear (a flower's
head wider than the grasp's opening dropped onto the pads), the grasp's own opening where it would hit."""

from __future__ import annotations

import numpy as np

from omnimanip_cli.artifacts.models import Grasp
from omnimanip_cli.artifacts.trajectory import PHASES
from omnimanip_cli.geometry.transforms import pose
from omnimanip_cli.planning.config import SolveConfig
from omnimanip_cli.planning.gripper import MAX_OPENING
from omnimanip_cli.planning.plan import Held, Planner, StageTask
from tests.planning.scenes import Obj, box_mesh, pen_and_holder, planning_scene


def test_the_hand_opens_its_full_stroke_to_release_an_inserted_pen() -> None:
    objs, stages = pen_and_holder()
    plan = Planner(planning_scene(objs), SolveConfig(), {}).plan(
        [StageTask(i, s.action, s.active, s.passive, s.constraint) for i, s in enumerate(stages)])
    traj = plan.trajectory
    release = np.flatnonzero(traj.phase == PHASES.index("release"))
    assert plan.steps[0].grasp is not None and plan.steps[0].grasp.width < 0.03
    assert float(traj.gripper[release[-1]]) == 1.0


def test_beside_an_obstacle_the_hand_opens_only_as_wide_as_it_came_in() -> None:
    T = pose(np.diag([1.0, -1.0, -1.0]), (0.5, 0.0, 0.2))  # pointing down, closing along world -y
    held = Held("pen", Grasp(object="pen", instance_id=1, T_world_tcp=T.tolist(), T_tcp_object=np.eye(4).tolist(),
                             width=0.01, approach=[0.0, 0.0, -1.0], score=1.0), np.eye(4), 0.034, False)
    pen = Obj("pen", box_mesh((0.01, 0.01, 0.1)), pose(None, (0.5, 0.0, 0.1)))
    # a wall 2.5 cm beside the TCP: the pads at 3.4 cm apart clear it, at the full 8 cm they do not
    wall = Obj("wall", box_mesh((0.1, 0.02, 0.3)), pose(None, (0.5, 0.035, 0.0)))
    assert Planner(planning_scene([pen]), SolveConfig(), {})._release_opening(T, held) == MAX_OPENING
    assert Planner(planning_scene([pen, wall]), SolveConfig(), {})._release_opening(T, held) == 0.034
