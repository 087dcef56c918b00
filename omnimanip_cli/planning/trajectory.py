"""Trajectory assembly: segments of reference TCP poses -> timed waypoints (artifacts/trajectory.py).

A segment is one stop-to-stop move (approach, descent, lift, an articulated motion, ...) or a hold (a
gripper ramp, a pause). A move's path is resampled every ``resample`` metres; free-space moves (tolerance
> 0) have their positions smoothed by the QP of planning/smoothing.py (fixed ends, workspace bounds,
keep-out half-spaces from the nearest obstacle surface), then the move is timed by its speeds with a smooth
start and stop (3s^2 - 2s^3, as the scripted motions that work in this simulator) and sampled every ``dt``;
orientations are interpolated on SO(3) (slerp between the path's reference orientations).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from omnimanip_cli.artifacts.trajectory import PHASES, Trajectory
from omnimanip_cli.geometry.transforms import matrix_from_quat, pose, quat_from_matrix, rotation_angle, slerp
from omnimanip_cli.planning.config import TrajectoryParams
from omnimanip_cli.planning.smoothing import HalfSpaces, smooth_positions

# nearest obstacle surface points (M, 3) and distances (M,) for query points (M, 3)
Closest = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]


@dataclass
class Segment:
    poses: list[np.ndarray]  # reference TCP poses; the first is where the previous segment ended
    phase: str
    stage: int
    gripper: tuple[float, float]  # command at the start and the end (ramped linearly)
    speed: float = 0.1  # m/s
    turn_speed: float = 0.8  # rad/s
    tolerance: float = 0.0  # how far smoothing may move an interior point, m (0: follow exactly)
    seconds: float | None = None  # a hold: stay at poses[-1] this long
    keepout: Closest | None = None  # obstacles to keep the TCP from (free-space moves)

    def __post_init__(self) -> None:
        if self.phase not in PHASES:
            raise ValueError(f"unknown phase {self.phase!r}")


def hold(T: np.ndarray, phase: str, stage: int, seconds: float, gripper: tuple[float, float]) -> Segment:
    return Segment([T, T], phase, stage, gripper, seconds=seconds)


def _resample(poses: list[np.ndarray], spacing: float, turn_spacing: float = np.radians(3.0),
              ) -> tuple[np.ndarray, np.ndarray]:
    """Positions (N, 3) and quaternions (N, 4) along the poses, at most ``spacing`` apart (and
    ``turn_spacing`` in rotation), the reference poses kept."""
    P, Q = [poses[0][:3, 3]], [quat_from_matrix(poses[0][:3, :3])]
    for A, B in zip(poses[:-1], poses[1:], strict=True):
        qa, qb = quat_from_matrix(A[:3, :3]), quat_from_matrix(B[:3, :3])
        if np.dot(qa, qb) < 0:
            qb = -qb
        n = max(1, int(np.ceil(max(np.linalg.norm(B[:3, 3] - A[:3, 3]) / spacing,
                                   rotation_angle(A[:3, :3], B[:3, :3]) / turn_spacing))))
        for s in np.linspace(0.0, 1.0, n + 1)[1:]:
            P.append(A[:3, 3] + s * (B[:3, 3] - A[:3, 3]))
            Q.append(slerp(qa, qb, s))
    return np.asarray(P), np.asarray(Q)


def keepout_halfspaces(points: np.ndarray, closest: Closest, distance: float) -> HalfSpaces:
    """n . x >= n . c + distance for each interior point within twice ``distance`` of an obstacle surface c,
    n pointing from c to the point (the QP relaxes any the reference breaks)."""
    if len(points) < 3 or distance <= 0:
        return HalfSpaces.none()
    inner = np.arange(1, len(points) - 1)
    c, d = closest(points[inner])
    near = (d < 2 * distance) & (d > 1e-6)
    idx = inner[near]
    if not len(idx):
        return HalfSpaces.none()
    n = (points[idx] - c[near]) / d[near][:, None]
    return HalfSpaces(idx, n, np.einsum("ij,ij->i", n, c[near]) + distance)


def _time_samples(P: np.ndarray, Q: np.ndarray, speed: float, turn_speed: float, dt: float,
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Samples every ``dt`` along the path with a smooth start and stop: positions (n, 3), rotations (n, 3, 3);
    the first sample is the path's second point in time (the start is the previous segment's end)."""
    step_len = np.linalg.norm(np.diff(P, axis=0), axis=1)
    step_ang = np.array([2.0 * np.arccos(min(1.0, abs(float(np.dot(a, b))))) for a, b in zip(Q[:-1], Q[1:],
                                                                                              strict=True)])
    u = np.concatenate([[0.0], np.cumsum(step_len / speed + step_ang / turn_speed)])
    n = max(1, int(np.ceil(u[-1] / dt)))
    s = np.arange(1, n + 1) / n
    s = (3 * s**2 - 2 * s**3) * u[-1]
    j = np.clip(np.searchsorted(u, s, side="right") - 1, 0, len(u) - 2)
    span = np.maximum(u[j + 1] - u[j], 1e-12)
    f = np.clip((s - u[j]) / span, 0.0, 1.0)
    pos = P[j] + f[:, None] * (P[j + 1] - P[j])
    rot = np.stack([matrix_from_quat(slerp(Q[a], Q[a + 1] if np.dot(Q[a], Q[a + 1]) >= 0 else -Q[a + 1], fa))
                    for a, fa in zip(j, f, strict=True)])
    return pos, rot


def assemble(segments: list[Segment], params: TrajectoryParams, table_z: float) -> Trajectory:
    """The timed trajectory of the segments, in order."""
    if not segments:
        raise ValueError("no segments")
    dt = params.dt
    lower = np.asarray(params.workspace_min, float) + [0.0, 0.0, table_z]
    upper = np.asarray(params.workspace_max, float) + [0.0, 0.0, table_z]
    first = segments[0].poses[0]
    Ts, grip, stage, phase = [first], [segments[0].gripper[0]], [segments[0].stage], [PHASES.index(segments[0].phase)]
    for seg in segments:
        ph = PHASES.index(seg.phase)
        if seg.seconds is not None:
            n = max(1, int(np.ceil(seg.seconds / dt)))
            for k in range(1, n + 1):
                Ts.append(seg.poses[-1])
                grip.append(seg.gripper[0] + (seg.gripper[1] - seg.gripper[0]) * k / n)
                stage.append(seg.stage)
                phase.append(ph)
            continue
        P, Q = _resample(seg.poses, params.resample)
        if len(P) < 2:
            continue
        if params.smoothing and seg.tolerance > 0 and len(P) >= 3:
            tol = np.full(len(P), seg.tolerance)
            keep = keepout_halfspaces(P, seg.keepout, params.keepout) if seg.keepout else HalfSpaces.none()
            P = smooth_positions(P, tol, lower, upper, keep)
        pos, rot = _time_samples(P, Q, seg.speed, seg.turn_speed, dt)
        n = len(pos)
        for k in range(n):
            Ts.append(pose(rot[k], pos[k]))
            grip.append(seg.gripper[0] + (seg.gripper[1] - seg.gripper[0]) * (k + 1) / n)
            stage.append(seg.stage)
            phase.append(ph)
    N = len(Ts)
    return Trajectory(times=np.arange(N) * dt, T_world_tcp=np.stack(Ts), gripper=np.clip(np.asarray(grip), 0, 1),
                      stage=np.asarray(stage, np.int64), phase=np.asarray(phase, np.int64))
