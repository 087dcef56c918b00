"""The planner: stage by stage, a grasp or an end-effector target or an articulated motion, then the trajectory.

State carried from stage to stage: the TCP pose and the joint angles (IK warm start), the gripper command,
and what is held (object, grasp, T_tcp_object). What each action does follows the lead's PIPELINE-SPEC:
- grasp: approach -> pre-grasp (backed off along the approach) -> grasp -> ramped close -> lift (none
  before an articulated motion);
- lift: to the optimised target, hold; place/fit/insert: carry above the pre-target, descend, release,
  retreat; pour: carry upright above the target, tilt about the active point onto the target, hold, tilt
  back; hammer: above, strike past the target, hold (the task is judged with the head on the button);
- press/push without a grasp: close, optimise the contact pose with the closed hand, come in, follow the
  motion (press: and back), retreat; pull/rotate with the part in the hand: follow the motion turning the
  hand, release, retreat.
Failures raise PlanFailed(stage, reason) naming the loss or the test that could not be met.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace

import numpy as np
import torch

from omnimanip_cli.artifacts.models import Constraint, Grasp, PlanStep, Violation
from omnimanip_cli.artifacts.trajectory import PHASES, Trajectory
from omnimanip_cli.geometry.constraints import evaluate
from omnimanip_cli.geometry.transforms import apply, axis_angle, invert, pose, rotate_about_line, rotation_angle
from omnimanip_cli.planning.config import SolveConfig
from omnimanip_cli.planning.grasps import GraspCandidate, HeatPoint, NoGraspError, choose_grasp, rank_grasps
from omnimanip_cli.planning.gripper import MAX_OPENING, hand_points, opening_command
from omnimanip_cli.planning.losses import Obstacle, PoseProblem, TorchLoss
from omnimanip_cli.planning.motions import motion_waypoints
from omnimanip_cli.planning.optimize import PoseSolution, solutions_from
from omnimanip_cli.planning.reach import Reach, follow_with_fallbacks
from omnimanip_cli.planning.scene import PlanningScene
from omnimanip_cli.planning.targets import goal_point, solve_target
from omnimanip_cli.planning.trajectory import Segment, assemble, hold
from omnimanip_cli.robot import panda

GRASP_ACTIONS = ("grasp",)
OBJECT_ACTIONS = ("lift", "place", "fit", "insert", "pour", "hammer")
PRESSING = ("hammer", "press", "push")  # actions that push into their passive object
PRESS_SLACK = 0.015  # m a pressing action may go past its target into the perceived mesh
GRIPPER_ACTIONS = ("press", "push", "pull", "rotate")
UP = np.array([0.0, 0.0, 1.0])


def only_final_retreat_from(traj: Trajectory, bad: int) -> bool:
    """Whether waypoint ``bad`` and every one after it are the last stage's retreat (the task's motions are
    done before it)."""
    retreat = PHASES.index("retreat")
    last = int(traj.stage[-1])
    return 1 <= bad < len(traj) and bool(np.all(traj.phase[bad:] == retreat) and np.all(traj.stage[bad:] == last))


class PlanFailed(Exception):
    def __init__(self, stage_index: int, reason: str) -> None:
        self.stage_index = stage_index
        self.reason = reason
        super().__init__(f"stage {stage_index}: {reason}")


@dataclass
class StageTask:
    """One stage as solve sees it: the task plan's action and the constraint rrc accepted."""

    index: int
    action: str
    active: str | None
    passive: str | None
    constraint: Constraint | None
    T_world_active: np.ndarray | None = None
    failure: str = ""  # why rrc accepted nothing


@dataclass
class Held:
    object: str
    grasp: Grasp
    T_tcp_object: np.ndarray
    opening: float  # pad gap to open to on release, m
    articulated: bool  # a part on a joint: it moves along a motion, not rigidly with the object frame


@dataclass
class Plan:
    steps: list[PlanStep]
    trajectory: Trajectory
    seconds: float


@dataclass
class _State:
    T: np.ndarray
    q: np.ndarray
    gripper: float
    held: Held | None = None
    segments: list[Segment] = field(default_factory=list)


