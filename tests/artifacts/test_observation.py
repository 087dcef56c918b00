from pathlib import Path

import numpy as np
import pytest

from omnimanip_cli.artifacts.observation import read_observation, write_observation
from omnimanip_cli.environment.protocol import Observation
from omnimanip_cli.errors import BadInputError


def test_write_then_read(run_dir: Path, observation: Observation) -> None:
    obs = read_observation(run_dir)
    cam = obs.cameras["front"]
    assert obs.instruction == observation.instruction
    assert cam.rgb.shape == (48, 64, 3) and cam.depth.dtype == np.float32
    assert np.allclose(cam.K, observation.cameras["front"].K)


def test_depth_size_mismatch_writes_nothing(tmp_path: Path, observation: Observation) -> None:
    observation.cameras["front"].depth = observation.cameras["front"].depth[:-2]
    with pytest.raises(BadInputError, match=r"depth\[front\]"):
        write_observation(tmp_path / "r", observation)
    assert not (tmp_path / "r").exists()


def test_nan_only_depth(tmp_path: Path, observation: Observation) -> None:
    observation.cameras["front"].depth[:] = np.nan
    with pytest.raises(BadInputError, match="no valid reading"):
        write_observation(tmp_path / "r", observation)


def test_millimetre_depth_hint(tmp_path: Path, observation: Observation) -> None:
    observation.cameras["front"].depth *= 1000
    with pytest.raises(BadInputError, match="millimetres"):
        write_observation(tmp_path / "r", observation)


def test_zero_focal_and_non_rigid(tmp_path: Path, observation: Observation) -> None:
    observation.cameras["front"].K = observation.cameras["front"].K * np.array([[0, 1, 1], [1, 1, 1], [1, 1, 1]])
    with pytest.raises(BadInputError, match=r"\[K\].*focal"):
        write_observation(tmp_path / "r", observation)
    observation.cameras["front"].K[0, 0] = 50
    observation.cameras["front"].T_world_cam[:3, :3] *= 2
    with pytest.raises(BadInputError, match=r"\[T_world_cam\].*rigid"):
        write_observation(tmp_path / "r", observation)


def test_read_checks_files(run_dir: Path) -> None:
    rgb = run_dir / "observation" / "rgb_front.png"
    rgb.write_bytes(rgb.read_bytes()[:50])
    with pytest.raises(BadInputError, match="rgb_front.png"):
        read_observation(run_dir)
    (run_dir / "observation" / "camera_front.json").unlink()
    with pytest.raises(BadInputError, match="camera_front.json: file not found"):
        read_observation(run_dir)
