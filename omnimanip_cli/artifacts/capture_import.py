"""`omnimanip init`: turn a user's RGB-D files and camera models into RUN/observation/."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from omnimanip_cli.artifacts.io import read_image, read_json
from omnimanip_cli.artifacts.observation import (
    load_depth_file,
    validate_camera_model,
    validate_depth,
    validate_robot_depth,
    write_observation,
)
from omnimanip_cli.environment.protocol import CameraFrame, Observation
from omnimanip_cli.errors import BadInputError


def read_camera_file(path: Path) -> tuple[np.ndarray, np.ndarray, int, int]:
    data = read_json(path)
    if not isinstance(data, dict):
        raise BadInputError(path, "camera file must be a JSON object with K, T_world_cam, width, height")
    for key in ("K", "T_world_cam", "width", "height"):
        if key not in data:
            raise BadInputError(path, "missing", field=key)
    try:
        K = np.asarray(data["K"], dtype=float)
        T = np.asarray(data["T_world_cam"], dtype=float)
    except (TypeError, ValueError) as e:
        raise BadInputError(path, f"not a numeric matrix ({e})", field="K/T_world_cam") from e
    validate_camera_model(K, T, path=path)
    w, h = data["width"], data["height"]
    if not (isinstance(w, int) and isinstance(h, int) and w > 0 and h > 0):
        raise BadInputError(path, f"width and height must be positive integers, got {w!r} x {h!r}", field="width")
    return K, T, w, h


def import_capture(run_dir: Path, rgb: list[Path], depth: list[Path], camera: list[Path], instruction: str,
                   camera_names: list[str] | None = None, depth_scale: float | None = None,
                   robot_depth: list[Path] | None = None) -> Path:
    """``robot_depth`` (optional, one per camera): the robot alone rendered from its model at its joint
    state, in the depth file's form; 0 where no robot part lies (the segment stage's self-filter)."""
    if not (len(rgb) == len(depth) == len(camera)):
        raise BadInputError(None, f"give one --rgb, --depth and --camera per camera (got {len(rgb)}, "
                            f"{len(depth)}, {len(camera)})", field="--rgb/--depth/--camera")
    if robot_depth and len(robot_depth) != len(rgb):
        raise BadInputError(None, f"give one --robot-depth per camera or none (got {len(robot_depth)} for "
                            f"{len(rgb)} cameras)", field="--robot-depth")
    names = list(camera_names or [f"cam{i}" for i in range(len(rgb))])
    if len(names) != len(rgb) or len(set(names)) != len(names):
        raise BadInputError(None, "one distinct --camera-name per camera", field="--camera-name")
    if not instruction.strip():
        raise BadInputError(None, "the instruction is empty", field="--instruction")
    if (Path(run_dir) / "observation" / "task.json").exists():
        raise BadInputError(Path(run_dir) / "observation", "already holds an observation; use a new run directory")
    frames: dict[str, CameraFrame] = {}
    robot_paths: list[Path | None] = list(robot_depth) if robot_depth else [None] * len(rgb)
    for name, rgb_path, depth_path, cam_path, robot_path in zip(names, rgb, depth, camera, robot_paths,
                                                                 strict=True):
        image = read_image(rgb_path)
        d = validate_depth(load_depth_file(depth_path, depth_scale), path=depth_path)
        K, T, w, h = read_camera_file(cam_path)
        if image.shape[:2] != (h, w):
            raise BadInputError(rgb_path, f"image is {image.shape[1]}x{image.shape[0]} but {cam_path} says "
                                f"{w}x{h}", field="width/height")
        if d.shape != image.shape[:2]:
            raise BadInputError(depth_path, f"depth is {d.shape[1]}x{d.shape[0]} but RGB is "
                                f"{image.shape[1]}x{image.shape[0]}", field="depth")
        robot = None
        if robot_path is not None:
            robot = validate_robot_depth(np.nan_to_num(load_depth_file(robot_path, depth_scale), nan=0.0),
                                         d.shape, path=robot_path, field="depth")
        frames[name] = CameraFrame(name=name, rgb=image, depth=d, K=K, T_world_cam=T, robot_depth=robot)
    write_observation(run_dir, Observation(instruction=instruction.strip(), cameras=frames), source="capture")
    return Path(run_dir) / "observation"
