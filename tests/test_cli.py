"""The CLI end to end: init, bad input exit codes, status, validate, schemas."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import pytest
from typer.testing import CliRunner

from omnimanip_cli.cli import app
from omnimanip_cli.environment.protocol import CameraFrame

runner = CliRunner()


def _capture_files(tmp_path: Path, frame: CameraFrame) -> dict[str, Path]:
    rgb = tmp_path / "rgb.png"
    cv2.imwrite(str(rgb), cv2.cvtColor(frame.rgb, cv2.COLOR_RGB2BGR))
    depth = tmp_path / "depth.png"
    cv2.imwrite(str(depth), np.round(frame.depth * 1000).astype(np.uint16))
    cam = tmp_path / "camera.json"
    cam.write_text(json.dumps({"K": frame.K.tolist(), "T_world_cam": frame.T_world_cam.tolist(),
                               "width": frame.width, "height": frame.height}))
    return {"rgb": rgb, "depth": depth, "camera": cam}


def _init(run: Path, files: dict[str, Path], *extra: str):
    return runner.invoke(app, ["init", str(run), "--rgb", str(files["rgb"]), "--depth", str(files["depth"]),
                               "--camera", str(files["camera"]), "--instruction", "pick up the red box", *extra])


def test_help_lists_every_command() -> None:
    out = runner.invoke(app, ["--help"]).output
    for cmd in ("init", "run", "segment", "mesh", "canonicalize", "primitives", "rrc", "solve", "execute",
                "status", "validate", "view", "schemas"):
        assert cmd in out


def test_init_from_png_depth_in_mm(tmp_path: Path) -> None:
    from tests.conftest import synthetic_frame

    files = _capture_files(tmp_path, synthetic_frame())
    res = _init(tmp_path / "run", files, "--camera-name", "front")
    assert res.exit_code == 0, res.output
    depth = np.load(tmp_path / "run" / "observation" / "depth_front.npz")["depth"]
    assert depth.dtype == np.float32 and 0.3 < np.median(depth) < 1.5
    res = runner.invoke(app, ["validate", str(tmp_path / "run")])
    assert res.exit_code == 0 and "artifacts valid" in res.output


def test_init_takes_a_robot_depth_per_camera(tmp_path: Path) -> None:
    from tests.conftest import synthetic_frame

    frame = synthetic_frame()
    files = _capture_files(tmp_path, frame)
    robot = np.zeros_like(frame.depth)
    robot[:5] = 0.5
    np.save(tmp_path / "robot.npy", robot)
    res = _init(tmp_path / "run", files, "--robot-depth", str(tmp_path / "robot.npy"))
    assert res.exit_code == 0, res.output
    back = np.load(tmp_path / "run" / "observation" / "robot_depth_cam0.npz")["depth"]
    np.testing.assert_allclose(back, robot)
    np.save(tmp_path / "small.npy", robot[:-1])
    res = _init(tmp_path / "run2", files, "--robot-depth", str(tmp_path / "small.npy"))
    assert res.exit_code == 2 and "small.npy" in res.output and "robot depth is" in res.output


@pytest.mark.parametrize("breakage,expected", [
    ("missing", "file not found"),
    ("truncated", "cannot decode"),
    ("size", "depth is"),
    ("zero_focal", "[K]"),
    ("non_rigid", "[T_world_cam]"),
    ("nan_depth", "no valid reading"),
])
def test_init_bad_input_exit_2(tmp_path: Path, breakage: str, expected: str) -> None:
    from tests.conftest import synthetic_frame

    frame = synthetic_frame()
    if breakage == "zero_focal":
        frame.K[0, 0] = 0
    if breakage == "non_rigid":
        frame.T_world_cam[:3, :3] *= 1.5
    files = _capture_files(tmp_path, frame)
    if breakage == "missing":
        files["rgb"].unlink()
    if breakage == "truncated":
        files["rgb"].write_bytes(files["rgb"].read_bytes()[:40])
    if breakage == "size":
        cv2.imwrite(str(files["depth"]), np.ones((10, 10), np.uint16) * 500)
    if breakage == "nan_depth":
        np.save(tmp_path / "d.npy", np.full((frame.height, frame.width), np.nan, np.float32))
        files["depth"] = tmp_path / "d.npy"
    res = _init(tmp_path / "run", files)
    assert res.exit_code == 2, res.output
    assert expected in res.output
    assert not (tmp_path / "run" / "observation" / "task.json").exists()


def test_run_without_observation_exit_2(tmp_path: Path) -> None:
    res = runner.invoke(app, ["run", str(tmp_path / "nothing")])
    assert res.exit_code == 2 and "task.json" in res.output



def test_corrupt_manifest_exit_2(run_dir: Path) -> None:
    (run_dir / "manifest.json").write_text("{ oops")
    res = runner.invoke(app, ["status", str(run_dir)])
    assert res.exit_code == 2 and "manifest.json" in res.output and "not valid JSON" in res.output


def test_unknown_artifact_version_exit_2(run_dir: Path) -> None:
    task = run_dir / "observation" / "task.json"
    data = json.loads(task.read_text())
    data["version"] = 7
    task.write_text(json.dumps(data))
    res = runner.invoke(app, ["validate", str(run_dir)])
    assert res.exit_code == 2 and "version 7 is not supported" in res.output


def test_schemas_check_passes_on_repo() -> None:
    res = runner.invoke(app, ["schemas", "--check", "--dir", str(Path(__file__).resolve().parents[1] / "schemas")])
    assert res.exit_code == 0, res.output


def test_bad_override_exit_2(run_dir: Path) -> None:
    res = runner.invoke(app, ["status", str(run_dir), "--set", "segment.nonexistent=3"])
    assert res.exit_code == 2 and "segment.nonexistent" in res.output
