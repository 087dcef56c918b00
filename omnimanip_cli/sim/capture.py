"""``sim capture``: observation + privileged ground truth of one seeded scene into a run directory.

Writes RUN/observation/ (via ``artifacts.observation.write_observation``, the same files as
``omnimanip init``) and RUN/sim/: ground_truth.json, scene.json, masks_<cam>.npz (key ``labels``,
int32, 0 = background, ids in ground_truth.json ``mask_labels``) and <object>.ply (world frame).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from omnimanip_cli.artifacts.io import write_json_atomic, write_npz_atomic, write_ply_atomic
from omnimanip_cli.artifacts.observation import write_observation
from omnimanip_cli.environment.protocol import Observation
from omnimanip_cli.sim.cameras import WRIST
from omnimanip_cli.sim.depth_noise import DEFAULT_NOISE, noise_model, noisy_observation
from omnimanip_cli.sim.environment import SimEnvironment
from omnimanip_cli.sim.errors import SimConfigError
from omnimanip_cli.sim.look import WristView, wrist_view
from omnimanip_cli.sim.scene_file import scene_record
from omnimanip_cli.sim.tasks import Task

WRIST_MODES = ("look", "home")


def check_wrist(mode: str) -> str:
    """``mode`` if it is a wrist mode of the capture; SimConfigError naming the known ones otherwise."""
    if mode not in WRIST_MODES:
        raise SimConfigError(f"wrist: {mode!r} is not one of {', '.join(WRIST_MODES)}")
    return mode


@dataclass(frozen=True)
class CaptureResult:
    run_dir: Path
    observation: Observation
    files: list[Path]


def write_capture(env: SimEnvironment, run_dir: Path, obs: Observation, depth_noise: str = "none",
                  look: WristView | None = None) -> list[Path]:
    """Write the files of a capture of ``env``'s current state (``obs`` rendered from it, with the sensor
    noise ``depth_noise`` already applied; recorded in scene.json, and so is the wrist ``look`` if any)."""
    run_dir = Path(run_dir)
    sim_dir = run_dir / "sim"
    write_observation(run_dir, obs, source="sim")
    files = [run_dir / "observation" / "task.json"]
    gt = env.ground_truth()
    mesh_files: dict[str, str] = {}
    for obj in env.scene.objects:
        mesh = gt.mesh(obj.name)
        path = sim_dir / f"{obj.name}.ply"
        write_ply_atomic(path, mesh.vertices, mesh.faces)
        mesh_files[obj.name] = path.name
        files.append(path)
    for cam in obs.cameras:
        path = sim_dir / f"masks_{cam}.npz"
        write_npz_atomic(path, labels=env.masks(cam))
        files.append(path)
    ground_truth = gt.to_json(mesh_files)
    ground_truth["seed"] = env.seed
    write_json_atomic(sim_dir / "ground_truth.json", ground_truth)
    record = {**scene_record(env), "depth_noise": depth_noise, "wrist_look": look.to_json() if look else None}
    write_json_atomic(sim_dir / "scene.json", record)
    files += [sim_dir / "ground_truth.json", sim_dir / "scene.json"]
    return files


def capture(
    task_id: str | Task,
    seed: int,
    run_dir: Path,
    *,
    elevation: float = 45.0,
    azimuth: float = 0.0,
    image_size: tuple[int, int] = (640, 480),
    depth_noise: str = DEFAULT_NOISE,
    wrist: str = "look",
) -> CaptureResult:
    """Build the seeded scene, render both cameras through the sensor model ``depth_noise`` (none,
    realsense, heavy; seeded by ``seed``), write observation and ground truth (masks stay exact).

    ``wrist``: ``look`` turns the hand first so that the wrist camera sees the workspace (``sim.look``;
    the third-person camera renders the arm there too), ``home`` leaves the arm at home (the wrist camera
    then sees the table in front of the base)."""
    noise_model(depth_noise)  # refuse an unknown level before building anything
    check_wrist(wrist)
    env = SimEnvironment(task_id, elevation=elevation, azimuth=azimuth, image_size=image_size)
    try:
        env.build(seed)
        look = wrist_view(env) if wrist == "look" and WRIST in env.camera_names else None
        if look is not None:
            env.place_arm(look.q)
        obs = noisy_observation(env.observe(), depth_noise, seed)
        files = write_capture(env, Path(run_dir), obs, depth_noise, look)
    finally:
        env.close()
    return CaptureResult(Path(run_dir), obs, files)
