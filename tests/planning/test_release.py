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
from tests.planning.scenes import Obj, box_mesh, object_constraint, pen_and_holder, planning_scene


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


def test_where_ik_cannot_back_out_the_open_hand_leaves_sideways_between_its_finger_faces() -> None:
    T = pose(np.diag([1.0, -1.0, -1.0]), (0.5, 0.0, 0.2))  # pointing down: hand x world x, closing along world -y
    pen = Obj("pen", box_mesh((0.01, 0.01, 0.1)), pose(None, (0.5, 0.0, 0.1)))
    planner = Planner(planning_scene([pen]), SolveConfig(), {})
    q = planner.reach.pose(T, np.zeros(7) if planner.q_start is None else planner.q_start)
    assert q is not None
    back, up = planner._release_retreat(T, q, "pen")
    assert back[2, 3] > T[2, 3] and np.allclose(back[:2, 3], T[:2, 3])  # backing out the way it came: up here
    real = planner.reach.path

    def no_backing(poses, q_start, T_from=None, steps=4):  # the arm cannot rise from T (at its reach's edge)
        if T_from is not None and poses[0][2, 3] > T_from[2, 3] + 1e-6:
            return None
        return real(poses, q_start, T_from=T_from, steps=steps)

    planner.reach.path = no_backing
    back, up = planner._release_retreat(T, q, "pen")
    move = back[:3, 3] - T[:3, 3]
    assert abs(move[0]) > 0.01 and abs(move[1]) < 1e-9  # along the hand's x, never its closing direction
    assert up[2, 3] > back[2, 3]


def test_an_insert_goes_deeper_only_as_far_as_ik_follows() -> None:
    objs, stages = pen_and_holder()
    # the tip end aimed at the holder's opening, 8 cm above its floor: the pen is let go only lower down
    rim = object_constraint(1, "axis_alignment", "pen", [-0.07, 0.0, 0.006], [-1.0, 0.0, 0.0], "holder",
                            [0.0, 0.0, 0.08], [0.0, 0.0, 1.0], 0.0, 0.01, theta=180.0, theta_tol=15.0)
    tasks = [StageTask(0, stages[0].action, stages[0].active, stages[0].passive, stages[0].constraint),
             StageTask(1, "insert", "pen", "holder", rim)]
    deep = Planner(planning_scene(objs), SolveConfig(), {}).plan(tasks).steps[1].target
    shallow_cfg = SolveConfig().model_copy(deep=True)
    shallow_cfg.motion.insert_floor_gap = None
    shallow = Planner(planning_scene(objs), shallow_cfg, {}).plan(tasks).steps[1].target
    assert deep[2][3] < shallow[2][3] - 0.005  # the pen goes on down into the holder
    planner = Planner(planning_scene(objs), SolveConfig(), {})
    real = planner.reach.path
    floor = 0.5 * (deep[2][3] + shallow[2][3])

    def not_below(poses, q_start, T_from=None, steps=4):  # IK cannot follow below halfway down over the holder
        if any(p[2, 3] < floor and np.linalg.norm(p[:2, 3] - [0.55, 0.12]) < 0.05 for p in poses):
            return None
        return real(poses, q_start, T_from=T_from, steps=steps)

    planner.reach.path = not_below
    z = planner.plan(tasks).steps[1].target[2][3]
    assert floor <= z < shallow[2][3]
