"""RUN/sim/scene.json: everything needed to rebuild the identical scene (for ``execute``).

Layout (schema ``omnimanip/sim_scene`` v1)::

    {"schema": "omnimanip/sim_scene", "version": 1, "task": "pick_cup_on_dish", "seed": 3,
     "camera": {"elevation_deg": 45, "azimuth_deg": 0, "azimuth_jitter_deg": 20, "distance": 1.05,
                "effective": {azimuth_deg, elevation_deg, distance, target, fovy_deg}},
     "image_size": [640, 480], "cameras": ["third_person", "wrist"],
     "params": {... the task's generated parameters ...}, "mjcf_sha256": "...",
     "depth_noise": "realsense",
     "wrist_look": {elevation_deg, distance, arm_q, camera_position} or null}

``wrist_look``: where the capture put the arm so that the wrist camera saw the workspace (``sim.look``), null
when the arm stayed at home; a rebuilt scene starts at home either way.

The rebuild regenerates the scene from (task, seed) and refuses it when the generated parameters
differ from the stored ones (the task code changed since the capture).
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

from omnimanip_cli.sim.environment import SimEnvironment
from omnimanip_cli.sim.errors import SceneMismatchError, SimConfigError

SCHEMA = "omnimanip/sim_scene"
VERSION = 1


def _normalised(data: Any) -> Any:
    return json.loads(json.dumps(data))


def scene_record(env: SimEnvironment) -> dict[str, Any]:
    """The scene.json content of the environment's current scene."""
    return {
        "schema": SCHEMA,
        "version": VERSION,
        "task": env.task.id,
        "seed": env.seed,
        "camera": {
            "elevation_deg": env.elevation,
            "azimuth_deg": env.azimuth,
            "azimuth_jitter_deg": env.azimuth_jitter_deg,
            "distance": env.distance,
            "effective": env.camera.to_json(),
        },
        "image_size": list(env.image_size),
        "cameras": list(env.camera_names),
        "params": _normalised(env.scene.params),
        "mjcf_sha256": hashlib.sha256(env.xml.encode()).hexdigest(),
    }


def read_scene_record(path: Path) -> dict[str, Any]:
    path = Path(path)
    try:
        record = json.loads(path.read_text())
    except FileNotFoundError:
        raise SimConfigError(f"{path}: scene file not found") from None
    except json.JSONDecodeError as exc:
        raise SimConfigError(f"{path}: not valid JSON ({exc})") from None
    if record.get("schema") != SCHEMA:
        raise SimConfigError(f"{path}: field 'schema' is {record.get('schema')!r}, expected {SCHEMA!r}")
    if record.get("version") != VERSION:
        raise SimConfigError(f"{path}: field 'version' is {record.get('version')!r}; this reader knows {VERSION}")
    for key in ("task", "seed", "camera", "image_size", "params"):
        if key not in record:
            raise SimConfigError(f"{path}: field {key!r} is missing")
    return record


def environment_from_scene(path: Path, *, image_size: tuple[int, int] | None = None,
                           robot_depth: bool = False) -> SimEnvironment:
    """A SimEnvironment rebuilt at the captured scene's initial state (built, not yet rendered).
    ``robot_depth`` off by default: an episode's observations feed the tracker, which skips the robot by
    its own rule, and one more render per camera would slow it."""
    record = read_scene_record(path)
    cam = record["camera"]
    env = SimEnvironment(
        record["task"],
        elevation=float(cam["elevation_deg"]),
        azimuth=float(cam["azimuth_deg"]),
        distance=float(cam.get("distance", 1.05)),
        azimuth_jitter_deg=float(cam.get("azimuth_jitter_deg", 20.0)),
        image_size=tuple(image_size or record["image_size"]),  # type: ignore[arg-type]
        cameras=tuple(record.get("cameras", ("third_person", "wrist"))),
        robot_depth=robot_depth,
    )
    env.build(int(record["seed"]))
    if _normalised(env.scene.params) != record["params"]:
        raise SceneMismatchError(
            f"{path}: the scene rebuilt from task {record['task']!r} seed {record['seed']} has different "
            "generated parameters than field 'params' (the task code changed since the capture)"
        )
    return env
