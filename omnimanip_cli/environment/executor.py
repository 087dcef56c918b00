"""Closed-loop execution of a plan through the environment protocol (``command`` + ``step`` only).

The executor follows trajectory.npz stage by stage: between waypoints it interpolates the TCP pose
(position linear, orientation slerp) every ``control_dt`` seconds, never faster than ``max_speed``
and ``max_turn_speed``; a gripper change happens at the waypoint it belongs to, ramped over
``gripper_seconds`` per full stroke (a step command lets the pads tunnel through a thin object),
followed by ``gripper_hold``.

Checks from what the robot senses, per stage:
- a grasp stage whose close leaves the gripper at ``empty_opening`` or less closed on nothing;
- while an object is held, a gripper that closes to ``empty_opening`` lost it (it left the hand).

Closed loop (``closed_loop``): every 1/``tracking.rate_hz`` seconds the objects are tracked
(perception.tracking) from a fresh observation. A passive object that moved more than
``resolve_translation`` / ``resolve_rotation_deg`` from the pose the plan assumed re-targets the
remaining waypoints of the stages defined on it (a target relative to an object moves with it); a
held object whose pose in the hand differs from the grasp's ``T_tcp_object`` by as much re-targets
the TCP so that the object, not the hand, follows the plan. Corrections are blended in at
``correction_speed``, and frozen once a stage makes contact (close, motion, release). Only a resting object
seen about as well as at its first fit (``retarget_visibility``) and fitting about as well as it does at rest
(``retarget_fitness``) re-targets: a fit that slides under the hand sees less of it or takes in the hand.
A failed check opens the hand, backs off, observes afresh and calls ``replan`` (at most ``max_replans`` times),
then resumes at the latest grasp stage. Open loop runs the first plan unchanged: checks are
recorded, nothing is re-planned or re-targeted.

A re-targeted pose the environment refuses is commanded with half its correction, then with none (the
planned pose, whose reach solve checked). An ``EnvironmentError_`` from ``command`` for a planned pose (an
unreachable pose) ends the episode: the stage failed.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from omnimanip_cli.artifacts.models import PlanStep, StageOutcome
from omnimanip_cli.artifacts.trajectory import PHASES
from omnimanip_cli.environment.config import ExecuteConfig
from omnimanip_cli.environment.episode import EpisodeLog, ExecutionPlan, ObjectSpec
from omnimanip_cli.environment.hand import grasp_change, hand_boxes
from omnimanip_cli.environment.protocol import Environment, EnvironmentError_, Observation
from omnimanip_cli.geometry.transforms import (
    apply,
    invert,
    matrix_from_quat,
    pose,
    quat_from_matrix,
    rotation_angle,
    slerp,
)
from omnimanip_cli.perception.tracking import ExclusionBox, PoseTracker, TrackResult, icp_conditioning, object_model

ReplanFn = Callable[[Observation, int], ExecutionPlan]  # (fresh observation, attempt 1..) -> a new plan
TruthFn = Callable[[], dict[str, np.ndarray]]  # simulation only: label -> true T_world_object
StageListener = Callable[[int], None]  # told when a stage starts (evaluation devices)

OBJECT_ACTIONS = ("lift", "place", "fit", "insert", "pour", "hammer")  # actions with a held, active object
# Phases in contact (or after it): the stage's corrections stay as they are from there on. A grasp's close is
# one; a press stage closes its fingers before it sets out, which is not.
RESTING_FITS = 20  # the updates a resting object's typical fitness is the median of
FREEZE_PHASES = frozenset(PHASES.index(p) for p in ("lift", "motion", "release", "retreat", "hold"))
CLOSE = PHASES.index("close")
CLOSING_IN = frozenset(PHASES.index(p) for p in ("grasp", "close"))
CLOSED_COMMAND = 1e-3  # a gripper command this low is a finished close


APPROACH_FREEZE_M = 0.12  # see Executor._hand_closing_in
OTHER_BOX_MARGIN = 0.01  # m around an untracked object's perceived box: its depth noise and its perception's error


def object_box(spec: ObjectSpec, margin: float) -> ExclusionBox:
    """The box of an object's canonical mesh at its perceived pose, grown by ``margin``."""
    lo, hi = np.min(spec.vertices, axis=0), np.max(spec.vertices, axis=0)
    return ExclusionBox(np.asarray(spec.T_world_object, float) @ pose(np.eye(3), (lo + hi) / 2.0),
                        (hi - lo) / 2.0 + margin)


