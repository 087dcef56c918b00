"""A scripted Environment for executor tests, and plans built by hand (no solver involved).

The fake robot reaches every commanded pose at once; its gripper follows the command down to the
width of whatever is between the fingers. What is there is scripted per close (``holds``), and a
drop can be scripted (``drop_when``). Observations ray-cast the scene's meshes (tests.raycast).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import trimesh

from omnimanip_cli.artifacts.models import Grasp, PlanStep
from omnimanip_cli.artifacts.trajectory import PHASES, Trajectory
from omnimanip_cli.environment.episode import ExecutionPlan, ObjectSpec
from omnimanip_cli.environment.protocol import Environment, EnvironmentError_, Observation
from omnimanip_cli.geometry.transforms import pose
from tests.raycast import render

DOWN = np.diag([1.0, -1.0, -1.0])  # TCP z pointing down
EYES = [np.array([1.2, 0.3, 0.6]), np.array([0.4, -0.6, 0.6])]


class FakeEnvironment(Environment):
    def __init__(self, holds: list[bool] | None = None, object_opening: float = 0.4,
                 unreachable: Callable[[np.ndarray], bool] | None = None,
                 scene: dict[str, tuple[trimesh.Trimesh, np.ndarray]] | None = None) -> None:
        self.holds = list(holds) if holds is not None else [True]
        self.object_opening = object_opening
        self.unreachable = unreachable
        self.scene = scene or {}
        self.commands: list[tuple[np.ndarray, float]] = []
        self.hints: list[np.ndarray | None] = []  # per command: the joint hint handed before it
        self._hint: np.ndarray | None = None
        self.observations = 0
        self.closed = False
        self.drop_when: Callable[[np.ndarray], bool] | None = None  # of the TCP pose: the object falls out
        self.moves: list[tuple[float, str, np.ndarray]] = []  # (time, object, new pose): scripted pushes
        self._t = 0.0
        self._pose = pose(DOWN, [0.4, 0.0, 0.4])
        self._command = 1.0
        self._opening = 1.0
        self._holding = False
        self._attached: tuple[str, np.ndarray] | None = None
        self._closes = 0

    def reset(self, seed: int) -> Observation:
        return self.observe()

    def observe(self) -> Observation:
        self.observations += 1
        if not self.scene:
            return Observation("fake", {}, time=self._t)
        return render("fake", list(self.scene.values()), EYES)

    def command(self, ee_pose_target: np.ndarray, gripper: float) -> None:
        T = np.asarray(ee_pose_target, float)
        if self.unreachable is not None and self.unreachable(T):
            raise EnvironmentError_(f"IK failed: {np.round(T[:3, 3], 3).tolist()} is out of reach")
        self.commands.append((T.copy(), float(gripper)))
        self.hints.append(self._hint)
        self._hint = None
        if gripper < self._command - 1e-9 and self._command >= 0.999:  # a close begins
            self._holding = self.holds[min(self._closes, len(self.holds) - 1)]
            self._closes += 1
            near = [n for n, (_, To) in self.scene.items() if np.linalg.norm(To[:3, 3] - T[:3, 3]) < 0.05]
            self._attached = (near[0], np.linalg.inv(T) @ self.scene[near[0]][1]) if near and self._holding \
                else None
        if gripper > self._command + 1e-9 and gripper > 0.5:  # opening: let go
            self._holding = False
            self._attached = None
        self._pose, self._command = T.copy(), float(gripper)
        if self._attached is not None:  # a held object moves with the hand
            name, T_tcp_object = self._attached
            self.scene[name] = (self.scene[name][0], T @ T_tcp_object)

    def hint_joints(self, q: np.ndarray) -> None:
        self._hint = np.asarray(q, float).copy()

    def step(self, seconds: float) -> None:
        self._t += seconds
        for t, name, T in list(self.moves):
            if self._t >= t:
                self.scene[name] = (self.scene[name][0], T)
                self.moves.remove((t, name, T))
        if self.drop_when is not None and self._holding and self.drop_when(self._pose):
            self._holding = False
            self._attached = None
        floor = self.object_opening if self._holding else 0.0
        self._opening = max(self._command, floor)

    @property
    def time(self) -> float:
        return self._t

    def ee_pose(self) -> np.ndarray:
        return self._pose.copy()

    def gripper_state(self) -> float:
        return self._opening

    def close(self) -> None:
        self.closed = True


def waypoint(stage: int, phase: str, position: list[float], gripper: float) -> tuple:
    return stage, PHASES.index(phase), pose(DOWN, position), gripper


def pick_and_place_plan(object_xy: tuple[float, float] = (0.5, 0.0), target_xy: tuple[float, float] = (0.5, 0.2),
                        objects: dict[str, ObjectSpec] | None = None, dt: float = 0.1) -> ExecutionPlan:
    """Stage 0: grasp 'block' at object_xy (approach, pre-grasp, grasp, close, lift); stage 1: place it on
    'pad' at target_xy (transport, pre-target, target, release, retreat)."""
    ox, oy = object_xy
    tx, ty = target_xy
    rows = [
        waypoint(0, "approach", [ox, oy, 0.30], 1.0),
        waypoint(0, "pre_grasp", [ox, oy, 0.12], 1.0),
        waypoint(0, "grasp", [ox, oy, 0.02], 1.0),
        waypoint(0, "close", [ox, oy, 0.02], 0.0),
        waypoint(0, "lift", [ox, oy, 0.10], 0.0),
        waypoint(1, "transport", [tx, ty, 0.15], 0.0),
        waypoint(1, "pre_target", [tx, ty, 0.08], 0.0),
        waypoint(1, "target", [tx, ty, 0.045], 0.0),
        waypoint(1, "release", [tx, ty, 0.045], 1.0),
        waypoint(1, "retreat", [tx, ty, 0.15], 1.0),
    ]
    n = len(rows)
    traj = Trajectory(times=np.arange(n) * dt, T_world_tcp=np.stack([r[2] for r in rows]),
                      gripper=np.array([r[3] for r in rows], float), stage=np.array([r[0] for r in rows]),
                      phase=np.array([r[1] for r in rows])).validate()
    T_block = pose(np.eye(3), [ox, oy, 0.0])
    T_tcp_object = np.linalg.inv(rows[2][2]) @ T_block
    grasp = Grasp(object="block", instance_id=1, T_world_tcp=rows[2][2].tolist(), T_tcp_object=T_tcp_object.tolist(),
                  width=0.03, approach=[0.0, 0.0, -1.0], score=1.0)
    steps = [
        PlanStep(stage_index=0, action="grasp", grasp=grasp, T_tcp_object=T_tcp_object.tolist(),
                 held_object="block", target=rows[4][2].tolist(), gripper="close", waypoints=[0, 4]),
        PlanStep(stage_index=1, action="place", grasp=grasp, T_tcp_object=T_tcp_object.tolist(),
                 held_object="block", target=rows[7][2].tolist(), gripper="open", waypoints=[5, 9]),
    ]
    return ExecutionPlan(steps=steps, trajectory=traj, passive=["block", "pad"], objects=objects or {},
                         plane=(np.array([0.0, 0.0, 1.0]), 0.0))


def block_mesh() -> trimesh.Trimesh:
    box = trimesh.creation.box(extents=[0.05, 0.03, 0.04])
    box.apply_translation([0, 0, 0.02])
    return box


def pad_mesh() -> trimesh.Trimesh:
    """A low L-shaped tray (not symmetric, so its yaw is observable)."""
    base = trimesh.creation.box(extents=[0.12, 0.10, 0.02])
    base.apply_translation([0, 0, 0.01])
    wall = trimesh.creation.box(extents=[0.02, 0.10, 0.04])
    wall.apply_translation([0.05, 0, 0.04])
    return trimesh.util.concatenate([base, wall])


def spec(label: str, mesh: trimesh.Trimesh, T: np.ndarray, symmetry: str = "none") -> ObjectSpec:
    return ObjectSpec(label, np.asarray(mesh.vertices), np.asarray(mesh.faces), symmetry, T)
