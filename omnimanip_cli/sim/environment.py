"""SimEnvironment: the MuJoCo world behind the Environment protocol.

    env = SimEnvironment("pick_cup_on_dish", elevation=45.0, azimuth=0.0, image_size=(640, 480))
    obs = env.reset(seed=3)                  # builds the seeded scene, returns RGB-D of both cameras
    env.command(T_world_tcp, gripper=1.0)    # IK now (IKError if unreachable), tracked by step()
    env.step(0.5)
    env.success()                            # the task predicate on the current state

Each reset compiles a fresh model: scenes differ per seed (sizes, distractors, camera azimuth).
The third-person camera azimuth is the given one plus a per-seed jitter of +-``azimuth_jitter_deg``.
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

from omnimanip_cli.environment.protocol import Environment, Observation
from omnimanip_cli.robot import panda as robot
from omnimanip_cli.robot.errors import IKError
from omnimanip_cli.robot.ik import TcpIK
from omnimanip_cli.sim.cameras import THIRD_PERSON, WRIST, CameraRig, CameraSpec, check_image_size
from omnimanip_cli.sim.controller import JointTracker
from omnimanip_cli.sim.errors import SimConfigError, SimError
from omnimanip_cli.sim.ground_truth import GroundTruth, geom_labels
from omnimanip_cli.sim.state import SimState
from omnimanip_cli.sim.tasks import Task, TaskScene, get_task
from omnimanip_cli.sim.world import scene_xml

CONTROL_SUBSTEPS = 2  # physics steps (2 ms each) per control update
SETTLE_SECONDS = 0.3  # objects come to rest before time 0
# a planner's joint hint further than this from the arm's IK goal (rad, any joint) is on another branch
# than the arm is: IK goes on from the goal (a hint there would swing the elbow round)
HINT_MAX_DEVIATION = 0.2


def arm_joints(q: np.ndarray) -> np.ndarray:
    """``q`` as the arm's joint vector (float), or SimConfigError naming what is wrong with it."""
    q = np.asarray(q, dtype=float)
    if q.shape != (len(robot.ARM_JOINTS),) or not np.all(np.isfinite(q)):
        raise SimConfigError(f"q: expected {len(robot.ARM_JOINTS)} finite joint angles, got shape {q.shape}")
    return q


def robot_geoms(model: mujoco.MjModel) -> np.ndarray:
    """A bool per geom: part of the robot (its base body and everything hanging from it)."""
    base = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, robot.BASE_BODY)
    mine = np.zeros(model.nbody, bool)
    for b in range(model.nbody):  # a body's parent has a lower id
        mine[b] = b == base or (b > 0 and mine[model.body_parentid[b]])
    return mine[model.geom_bodyid]


