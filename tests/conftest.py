"""Shared test fixtures: a tiny synthetic RGB-D observation written through the real writer."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

os.environ.setdefault("MUJOCO_GL", "egl")

from omnimanip_cli.environment.protocol import CameraFrame, Observation  # noqa: E402
from omnimanip_cli.geometry.camera import look_at  # noqa: E402


def synthetic_frame(name: str = "front", width: int = 64, height: int = 48) -> CameraFrame:
    """A camera 45 degrees above a table plane z=0 with a 6 cm box on it; depth ray-cast exactly."""
    f = (height / 2) / np.tan(np.radians(45) / 2)
    K = np.array([[f, 0, (width - 1) / 2], [0, f, (height - 1) / 2], [0, 0, 1.0]])
    T = look_at(np.array([0.5, 0.0, 0.5]), np.array([0.0, 0.0, 0.0]))
    v, u = np.mgrid[0:height, 0:width]
    rays = np.stack([(u - K[0, 2]) / f, (v - K[1, 2]) / f, np.ones_like(u, float)], axis=-1)
    dirs = rays @ T[:3, :3].T
    t_plane = -T[2, 3] / dirs[..., 2]
    depth = t_plane.copy()  # z along the optical axis equals t for rays with z component 1
    hit = T[:3, 3] + dirs * t_plane[..., None]
    box = (np.abs(hit[..., 0]) < 0.03) & (np.abs(hit[..., 1]) < 0.03)
    depth[box] *= 0.93  # a raised patch where the box stands
    rgb = np.full((height, width, 3), 180, np.uint8)
    rgb[box] = (200, 30, 30)
    return CameraFrame(name=name, rgb=rgb, depth=depth.astype(np.float32), K=K, T_world_cam=T)


@pytest.fixture
def observation() -> Observation:
    return Observation(instruction="pick up the red box", cameras={"front": synthetic_frame()})


@pytest.fixture
def run_dir(tmp_path: Path, observation: Observation) -> Path:
    from omnimanip_cli.artifacts.observation import write_observation

    run = tmp_path / "run"
    write_observation(run, observation)
    return run


@pytest.fixture(scope="session")
def cup_run(tmp_path_factory: pytest.TempPathFactory):  # type: ignore[no-untyped-def]
    """The committed pick_cup_on_dish capture through segment, mesh and canonicalize, once per session
    (tests copy it with tests.stages.perceived_runs.copy_run before changing anything)."""
    from tests.stages.perceived_runs import canonicalized_run

    return canonicalized_run(tmp_path_factory.mktemp("cup") / "run")