def retargeted(moved: np.ndarray, reference: np.ndarray, *, rotation: bool,
               point: Sequence[float] | None = None) -> np.ndarray:
    """The new reference pose of a tracked object: the tracked pose itself (``rotation``), or the reference's
    rotation moved so that ``point`` (object frame; the origin when None) lies where the tracked pose has it:
    a held teapot that turned in the hand keeps its spout, not its bottom, where the plan put it."""
    if rotation:
        return moved
    p = np.zeros(3) if point is None else np.asarray(point, float)
    out = np.asarray(reference, float).copy()
    out[:3, 3] = apply(moved, p) - out[:3, :3] @ p
    return out


class StageCheckFailed(Exception):
    """What the robot sensed says the stage did not do its job."""


class ReplanFailed(Exception):
    """The pipeline could not plan again from the fresh observation."""


def interpolate(T0: np.ndarray, T1: np.ndarray, s: float) -> np.ndarray:
    """Position linear, orientation slerp, at fraction ``s``."""
    q = slerp(quat_from_matrix(T0[:3, :3]), quat_from_matrix(T1[:3, :3]), float(s))
    return pose(matrix_from_quat(q), T0[:3, 3] + s * (T1[:3, 3] - T0[:3, 3]))


def pose_change(Ta: np.ndarray, Tb: np.ndarray) -> tuple[float, float]:
    """(metres, degrees) between two poses."""
    return float(np.linalg.norm(Ta[:3, 3] - Tb[:3, 3])), float(np.degrees(rotation_angle(Ta[:3, :3], Tb[:3, :3])))


def step_towards(T_from: np.ndarray, T_to: np.ndarray, max_metres: float, max_radians: float) -> np.ndarray:
    dist, angle = pose_change(T_from, T_to)
    s = min(1.0, max_metres / dist if dist > 1e-12 else 1.0, max_radians / np.radians(angle) if angle > 1e-9 else 1.0)
    return T_to.copy() if s >= 1.0 else interpolate(T_from, T_to, s)


@dataclass
class EpisodeResult:
    stages: list[StageOutcome]
    replans: int
    resolves: int
    tracking_error_mm: float | None
    tracking_hz: float | None
    sim_seconds: float
    aborted: bool
    message: str
    log: EpisodeLog
    plan: ExecutionPlan  # the last plan followed


@dataclass
class _StageRecord:
    start_time: float | None = None
    end_time: float | None = None
    outcome: str = "skipped"
    replans: int = 0
    resolves: int = 0
    errors: list[float] = field(default_factory=list)
    message: str = ""


