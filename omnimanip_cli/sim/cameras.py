"""RGB-D cameras: placement on a sphere, pinhole intrinsics, OpenCV extrinsics, rendering.

Conventions (the same ``omnimanip init`` writes):
- K from MuJoCo's vertical fovy: fx = fy = (H/2) / tan(fovy/2), principal point ((W-1)/2, (H-1)/2);
- T_world_cam in OpenCV axes (x right, y down, z forward): R = cam_xmat @ diag(1, -1, -1);
- depth in metres along the optical axis, 0 where nothing was hit (far plane).
The third-person camera sits on a sphere around the workspace centre: azimuth 0 is on the +x side
(facing the robot), counter-clockwise seen from above; elevation 0 is level, 90 straight down.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import mujoco
import numpy as np

from omnimanip_cli.environment.protocol import CameraFrame
from omnimanip_cli.geometry.camera import intrinsics, opencv_from_mujoco_rotation
from omnimanip_cli.geometry.transforms import pose
from omnimanip_cli.sim.errors import SimConfigError

THIRD_PERSON = "third_person"
WRIST = "wrist"
MIN_IMAGE_SIDE = 64


@dataclass(frozen=True)
class CameraSpec:
    """Third-person camera on a sphere: degrees, metres, world frame."""

    azimuth_deg: float
    elevation_deg: float
    distance: float = 1.05
    target: tuple[float, float, float] = (0.52, 0.0, 0.05)
    fovy_deg: float = 45.0

    def __post_init__(self) -> None:
        if not 0.0 <= self.elevation_deg <= 90.0:
            raise SimConfigError(f"elevation: {self.elevation_deg} deg is outside 0..90")
        if self.distance <= 0.1:
            raise SimConfigError(f"distance: {self.distance} m is too close (> 0.1 m)")

    def pose_mjcf(self) -> tuple[np.ndarray, np.ndarray]:
        """Camera position and MJCF ``xyaxes`` (x right, y up; MuJoCo cameras look along -z)."""
        az, el = np.radians(self.azimuth_deg), np.radians(self.elevation_deg)
        back = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
        position = np.asarray(self.target) + self.distance * back
        right = np.array([-np.sin(az), np.cos(az), 0.0])  # horizontal, defined even at 90 deg
        up = np.cross(back, right)
        return position, np.concatenate([right, up])

    def to_json(self) -> dict:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(self).items()}


def check_image_size(size: tuple[int, int]) -> tuple[int, int]:
    width, height = int(size[0]), int(size[1])
    if width < MIN_IMAGE_SIDE or height < MIN_IMAGE_SIDE:
        raise SimConfigError(f"size: {width}x{height} is smaller than {MIN_IMAGE_SIDE}x{MIN_IMAGE_SIDE}")
    return width, height


def parse_size(text: str) -> tuple[int, int]:
    """'640x480' -> (640, 480)."""
    try:
        w, h = text.lower().split("x")
        return check_image_size((int(w), int(h)))
    except ValueError as exc:
        if isinstance(exc, SimConfigError):
            raise
        raise SimConfigError(f"size: {text!r} is not WIDTHxHEIGHT, e.g. 640x480") from None


def camera_extrinsics(model: mujoco.MjModel, data: mujoco.MjData, camera: str) -> np.ndarray:
    """T_world_cam (OpenCV axes) of a MuJoCo camera in the current state."""
    i = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
    R = opencv_from_mujoco_rotation(data.cam_xmat[i])
    return pose(R, data.cam_xpos[i])


class CameraRig:
    """Renders the named cameras of a model into CameraFrames (one EGL renderer, reused)."""

    def __init__(self, model: mujoco.MjModel, width: int, height: int, cameras: tuple[str, ...]) -> None:
        self.model = model
        self.width, self.height = check_image_size((width, height))
        self.cameras = cameras
        self._renderer: mujoco.Renderer | None = None
        self._far = float(model.vis.map.zfar * model.stat.extent)

    @property
    def renderer(self) -> mujoco.Renderer:
        if self._renderer is None:
            self._renderer = mujoco.Renderer(self.model, height=self.height, width=self.width)
        return self._renderer

    def K(self, camera: str) -> np.ndarray:
        i = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
        return intrinsics(self.width, self.height, float(self.model.cam_fovy[i]))

    def rgb(self, data: mujoco.MjData, camera: str) -> np.ndarray:
        r = self.renderer
        r.update_scene(data, camera=camera)
        return r.render().copy()

    def depth(self, data: mujoco.MjData, camera: str) -> np.ndarray:
        return self._render_depth(data, camera)

    def _render_depth(self, data: mujoco.MjData, camera: str, only: np.ndarray | None = None) -> np.ndarray:
        """Depth in metres, 0 where nothing is hit; with ``only`` (a bool per model geom), of those geoms alone."""
        r = self.renderer
        r.enable_depth_rendering()
        try:
            r.update_scene(data, camera=camera)
            if only is not None:
                scene, geom_type = r.scene, int(mujoco.mjtObj.mjOBJ_GEOM)
                for i in range(scene.ngeom):
                    g = scene.geoms[i]
                    if not (g.objtype == geom_type and only[g.objid]):
                        g.pos[:] = (0.0, 0.0, -1e4)  # out of every view
            depth = np.asarray(r.render(), dtype=np.float32).copy()
        finally:
            r.disable_depth_rendering()
        depth[depth >= 0.99 * self._far] = 0.0  # nothing hit: no reading
        return depth

    def geom_ids(self, data: mujoco.MjData, camera: str) -> np.ndarray:
        """Geom id per pixel, -1 where no geom is seen."""
        r = self.renderer
        r.enable_segmentation_rendering()
        try:
            r.update_scene(data, camera=camera)
            seg = np.asarray(r.render()).copy()
        finally:
            r.disable_segmentation_rendering()
        ids = seg[:, :, 0].astype(np.int32)
        ids[seg[:, :, 1] != int(mujoco.mjtObj.mjOBJ_GEOM)] = -1
        return ids

    def robot_depth(self, data: mujoco.MjData, camera: str, robot_geoms: np.ndarray) -> np.ndarray:
        """Depth of the robot's geoms alone (``robot_geoms``: a bool per model geom), 0 elsewhere: what a
        self-filter renders from the robot's model at its joint state, whatever stands in front."""
        return self._render_depth(data, camera, robot_geoms)

    def frame(self, data: mujoco.MjData, camera: str, robot_geoms: np.ndarray | None = None) -> CameraFrame:
        return CameraFrame(
            name=camera,
            rgb=self.rgb(data, camera),
            depth=self.depth(data, camera),
            K=self.K(camera),
            T_world_cam=camera_extrinsics(self.model, data, camera),
            robot_depth=None if robot_geoms is None else self.robot_depth(data, camera, robot_geoms),
        )

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
