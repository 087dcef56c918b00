"""Environment protocol.

The pipeline talks only to this interface; the MuJoCo world in ``omnimanip_cli.sim`` is one
implementation, a real robot adapter is another. Poses are 4x4 homogeneous matrices in the world
frame (metres); cameras use OpenCV axes (x right, y down, z forward).

The TCP (tool centre point) is the point midway between the two finger pads' centres. Its frame: z is
the approach direction (out of the palm, towards the fingertips), y the direction the fingers close
along (the line joining the pads), x = y cross z. The gripper command and state are the opening as a
fraction of the full stroke: 0 = closed (pads touching, or squeezing whatever is between them with the
hand's force limit), 1 = fully open (the Panda's 8 cm). ``command`` returns at once; ``step`` moves.
"""

from __future__ import annotations

import abc
from dataclasses import dataclass, field

import numpy as np

FULL_OPENING_M = 0.08  # the distance between the pads at gripper opening 1 (the Panda's stroke)


class EnvironmentError_(RuntimeError):
    """Raised by an environment for a command it cannot carry out (e.g. an unreachable pose)."""


@dataclass
class CameraFrame:
    """One RGB-D image with its camera model, in the form ``omnimanip init`` writes."""

    name: str
    rgb: np.ndarray  # (H, W, 3) uint8
    depth: np.ndarray  # (H, W) float32 metres along the optical axis; 0 = no reading
    K: np.ndarray  # (3, 3) intrinsics
    T_world_cam: np.ndarray  # (4, 4) camera pose in the world, OpenCV axes
    # (H, W) float32 metres: the robot's own body alone as this camera would see it, from the robot's
    # model at its sensed joint state (what a URDF self-filter renders); 0 where no part of the robot
    # lies on the pixel's ray. None: the environment has no robot model, and the pipeline tells the
    # robot apart from geometry alone.
    robot_depth: np.ndarray | None = None

    @property
    def width(self) -> int:
        return int(self.rgb.shape[1])

    @property
    def height(self) -> int:
        return int(self.rgb.shape[0])


@dataclass
class Observation:
    """Everything an environment shows the pipeline at one instant."""

    instruction: str
    cameras: dict[str, CameraFrame]
    time: float = 0.0
    extra: dict[str, object] = field(default_factory=dict)


class Environment(abc.ABC):
    """A robot (real or simulated) with RGB-D cameras, commanded by end-effector pose."""

    @abc.abstractmethod
    def reset(self, seed: int) -> Observation:
        """Start a new episode from ``seed`` and return the first observation."""

    @abc.abstractmethod
    def observe(self) -> Observation:
        """RGB-D of every camera now."""

    @abc.abstractmethod
    def command(self, ee_pose_target: np.ndarray, gripper: float) -> None:
        """Set the end-effector (TCP) pose target (4x4, world) and the gripper opening (0 closed .. 1 open).

        Raises ``EnvironmentError_`` when the target is unreachable.
        """

    def hint_joints(self, q: np.ndarray) -> None:
        """The planned arm joint angles (7, radians) of the pose the next ``command`` sends, for that command
        only: an environment that solves its own IK may warm-start from them, keeping the arm on the branch
        the planner checked the whole trajectory on. The default ignores them."""
        del q

    @abc.abstractmethod
    def step(self, seconds: float) -> None:
        """Advance time by ``seconds`` while tracking the last command."""

    @property
    @abc.abstractmethod
    def time(self) -> float:
        """Seconds since reset."""

    @abc.abstractmethod
    def ee_pose(self) -> np.ndarray:
        """Current TCP pose (4x4, world)."""

    @abc.abstractmethod
    def gripper_state(self) -> float:
        """Current gripper opening, 0 closed .. 1 open."""

    @abc.abstractmethod
    def close(self) -> None:
        """Release whatever the environment holds (renderers, connections); safe to call twice."""
