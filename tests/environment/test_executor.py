"""The executor against a scripted fake environment: order, gripper ramps, checks, re-plans, re-targets."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from omnimanip_cli.environment.config import ExecuteConfig
from omnimanip_cli.environment.executor import Executor, object_box, retargeted
from omnimanip_cli.environment.protocol import Observation
from omnimanip_cli.geometry.transforms import apply, pose, rot_x
from tests.environment.fakes import FakeEnvironment, block_mesh, pad_mesh, pick_and_place_plan, spec


def config(**kw: object) -> ExecuteConfig:
    return ExecuteConfig(**{"settle_seconds": 0.0, **kw})


def command_index(env: FakeEnvironment, T: np.ndarray, after: int) -> int:
    for k in range(after, len(env.commands)):
        if np.allclose(env.commands[k][0], T, atol=1e-9):
            return k
    raise AssertionError(f"waypoint {np.round(T[:3, 3], 3).tolist()} never commanded after command {after}")


def test_waypoints_arrive_in_order_with_a_ramped_close() -> None:
    plan = pick_and_place_plan()
    env = FakeEnvironment()
    result = Executor(env, plan, config()).run()
    assert not result.aborted, result.message
    assert [s.outcome for s in result.stages] == ["success", "success"]
    k = 0
    for T in plan.trajectory.T_world_tcp:
        k = command_index(env, T, k)
    grips = [g for _, g in env.commands]
    closing = [g for g in grips if 0.0 < g < 1.0]
    assert len(closing) >= 5  # ramped, not a step
    assert grips[-1] == 1.0
    # the interpolation keeps every step within the speed limit
    positions = np.array([T[:3, 3] for T, _ in env.commands])
    assert np.max(np.linalg.norm(np.diff(positions, axis=0), axis=1)) <= 0.3 * 0.02 + 1e-6
    assert len(result.log.time) == len(env.commands)


def test_the_plans_joint_angles_reach_the_robot_as_ik_hints() -> None:
    plan = pick_and_place_plan()
    n = len(plan.trajectory)
    q = np.outer(np.arange(n), np.linspace(0.01, 0.07, 7))  # waypoint k: k times a fixed step
    plan = dataclasses.replace(plan, trajectory=dataclasses.replace(plan.trajectory, q=q).validate())
    env = FakeEnvironment()
    result = Executor(env, plan, config()).run()
    assert not result.aborted, result.message
    k = command_index(env, plan.trajectory.T_world_tcp[0], 0)
    assert env.hints[k] is None  # the bridge from where the arm is to the first waypoint: no plan's joints
    for i in range(1, n):
        T = plan.trajectory.T_world_tcp[i]
        if np.allclose(T, plan.trajectory.T_world_tcp[i - 1]):
            continue  # a gripper change in place: its first command is the waypoint before's
        k = command_index(env, T, k)
        assert env.hints[k] is not None and np.allclose(env.hints[k], q[i])
    # between two waypoints the hints are interpolated like the poses
    between = [h for h in env.hints if h is not None and not np.allclose(h / q[1], np.round(h / q[1]))]
    assert between and all(np.allclose(h / q[1], (h / q[1])[0]) for h in between)


def test_a_grasp_that_closes_on_nothing_triggers_a_replan() -> None:
    env = FakeEnvironment(holds=[False, True])
    calls: list[tuple[Observation, int]] = []

    def replan(obs: Observation, attempt: int):  # noqa: ANN202
        calls.append((obs, attempt))
        return pick_and_place_plan(object_xy=(0.52, 0.01))

    result = Executor(env, pick_and_place_plan(), config(), replan=replan).run()
    assert len(calls) == 1 and isinstance(calls[0][0], Observation) and calls[0][1] == 1
    assert result.replans == 1 and result.stages[0].replans == 1
    assert not result.aborted and [s.outcome for s in result.stages] == ["success", "success"]
    assert "closed on nothing" in result.stages[0].message
    # the second grasp went to the re-planned object position
    replanned = pick_and_place_plan(object_xy=(0.52, 0.01)).trajectory.T_world_tcp[2]
    command_index(env, replanned, 0)


def test_the_stage_fails_once_the_replans_are_spent() -> None:
    env = FakeEnvironment(holds=[False])
    calls = []

    def replan(obs: Observation, attempt: int):  # noqa: ANN202
        calls.append(attempt)
        return pick_and_place_plan()

    result = Executor(env, pick_and_place_plan(), config(max_replans=2), replan=replan).run()
    assert calls == [1, 2]
    assert result.aborted and result.stages[0].outcome == "failure" and result.stages[1].outcome == "skipped"
    assert "closed on nothing" in result.message and "after 2 re-plans" in result.message


def test_an_object_that_leaves_the_gripper_is_regrasped_from_the_grasp_stage() -> None:
    env = FakeEnvironment(holds=[True, True])
    env.drop_when = lambda T: T[1, 3] > 0.05  # on the way to the tray
    replans = []

    def replan(obs: Observation, attempt: int):  # noqa: ANN202
        replans.append(attempt)
        env.drop_when = None
        return pick_and_place_plan()

    result = Executor(env, pick_and_place_plan(), config(), replan=replan).run()
    assert replans == [1]
    assert "left the gripper" in result.stages[1].message
    assert [s.outcome for s in result.stages] == ["success", "success"] and not result.aborted
    # after the re-plan the robot went back to grasp (stage 0's grasp pose commanded twice)
    grasp_pose = pick_and_place_plan().trajectory.T_world_tcp[2]
    first = command_index(env, grasp_pose, 0)
    command_index(env, grasp_pose, first + 1)


def test_open_loop_records_a_failed_check_and_goes_on_without_replanning() -> None:
    env = FakeEnvironment(holds=[False])
    called = []
    result = Executor(env, pick_and_place_plan(), config(closed_loop=False),
                      replan=lambda obs, k: called.append(k)).run()  # type: ignore[arg-type,func-returns-value]
    assert called == [] and result.replans == 0 and not result.aborted
    assert result.stages[0].outcome == "failure"


def test_an_unreachable_command_ends_the_episode_with_the_protocols_error() -> None:
    env = FakeEnvironment(unreachable=lambda T: T[1, 3] > 0.1)  # the place target is out of reach
    result = Executor(env, pick_and_place_plan(), config()).run()
    assert result.aborted
    assert [s.outcome for s in result.stages] == ["success", "failure"]
    assert "refused a command" in result.message and "out of reach" in result.stages[1].message


@pytest.mark.parametrize("closed_loop", [True, False])
def test_a_moved_passive_object_retargets_the_stage_in_closed_loop_only(closed_loop: bool) -> None:
    """The tray is pushed 4 cm while the block is carried: closed loop places on the tray where it is now."""
    T_block, T_pad = pose(np.eye(3), [0.5, 0.0, 0.0]), pose(np.eye(3), [0.5, 0.2, 0.0])
    scene = {"block": (block_mesh(), T_block), "pad": (pad_mesh(), T_pad)}
    objects = {"block": spec("block", block_mesh(), T_block), "pad": spec("pad", pad_mesh(), T_pad)}
    env = FakeEnvironment(scene=scene)
    moved = pose(np.eye(3), [0.54, 0.2, 0.0])
    env.moves.append((2.4, "pad", moved))
    result = Executor(env, pick_and_place_plan(objects=objects), config(closed_loop=closed_loop,
                                                                           correction_speed=0.3)).run()
    assert not result.aborted, result.message
    planned_target = pick_and_place_plan().trajectory.T_world_tcp[7]
    last_closed = max(k for k, (_, g) in enumerate(env.commands) if g == 0.0)
    released = env.commands[last_closed + 1][0]  # where the hand was when it began to open
    offset = released[:3, 3] - planned_target[:3, 3]
    if closed_loop:
        assert result.resolves >= 1 and result.stages[1].resolves >= 1
        assert np.allclose(offset, [0.04, 0.0, 0.0], atol=0.005), offset
        assert result.tracking_hz is not None and result.tracking_hz > 0
    else:
        assert result.resolves == 0 and np.allclose(offset, 0.0, atol=1e-9)


def test_a_retarget_out_of_reach_is_scaled_back_towards_the_plan() -> None:
    """The tray is pushed 4 cm but the arm reaches only 3 cm past the planned place: half the correction."""
    T_block, T_pad = pose(np.eye(3), [0.5, 0.0, 0.0]), pose(np.eye(3), [0.5, 0.2, 0.0])
    scene = {"block": (block_mesh(), T_block), "pad": (pad_mesh(), T_pad)}
    objects = {"block": spec("block", block_mesh(), T_block), "pad": spec("pad", pad_mesh(), T_pad)}
    planned_target = pick_and_place_plan().trajectory.T_world_tcp[7]
    reach_x = float(planned_target[0, 3]) + 0.03
    env = FakeEnvironment(scene=scene, unreachable=lambda T: T[0, 3] > reach_x + 1e-9)
    env.moves.append((2.4, "pad", pose(np.eye(3), [0.54, 0.2, 0.0])))
    executor = Executor(env, pick_and_place_plan(objects=objects), config(correction_speed=0.3))
    result = executor.run()
    assert not result.aborted, result.message
    last_closed = max(k for k, (_, g) in enumerate(env.commands) if g == 0.0)
    offset = env.commands[last_closed + 1][0][:3, 3] - planned_target[:3, 3]
    assert np.allclose(offset, [0.02, 0.0, 0.0], atol=0.005), offset
    assert all(T[0, 3] <= reach_x + 1e-9 for T, _ in env.commands)
    assert any("out of reach" in text for text in executor.log.event)


def test_a_position_only_retarget_keeps_the_held_point_where_planned() -> None:
    planned = pose(None, (0.0, 0.0, 0.05))  # the object in the TCP frame, as planned
    turned = planned @ pose(rot_x(np.radians(20.0)), (0.0, 0.0, 0.0))  # it turned 20 degrees in the hand
    spout = np.array([0.0, 0.12, 0.08])
    ref = retargeted(turned, planned, rotation=False, point=spout)
    assert np.allclose(ref[:3, :3], planned[:3, :3])  # rotation is not re-targeted
    assert np.allclose(apply(ref, spout), apply(turned, spout))  # the spout is where the object really has it
    origin_only = retargeted(turned, planned, rotation=False)
    assert np.allclose(origin_only[:3, 3], turned[:3, 3])
    assert np.linalg.norm(apply(origin_only, spout) - apply(turned, spout)) > 0.02
    assert np.allclose(retargeted(turned, planned, rotation=True), turned)


def test_a_held_pose_that_fits_no_better_than_the_prediction_is_no_slip() -> None:
    import trimesh

    from omnimanip_cli.perception.tracking import TrackResult

    stem = trimesh.creation.cylinder(radius=0.004, height=0.2)
    objects = {"block": spec("block", block_mesh(), pose(np.eye(3), (0.5, 0.0, 0.0))),
               "stem": spec("stem", stem, pose(np.eye(3), (0.4, 0.1, 0.1)))}
    executor = Executor(FakeEnvironment(), pick_and_place_plan(objects=objects), config())
    assert executor._gated == {"stem"}  # ICP leaves its roll free; a box pins ICP down
    executor._held = "block"
    moved = pose(np.eye(3), (0.5, 0.02, 0.1))
    alike = TrackResult("block", moved, True, 200, fitness=0.82, rmse=0.002, prior_fitness=0.78)
    slipped = TrackResult("block", moved, True, 200, fitness=0.80, rmse=0.002, prior_fitness=0.30)
    resting = TrackResult("block", moved, True, 200, fitness=0.80, rmse=0.002)  # no prediction's fit: planar
    assert executor._explains_better(alike)  # the block's tracked pose is taken as it comes
    executor._gated = {"block"}  # as were it a stem
    assert not executor._explains_better(alike)
    assert executor._explains_better(slipped)
    assert executor._explains_better(resting)
    assert not Executor(FakeEnvironment(), pick_and_place_plan(objects=objects), config(in_hand_min_gain=None))._gated


def test_a_resting_fit_that_fits_worse_than_the_object_usually_does_does_not_retarget() -> None:
    # a holder fitted at 0.8 where it stands; then a fit 2 cm off at 0.55, the hand's points in its crop (it slid
    # under the hand: insert_pen 10360), and a pushed holder found 4 cm off at 0.75
    from omnimanip_cli.perception.tracking import TrackResult

    T_pad = pose(np.eye(3), (0.5, 0.2, 0.0))
    objects = {"block": spec("block", block_mesh(), pose(np.eye(3), (0.5, 0.0, 0.0))),
               "pad": spec("pad", pad_mesh(), T_pad)}
    executor = Executor(FakeEnvironment(), pick_and_place_plan(objects=objects), config())
    executor._reference["pad"] = T_pad.copy()

    def fit(dx: float, fitness: float) -> TrackResult:
        return TrackResult("pad", pose(np.eye(3), (0.5 + dx, 0.2, 0.0)), True, 300, fitness, 0.002, visible=1.0)

    assert executor._fits_well("pad", fit(0.0, 0.8))  # no typical fitness yet: the visibility decides
    for f in (0.82, 0.78, 0.8):
        assert executor._fits_well("pad", fit(0.001, f))
    assert not executor._fits_well("pad", fit(0.02, 0.55))
    assert executor._fits_well("pad", fit(0.04, 0.75))
    assert not executor._fits_well("pad", TrackResult("pad", T_pad, True, 300, 0.8, 0.002, visible=0.5))
    assert executor._resting_fits["pad"] == [0.8, 0.82, 0.78, 0.8]  # moved fits are no measure of the rest
    # a fit 3 cm off whose points the unmoved pose explains as well: a slide along the object, not a move
    slid = dataclasses.replace(fit(0.03, 0.78), reference_fitness=0.8)
    assert not executor._fits_well("pad", slid)
    assert executor._fits_well("pad", dataclasses.replace(slid, reference_fitness=0.05))


@pytest.mark.parametrize("axis, taken", [((0.0, 1.0, 0.0), True), ((1.0, 0.0, 0.0), False)])
def test_a_held_object_may_swing_about_the_closing_axis_but_not_turn_as_far_otherwise(
        axis: tuple[float, float, float], taken: bool) -> None:
    """A 40-degree swing about TCP y at the pads is what a pinched handle does under load; 40 degrees about x
    is beyond what pads let an object turn: a tracking error."""
    from omnimanip_cli.geometry.transforms import rotate_about_line

    objects = {"block": spec("block", block_mesh(), pose(np.eye(3), (0.5, 0.0, 0.0)))}
    executor = Executor(FakeEnvironment(), pick_and_place_plan(objects=objects), config())
    grasp = pose(np.eye(3), (0.0, 0.0, 0.06))  # T_tcp_object: the block's origin 6 cm beyond the pads
    executor._held = "block"
    executor._in_hand = executor._in_hand_reference = executor._in_hand_grasp = grasp.copy()
    T_tcp = pose(np.eye(3), (0.5, 0.0, 0.3))
    moved = rotate_about_line(grasp, np.zeros(3), np.array(axis), np.radians(40.0))
    executor._update_in_hand(T_tcp @ moved, T_tcp)
    assert executor._rejected == (0 if taken else 1)
    assert np.allclose(executor._in_hand, grasp) != taken


def test_an_untracked_objects_box_holds_its_mesh_at_its_pose_with_the_margin() -> None:
    mesh = block_mesh()
    T = pose(rot_x(0.0), (0.3, -0.2, 0.0))
    box = object_box(spec("can", mesh, T), 0.01)
    world = apply(T, np.asarray(mesh.vertices))
    local = (world - box.T_world_box[:3, 3]) @ box.T_world_box[:3, :3]
    assert np.all(np.abs(local) <= box.half_extents - 0.01 + 1e-9)
    assert np.allclose(box.half_extents, np.ptp(mesh.vertices, axis=0) / 2 + 0.01)
