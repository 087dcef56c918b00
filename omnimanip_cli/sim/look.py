"""The wrist camera's look at the workspace for a capture (the paper's first-person view of the manipulation area).

At the home pose the wrist camera looks down and back, at bare table in front of the robot's base. For a
capture the hand is turned so that the wrist camera looks at the workspace centre from the robot's side,
from ``elevation_deg`` above the table plane and ``distance`` away. The arm configuration comes from the
same IK as every command; the first of the candidate views that the arm reaches within its joint limits is
taken, so one scene always gets the same view. The capture places the arm there kinematically (a capture is
instantaneous: no physics step, nothing in the scene moves) and an episode still starts from home.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from omnimanip_cli.geometry.transforms import pose
from omnimanip_cli.robot import panda as robot
from omnimanip_cli.robot.errors import IKError
from omnimanip_cli.sim.cameras import WRIST, camera_extrinsics
from omnimanip_cli.sim.errors import SimError

if TYPE_CHECKING:
    from omnimanip_cli.sim.environment import SimEnvironment

# (elevation deg, distance m), tried in order: high enough to see into open tops and over a cabinet, far
# enough that the 75-degree wrist view spans the table's task area
LOOK_CANDIDATES: tuple[tuple[float, float], ...] = (
    (65.0, 0.60), (60.0, 0.60), (70.0, 0.60), (65.0, 0.55), (65.0, 0.65), (60.0, 0.65), (70.0, 0.55),
)


@dataclass(frozen=True)
class WristView:
    """The view a look configuration gives: where the camera is, and the arm joints that put it there."""

    elevation_deg: float
    distance: float
    q: np.ndarray  # (7,) arm joints
    T_world_cam: np.ndarray  # 4x4, OpenCV axes

    def to_json(self) -> dict:
        return {"elevation_deg": self.elevation_deg, "distance": self.distance,
                "arm_q": [round(float(v), 6) for v in self.q],
                "camera_position": [round(float(v), 4) for v in self.T_world_cam[:3, 3]]}


def camera_looking_at(target: np.ndarray, elevation_deg: float, distance: float) -> np.ndarray:
    """T_world_cam (OpenCV: x right, y down, z forward) on the robot's side (-x) of ``target``, looking at it,
    image rows upright (image x along world -y)."""
    e = np.radians(elevation_deg)
    back = np.array([-np.cos(e), 0.0, np.sin(e)])
    forward = -back
    right = np.array([0.0, -1.0, 0.0])
    down = np.cross(forward, right)
    return pose(np.stack([right, down, forward], axis=1), np.asarray(target, float) + distance * back)


def wrist_view(env: SimEnvironment, target: np.ndarray | None = None) -> WristView:
    """The first candidate view of ``target`` (default: the scene's workspace centre) the arm reaches.

    The wrist camera's mounting (TCP to camera) is read from the model in its current state, so a change to
    the hand's model carries over. Raises SimError when no candidate is reachable."""
    model, data = env.model, env.data
    T_tcp_cam = np.linalg.inv(env.state.tcp_pose()) @ camera_extrinsics(model, data, WRIST)
    centre = np.asarray(env.scene.workspace_center if target is None else target, dtype=float)
    reasons = []
    for elevation, distance in LOOK_CANDIDATES:
        T_cam = camera_looking_at(centre, elevation, distance)
        try:
            q = env.ik.solve(T_cam @ np.linalg.inv(T_tcp_cam), robot.HOME_Q).q
        except IKError as exc:
            reasons.append(f"{elevation:g} deg at {distance:g} m: {str(exc).split(';')[0]}")
            continue
        return WristView(elevation, distance, q, T_cam)
    raise SimError(f"no wrist-camera look at {np.round(centre, 3).tolist()} is reachable: " + "; ".join(reasons))
