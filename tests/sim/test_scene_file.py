import json
from pathlib import Path

import numpy as np
import pytest

from omnimanip_cli.sim.environment import SimEnvironment
from omnimanip_cli.sim.errors import SceneMismatchError, SimConfigError
from omnimanip_cli.sim.scene_file import environment_from_scene, scene_record


@pytest.fixture()
def scene_path(tmp_path: Path) -> tuple[Path, SimEnvironment]:
    env = SimEnvironment("recycle_battery", elevation=30.0, azimuth=-15.0, image_size=(80, 64))
    env.build(7)
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(scene_record(env)))
    return path, env


def test_rebuild_is_identical(scene_path: tuple[Path, SimEnvironment]) -> None:
    path, original = scene_path
    rebuilt = environment_from_scene(path)
    assert rebuilt.xml == original.xml
    np.testing.assert_array_equal(rebuilt.data.qpos, original.data.qpos)
    assert rebuilt.camera == original.camera and rebuilt.image_size == (80, 64)


def test_changed_parameters_are_refused(scene_path: tuple[Path, SimEnvironment]) -> None:
    path, _ = scene_path
    record = json.loads(path.read_text())
    record["params"]["bin"]["x"] += 0.01
    path.write_text(json.dumps(record))
    with pytest.raises(SceneMismatchError, match="params"):
        environment_from_scene(path)


def test_bad_scene_files_name_the_field(tmp_path: Path) -> None:
    with pytest.raises(SimConfigError, match="not found"):
        environment_from_scene(tmp_path / "missing.json")
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"schema": "omnimanip/sim_scene", "version": 1, "task": "recycle_battery"}))
    with pytest.raises(SimConfigError, match="'seed'"):
        environment_from_scene(bad)
    bad.write_text(json.dumps({"schema": "omnimanip/sim_scene", "version": 2}))
    with pytest.raises(SimConfigError, match="version"):
        environment_from_scene(bad)