class Executor:
    def __init__(self, env: Environment, plan: ExecutionPlan, config: ExecuteConfig, *,
                 replan: ReplanFn | None = None, truth: TruthFn | None = None,
                 listeners: Sequence[StageListener] = (), progress: Callable[[str], None] = lambda m: None) -> None:
        self.env, self.config = env, config
        self.replan_fn, self.truth_fn = replan, truth
        self.listeners = list(listeners)
        self.progress = progress
        self.log = EpisodeLog()
        self.closed_loop = bool(config.closed_loop)
        self.replans = 0
        self.resolves = 0
        self._records: list[_StageRecord] = [_StageRecord() for _ in plan.steps]
        self._plan_index = -1
        self._tracker: PoseTracker | None = None
        self._hz: list[tuple[int, float]] = []
        self._stage, self._phase = 0, 0
        self._bridge = True
        self._start(plan)

    # ------------------------------------------------------------------ plan state
    def _start(self, plan: ExecutionPlan) -> None:
        """Follow ``plan`` from now: fresh tracker, no corrections, the pose the plan assumed per object."""
        self.plan = plan
        self._plan_index += 1
        if self._tracker is not None:
            self._hz.append((self._tracker.object_updates, self._tracker.seconds))
        self._planned = {k: np.asarray(o.T_world_object, float) for k, o in plan.objects.items()}
        self._estimate = {k: T.copy() for k, T in self._planned.items()}  # tracked poses
        self._reference = {k: T.copy() for k, T in self._planned.items()}  # last pose that re-targeted
        self._correction = {k: np.eye(4) for k in plan.objects}  # target of the passive correction
        self._applied = {k: np.eye(4) for k in plan.objects}  # blended correction in use
        self._held: str | None = None
        self._lifted: set[str] = set()  # objects held since this plan's observation: no longer resting
        self._released: set[str] = set()  # let go in this stage: falling or settling, not tracked till the next
        self._scaled_back: set[int] = set()  # stages whose re-target was scaled back to stay within reach
        self._in_hand: np.ndarray | None = None  # tracked T_tcp_object of the held object
        self._in_hand_reference: np.ndarray | None = None
        self._in_hand_applied: np.ndarray | None = None
        self._in_hand_grasp: np.ndarray | None = None  # the planned grasp, the bound of plausible in-hand poses
        self._rejected = 0  # in-hand measurements found implausible
        self._tracker = None
        if self.closed_loop and plan.objects:
            tracking = self.config.tracking
            models = {k: object_model(k, o.vertices, o.faces, o.symmetry, tracking.model_points,
                                      spacing=tracking.model_spacing) for k, o in plan.objects.items()}
            self._tracker = PoseTracker(models, self._planned, tracking, plane=plan.plane,
                                        others=[object_box(o, OTHER_BOX_MARGIN) for o in plan.others.values()])
        # held objects whose in-hand pose the fit gate guards (ICP pins their pose down poorly)
        self._gated: set[str] = set() if self._tracker is None or self.config.in_hand_min_gain is None else {
            k for k, m in self._tracker.models.items() if icp_conditioning(m) < self.config.in_hand_gate_conditioning}
        self._truth0 = self.truth_fn() if self.truth_fn is not None else None
        self._track0 = {k: T.copy() for k, T in self._planned.items()}
        self._next_track = self.env.time
        self._frozen = False
        self._pending: dict[str, np.ndarray] = {}  # a move seen once, waiting for confirmation
        self._well_seen: dict[str, bool] = {}  # last update saw it about as well as the first: it may re-target
        self._resting_fits: dict[str, list[float]] = {}  # fitness of the updates that found it where it was

    def _step_of(self, stage: int) -> PlanStep:
        return self.plan.steps[stage]

    def _passive_of(self, stage: int) -> str | None:
        """The object a stage's target is defined relative to, if any."""
        return self.plan.passive[stage] if stage < len(self.plan.passive) else None

    # ------------------------------------------------------------------ the episode
    def run(self) -> EpisodeResult:
        env, cfg = self.env, self.config
        t_start = env.time
        self._home = env.ee_pose()
        self._raw_last = self._home.copy()  # the last waypoint reached, in the plan's coordinates
        self._q_last: np.ndarray | None = None  # the plan's joint angles there (None: none known)
        self._command_pose = self._home.copy()
        self._command_grip = float(env.gripper_state())
        self._observe_frame(force=True)
        stage, aborted, message = 0, False, ""
        while stage < self.plan.stage_count:
            record = self._records[stage]
            if record.start_time is None:
                record.start_time = env.time
            for listener in self.listeners:
                listener(stage)
            try:
                self._run_stage(stage)
                record.outcome, record.end_time = "success", env.time
                stage += 1
            except StageCheckFailed as e:
                record.message = str(e)
                self.log.note(env.time, f"stage {stage}: {e}")
                self.progress(f"execute: stage {stage} ({self._step_of(stage).action}): {e}")
                if not self.closed_loop:  # open loop: note it and go on with the plan as it is
                    record.outcome, record.end_time = "failure", env.time
                    stage += 1
                    continue
                if self.replan_fn is None or self.replans >= cfg.max_replans:
                    record.outcome, record.end_time = "failure", env.time
                    aborted = True
                    message = f"stage {stage} ({self._step_of(stage).action}) failed: {e}" + (
                        f" after {self.replans} re-plans" if self.replans else "")
                    break
                try:
                    stage = self._recover_and_replan(stage)
                except (ReplanFailed, EnvironmentError_) as e2:
                    record.outcome, record.end_time = "failure", env.time
                    aborted = True
                    message = f"stage {stage} ({self._step_of(stage).action}) failed: {e}; re-plan failed: {e2}"
                    break
            except EnvironmentError_ as e:
                record.outcome, record.end_time = "failure", env.time
                record.message = f"{type(e).__name__}: {e}"
                aborted = True
                message = f"stage {stage} ({self._step_of(stage).action}) failed: the environment refused a " \
                          f"command: {e}"
                self.log.note(env.time, message)
                break
        if not aborted and cfg.settle_seconds > 0:
            self._hold(cfg.settle_seconds)
        self._observe_frame(force=True)
        return self._result(aborted, message, env.time - t_start)

    def _result(self, aborted: bool, message: str, sim_seconds: float) -> EpisodeResult:
        outcomes = []
        for i, r in enumerate(self._records):
            action = self.plan.steps[i].action if i < len(self.plan.steps) else "grasp"
            duration = (r.end_time - r.start_time) if r.start_time is not None and r.end_time is not None else 0.0
            errors = [e for e in r.errors if np.isfinite(e)]
            outcomes.append(StageOutcome(stage_index=i, action=action, outcome=r.outcome, replans=r.replans,
                                         resolves=r.resolves, duration_s=round(max(0.0, duration), 4),
                                         tracking_error_mm=round(float(np.mean(errors)), 3) if errors else None,
                                         message=r.message))
        errors = [e for r in self._records for e in r.errors if np.isfinite(e)]
        updates, seconds = 0, 0.0
        for u, s in [*self._hz, *([(self._tracker.object_updates, self._tracker.seconds)] if self._tracker else [])]:
            updates, seconds = updates + u, seconds + s
        return EpisodeResult(
            stages=outcomes, replans=self.replans, resolves=self.resolves,
            tracking_error_mm=round(float(np.mean(errors)), 3) if errors else None,
            tracking_hz=round(updates / seconds, 2) if seconds > 0 else None,
            sim_seconds=round(float(sim_seconds), 4), aborted=aborted, message=message, log=self.log,
            plan=self.plan)

    # ------------------------------------------------------------------ one stage
    def _run_stage(self, stage: int) -> None:
        step = self._step_of(stage)
        self._frozen = False
        self._stage = stage
        self._released.clear()
        if step.action != "grasp" and step.held_object is not None and self._held is None \
                and step.T_tcp_object is not None:
            self._held = step.held_object  # a plan that starts holding (a re-plan from a later stage)
            self._lifted.add(step.held_object)
        for i in self.plan.trajectory.indices(stage):
            phase = int(self.plan.trajectory.phase[i])
            self._phase = phase
            if phase in FREEZE_PHASES or (phase == CLOSE and step.action == "grasp"):
                self._frozen = True
            self._goto(int(i))
        if step.action == "grasp" and self._held is None:
            raise StageCheckFailed("the grasp stage ended without closing the gripper on its object")

    def _goto(self, i: int) -> None:
        traj = self.plan.trajectory
        raw = traj.T_world_tcp[i]
        grip = float(traj.gripper[i])
        # the first waypoint (of the episode, or after a re-plan) is reached by a smooth bridging move
        dt_plan = 0.0 if self._bridge or i == 0 else float(traj.times[i] - traj.times[i - 1])
        gripper_changes = abs(grip - self._command_grip) > 1e-3
        dist, angle = pose_change(self._raw_last, raw)
        q = None if traj.q is None else np.asarray(traj.q[i], float)
        if not gripper_changes or dist > 1e-6 or angle > 1e-6:
            # a bridging move starts where no plan's joints are known: no hints on the way
            self._move(self._raw_last, raw, dt_plan, smooth=self._bridge,
                       q_from=None if self._bridge else self._q_last, q_to=q)
            dt_plan = 0.0
        self._bridge = False
        self._raw_last = raw.copy()
        self._q_last = q
        if gripper_changes:  # at the waypoint: a planner's ramp is followed, a step is ramped here
            self._gripper_to(grip, dt_plan)

    def _move(self, raw_from: np.ndarray, raw_to: np.ndarray, duration: float, smooth: bool,
              q_from: np.ndarray | None = None, q_to: np.ndarray | None = None) -> None:
        """From one waypoint to the next at ``control_dt``; the plan's joint angles at both ends, when known,
        are interpolated into the robot's IK hints."""
        cfg = self.config
        dist, angle = pose_change(raw_from, raw_to)
        # a smooth start and stop peaks at 1.5 times the mean speed
        limit = 1.5 if smooth else 1.0
        duration = max(duration, limit * dist / cfg.max_speed, limit * np.radians(angle) / cfg.max_turn_speed)
        n = max(1, int(np.ceil(duration / cfg.control_dt - 1e-9)))
        for k in range(1, n + 1):
            s = k / n
            if smooth:
                s = 3 * s**2 - 2 * s**3
            hint = None if q_from is None or q_to is None else q_from + s * (q_to - q_from)
            self._command_planned(interpolate(raw_from, raw_to, s), self._command_grip, hint)
            self._advance(duration / n)

    def _gripper_to(self, target: float, at_least: float = 0.0) -> None:
        """Ramp the gripper command to ``target`` (never faster than a full stroke per ``gripper_seconds``);
        once a close is complete, wait ``gripper_hold`` and check what the fingers hold."""
        cfg = self.config
        start = self._command_grip
        seconds = max(cfg.control_dt, at_least, abs(target - start) * cfg.gripper_seconds)
        n = max(1, int(np.ceil(seconds / cfg.control_dt - 1e-9)))
        for k in range(1, n + 1):
            self._command_planned(self._raw_last, start + (target - start) * k / n, self._q_last)
            self._advance(seconds / n)
        closed = target <= CLOSED_COMMAND < start
        if closed:
            self._hold(cfg.gripper_hold)
        self._after_gripper(closed, opening=target > start)

    def _after_gripper(self, closed: bool, opening: bool) -> None:
        step = self._step_of(self._stage)
        sensed = float(self.env.gripper_state())
        if closed and step.action == "grasp" and self._held is None:
            opening_now = sensed
            if opening_now <= self.config.empty_opening:
                raise StageCheckFailed(f"the gripper closed on nothing (opening {opening_now:.3f} <= "
                                       f"{self.config.empty_opening})")
            self._held = step.grasp.object if step.grasp is not None else step.held_object
            if self._held is not None:
                self._lifted.add(self._held)
            if self._held is not None and step.T_tcp_object is not None:
                P = np.asarray(step.T_tcp_object, float)
                self._in_hand = self._in_hand_reference = self._in_hand_applied = P.copy()
                self._in_hand_grasp = P.copy()
            self.log.note(self.env.time, f"stage {self._stage}: holding {self._held} (opening {opening_now:.3f})")
        elif opening and self._held is not None and self._command_grip > self.config.empty_opening:
            self.log.note(self.env.time, f"stage {self._stage}: released {self._held}")
            self._released.add(self._held)
            if self._held in self._estimate:  # what lies where it was let go is the new reference
                self._reference[self._held] = self._estimate[self._held].copy()
            self._held = None
            self._in_hand = self._in_hand_reference = self._in_hand_applied = self._in_hand_grasp = None

    def _hold(self, seconds: float) -> None:
        cfg = self.config
        n = max(1, int(np.ceil(seconds / cfg.control_dt - 1e-9)))
        for _ in range(n):
            self._command_planned(self._raw_last, self._command_grip, self._q_last)
            self._advance(seconds / n)

    # ------------------------------------------------------------------ commands and time
    def _command_planned(self, T_raw: np.ndarray, grip: float, q_hint: np.ndarray | None = None) -> None:
        """A planned pose with the current corrections (``q_hint``: the plan's joint angles at the planned pose,
        handed to the robot's IK). A correction that takes it out of the arm's reach is applied by half, then
        not at all (solve checked the planned pose's reach); only a planned pose the arm cannot reach ends
        the episode."""
        T = self._corrected(T_raw)
        try:
            self._command(T, grip, q_hint)
            return
        except EnvironmentError_ as e:
            if np.allclose(T, T_raw, atol=1e-9):
                raise
            refused = e
        for share in (0.5, 0.0):
            try:
                self._command(interpolate(T_raw, T, share), grip, q_hint)
            except EnvironmentError_:
                continue
            if self._stage not in self._scaled_back:
                self._scaled_back.add(self._stage)
                self.log.note(self.env.time, f"stage {self._stage}: a re-targeted pose is out of reach; the "
                                             f"correction is applied by {share:.0%}")
            return
        raise refused

    def _command(self, T: np.ndarray, grip: float, q_hint: np.ndarray | None = None) -> None:
        grip = float(np.clip(grip, 0.0, 1.0))
        if q_hint is not None:
            self.env.hint_joints(q_hint)
        self.env.command(T, grip)
        self._command_pose, self._command_grip = T, grip

    def _advance(self, seconds: float) -> None:
        env = self.env
        env.step(seconds)
        self._blend(seconds)
        step = self._step_of(self._stage)
        opening = float(env.gripper_state())
        T_tcp = env.ee_pose()
        log = self.log
        log.time.append(env.time)
        log.T_tcp.append(T_tcp)
        log.T_command.append(self._command_pose.copy())
        log.T_target.append(self._corrected(np.asarray(step.target, float)))
        log.gripper_command.append(self._command_grip)
        log.gripper_state.append(opening)
        log.stage.append(self._stage)
        log.phase.append(self._phase)
        log.plan.append(self._plan_index)
        if self._held is not None and self._command_grip <= self.config.empty_opening \
                and opening <= self.config.empty_opening:
            held, self._held = self._held, None
            raise StageCheckFailed(f"{held} left the gripper (the fingers closed to {opening:.3f})")
        if self._tracker is not None:  # camera images for the log come from the tracker's observations
            if env.time >= self._next_track - 1e-9:
                self._next_track = env.time + 1.0 / self.config.tracking.rate_hz
                self._track(T_tcp, opening)
        else:
            self._observe_frame()

    # ------------------------------------------------------------------ tracking and corrections
    def _observe_frame(self, force: bool = False, obs: Observation | None = None) -> None:
        t = self.env.time
        if not force and self.log.frame_time and t - self.log.frame_time[-1] < self.config.frame_interval:
            return
        if force and self.log.frame_time and abs(t - self.log.frame_time[-1]) < 1e-9:
            return
        obs = obs if obs is not None else self.env.observe()
        self.log.frame_time.append(t)
        for name, frame in obs.cameras.items():
            self.log.frames.setdefault(name, []).append(np.asarray(frame.rgb)[::2, ::2].copy())

    def _track(self, T_tcp: np.ndarray, opening: float) -> None:
        assert self._tracker is not None
        obs = self.env.observe()
        self._observe_frame(obs=obs)
        # ICP starts where an object should be: a held one with the hand, a resting one where it was last taken
        # to be (not its last estimate: from there, noise random-walks a badly fitting mesh away), or where it
        # was just seen to have moved to, to confirm that
        predicted = {k: self._pending.get(k, T) for k, T in self._reference.items() if k not in self._lifted}
        if self._held is not None and self._in_hand is not None and self._held in self._estimate:
            predicted[self._held] = T_tcp @ self._in_hand
        # 6D for what is or was in the hand (a released object may come to rest anywhere), planar for the rest
        passive = self._passive_of(self._stage)
        results = self._tracker.update(obs, predicted, exclude=hand_boxes(T_tcp, opening), held=self._lifted,
                                       only=self._to_track(),
                                       score_prediction=self._held in self._gated,
                                       score_at={passive: self._reference[passive]}
                                       if passive in self._reference else None)
        record = self._records[self._stage]
        seen = {}
        for name, r in results.items():
            seen[name] = r.seen
            if name == self._held:
                self._update_in_hand(r.pose if r.seen and self._explains_better(r) else None, T_tcp)
            elif r.seen:
                self._estimate[name] = self._filtered(self._estimate[name], r.pose)
                self._well_seen[name] = self._fits_well(name, r)
            if self._tracker is not None:
                self._tracker.set_pose(name, self._estimate[name])
        self._retarget(record)
        self.log.track_time.append(self.env.time)
        self.log.track_pose.append({k: self._estimate[k].copy() for k in results})
        self.log.track_seen.append(seen)
        if self.truth_fn is not None and self._truth0 is not None:
            truth = self.truth_fn()
            self.log.true_pose.append({k: truth[k] for k in results if k in truth})
            errors = {k: self._tracking_error(k, truth) for k in results if k in truth}
            self.log.track_error_mm.append(errors)
            record.errors += [e for e in errors.values() if np.isfinite(e)]

    def _filtered(self, previous: np.ndarray, measured: np.ndarray) -> np.ndarray:
        """A small change is mostly sensor noise: blend it in; a large one is a move: take it."""
        if self._moved(measured, previous):
            return measured.copy()
        return interpolate(previous, measured, self.config.tracking.smoothing)

    def _fits_well(self, name: str, r: TrackResult) -> bool:
        """Whether a resting object's fit may re-target: seen about as well as at first, and fitting about as
        well as it does where it stays put (a fit sliding under the hand takes in the hand's points)."""
        cfg = self.config
        visible = r.visible is None or r.visible >= cfg.retarget_visibility
        resting = self._resting_fits.setdefault(name, [])
        typical = float(np.median(resting)) if len(resting) >= 3 else None
        if visible and name in self._reference and not self._moved(r.pose, self._reference[name]):
            resting.append(r.fitness)
            del resting[:-RESTING_FITS]
        # the points the moved fit took are explained better there than where it was (not a slide along it)
        moved_there = r.reference_fitness is None or r.fitness >= r.reference_fitness + cfg.retarget_gain
        return visible and moved_there and (typical is None or r.fitness >= cfg.retarget_fitness * typical)

    def _explains_better(self, r: TrackResult) -> bool:
        """Whether a held object's tracked pose fits the points clearly better than the prediction (a slip), where
        the gate asks for it (``in_hand_min_gain``, on the objects ICP pins down poorly)."""
        gain = self.config.in_hand_min_gain
        return gain is None or self._held not in self._gated or r.prior_fitness is None \
            or r.fitness >= r.prior_fitness + gain

    def _update_in_hand(self, measured: np.ndarray | None, T_tcp: np.ndarray) -> None:
        """The held object's pose in the hand from a tracked pose, unless it is implausible: without the fingers
        closing, a grasp does not slide by more than ``in_hand_max_shift``, swing about the closing axis by more than
        ``in_hand_max_swing_deg`` or turn otherwise by more than ``in_hand_max_turn_deg``."""
        held, cfg = self._held, self.config
        assert held is not None
        if self._in_hand is not None and measured is not None:
            A = invert(T_tcp) @ measured
            grasp = self._in_hand_reference if self._in_hand_grasp is None else self._in_hand_grasp
            slide, swing, turn = grasp_change(A, grasp) if grasp is not None else (0.0, 0.0, 0.0)
            if slide <= cfg.in_hand_max_shift and swing <= cfg.in_hand_max_swing_deg \
                    and turn <= cfg.in_hand_max_turn_deg:
                self._in_hand = interpolate(self._in_hand, A, cfg.tracking.smoothing)
            else:
                self._rejected += 1
        if self._in_hand is not None:
            self._estimate[held] = T_tcp @ self._in_hand

    def _to_track(self) -> list[str]:
        """What this and later stages act on or relative to, and what is in the hand; not what was just let go."""
        names = {p for p in self.plan.passive[self._stage:] if p is not None}
        names |= {s.held_object for s in self.plan.steps[self._stage:] if s.held_object is not None}
        if self._held is not None:
            names.add(self._held)
        return [n for n in self.plan.objects if n in names and n not in self._released | self._untracked()]

    def _untracked(self) -> set[str]:
        """The object a grasp stage is closing in on: from its final approach until it is held the hand
        hides and touches it, and the tracker would follow the fingers."""
        step = self._step_of(self._stage)
        if step.action == "grasp" and self._held is None and self._phase in CLOSING_IN and step.grasp is not None:
            return {step.grasp.object}
        return set()

    def _tracking_error(self, name: str, truth: dict[str, np.ndarray]) -> float:
        """Mean distance (mm) between the mesh's points moved by the tracked motion and by the true one
        since the plan's observation (the perceived pose itself is perception's error, not tracking's)."""
        if self._truth0 is None or name not in self._truth0:
            return float("nan")
        pts = self._tracker.models[name].points if self._tracker is not None else None
        if pts is None:
            return float("nan")
        world0 = pts @ self._track0[name][:3, :3].T + self._track0[name][:3, 3]
        T_true = truth[name] @ invert(self._truth0[name])
        tracked = pts @ self._estimate[name][:3, :3].T + self._estimate[name][:3, 3]
        true = world0 @ T_true[:3, :3].T + T_true[:3, 3]
        return float(np.mean(np.linalg.norm(tracked - true, axis=1)) * 1000.0)

    def _moved(self, Ta: np.ndarray, Tb: np.ndarray, rotation: bool = True) -> bool:
        d, a = pose_change(Ta, Tb)
        return d > self.config.resolve_translation or (rotation and a > self.config.resolve_rotation_deg)

    def _retarget_pose(self, moved: np.ndarray, reference: np.ndarray, point: Sequence[float] | None = None
                       ) -> np.ndarray:
        return retargeted(moved, reference, rotation=self.config.retarget_rotation, point=point)

    def _confirmed(self, key: str, T_now: np.ndarray, T_reference: np.ndarray) -> np.ndarray | None:
        """A pose that moved past the thresholds in two updates in a row that agree with each other (noise
        or a wrong match rarely does twice alike; a push does): the mean of the two, else None."""
        rotation = self.config.retarget_rotation
        if not self._moved(T_now, T_reference, rotation):
            self._pending.pop(key, None)
            return None
        previous = self._pending.pop(key, None)
        if previous is None or self._moved(T_now, previous, rotation):
            self._pending[key] = T_now.copy()
            return None
        return interpolate(previous, T_now, 0.5)

    def _retarget(self, record: _StageRecord) -> None:
        if self._frozen:
            return
        stage = self._stage
        passive = self._passive_of(stage)
        if passive is not None and self._hand_closing_in(stage):
            passive = None  # the hand hides what it is about to grasp, and a resting object does not move away
        if passive is not None and passive != self._held and passive in self._estimate \
                and passive not in self._untracked() and self._well_seen.get(passive, False):
            moved = self._confirmed(passive, self._estimate[passive], self._reference[passive])
            if moved is not None:
                self._reference[passive] = self._retarget_pose(moved, self._reference[passive])
                self._correction[passive] = self._reference[passive] @ invert(self._planned[passive])
                self._count_resolve(record, f"{passive} moved: stage {stage} re-targeted")
        step = self._step_of(stage)
        if step.action in OBJECT_ACTIONS and self._held is not None and self._in_hand is not None \
                and self._in_hand_reference is not None:
            moved = self._confirmed("in hand", self._in_hand, self._in_hand_reference)
            if moved is not None:
                # the held object's interaction point (the spout, the stem's end) is what the stage
                # places: it is kept where planned, not the object's origin
                self._in_hand_reference = self._retarget_pose(moved, self._in_hand_reference, step.held_point)
                self._count_resolve(record, f"{self._held} moved in the hand: stage {stage} re-targeted")

    def _hand_closing_in(self, stage: int) -> bool:
        """In a grasp stage, the TCP is within APPROACH_FREEZE_M of the grasp: tracking of the object under the
        hand is unreliable there (occluded), so it no longer re-targets."""
        step = self._step_of(stage)
        if step.action != "grasp":
            return False
        return float(np.linalg.norm(self.env.ee_pose()[:3, 3] - np.asarray(step.target)[:3, 3])) < APPROACH_FREEZE_M

    def _count_resolve(self, record: _StageRecord, text: str) -> None:
        self.resolves += 1
        record.resolves += 1
        self.log.note(self.env.time, text)

    def _blend(self, seconds: float) -> None:
        """Move the applied corrections towards their targets at ``correction_speed``."""
        if self._frozen:
            return
        cfg = self.config
        metres, radians = cfg.correction_speed * seconds, cfg.max_turn_speed * 0.5 * seconds
        for k in self._applied:
            self._applied[k] = step_towards(self._applied[k], self._correction[k], metres, radians)
        if self._in_hand_applied is not None and self._in_hand_reference is not None:
            self._in_hand_applied = step_towards(self._in_hand_applied, self._in_hand_reference, metres, radians)

    def _corrected(self, T_raw: np.ndarray) -> np.ndarray:
        """A planned TCP pose with the current corrections: the passive object's motion, the held object's
        pose in the hand."""
        stage = self._stage
        T = np.asarray(T_raw, float)
        passive = self._passive_of(stage)
        if passive is not None and passive in self._applied and passive != self._held:
            T = self._applied[passive] @ T
        step = self._step_of(stage)
        if step.action in OBJECT_ACTIONS and self._held is not None and self._in_hand_applied is not None \
                and step.T_tcp_object is not None:
            T = T @ np.asarray(step.T_tcp_object, float) @ invert(self._in_hand_applied)
        return T

    # ------------------------------------------------------------------ recovery
    def _recover_and_replan(self, stage: int) -> int:
        """Open, back off, return to where the first observation was taken, observe, re-plan; the stage to
        resume at (the latest grasp stage up to the failed one)."""
        cfg, env = self.config, self.env
        self._frozen = True
        self._held = None
        self._in_hand = self._in_hand_reference = self._in_hand_applied = self._in_hand_grasp = None
        if self._command_grip < 1.0:
            self._gripper_to_open()
        up = self._command_pose.copy()
        up[2, 3] += cfg.retreat
        self._move_free(self._command_pose, up)
        self._move_free(up, self._home)
        self._hold(0.3)
        obs = env.observe()
        self.replans += 1
        self._records[stage].replans += 1
        self.log.note(env.time, f"re-plan {self.replans} after stage {stage} failed")
        self.progress(f"execute: re-plan {self.replans} from a fresh observation")
        try:
            plan = self.replan_fn(obs, self.replans)  # type: ignore[misc]
        except ReplanFailed:
            raise
        except Exception as e:  # the pipeline's own failure (no objects found, no constraint passed, ...)
            raise ReplanFailed(f"{type(e).__name__}: {e}") from e
        resume = stage
        if plan.stage_count != len(self._records):
            raise ReplanFailed(f"the new plan has {plan.stage_count} stages, the first had {len(self._records)}")
        grasps = [i for i in range(stage + 1) if plan.steps[i].action == "grasp"]
        resume = grasps[-1] if grasps else stage
        self._start(plan)
        self._raw_last = self._command_pose.copy()
        self._q_last = None
        self._bridge = True
        for later in range(resume, len(self._records)):
            if later != stage:
                self._records[later].outcome = "skipped"
        return resume

    def _gripper_to_open(self) -> None:
        cfg = self.config
        start = self._command_grip
        n = max(1, int(np.ceil((1.0 - start) * cfg.gripper_seconds / cfg.control_dt)))
        for k in range(1, n + 1):
            self._command(self._command_pose, start + (1.0 - start) * k / n)
            self._advance_plain(cfg.control_dt)
        self._advance_plain(cfg.gripper_hold)

    def _move_free(self, T_from: np.ndarray, T_to: np.ndarray) -> None:
        """A recovery move along a straight line; poses on it that the arm cannot reach are passed over (the
        arm keeps heading for the last reachable one), only an unreachable end fails."""
        cfg = self.config
        dist, angle = pose_change(T_from, T_to)
        duration = max(1.5 * dist / cfg.max_speed, 1.5 * np.radians(angle) / cfg.max_turn_speed, cfg.control_dt)
        n = max(1, int(np.ceil(duration / cfg.control_dt)))
        for k in range(1, n + 1):
            s = k / n
            try:
                self._command(interpolate(T_from, T_to, 3 * s**2 - 2 * s**3), self._command_grip)
            except EnvironmentError_:
                if k == n:
                    raise
            self._advance_plain(duration / n)

    def _advance_plain(self, seconds: float) -> None:
        """Time passes with no checks or tracking (recovery motions)."""
        self.env.step(seconds)
        log = self.log
        log.time.append(self.env.time)
        log.T_tcp.append(self.env.ee_pose())
        log.T_command.append(self._command_pose.copy())
        log.T_target.append(self._command_pose.copy())
        log.gripper_command.append(self._command_grip)
        log.gripper_state.append(float(self.env.gripper_state()))
        log.stage.append(self._stage)
        log.phase.append(self._phase)
        log.plan.append(self._plan_index)

