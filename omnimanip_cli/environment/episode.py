"""What the executor follows (a plan with its trajectory and the objects it assumed) and what it records.

``ExecutionPlan`` is built by the execute stage from solve/plan.json, solve/trajectory.npz, the task
plan's passive objects and the canonical meshes and poses; a re-plan builds a new one from a fresh
observation. ``EpisodeLog`` collects, per control tick, the commanded and sensed TCP and gripper, and
per tracker update the tracked (and, in simulation, the true) object poses; ``arrays()`` is log.npz.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from omnimanip_cli.artifacts.models import PlanStep
from omnimanip_cli.artifacts.trajectory import Trajectory


@dataclass
class ObjectSpec:
    """A task object as the plan perceived it: its canonical mesh and pose (canonical -> world)."""

    label: str
    vertices: np.ndarray  # (V, 3) canonical frame
    faces: np.ndarray  # (F, 3)
    symmetry: str
    T_world_object: np.ndarray


@dataclass
class ExecutionPlan:
    steps: list[PlanStep]
    trajectory: Trajectory
    passive: list[str | None]  # per stage: the object its targets are defined on (grasped, placed on, pressed)
    objects: dict[str, ObjectSpec]
    plane: tuple[np.ndarray, float] | None = None  # the support plane n.x + offset = 0
    others: dict[str, ObjectSpec] = field(default_factory=dict)  # the other perceived objects: not tracked

    def __post_init__(self) -> None:
        if len(self.passive) != len(self.steps):
            raise ValueError(f"{len(self.passive)} passive objects for {len(self.steps)} plan steps")
        stages = set(np.unique(self.trajectory.stage).tolist())
        unknown = sorted(stages - set(range(len(self.steps))))
        if unknown:
            raise ValueError(f"trajectory waypoints of stages {unknown} that the plan does not have")

    @property
    def stage_count(self) -> int:
        return len(self.steps)


def _stack(rows: list[np.ndarray], shape: tuple[int, ...], dtype: type = np.float64) -> np.ndarray:
    return np.asarray(rows, dtype=dtype) if rows else np.zeros((0, *shape), dtype)


@dataclass
class EpisodeLog:
    # per control tick
    time: list[float] = field(default_factory=list)
    T_tcp: list[np.ndarray] = field(default_factory=list)
    T_command: list[np.ndarray] = field(default_factory=list)
    T_target: list[np.ndarray] = field(default_factory=list)
    gripper_command: list[float] = field(default_factory=list)
    gripper_state: list[float] = field(default_factory=list)
    stage: list[int] = field(default_factory=list)
    phase: list[int] = field(default_factory=list)
    plan: list[int] = field(default_factory=list)
    # per tracker update, keyed by object label (the objects may change with a re-plan)
    track_time: list[float] = field(default_factory=list)
    track_pose: list[dict[str, np.ndarray]] = field(default_factory=list)
    track_seen: list[dict[str, bool]] = field(default_factory=list)
    true_pose: list[dict[str, np.ndarray]] = field(default_factory=list)  # simulation only
    track_error_mm: list[dict[str, float]] = field(default_factory=list)
    # camera images, every ``frame_interval`` seconds, half resolution
    frame_time: list[float] = field(default_factory=list)
    frames: dict[str, list[np.ndarray]] = field(default_factory=dict)
    # events: replans, re-targets, failed checks, devices
    event_time: list[float] = field(default_factory=list)
    event: list[str] = field(default_factory=list)

    def note(self, time: float, text: str) -> None:
        self.event_time.append(float(time))
        self.event.append(text)

    def objects(self) -> list[str]:
        names: list[str] = []
        for row in self.track_pose:
            names += [n for n in row if n not in names]
        return names

    def _per_object(self, rows: list[dict], names: list[str], shape: tuple[int, ...], fill: object,
                    dtype: type) -> np.ndarray:
        out = np.full((len(rows), len(names), *shape), fill, dtype=dtype)
        for i, row in enumerate(rows):
            for j, n in enumerate(names):
                if n in row:
                    out[i, j] = row[n]
        return out

    def arrays(self) -> dict[str, np.ndarray]:
        names = self.objects()
        nan = float("nan")
        out = {
            "objects": np.asarray(names, dtype=str) if names else np.zeros(0, dtype="<U1"),
            "time": _stack(self.time, ()),
            "T_tcp": _stack(self.T_tcp, (4, 4)),
            "T_command": _stack(self.T_command, (4, 4)),
            "T_target": _stack(self.T_target, (4, 4)),
            "gripper_command": _stack(self.gripper_command, ()),
            "gripper_state": _stack(self.gripper_state, ()),
            "stage": _stack(self.stage, (), np.int64),
            "phase": _stack(self.phase, (), np.int64),
            "plan": _stack(self.plan, (), np.int64),
            "track_time": _stack(self.track_time, ()),
            "track_pose": self._per_object(self.track_pose, names, (4, 4), nan, np.float64),
            "track_seen": self._per_object(self.track_seen, names, (), False, np.bool_),
            "track_error_mm": self._per_object(self.track_error_mm, names, (), nan, np.float64),
            "frame_time": _stack(self.frame_time, ()),
        }
        order = np.argsort(np.asarray(self.event_time, float), kind="stable")
        out["event_time"] = _stack([self.event_time[i] for i in order], ())
        out["event"] = np.asarray([self.event[i] for i in order], dtype=str) if self.event else np.zeros(0, "<U1")
        if self.true_pose:
            out["true_pose"] = self._per_object(self.true_pose, names, (4, 4), nan, np.float64)
        for cam, images in self.frames.items():
            out[f"frame_{cam}"] = np.asarray(images, dtype=np.uint8)
        return out