class Planner:
    def __init__(self, scene: PlanningScene, config: SolveConfig, heat_points: dict[str, list[HeatPoint]],
                 reach: Reach | None = None, q_start: np.ndarray | None = None, seed: int = 0,
                 on_problem: Callable[[StageTask, PoseProblem, np.ndarray | None], None] | None = None) -> None:
        self.on_problem = on_problem  # sees every end-effector pose problem (bench solve)
        self.scene = scene
        self.config = config
        self.heat_points = heat_points
        self.reach = reach or Reach()
        self.q_start = np.asarray(panda.HOME_Q if q_start is None else q_start, float)
        self.rng = np.random.default_rng(seed)
        self._closest_cache: dict[tuple[str, ...], object] = {}
        self._ranked: dict[int, list[GraspCandidate]] = {}  # per grasp stage: its ranked grasps, for retries

    # ------------------------------------------------------------------ entry point
    def plan(self, stages: list[StageTask]) -> Plan:
        threads = torch.get_num_threads()
        torch.set_num_threads(1)  # tiny tensors: threads cost more than they give
        try:
            return self._plan(stages)
        finally:
            torch.set_num_threads(threads)

    def _plan(self, stages: list[StageTask]) -> Plan:
        t0 = time.perf_counter()
        T0 = self.reach.ik.forward(self.q_start)
        state = _State(T0, self.q_start.copy(), 1.0)
        steps: list[PlanStep] = []
        ahead: set[int] = set()  # object stages already planned with the grasp before them
        for i, stage in enumerate(stages):
            if i in ahead:
                continue
            if stage.constraint is None:
                raise PlanFailed(stage.index, "rrc accepted no constraint for this stage "
                                 f"({stage.failure or 'failed'})")
            nxt = stages[i + 1] if i + 1 < len(stages) else None
            t_stage = time.perf_counter()
            if stage.action in GRASP_ACTIONS or stage.constraint.kind == "grasp":
                step, after = self._grasp_for_next(stage, nxt, state)
                if after is not None:
                    ahead.add(i + 1)
                    step.seconds = round(max(0.0, time.perf_counter() - t_stage - after.seconds), 4)
                    steps.extend([step, after])
                    continue
            elif stage.action in OBJECT_ACTIONS:
                step = self._object_stage(stage, state)
            elif stage.action in GRIPPER_ACTIONS:
                step = self._gripper_stage(stage, state)
            else:
                raise PlanFailed(stage.index, f"action {stage.action!r} is not one solve plans")
            step.seconds = round(time.perf_counter() - t_stage, 4)
            steps.append(step)
        traj = assemble(state.segments, self.config.trajectory, self.scene.table.z)
        p = self.config.trajectory
        timed, bad = follow_with_fallbacks(self.reach, traj, self.q_start, p.max_joint_speed, p.max_joint_jump,
                                           p.posture_fallbacks)
        where = np.round(traj.T_world_tcp[bad][:3, 3], 3).tolist() if bad >= 0 else None
        cut_note = ""
        if bad >= 0 and timed is not None and only_final_retreat_from(traj, bad):
            # the task's motions are all reachable; only the way out after the last release is not: the arm
            # stays where IK can still follow (an open hand that stays put leaves the task done)
            cut_note = f"retreat cut short at waypoint {bad} (TCP at {where}): IK cannot follow it further"
        elif bad >= 0:
            s = int(traj.stage[bad])
            raise PlanFailed(s, f"unreachable target: IK cannot follow the trajectory at waypoint {bad} "
                             f"({PHASES[int(traj.phase[bad])]}, TCP at {where})")
        assert timed is not None
        traj = timed
        for step in steps:
            idx = np.flatnonzero(traj.stage == step.stage_index)
            step.waypoints = [int(idx[0]), int(idx[-1])] if len(idx) else [0, 0]
        if cut_note:
            steps[-1].notes.append(cut_note)
        return Plan(steps, traj, time.perf_counter() - t0)

    # ------------------------------------------------------------------ helpers
    def _closest(self, *exclude: str | None):
        """A function giving the nearest obstacle surface point to query points (TCP keep-out)."""
        import open3d as o3d

        key = tuple(sorted(e for e in exclude if e))
        if key not in self._closest_cache:
            scene = o3d.t.geometry.RaycastingScene()
            for o in self.scene.others(*exclude):
                scene.add_triangles(o3d.core.Tensor(o.world_vertices.astype(np.float32)),
                                    o3d.core.Tensor(o.faces.astype(np.uint32)))

            def closest(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
                if not self.scene.others(*exclude):
                    return points.copy(), np.full(len(points), np.inf)
                res = scene.compute_closest_points(o3d.core.Tensor(points.astype(np.float32)))
                c = res["points"].numpy().astype(float)
                return c, np.linalg.norm(points - c, axis=1)

            self._closest_cache[key] = closest
        return self._closest_cache[key]

    def _carry_z(self, *exclude: str | None, below_tcp: float = panda.PAD_HALF_SIZE[2]) -> float:
        """A TCP height at which whatever hangs ``below_tcp`` under the TCP clears every obstacle."""
        return self.scene.tallest(*exclude) + self.config.motion.carry_clearance + below_tcp

    def _free(self, state: _State, poses: list[np.ndarray], phase: str, stage: int, speed: float,
              exclude: tuple[str | None, ...], gripper: float | None = None) -> None:
        """A free-space move through ``poses`` (orientation spread along the way), smoothed and kept out."""
        g = state.gripper if gripper is None else gripper
        path = _spread_orientation([state.T, *poses])
        state.segments.append(Segment(path, phase, stage, (state.gripper, g), speed, self.config.motion.turn_speed,
                                      tolerance=self.config.trajectory.free_tolerance,
                                      keepout=self._closest(*exclude)))
        state.T, state.gripper = path[-1], g

    def _straight(self, state: _State, poses: list[np.ndarray], phase: str, stage: int, speed: float,
                  gripper: float | None = None) -> None:
        g = state.gripper if gripper is None else gripper
        state.segments.append(Segment([state.T, *poses], phase, stage, (state.gripper, g), speed,
                                      self.config.motion.turn_speed))
        state.T, state.gripper = poses[-1], g

    def _hold(self, state: _State, phase: str, stage: int, seconds: float, gripper: float | None = None) -> None:
        g = state.gripper if gripper is None else gripper
        if seconds > 0 or g != state.gripper:
            state.segments.append(hold(state.T, phase, stage, max(seconds, self.config.trajectory.dt),
                                       (state.gripper, g)))
        state.gripper = g

    def _settle_q(self, state: _State) -> None:
        """The joint angles at the stage's last pose (the next stage's IK warm start)."""
        q = self.reach.pose(state.T, state.q)
        state.q = q if q is not None else state.q

    # ------------------------------------------------------------------ grasp
    def _grasp_for_next(self, stage: StageTask, nxt: StageTask | None, state: _State
                        ) -> tuple[PlanStep, PlanStep | None]:
        """The grasp stage and, when an object stage follows, that stage too: the grasps are tried in rank
        order (``grasp.next_stage_retries`` more after the first) until one lets the next stage be planned
        (a stem grasped square may leave no reachable insertion; the next grasp may). The first failure is
        the one raised when none does."""
        follows = nxt is not None and nxt.constraint is not None and nxt.action in OBJECT_ACTIONS
        if not follows:
            return self._grasp(stage, nxt, state), None
        assert nxt is not None
        first: PlanFailed | None = None
        failed: list[np.ndarray] = []
        for _ in range(self.config.grasp.next_stage_retries + 1):
            trial = replace(state, T=state.T.copy(), q=state.q.copy(), segments=list(state.segments))
            try:
                step = self._grasp(stage, nxt, trial, failed)
            except PlanFailed:
                if first is None:
                    raise
                break  # no further reachable grasp
            t_next = time.perf_counter()
            try:
                after = self._object_stage(nxt, trial)
            except PlanFailed as e:
                first = first or e
                assert step.grasp is not None
                failed.append(np.asarray(step.grasp.T_world_tcp, float))
                continue
            after.seconds = round(time.perf_counter() - t_next, 4)
            state.T, state.q, state.gripper, state.held, state.segments = (trial.T, trial.q, trial.gripper,
                                                                           trial.held, trial.segments)
            return step, after
        assert first is not None
        raise first

    def _grasp(self, stage: StageTask, nxt: StageTask | None, state: _State,
               exclude: Sequence[np.ndarray] = ()) -> PlanStep:
        c = stage.constraint
        assert c is not None
        name = c.passive.object or stage.passive
        if name not in self.scene.objects:
            raise PlanFailed(stage.index, f"grasp: object {name!r} is not in the perceived scene "
                             f"(poses.json has {sorted(self.scene.objects)})")
        if state.held is not None:
            raise PlanFailed(stage.index, f"grasp: the gripper still holds {state.held.object}")
        obj = self.scene.objects[name]
        p = self.config.grasp
        motion_next = nxt is not None and nxt.constraint is not None and nxt.constraint.motion is not None \
            and nxt.action in GRIPPER_ACTIONS
        if stage.index not in self._ranked:
            try:
                turn_axis = None
                if motion_next:
                    assert nxt is not None and nxt.constraint is not None and nxt.constraint.motion is not None
                    if nxt.constraint.motion.type == "turn":
                        turn_axis = np.asarray(nxt.constraint.motion.axis, float)
                self._ranked[stage.index] = rank_grasps(self.scene, obj, c, self.heat_points.get(name, []), p,
                                                        self.config.optimize, self.rng, keep=p.max_ik_checks,
                                                        turn_axis=turn_axis)
            except NoGraspError as e:
                raise PlanFailed(stage.index, f"grasp: {e}") from e
        ranked = self._ranked[stage.index]

        def reachable(cand: GraspCandidate) -> bool:
            poses = [cand.pre_grasp(p.pre_grasp), cand.T_world_tcp]
            if motion_next:
                assert nxt is not None and nxt.constraint is not None and nxt.constraint.motion is not None
                poses += motion_waypoints(nxt.constraint.motion, cand.T_world_tcp, True, 0.03, 15.0)[1:]
            q = self.reach.path(poses[:1], state.q) if poses else None
            if q is None:
                return False
            return self.reach.path(poses[1:], q, T_from=poses[0]) is not None

        try:
            cand = choose_grasp(ranked, reachable, p.max_ik_checks, exclude)
        except NoGraspError as e:
            raise PlanFailed(stage.index, f"grasp: unreachable target: {e}") from e
        T_obj = obj.T_world_canon
        T_tcp_obj = cand.T_tcp_object(T_obj)
        grasp = Grasp(object=name, instance_id=obj.instance_id, T_world_tcp=_r(cand.T_world_tcp),
                      T_tcp_object=_r(T_tcp_obj), width=round(cand.width, 5),
                      approach=(cand.approach / np.linalg.norm(cand.approach)).tolist(), score=round(cand.score, 4),
                      point=c.passive.point)
        m = self.config.motion
        pre = cand.pre_grasp(p.pre_grasp)
        hover = pre.copy()
        hover[2, 3] = max(pre[2, 3] + 0.05, min(self._carry_z(), pre[2, 3] + 0.15))
        open_cmd = opening_command(cand.opening)
        self._free(state, [hover, pre], "approach", stage.index, m.transit_speed, exclude=(), gripper=open_cmd)
        self._straight(state, [cand.T_world_tcp], "grasp", stage.index, m.approach_speed)
        self._hold(state, "close", stage.index, m.close_seconds, gripper=0.0)
        self._hold(state, "close", stage.index, m.close_hold)
        if not motion_next and p.lift > 0:
            up = cand.T_world_tcp.copy()
            up[:3, 3] += p.lift * UP
            self._straight(state, [up], "lift", stage.index, m.lift_speed)
        state.held = Held(name, grasp, T_tcp_obj, cand.opening, articulated=motion_next)
        self._settle_q(state)
        err = evaluate(c, cand.T_world_tcp, T_obj)
        return PlanStep(stage_index=stage.index, action=stage.action, constraint_id=c.id, grasp=grasp,
                        T_tcp_object=_r(T_tcp_obj), held_object=name, target=_r(cand.T_world_tcp),
                        T_world_object_target=_r(T_obj), gripper="close", waypoints=[0, 0],
                        losses={f"grasp_{k}": round(v, 4) for k, v in {"score": cand.score, **cand.terms}.items()},
                        violation=_violation(err.distance_m, err.angle_deg), optimizer="antipodal")

    # ------------------------------------------------------------------ object stages
    def _problem(self, stage: StageTask, state: _State, T_tcp_active: np.ndarray, held_points: np.ndarray,
                 hand_opening: float, held_name: str | None) -> PoseProblem:
        c = stage.constraint
        assert c is not None
        passive = c.passive.object
        if passive not in self.scene.objects:
            raise PlanFailed(stage.index, f"{stage.action}: passive object {passive!r} is not in the perceived scene")
        cfg = self.config
        passive_margin = cfg.passive_margin
        if stage.action in PRESSING and c.distance is not None:
            # a strike or a press goes into its target by design, and a perceived mesh is a few mm off
            passive_margin = -(abs(c.distance.target) + PRESS_SLACK)
        hand_margin_passive = passive_margin if held_name is None else cfg.collision_margin
        hand = hand_points(hand_opening, cfg.optimize.gripper_points)
        obstacles = [Obstacle(o, passive_margin if o.name == passive else cfg.collision_margin,
                              hand_margin_passive if o.name == passive else cfg.collision_margin)
                     for o in self.scene.others(held_name)]
        problem = PoseProblem(c, self.scene.objects[passive].T_world_canon, T_tcp_active, held_points, hand,
                              obstacles, self.scene.table, cfg.collision_margin, state.T, cfg.optimize,
                              cfg.optimize.collision_tolerance)
        # what the held object and the hand can touch lies within their reach of the goal point
        p_act = apply(T_tcp_active, np.asarray(c.active.p, float))
        pts = np.concatenate([apply(T_tcp_active, held_points), hand]) if len(held_points) else hand
        reach = float(np.linalg.norm(pts - p_act, axis=1).max()) + cfg.collision_margin + cfg.optimize.obstacle_reach
        goal = goal_point(problem)
        problem.obstacles = [ob for ob in obstacles if ob.body.name == passive or _sphere_gap(ob.body, goal) < reach]
        return problem

    def _choose_target(self, stage: StageTask, problem: PoseProblem, warm: np.ndarray | None,
                       path_of: Callable[[np.ndarray], list[np.ndarray]], state: _State
                       ) -> tuple[PoseSolution, np.ndarray]:
        """The best solution that meets the constraint and whose path (``path_of``: the poses the stage goes
        through from the current TCP pose to the target and on) IK follows without a joint jump, and the joint
        angles at the path's end (the IK branch the arm will be on there)."""
        if self.on_problem is not None:
            self.on_problem(stage, problem, warm)
        tried: list[np.ndarray] = []
        best: PoseSolution | None = None
        for start in ([warm, None] if warm is not None else [None]):  # rrc's outcome first, then a cold solve
            sols = solve_target(problem, self.config, start)
            met = [s for s in sols if s.met]
            best = best or (met[0] if met else None)
            if not met:
                if start is None and best is None:
                    raise PlanFailed(stage.index, f"{stage.action}: {_unmet(problem, sols[0])}")
                continue
            for s in [*met, *self._turned_about_passive(problem, met[0])]:
                if any(np.abs(s.T_world_tcp - t).max() < 1e-3 for t in tried):
                    continue  # starts that converged to the same pose
                tried.append(s.T_world_tcp)
                q_end = self.reach.path(path_of(s.T_world_tcp), state.q, T_from=state.T, steps=6)
                if q_end is not None:
                    return s, q_end
        assert best is not None
        raise PlanFailed(stage.index, f"{stage.action}: unreachable target: IK follows the path to none of the "
                         f"{len(tried)} distinct poses that meet the constraint (best at "
                         f"{np.round(best.T_world_tcp[:3, 3], 3).tolist()})")

    def _turned_about_passive(self, problem: PoseProblem, sol: PoseSolution, count: int = 12) -> list[PoseSolution]:
        """``sol`` turned about the passive direction's line through the goal point: the distance and angle
        terms do not change, so these meet the constraint too where they stay clear (the oracles' search over
        approach azimuths). The ones that still meet it, best first."""
        c = problem.constraint
        Tp = np.asarray(problem.T_world_passive, float)
        v = Tp[:3, :3] @ np.asarray(c.passive.v, float)
        goal = goal_point(problem)
        poses = [rotate_about_line(sol.T_world_tcp, goal, v, 2 * np.pi * k / count) for k in range(1, count)]
        loss = TorchLoss(problem)
        T = torch.as_tensor(np.stack(poses))
        sols = solutions_from(loss, T[:, :3, 3], T[:, :3, :3], sol.iterations, sol.seconds, sol.optimizer)
        return [s for s in sols if s.met]

    def _object_stage(self, stage: StageTask, state: _State) -> PlanStep:
        c = stage.constraint
        assert c is not None
        held = state.held
        if held is None or (c.active.object is not None and held.object != c.active.object):
            what = held.object if held else "nothing"
            raise PlanFailed(stage.index, f"{stage.action}: needs {c.active.object} in the gripper, holds {what}")
        obj = self.scene.objects[held.object]
        cfg = self.config
        problem = self._problem(stage, state, held.T_tcp_object, obj.surface_points(cfg.optimize.object_points),
                                held.grasp.width, held.object)
        warm = None
        if cfg.warm_start and stage.T_world_active is not None:
            warm = np.asarray(stage.T_world_active, float) @ invert(held.T_tcp_object)
        v_up = _passive_up(problem)
        m = cfg.motion
        below = float(state.T[2, 3] - apply(state.T @ held.T_tcp_object, obj.surface_points(64))[:, 2].min())
        carry = self._carry_z(held.object, below_tcp=below)

        def pre_of(T: np.ndarray) -> np.ndarray:
            pre = T.copy()
            pre[:3, 3] += m.pre_target * v_up
            return pre

        def path_of(T: np.ndarray) -> list[np.ndarray]:
            if stage.action == "lift":
                return [T]
            if stage.action == "pour":
                T_start, tilt = self._pour_path(state, problem, T, held)
                return [*self._transport_poses(state.T, T_start, carry), *tilt[::4], tilt[-1]]
            return [*self._transport_poses(state.T, pre_of(T), carry), T]

        sol, q_end = self._choose_target(stage, problem, warm, path_of, state)
        T = sol.T_world_tcp
        gripper = "keep"
        if stage.action == "lift":
            self._free(state, [T], "transport", stage.index, m.lift_speed, exclude=(held.object,))
            self._hold(state, "hold", stage.index, m.hold)
        elif stage.action in ("place", "fit", "insert"):
            self._free(state, self._transport_poses(state.T, pre_of(T), carry), "transport", stage.index,
                       m.lift_speed, exclude=(held.object,))
            self._straight(state, [T], "target", stage.index, m.contact_speed)
            # path_of(T) ends at T: q_end is the arm's IK branch at the target
            deep = (self._insert_deeper(T, held, c.passive.object, v_up, q_end) if stage.action == "insert"
                    else None)
            if deep is not None:
                self._straight(state, [deep], "target", stage.index, m.contact_speed)
                T = deep
            self._hold(state, "hold", stage.index, 0.2)
            self._hold(state, "release", stage.index, m.open_seconds,
                       gripper=opening_command(self._release_opening(T, held)))
            self._straight(state, self._release_retreat(T, q_end, held.object), "retreat", stage.index,
                           m.approach_speed)
            state.held, gripper = None, "open"
        elif stage.action == "pour":
            T_start, tilt = self._pour_path(state, problem, T, held)
            T = tilt[-1]  # the solved target moved back by motion.pour_lead
            self._free(state, self._transport_poses(state.T, T_start, carry), "transport", stage.index,
                       m.lift_speed, exclude=(held.object,))
            self._straight(state, tilt, "target", stage.index, m.contact_speed)
            self._hold(state, "hold", stage.index, m.pour_hold)
            self._straight(state, [*tilt[-2::-1], T_start], "retreat", stage.index, m.contact_speed)
        elif stage.action == "hammer":
            strike = T.copy()
            strike[:3, 3] -= m.strike_depth * v_up
            self._free(state, self._transport_poses(state.T, pre_of(T), carry), "transport", stage.index,
                       m.lift_speed, exclude=(held.object,))
            self._straight(state, [T, strike], "target", stage.index, m.press_speed)
            self._hold(state, "hold", stage.index, m.hammer_hold)
        self._settle_q(state)
        return PlanStep(stage_index=stage.index, action=stage.action, constraint_id=c.id, grasp=held.grasp,
                        T_tcp_object=_r(held.T_tcp_object), held_object=held.object,
                        held_point=[round(float(x), 6) for x in c.active.p], target=_r(T),
                        T_world_object_target=_r(T @ held.T_tcp_object), gripper=gripper, waypoints=[0, 0],
                        losses=_rounded(sol.losses), violation=_violation(sol.distance_m, sol.angle_deg),
                        optimizer=sol.optimizer, iterations=sol.iterations)

    def _insert_deeper(self, T: np.ndarray, held: Held, container: str | None, v_up: np.ndarray,
                       q_near: np.ndarray, step: float = 0.005) -> np.ndarray | None:
        """The TCP pose lower along ``v_up`` than the insert's target ``T`` that brings the held object's lowest
        point ``motion.insert_floor_gap`` above the container's lowest perceived point, raised in ``step``s until
        the hand stays ``motion.insert_hand_clearance`` clear of the scene and IK follows the way down from
        ``T`` (warm-started from ``q_near``; insert_flower 10121: the full depth was out of the arm's reach and
        the whole plan failed); None when no deeper pose is needed, clear and reachable. The container's inside
        is perceived poorly (a narrow vase shows few points of its floor), so its bottom is its lowest point: the
        gap allows for the floor's thickness."""
        m = self.config.motion
        if m.insert_floor_gap is None or container is None or container not in self.scene.objects:
            return None
        obj = self.scene.objects[held.object]
        lowest = float((apply(T @ held.T_tcp_object, obj.surface_points(256)) @ v_up).min())
        bottom = float((self.scene.objects[container].world_vertices @ v_up).min())
        depth = lowest - bottom - m.insert_floor_gap
        hand = hand_points(held.opening, self.config.optimize.gripper_points)
        q_target = self.reach.pose(T, q_near)
        if q_target is None:
            return None
        for d in np.arange(depth, step, -step):
            deep = T.copy()
            deep[:3, 3] -= d * v_up
            if (float(self.scene.distance(apply(deep, hand), held.object).min()) >= m.insert_hand_clearance
                    and self.reach.path([deep], q_target, T_from=T, steps=10) is not None):
                return deep
        return None

    def _release_retreat(self, T: np.ndarray, q_near: np.ndarray, released: str) -> list[np.ndarray]:
        """The way out of an open hand at ``T``: back along the approach axis and up, or, where IK cannot follow
        that (insert_flower 10121: the arm at the edge of its reach stayed with its fingers round the stem, which
        leant on them), out sideways between the finger faces (the hand's x, never its closing y) with or
        without backing, then up; the first whose poses IK follows and whose open hand stays clear of the other
        objects. The plain way when none is (only a final retreat may then be cut short)."""
        m = self.config.motion

        def way_out(way: np.ndarray) -> list[np.ndarray]:
            back = T.copy()
            back[:3, 3] += m.retreat * way
            up = back.copy()
            up[:3, 3] += m.retreat * UP
            return [back, up]

        x, z = T[:3, 0], T[:3, 2]
        plain = way_out(-z)
        q_target = self.reach.pose(T, q_near)
        if q_target is None:
            return plain
        if self.reach.path(plain, q_target, T_from=T) is not None:
            return plain  # the usual way out needs no clearance check: it backs out the way it came
        hand = hand_points(MAX_OPENING, self.config.optimize.gripper_points)
        for way in [(-z + x) / np.sqrt(2.0), (-z - x) / np.sqrt(2.0), x, -x]:
            poses = way_out(way)
            if (float(self.scene.distance(apply(poses[0], hand), released).min()) > 0.0
                    and self.reach.path(poses, q_target, T_from=T) is not None):
                return poses
        return plain

    def _release_opening(self, T: np.ndarray, held: Held) -> float:
        """The widest the hand may open at ``T`` to let go: the full stroke where the open hand stays clear of
        the table and the other objects (a flower's head wider than the opening the stem was grasped with
        dropped onto the pads and stayed in the hand), else the grasp's own opening."""
        pts = apply(T, hand_points(MAX_OPENING, self.config.optimize.gripper_points))
        clear = min(float(self.scene.distance(pts, held.object).min()), float(self.scene.table.height_of(pts).min()))
        return MAX_OPENING if clear >= self.config.grasp.min_clearance else held.opening

    @staticmethod
    def _transport_poses(T_from: np.ndarray, pre: np.ndarray, carry: float) -> list[np.ndarray]:
        """Up to the carry height, across, down to ``pre``, the orientation turning along the way."""
        up = T_from.copy()
        up[2, 3] = max(up[2, 3], carry)
        over = pre.copy()
        over[2, 3] = max(pre[2, 3], carry)
        poses = [p for p in (up, over) if np.linalg.norm(p[:3, 3] - T_from[:3, 3]) > 1e-3] + [pre]
        return _spread_orientation([T_from, *poses])[1:]

    def _pour_path(self, state: _State, problem: PoseProblem, T: np.ndarray, held: Held,
                   ) -> tuple[np.ndarray, list[np.ndarray]]:
        """The upright start and the tilt onto the target ``T``: a pure tilt in the vertical plane holding the
        held object's axis (the constraint's active direction), about the active point, which comes down to
        the goal early in the tilt; the goal is the target's active point moved ``motion.pour_lead`` back
        against the direction the tilted mouth faces. The start is raised until the held object clears
        everything all along the tilt (the first of a few clearances that does)."""
        m = self.config.motion
        c = problem.constraint
        tip_tcp = apply(held.T_tcp_object, np.asarray(c.active.p, float))  # the active point in the TCP frame
        v_up = _passive_up(problem)
        v_tilted = T[:3, :3] @ (held.T_tcp_object[:3, :3] @ np.asarray(c.active.v, float))
        angle = float(np.arccos(np.clip(v_up @ v_tilted, -1.0, 1.0)))
        axis = np.cross(v_up, v_tilted)
        axis = axis / np.linalg.norm(axis) if np.linalg.norm(axis) > 1e-9 else _rotation_axis(state.T[:3, :3],
                                                                                             T[:3, :3])
        R_up = axis_angle(axis, -angle) @ T[:3, :3]  # the hand with the object upright, heading as at the target
        forward = v_tilted - (v_tilted @ v_up) * v_up  # where the tilted mouth faces, horizontally
        reach = float(np.linalg.norm(forward))
        lead = m.pour_lead * forward / reach if reach > 1e-6 else 0.0
        tip_goal = T[:3, :3] @ tip_tcp + T[:3, 3] - lead
        obj = self.scene.objects[held.object]
        pts = apply(held.T_tcp_object, obj.surface_points(64))
        passive_top = self.scene.objects[c.passive.object].top_height()
        n = max(2, int(np.ceil(np.degrees(angle) / m.pour_tilt_step_deg)))
        loss = TorchLoss(problem)
        best: tuple[float, np.ndarray, list[np.ndarray]] | None = None
        for clearance in (0.015, 0.04, 0.07):
            low = float((pts @ R_up.T)[:, 2].min() - (R_up @ tip_tcp)[2])  # lowest point below the tip, upright
            start_tip = tip_goal + max(0.0, passive_top + clearance - (tip_goal[2] + low)) * UP
            path = []
            for k in range(0, n + 1):
                s = k / n
                R = axis_angle(axis, s * angle) @ R_up
                descent = float(np.clip((s - 0.1) / 0.4, 0.0, 1.0))  # the tip comes down early in the tilt
                tip = start_tip + descent * (tip_goal - start_tip)
                path.append(pose(R, tip - R @ tip_tcp))
            P = torch.as_tensor(np.stack(path))
            depth = float(loss(P[:, :3, 3], P[:, :3, :3]).depth.max())
            if best is None or depth < best[0]:
                best = (depth, path[0], path[1:])
            if depth <= problem.collision_tolerance:
                break
        assert best is not None
        return best[1], best[2]

    # ------------------------------------------------------------------ gripper stages (articulated)
    def _gripper_stage(self, stage: StageTask, state: _State) -> PlanStep:
        c = stage.constraint
        assert c is not None
        if c.motion is None:
            raise PlanFailed(stage.index, f"{stage.action}: the constraint has no motion term (kind {c.kind})")
        m = self.config.motion
        held = state.held
        if held is not None and held.articulated:
            start = state.T.copy()
            path = motion_waypoints(c.motion, start, True, m.line_step, m.arc_step_deg)
            if self.reach.path(path[1:], state.q, T_from=start) is None:
                raise PlanFailed(stage.index, f"{stage.action}: unreachable target: IK cannot follow the "
                                 f"{c.motion.type} motion of {c.motion.travel:.3g} from the grasp")
            self._straight(state, path[1:], "motion", stage.index, m.contact_speed)
            self._hold(state, "release", stage.index, m.open_seconds, gripper=opening_command(held.opening))
            back = state.T.copy()
            back[:3, 3] -= m.retreat * back[:3, 2]
            up = back.copy()
            up[:3, 3] += m.retreat * UP
            self._straight(state, [back, up], "retreat", stage.index, m.approach_speed)
            err = evaluate(c, start, self.scene.objects[c.passive.object].T_world_canon) if \
                c.passive.object in self.scene.objects else None
            state.held = None
            self._settle_q(state)
            return PlanStep(stage_index=stage.index, action=stage.action, constraint_id=c.id, grasp=held.grasp,
                            T_tcp_object=None, held_object=held.object, target=_r(path[-1]), gripper="open",
                            waypoints=[0, 0], optimizer="motion",
                            violation=_violation(err.distance_m, err.angle_deg) if err else Violation())
        if held is not None:
            raise PlanFailed(stage.index, f"{stage.action}: the gripper holds {held.object}, which is not a part "
                             "the motion moves")
        problem = self._problem(stage, state, np.eye(4), np.zeros((0, 3)), 0.0, None)
        motion = c.motion

        def path_of(T: np.ndarray) -> list[np.ndarray]:
            return [_pre_contact(T, motion, m.pre_contact), T, *motion_waypoints(motion, T, False, 0.03, 15.0)[1:]]

        sol, _ = self._choose_target(stage, problem, None, path_of, state)
        T = sol.T_world_tcp
        path = motion_waypoints(motion, T, False, m.line_step, m.arc_step_deg)
        pre = _pre_contact(T, motion, m.pre_contact)
        hover = pre.copy()
        hover[2, 3] = max(pre[2, 3], min(pre[2, 3] + 0.10, self._carry_z()))
        self._hold(state, "close", stage.index, m.close_seconds, gripper=0.0)
        self._free(state, [hover, pre], "approach", stage.index, m.transit_speed, exclude=())
        self._straight(state, [T], "pre_target", stage.index, m.approach_speed)
        speed = m.press_speed if stage.action == "press" else m.contact_speed
        self._straight(state, path[1:], "motion", stage.index, speed)
        if stage.action == "press":
            self._hold(state, "hold", stage.index, m.hold)
            self._straight(state, [T, pre], "retreat", stage.index, m.approach_speed)
        else:
            end = path[-1]
            back = _pre_contact(end, motion, m.pre_contact, at_end=True)
            self._straight(state, [back], "retreat", stage.index, m.approach_speed)
        up = state.T.copy()
        up[:3, 3] += m.retreat * UP
        self._straight(state, [up], "retreat", stage.index, m.approach_speed)
        self._settle_q(state)
        return PlanStep(stage_index=stage.index, action=stage.action, constraint_id=c.id, target=_r(path[-1]),
                        gripper="close", waypoints=[0, 0], losses=_rounded(sol.losses),
                        violation=_violation(sol.distance_m, sol.angle_deg), optimizer=sol.optimizer,
                        iterations=sol.iterations)


# ---------------------------------------------------------------------- small helpers
def _r(T: np.ndarray) -> list[list[float]]:
    return np.round(np.asarray(T, float), 7).tolist()


def _rounded(d: dict[str, float]) -> dict[str, float]:
    return {k: float(f"{v:.6g}") for k, v in d.items()}


def _violation(d: float | None, a: float | None) -> Violation:
    return Violation(distance_cm=None if d is None else round(100 * d, 3), angle_deg=None if a is None else round(a, 3))


def _unmet(problem: PoseProblem, s: PoseSolution) -> str:
    """Which loss stayed above its tolerance in the best solution."""
    c = problem.constraint
    parts = []
    if c.distance is not None and s.distance_m is not None and s.distance_m > c.distance.tolerance:
        parts.append(f"L_C distance error {100 * s.distance_m:.1f} cm stayed above its tolerance "
                     f"{100 * c.distance.tolerance:.1f} cm")
    if c.angle is not None and s.angle_deg is not None and s.angle_deg > c.angle.tolerance_deg:
        parts.append(f"L_C angle error {s.angle_deg:.1f} deg stayed above its tolerance "
                     f"{c.angle.tolerance_deg:.1f} deg")
    if s.depth > problem.collision_tolerance:
        parts.append(f"L_collision: a point stays {100 * s.depth:.1f} cm inside its clearance (tolerance "
                     f"{100 * problem.collision_tolerance:.1f} cm)")
    why = "; ".join(parts) or "no pose met the constraint"
    return f"no pose satisfies the constraint within tolerance ({s.optimizer}, {s.iterations} iterations): {why}"


def _sphere_gap(body, point: np.ndarray) -> float:
    """Distance from ``point`` to the body's bounding sphere (0 inside)."""
    v = body.world_vertices
    c = (v.min(axis=0) + v.max(axis=0)) / 2
    return max(0.0, float(np.linalg.norm(point - c) - np.linalg.norm(v - c, axis=1).max()))


def _passive_up(problem: PoseProblem) -> np.ndarray:
    """The direction a pre-target backs off along: the passive direction when it points up-ish, else up."""
    Tp = np.asarray(problem.T_world_passive, float)
    v = Tp[:3, :3] @ np.asarray(problem.constraint.passive.v, float)
    v = v / np.linalg.norm(v)
    return v if v[2] > 0.5 else UP


def _spread_orientation(poses: list[np.ndarray]) -> list[np.ndarray]:
    """The poses with their orientations re-interpolated from the first to the last by path length."""
    P = np.stack([T[:3, 3] for T in poses])
    d = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(P, axis=0), axis=1))])
    if d[-1] < 1e-9:
        return poses
    R0, R1 = poses[0][:3, :3], poses[-1][:3, :3]
    angle = rotation_angle(R0, R1)
    axis = _rotation_axis(R0, R1)
    out = []
    for T, s in zip(poses, d / d[-1], strict=True):
        U = T.copy()
        U[:3, :3] = axis_angle(axis, s * angle) @ R0 if angle > 1e-9 else R0
        out.append(U)
    out[-1] = poses[-1]
    return out


