from pathlib import Path

import pytest

from omnimanip_cli.artifacts.io import write_json_atomic
from omnimanip_cli.artifacts.models import CameraArtifact, TaskArtifact
from omnimanip_cli.artifacts.store import read_artifact, write_artifact
from omnimanip_cli.errors import BadInputError, UnknownVersionError


def test_roundtrip(tmp_path: Path) -> None:
    p = tmp_path / "task.json"
    write_artifact(p, TaskArtifact(instruction="open the jar", cameras=["front"]))
    t = read_artifact(p, TaskArtifact)
    assert t.instruction == "open the jar" and t.version == 1


def test_unknown_version_is_refused_clearly(tmp_path: Path) -> None:
    p = tmp_path / "task.json"
    write_json_atomic(p, {"schema": "omnimanip/task", "version": 2, "instruction": "x", "cameras": ["a"]})
    with pytest.raises(UnknownVersionError, match=r"task.json \[version\].*version 2 is not supported"):
        read_artifact(p, TaskArtifact)


def test_wrong_field_is_named(tmp_path: Path) -> None:
    p = tmp_path / "camera_front.json"
    write_json_atomic(p, {"schema": "omnimanip/camera", "version": 1, "camera": "front",
                          "K": [[1, 0, 0], [0, 1, 0]], "T_world_cam": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0],
                                                                      [0, 0, 0, 1]], "width": 4, "height": 3})
    with pytest.raises(BadInputError, match=r"camera_front.json \[K\].*3x3"):
        read_artifact(p, CameraArtifact)


def test_wrong_schema_name(tmp_path: Path) -> None:
    p = tmp_path / "x.json"
    write_json_atomic(p, {"schema": "omnimanip/camera", "version": 1})
    with pytest.raises(BadInputError, match=r"\[schema\]"):
        read_artifact(p, TaskArtifact)
