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


def test_robot_depth_round_trip_and_optional(tmp_path: Path, observation: Observation) -> None:
    frame = observation.cameras["front"]
    assert read_observation(_written(tmp_path / "plain", observation)).cameras["front"].robot_depth is None
    frame.robot_depth = np.zeros_like(frame.depth)
    frame.robot_depth[:10, :10] = 0.4
    back = read_observation(_written(tmp_path / "with", observation)).cameras["front"].robot_depth
    assert back is not None and back.dtype == np.float32
    np.testing.assert_array_equal(back, frame.robot_depth)


def test_bad_robot_depth_names_field_and_file(tmp_path: Path, observation: Observation) -> None:
    frame = observation.cameras["front"]
    frame.robot_depth = np.zeros((3, 3), np.float32)
    with pytest.raises(BadInputError, match=r"robot_depth\[front\].*robot depth is 3x3"):
        write_observation(tmp_path / "r", observation)
    assert not (tmp_path / "r").exists()
    frame.robot_depth = np.zeros_like(frame.depth)
    run = _written(tmp_path / "ok", observation)
    bad = np.zeros_like(frame.depth)
    bad[0, 0] = np.nan
    np.savez(run / "observation" / "robot_depth_front.npz", depth=bad)
    with pytest.raises(BadInputError, match=r"robot_depth_front.npz.*finite"):
        read_observation(run)


def _written(run: Path, observation: Observation) -> Path:
    write_observation(run, observation)
    return run
