"""The simulated execute backend: the captured scene rebuilt from RUN/sim/scene.json, behind the protocol.

The pipeline gets observations (through the capture's depth noise, unless ``execute.sim.depth_noise``
says otherwise) and the robot's senses from it, nothing else. For evaluation only, it
also offers the task predicate (``judged_by: simulator``), the true poses of the objects the plan
perceived (matched by position at the start, for the tracking error) and the evaluation devices
(``sim.devices``, off by default).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from omnimanip_cli.environment.config import SimExecuteConfig
from omnimanip_cli.environment.protocol import Observation
from omnimanip_cli.environment.session import EnvironmentSession
from omnimanip_cli.sim.capture import write_capture
from omnimanip_cli.sim.devices import DeviceEnvironment
from omnimanip_cli.sim.environment import SimEnvironment
from omnimanip_cli.sim.scene_file import environment_from_scene, read_scene_record


def match_objects(env: SimEnvironment, centres: dict[str, np.ndarray], max_distance: float = 0.08) -> dict[str, str]:
    """Perceived label -> simulator object whose mesh centre is nearest the perceived one (within
    ``max_distance``); labels with no object that near are left out."""
    gt = env.ground_truth()
    sim_centres = {o.name: np.asarray(gt.mesh(o.name).bounds, float).mean(axis=0) for o in env.scene.objects}
    out = {}
    for label, c in centres.items():
        name, d = min(((n, float(np.linalg.norm(sc - c))) for n, sc in sim_centres.items()), key=lambda x: x[1])
        if d <= max_distance:
            out[label] = name
    return out


def sim_session(sim_dir: Path, config: SimExecuteConfig, centres: dict[str, np.ndarray]) -> EnvironmentSession:
    """A session on the rebuilt scene; ``centres``: the perceived objects' world bounding-box centres."""
    size = tuple(config.image_size) if config.image_size is not None else None
    scene = Path(sim_dir) / "scene.json"
    env = environment_from_scene(scene, image_size=size)  # type: ignore[arg-type]
    noise = config.depth_noise if config.depth_noise is not None else \
        str(read_scene_record(scene).get("depth_noise", "none"))
    devices = DeviceEnvironment(env, config.displace, config.slip, depth_noise=noise)
    names = match_objects(env, centres)

    def truth() -> dict[str, np.ndarray]:
        state = env.state
        return {label: state.object_pose(name) for label, name in names.items()}

    def capture(run_dir: Path, obs: Observation) -> None:
        write_capture(env, run_dir, obs, noise)  # obs came through the noise already

    return EnvironmentSession(env=devices, judged_by="simulator", judge=env.success, truth=truth,
                              listeners=[devices.on_stage], capture=capture, diagnostics=env.diagnostics,
                              events=lambda: list(devices.events))