class SimEnvironment(Environment):
    """A seeded task scene with the Panda, a third-person and a wrist RGB-D camera."""

    def __init__(
        self,
        task: str | Task,
        *,
        elevation: float = 45.0,
        azimuth: float = 0.0,
        image_size: tuple[int, int] = (640, 480),
        distance: float = 1.05,
        azimuth_jitter_deg: float = 20.0,
        cameras: tuple[str, ...] = (THIRD_PERSON, WRIST),
        robot_depth: bool = True,
    ) -> None:
        self.task: Task = get_task(task) if isinstance(task, str) else task
        if not 0.0 <= float(elevation) <= 90.0:
            raise SimConfigError(f"elevation: {elevation} deg is outside 0..90")
        for cam in cameras:
            if cam not in (THIRD_PERSON, WRIST):
                raise SimConfigError(f"cameras: unknown camera {cam!r}; known: {THIRD_PERSON}, {WRIST}")
        self.elevation, self.azimuth, self.distance = float(elevation), float(azimuth), float(distance)
        self.image_size = check_image_size(image_size)
        self.azimuth_jitter_deg = float(azimuth_jitter_deg)
        self.camera_names = tuple(cameras)
        # every observation carries the robot's model depth per camera (a self-filter's input); one
        # more render per camera, so an episode's tracking may turn it off
        self.robot_depth = bool(robot_depth)
        self.ik = TcpIK()
        self.seed: int | None = None
        self._model: mujoco.MjModel | None = None
        self._data: mujoco.MjData | None = None
        self._scene: TaskScene | None = None
        self._rig: CameraRig | None = None
        self._camera: CameraSpec | None = None
        self._target = np.eye(4)
        self._q_hint: np.ndarray | None = None  # the planner's joints for the next command (hint_joints)

    # -- construction -------------------------------------------------------------------------
    def _require(self) -> tuple[mujoco.MjModel, mujoco.MjData]:
        if self._model is None or self._data is None:
            raise SimError("the environment has no scene yet: call reset(seed) first")
        return self._model, self._data

    def build(self, seed: int) -> None:
        """Build and settle the scene of ``seed`` without rendering (``reset`` = build + observe)."""
        self.close()
        self.seed = int(seed)
        self._scene = self.task.build(np.random.default_rng(self.seed))
        jitter = np.random.default_rng([self.seed, 20]).uniform(-1.0, 1.0) * self.azimuth_jitter_deg
        self._camera = CameraSpec(
            azimuth_deg=self.azimuth + float(jitter), elevation_deg=self.elevation, distance=self.distance,
            target=tuple(float(v) for v in self._scene.workspace_center),
        )
        self.xml = scene_xml(self._scene, self._camera, self.image_size)
        try:
            model = mujoco.MjModel.from_xml_string(self.xml)
        except ValueError as exc:
            raise SimError(f"task {self.task.id!r} seed {seed}: the scene MJCF does not compile: {exc}") from exc
        data = mujoco.MjData(model)
        self._model, self._data = model, data
        state = SimState(model, data)
        for name, q in zip(robot.ARM_JOINTS, robot.HOME_Q, strict=False):
            state.set_joint_value(name, float(q))
        for name in robot.FINGER_JOINTS:
            state.set_joint_value(name, robot.FINGER_TRAVEL)
        for name, value in self._scene.initial_joints.items():
            state.set_joint_value(name, value)
        mujoco.mj_forward(model, data)
        self.tracker = JointTracker(model, robot.HOME_Q)
        self._q_goal = robot.HOME_Q.copy()
        self._q_hint = None
        self._target = state.tcp_pose()
        self._gripper_command = 1.0
        self._labels = geom_labels(model, self._scene)
        self._robot_geoms = robot_geoms(model)
        self.step(SETTLE_SECONDS)
        data.time = 0.0

    def reset(self, seed: int) -> Observation:
        self.build(seed)
        return self.observe()

    # -- protocol -----------------------------------------------------------------------------
    def observe(self) -> Observation:
        model, data = self._require()
        rig = self.rig
        mine = self._robot_geoms if self.robot_depth else None
        frames = {cam: rig.frame(data, cam, mine) for cam in self.camera_names}
        return Observation(instruction=self.task.instruction, cameras=frames, time=self.time,
                           extra={"task": self.task.id, "seed": self.seed})

    def command(self, ee_pose_target: np.ndarray, gripper: float) -> None:
        self._require()
        T = np.asarray(ee_pose_target, dtype=float)
        if T.shape != (4, 4) or not np.all(np.isfinite(T)):
            raise SimConfigError("ee_pose_target: expected a finite 4x4 matrix")
        hint, self._q_hint = self._q_hint, None
        if hint is not None and np.abs(hint - self._q_goal).max() <= HINT_MAX_DEVIATION:
            try:
                result = self.ik.solve(T, hint)
            except IKError:  # from where the arm is, as without a hint
                result = self.ik.solve(T, self._q_goal)
        else:
            result = self.ik.solve(T, self._q_goal)  # IKError (an EnvironmentError_) when unreachable
        self._q_goal = result.q
        self._target = T.copy()
        self._gripper_command = float(np.clip(gripper, 0.0, 1.0))
        self.tracker.set_goal(result.q, self._gripper_command)

    def hint_joints(self, q: np.ndarray) -> None:
        q = arm_joints(q)
        self._q_hint = q.copy()

    def step(self, seconds: float) -> None:
        model, data = self._require()
        dt = model.opt.timestep * CONTROL_SUBSTEPS
        for _ in range(max(1, int(round(seconds / dt)))):
            self.tracker.update(data, dt)
            mujoco.mj_step(model, data, CONTROL_SUBSTEPS)
        if not np.all(np.isfinite(data.qpos)):
            raise SimError(f"physics diverged (NaN state) at t={data.time:.3f} s")

    @property
    def time(self) -> float:
        return float(self._data.time) if self._data is not None else 0.0

    def ee_pose(self) -> np.ndarray:
        return self.state.tcp_pose()

    def gripper_state(self) -> float:
        return self.state.gripper_opening()

    # -- simulator extras ---------------------------------------------------------------------
    def place_arm(self, q: np.ndarray) -> None:
        """Put the arm at joints ``q`` without physics (a capture's look; nothing else moves) and hold it there."""
        model, data = self._require()
        q = arm_joints(q)
        state = SimState(model, data)
        for name, value in zip(robot.ARM_JOINTS, q, strict=True):
            state.set_joint_value(name, float(value))
        mujoco.mj_forward(model, data)
        self.tracker = JointTracker(model, q)
        self.tracker.set_goal(q, self._gripper_command)
        self._q_goal = q.copy()
        self._target = state.tcp_pose()

    @property
    def model(self) -> mujoco.MjModel:
        return self._require()[0]

    @property
    def data(self) -> mujoco.MjData:
        return self._require()[1]

    @property
    def scene(self) -> TaskScene:
        self._require()
        assert self._scene is not None
        return self._scene

    @property
    def camera(self) -> CameraSpec:
        self._require()
        assert self._camera is not None
        return self._camera

    @property
    def rig(self) -> CameraRig:
        if self._rig is None:
            model, _ = self._require()
            self._rig = CameraRig(model, *self.image_size, self.camera_names)
        return self._rig

    @property
    def state(self) -> SimState:
        return SimState(*self._require())

    @property
    def target_pose(self) -> np.ndarray:
        """The last commanded TCP pose (the start pose after reset)."""
        return self._target.copy()

    @property
    def gripper_command(self) -> float:
        return self._gripper_command

    def set_arm_configuration(self, q: np.ndarray, gripper: float | None = None) -> None:
        """Teleport the arm to joint angles ``q`` and hold it there (tests and scene setup)."""
        model, data = self._require()
        state = SimState(model, data)
        q = np.asarray(q, dtype=float)
        for name, value in zip(robot.ARM_JOINTS, q, strict=False):
            state.set_joint_value(name, float(value))
        if gripper is not None:
            for name in robot.FINGER_JOINTS:
                state.set_joint_value(name, float(np.clip(gripper, 0.0, 1.0)) * robot.FINGER_TRAVEL)
            self._gripper_command = float(np.clip(gripper, 0.0, 1.0))
        data.qvel[:] = 0.0
        mujoco.mj_forward(model, data)
        self._q_goal = q.copy()
        self._target = state.tcp_pose()
        self.tracker.q_ref = q.copy()
        self.tracker.set_goal(q, self._gripper_command)

    def ground_truth(self) -> GroundTruth:
        return GroundTruth(self.model, self.data, self.scene, self.task)

    def success(self) -> bool:
        return bool(self.task.success(self.state, self.scene))

    def diagnostics(self) -> dict[str, Any]:
        return self.task.diagnostics(self.state, self.scene)

    def masks(self, camera: str) -> np.ndarray:
        """Instance label image (int32, 0 = background) of ``camera``; labels as in ground truth."""
        ids = self.rig.geom_ids(self.data, camera)
        out = np.zeros(ids.shape, dtype=np.int32)
        seen = ids >= 0
        out[seen] = self._labels[ids[seen]]
        return out

    def close(self) -> None:
        if self._rig is not None:
            self._rig.close()
            self._rig = None

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:
            pass
