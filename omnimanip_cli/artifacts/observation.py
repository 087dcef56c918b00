"""The observation folder: what `omnimanip init` and `omnimanip sim capture` write, and its checks.

Layout: task.json, camera_<cam>.json (K, T_world_cam, width, height), rgb_<cam>.png, depth_<cam>.npz
(key ``depth``, float32 metres; 0 or NaN = no reading); optional robot_depth_<cam>.npz (key ``depth``:
the robot's own body alone rendered from its model at its joint state, 0 where no robot part lies).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from omnimanip_cli.artifacts.io import check_array, read_image, read_npz, write_npz_atomic, write_png_atomic
from omnimanip_cli.artifacts.models import CameraArtifact, TaskArtifact
from omnimanip_cli.artifacts.store import read_artifact, write_artifact
from omnimanip_cli.environment.protocol import CameraFrame, Observation
from omnimanip_cli.errors import BadInputError

MAX_PLAUSIBLE_MEDIAN_DEPTH_M = 20.0


def observation_files(obs_dir: Path, cameras: list[str]) -> list[Path]:
    files = [obs_dir / "task.json"]
    for cam in cameras:
        files += [obs_dir / f"camera_{cam}.json", obs_dir / f"rgb_{cam}.png", obs_dir / f"depth_{cam}.npz"]
    return files


def validate_camera_model(K: np.ndarray, T: np.ndarray, *, path: Path | None) -> None:
    K = np.asarray(K, dtype=float)
    T = np.asarray(T, dtype=float)
    check_array(K, path=path, field="K", shape=(3, 3), finite=True)
    check_array(T, path=path, field="T_world_cam", shape=(4, 4), finite=True)
    if K[0, 0] <= 0 or K[1, 1] <= 0:
        raise BadInputError(path, f"focal lengths must be positive (fx={K[0, 0]}, fy={K[1, 1]})", field="K")
    R = T[:3, :3]
    if (not np.allclose(R.T @ R, np.eye(3), atol=1e-4) or abs(np.linalg.det(R) - 1.0) > 1e-4
            or not np.allclose(T[3], [0, 0, 0, 1], atol=1e-9)):
        raise BadInputError(path, "not a rigid transform (rotation must be orthonormal with det +1, "
                            "last row 0 0 0 1)", field="T_world_cam")


def validate_depth(depth: np.ndarray, *, path: Path | None, field: str = "depth") -> np.ndarray:
    """Depth in metres with NaN replaced by 0 (no reading); refuses empty or implausible maps."""
    check_array(depth, path=path, field=field, ndim=2)
    d = np.asarray(depth, dtype=np.float32).copy()
    if np.isinf(d).any():
        raise BadInputError(path, "depth contains infinite values", field=field)
    d[np.isnan(d)] = 0.0
    if (d < 0).any():
        raise BadInputError(path, "depth contains negative values", field=field)
    valid = d > 0
    if not valid.any():
        raise BadInputError(path, "depth has no valid reading (all zero or NaN)", field=field)
    med = float(np.median(d[valid]))
    if med > MAX_PLAUSIBLE_MEDIAN_DEPTH_M:
        raise BadInputError(path, f"median depth is {med:.1f} m, implausible for a tabletop: depth in "
                            "millimetres? use --depth-scale 0.001 or a 16-bit PNG in mm", field=field)
    return d


def validate_robot_depth(robot_depth: np.ndarray, shape: tuple[int, ...], *, path: Path | None,
                         field: str) -> np.ndarray:
    """The robot's model depth: the camera's image size, finite, metres, 0 where no robot part lies."""
    d = np.asarray(robot_depth)
    if d.shape != tuple(shape):
        raise BadInputError(path, f"robot depth is {d.shape[1] if d.ndim > 1 else '?'}x{d.shape[0]} but the "
                            f"depth image is {shape[1]}x{shape[0]}", field=field)
    if not np.issubdtype(d.dtype, np.floating) or not np.isfinite(d).all() or (d < 0).any():
        raise BadInputError(path, "robot depth must be finite metres >= 0 (0 = no robot part on the ray)",
                            field=field)
    return d.astype(np.float32)


def write_observation(run_dir: Path, obs: Observation, *, source: str = "capture") -> None:
    """Write RUN/observation/ after checking every camera; nothing is written when a check fails."""
    obs_dir = Path(run_dir) / "observation"
    checked: list[tuple[CameraFrame, np.ndarray]] = []
    for name, frame in obs.cameras.items():
        if not name.replace("_", "").replace("-", "").isalnum():
            raise BadInputError(None, f"camera name {name!r} must be letters, digits, '-' or '_'", field="camera")
        rgb = np.asarray(frame.rgb)
        check_array(rgb, path=None, field=f"rgb[{name}]", ndim=3)
        if rgb.shape[2] != 3 or rgb.dtype != np.uint8:
            raise BadInputError(None, f"expected (H, W, 3) uint8, got {rgb.shape} {rgb.dtype}", field=f"rgb[{name}]")
        depth = validate_depth(frame.depth, path=None, field=f"depth[{name}]")
        if depth.shape != rgb.shape[:2]:
            raise BadInputError(None, f"depth is {depth.shape[1]}x{depth.shape[0]} but RGB is "
                                f"{rgb.shape[1]}x{rgb.shape[0]}", field=f"depth[{name}]")
        validate_camera_model(frame.K, frame.T_world_cam, path=None)
        if frame.robot_depth is not None:
            validate_robot_depth(frame.robot_depth, depth.shape, path=None, field=f"robot_depth[{name}]")
        checked.append((frame, depth))
    if not checked:
        raise BadInputError(None, "an observation needs at least one camera", field="cameras")
    for frame, depth in checked:
        write_png_atomic(obs_dir / f"rgb_{frame.name}.png", np.asarray(frame.rgb))
        write_npz_atomic(obs_dir / f"depth_{frame.name}.npz", depth=depth.astype(np.float32))
        if frame.robot_depth is not None:
            write_npz_atomic(obs_dir / f"robot_depth_{frame.name}.npz",
                             depth=np.asarray(frame.robot_depth, np.float32))
        write_artifact(obs_dir / f"camera_{frame.name}.json", CameraArtifact(
            camera=frame.name, K=np.asarray(frame.K, float).tolist(),
            T_world_cam=np.asarray(frame.T_world_cam, float).tolist(),
            width=frame.width, height=frame.height))
    # task.json last: its presence marks a complete observation
    write_artifact(obs_dir / "task.json", TaskArtifact(
        instruction=obs.instruction, cameras=list(obs.cameras), source=source))


def read_observation(run_dir: Path) -> Observation:
    """Read and check RUN/observation/; every error names the file and field."""
    obs_dir = Path(run_dir) / "observation"
    task = read_artifact(obs_dir / "task.json", TaskArtifact)
    cameras: dict[str, CameraFrame] = {}
    for name in task.cameras:
        cam_path = obs_dir / f"camera_{name}.json"
        cam = read_artifact(cam_path, CameraArtifact)
        K, T = np.asarray(cam.K, float), np.asarray(cam.T_world_cam, float)
        validate_camera_model(K, T, path=cam_path)
        rgb_path = obs_dir / f"rgb_{name}.png"
        rgb = read_image(rgb_path)
        if rgb.shape[:2] != (cam.height, cam.width):
            raise BadInputError(rgb_path, f"image is {rgb.shape[1]}x{rgb.shape[0]}, camera says "
                                f"{cam.width}x{cam.height}", field="width/height")
        depth_path = obs_dir / f"depth_{name}.npz"
        depth = read_npz(depth_path, "depth", ndim=2)
        depth = validate_depth(depth, path=depth_path)
        if depth.shape != rgb.shape[:2]:
            raise BadInputError(depth_path, f"depth is {depth.shape[1]}x{depth.shape[0]} but RGB is "
                                f"{rgb.shape[1]}x{rgb.shape[0]}", field="depth")
        robot_path = obs_dir / f"robot_depth_{name}.npz"
        robot_depth = None
        if robot_path.is_file():  # optional: an environment with a robot model writes it
            robot_depth = validate_robot_depth(read_npz(robot_path, "depth", ndim=2), depth.shape,
                                               path=robot_path, field="depth")
        cameras[name] = CameraFrame(name=name, rgb=rgb, depth=depth, K=K, T_world_cam=T, robot_depth=robot_depth)
    return Observation(instruction=task.instruction, cameras=cameras)


def load_depth_file(path: Path, depth_scale: float | None) -> np.ndarray:
    """Depth from a 16-bit PNG (millimetres unless ``depth_scale``) or NPY/NPZ (metres)."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".png":
        raw = read_image(path, channels=None)
        if raw.ndim != 2:
            raise BadInputError(path, f"depth PNG must be single-channel, got shape {raw.shape}", field="depth")
        scale = 0.001 if depth_scale is None else depth_scale
        return raw.astype(np.float32) * np.float32(scale)
    if suffix == ".npz":
        with np.load(path, allow_pickle=False) as z:
            key = "depth" if "depth" in z.files else (z.files[0] if len(z.files) == 1 else None)
        if key is None:
            raise BadInputError(path, "NPZ must hold an array named 'depth'", field="depth")
        arr = read_npz(path, key, ndim=2)
    elif suffix == ".npy":
        if not path.is_file():
            raise BadInputError(path, "file not found")
        try:
            arr = np.load(path, allow_pickle=False)
        except Exception as e:
            raise BadInputError(path, f"cannot read NPY ({e})") from e
    else:
        raise BadInputError(path, "depth must be .png (16-bit mm), .npy or .npz (float metres)")
    return arr.astype(np.float32) * np.float32(1.0 if depth_scale is None else depth_scale)