def _rotation_axis(R0: np.ndarray, R1: np.ndarray) -> np.ndarray:
    """Unit axis (world) of the rotation taking R0 to R1 (R1 = Rot(axis, angle) R0)."""
    D = R1 @ R0.T
    w = np.array([D[2, 1] - D[1, 2], D[0, 2] - D[2, 0], D[1, 0] - D[0, 1]])
    n = np.linalg.norm(w)
    if n > 1e-9:
        return w / n
    # 0 or 180 degrees: the eigenvector of eigenvalue 1
    vals, vecs = np.linalg.eigh((D + D.T) / 2)
    return vecs[:, int(np.argmax(vals))]


def _pre_contact(T: np.ndarray, motion, back: float, at_end: bool = False) -> np.ndarray:
    """``T`` backed off ``back`` against the motion's direction at the contact (a line's axis; an arc's tangent)."""
    a = np.asarray(motion.axis, float) / np.linalg.norm(motion.axis)
    if motion.type == "line":
        direction = a * np.sign(motion.travel or 1.0)
    else:
        r = T[:3, 3] - np.asarray(motion.origin, float)
        direction = np.cross(a, r) * np.sign(motion.travel or 1.0)
        if np.linalg.norm(direction) < 1e-9:
            direction = a
        direction = direction / np.linalg.norm(direction)
    out = np.asarray(T, float).copy()
    out[:3, 3] -= back * direction
    return out
