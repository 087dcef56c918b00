"""solve/trajectory.npz: the typed waypoint artifact execute follows.

Arrays (N waypoints):
- ``times`` (N,) float64, seconds from the start, strictly increasing;
- ``T_world_tcp`` (N, 4, 4) float64, the TCP pose per waypoint (world frame, rigid);
- ``gripper`` (N,) float64, the gripper command per waypoint, 0 closed .. 1 fully open (the protocol's);
- ``stage`` (N,) int64, the task stage index each waypoint belongs to;
- ``phase`` (N,) int64, an index into ``PHASES`` (approach, pre-grasp, grasp, ...);
- optionally ``q`` (N, 7) float64, joint positions the planner found for each waypoint (IK warm starts).
A reader checks every array's presence, shape, dtype and finiteness and names the field at fault.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from omnimanip_cli.artifacts.io import check_array, write_bytes_atomic
from omnimanip_cli.errors import BadInputError

PHASES: tuple[str, ...] = ("approach", "pre_grasp", "grasp", "close", "lift", "transport", "pre_target", "target",
                           "motion", "release", "retreat", "hold")


@dataclass
class Trajectory:
    times: np.ndarray
    T_world_tcp: np.ndarray
    gripper: np.ndarray
    stage: np.ndarray
    phase: np.ndarray
    q: np.ndarray | None = None

    def __len__(self) -> int:
        return int(len(self.times))

    def validate(self, path: Path | None = None) -> Trajectory:
        n = len(self.times)
        check_array(self.times, path=path, field="times", ndim=1, finite=True)
        check_array(self.T_world_tcp, path=path, field="T_world_tcp", shape=(n, 4, 4), finite=True)
        check_array(self.gripper, path=path, field="gripper", shape=(n,), finite=True)
        check_array(self.stage, path=path, field="stage", shape=(n,))
        check_array(self.phase, path=path, field="phase", shape=(n,))
        if self.q is not None:
            check_array(self.q, path=path, field="q", shape=(n, 7), finite=True)
        if n == 0:
            raise BadInputError(path, "has no waypoints", field="times")
        if n > 1 and np.any(np.diff(self.times) <= 0):
            raise BadInputError(path, "times must increase strictly", field="times")
        if np.any((self.gripper < 0) | (self.gripper > 1)):
            raise BadInputError(path, "gripper commands must lie in 0..1", field="gripper")
        R = self.T_world_tcp[:, :3, :3]
        if np.any(np.abs(R @ np.transpose(R, (0, 2, 1)) - np.eye(3)) > 1e-4) or \
                np.any(np.abs(self.T_world_tcp[:, 3] - [0, 0, 0, 1]) > 1e-9):
            raise BadInputError(path, "every pose must be rigid (orthonormal rotation, last row 0 0 0 1)",
                                field="T_world_tcp")
        if np.any((self.phase < 0) | (self.phase >= len(PHASES))):
            raise BadInputError(path, f"phase indices must lie in 0..{len(PHASES) - 1}", field="phase")
        return self

    def indices(self, stage: int) -> np.ndarray:
        return np.flatnonzero(self.stage == stage)


def write_trajectory(path: Path, traj: Trajectory) -> None:
    import io

    traj.validate(path)
    arrays = dict(times=traj.times.astype(np.float64), T_world_tcp=traj.T_world_tcp.astype(np.float64),
                  gripper=traj.gripper.astype(np.float64), stage=traj.stage.astype(np.int64),
                  phase=traj.phase.astype(np.int64))
    if traj.q is not None:
        arrays["q"] = traj.q.astype(np.float64)
    buf = io.BytesIO()
    np.savez_compressed(buf, **arrays)
    write_bytes_atomic(Path(path), buf.getvalue())


def read_trajectory(path: Path) -> Trajectory:
    path = Path(path)
    if not path.is_file():
        raise BadInputError(path, "file not found")
    try:
        with np.load(path, allow_pickle=False) as z:
            files = set(z.files)
            missing = [k for k in ("times", "T_world_tcp", "gripper", "stage", "phase") if k not in files]
            if missing:
                raise BadInputError(path, f"missing array (has {sorted(files)})", field=missing[0])
            traj = Trajectory(times=z["times"].astype(np.float64), T_world_tcp=z["T_world_tcp"].astype(np.float64),
                              gripper=z["gripper"].astype(np.float64), stage=z["stage"].astype(np.int64),
                              phase=z["phase"].astype(np.int64), q=z["q"].astype(np.float64) if "q" in files else None)
    except BadInputError:
        raise
    except Exception as e:
        raise BadInputError(path, f"cannot read NPZ ({e})") from e
    return traj.validate(path)
