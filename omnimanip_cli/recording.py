"""Builds RUN/recording.rrd from the observation and every stage that has run (each stage logs its own)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from omnimanip_cli.artifacts.observation import read_observation
from omnimanip_cli.artifacts.rundir import RunDir
from omnimanip_cli.geometry.camera import backproject
from omnimanip_cli.stages.registry import STAGE_ORDER, get_stage
from omnimanip_cli.viz.recorder import Recorder


def log_observation(run: RunDir, rec: Recorder) -> None:
    obs = read_observation(run.root)
    rec.text("/observation/instruction", obs.instruction)
    for name, cam in obs.cameras.items():
        base = f"/observation/{name}"
        rec.camera(base, cam.K, cam.T_world_cam, cam.width, cam.height)
        rec.image(f"{base}/rgb", cam.rgb)
        rec.depth(f"{base}/depth", cam.depth)
        stride = max(1, int(np.sqrt(cam.width * cam.height / 40000)))
        pts, pix = backproject(cam.depth, cam.K, cam.T_world_cam, stride=stride)
        rec.points(f"/observation/cloud/{name}", pts, colors=cam.rgb[pix[:, 0], pix[:, 1]])


def write_recording(run: RunDir, path: Path | None = None, *, spawn: bool = False) -> Path | None:
    """Log everything present into ``path`` (default RUN/recording.rrd, written atomically) or a viewer."""
    manifest = run.read_manifest()
    target = Path(path) if path is not None else run.recording_path
    tmp = target.with_name(f".{target.name}.{os.getpid()}.tmp")
    rec = Recorder(None if spawn else tmp, spawn=spawn, recording_id=str(run.root.resolve()))
    try:
        log_observation(run, rec)
        for name in STAGE_ORDER:
            r = manifest.stages.get(name)
            if r is not None and r.status == "done" and run.stage_dir(name).is_dir():
                get_stage(name).log(run, rec)
    finally:
        rec.close()
    if spawn:
        return None
    os.replace(tmp, target)
    return target
