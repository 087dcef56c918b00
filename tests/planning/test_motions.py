"""Articulated motions through the whole planner (grasp, motion waypoints, QP, timing): the handle stays on
the line or the arc within 5 mm, and the motion covers the travel."""

from __future__ import annotations

import numpy as np
import pytest

from omnimanip_cli.artifacts.trajectory import PHASES
from omnimanip_cli.planning.config import SolveConfig
from omnimanip_cli.planning.motions import arc_waypoints, contact_path_error, line_waypoints
from omnimanip_cli.planning.plan import Planner, StageTask
from tests.planning.scenes import SCENES, planning_scene


def _plan(name: str):
    objs, stages = SCENES[name]()
    scene = planning_scene(objs)
    tasks = [StageTask(i, s.action, s.active, s.passive, s.constraint) for i, s in enumerate(stages)]
    return Planner(scene, SolveConfig(), {}).plan(tasks), stages


@pytest.mark.parametrize("scene", ["drawer", "jar", "lid_on_hinge"])
def test_the_handle_stays_on_the_motion(scene: str) -> None:
    """The contact is the TCP (between the pads on a handle; the closed fingers on a lid)."""
    plan, stages = _plan(scene)
    traj = plan.trajectory
    motion = stages[-1].constraint.motion
    idx = np.flatnonzero(traj.phase == PHASES.index("motion"))
    assert len(idx) > 10
    T_start = traj.T_world_tcp[idx[0] - 1]
    poses = list(traj.T_world_tcp[idx])
    assert contact_path_error(poses, np.zeros(3), motion, T_start) < 0.005
    end = poses[-1]
    if motion.type == "line":
        moved = float((end[:3, 3] - T_start[:3, 3]) @ np.asarray(motion.axis))
        assert moved == pytest.approx(motion.travel, abs=0.002)
    else:
        o, a = np.asarray(motion.origin), np.asarray(motion.axis)
        r0, r1 = T_start[:3, 3] - o, end[:3, 3] - o
        r0, r1 = r0 - (r0 @ a) * a, r1 - (r1 @ a) * a
        turned = np.degrees(np.arctan2(np.cross(r0, r1) @ a, r0 @ r1))
        if np.linalg.norm(r0) > 0.01:  # a turn about an axis through the TCP moves no point: check the hand
            assert turned == pytest.approx(motion.travel, abs=1.0)
        else:
            x0, x1 = T_start[:3, 0], end[:3, 0]
            assert np.degrees(np.arctan2(np.cross(x0, x1) @ a, x0 @ x1)) == pytest.approx(motion.travel, abs=1.0)
    # the joint path IK found follows every waypoint (q written to trajectory.npz)
    assert traj.q is not None and traj.q.shape == (len(traj), 7)


def test_waypoint_builders_follow_line_and_arc() -> None:
    T = np.eye(4)
    T[:3, 3] = [0.5, 0.1, 0.2]
    line = line_waypoints(T, np.array([1.0, 0.0, 0.0]), -0.1, 0.01)
    assert len(line) == 11 and np.allclose(line[-1][:3, 3], [0.4, 0.1, 0.2])
    arc = arc_waypoints(T, np.array([0.5, 0.0, 0.2]), np.array([0.0, 0.0, 1.0]), 90.0, 5.0, turn_hand=True)
    assert np.allclose(arc[-1][:3, 3], [0.4, 0.0, 0.2], atol=1e-9) and np.allclose(arc[-1][:3, 0], [0, 1, 0])
    push = arc_waypoints(T, np.array([0.5, 0.0, 0.2]), np.array([0.0, 0.0, 1.0]), 90.0, 5.0, turn_hand=False)
    assert np.allclose(push[-1][:3, :3], np.eye(3))


def test_a_pour_holds_the_mouth_back_against_the_way_it_faces_by_the_lead() -> None:
    """The tilted mouth's stream moves forward as it falls: the pour's last tilt pose puts the active point
    ``motion.pour_lead`` back from the constraint's target, against the horizontal way the tilted pot faces."""
    objs, stages = SCENES["teapot_and_cup"]()
    tasks = [StageTask(i, s.action, s.active, s.passive, s.constraint) for i, s in enumerate(stages)]
    tips = {}
    for lead in (0.0, 0.02):
        config = SolveConfig()
        config.motion.pour_lead = lead
        plan = Planner(planning_scene(objs), config, {}).plan(tasks)
        step = plan.steps[-1]
        assert step.action == "pour"
        T_obj = np.asarray(step.T_world_object_target)
        tips[lead] = (T_obj[:3, :3] @ np.asarray(step.held_point) + T_obj[:3, 3], T_obj[:3, 2])
        traj = plan.trajectory
        target = traj.T_world_tcp[traj.phase == PHASES.index("target")]
        assert np.allclose(target[-1], np.asarray(step.target), atol=1e-5)  # the step's target is where it tilts to
    (tip0, up0), (tip2, _) = tips[0.0], tips[0.02]
    faces = up0[:2] / np.linalg.norm(up0[:2])  # the tilted pot's axis, horizontally: the way its mouth faces
    moved = tip2 - tip0
    assert abs(moved[2]) < 0.004 and float(moved[:2] @ faces) == pytest.approx(-0.02, abs=0.004)
