import json
from pathlib import Path

import numpy as np
import pytest
import trimesh

from omnimanip_cli.artifacts.observation import read_observation
from omnimanip_cli.sim.capture import capture


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("cap") / "run"
    capture("pick_cup_on_dish", 2, out, elevation=60.0, azimuth=10.0, image_size=(96, 72))
    return out


def test_observation_reads_back_like_init(run_dir: Path) -> None:
    obs = read_observation(run_dir)
    assert obs.instruction == "pick up the cup on the dish"
    assert set(obs.cameras) == {"third_person", "wrist"}
    frame = obs.cameras["third_person"]
    assert frame.rgb.shape == (72, 96, 3) and frame.depth.shape == (72, 96)


def test_ground_truth_layout(run_dir: Path) -> None:
    gt = json.loads((run_dir / "sim" / "ground_truth.json").read_text())
    assert gt["schema"] == "omnimanip/sim_ground_truth" and gt["version"] == 1
    assert gt["task"] == "pick_cup_on_dish" and gt["seed"] == 2
    by_name = {o["name"]: o for o in gt["objects"]}
    assert by_name["cup"]["role"] == "task" and by_name["dish"]["role"] == "task"
    assert any(o["role"] == "distractor" for o in gt["objects"])
    cup = by_name["cup"]
    assert {"rim", "bottom", "handle"} <= set(cup["parts"])
    T = np.array(cup["T_world_object"])
    assert T.shape == (4, 4) and abs(T[2, 3] - 0.01) < 0.005  # standing on the dish
    assert gt["mask_labels"][str(cup["label"])] == "cup"
    mesh = trimesh.load(run_dir / "sim" / cup["mesh"])
    centre = mesh.bounds.mean(axis=0)
    assert np.linalg.norm(centre[:2] - T[:2, 3]) < 0.03


def test_masks_label_the_visible_task_objects(run_dir: Path) -> None:
    gt = json.loads((run_dir / "sim" / "ground_truth.json").read_text())
    labels = np.load(run_dir / "sim" / "masks_third_person.npz")["labels"]
    assert labels.dtype == np.int32 and labels.shape == (72, 96)
    seen = {gt["mask_labels"][str(v)] for v in np.unique(labels) if v != 0}
    assert {"cup", "dish"} <= seen
    assert (labels == 0).any()


def test_scene_json_has_what_a_rebuild_needs(run_dir: Path) -> None:
    scene = json.loads((run_dir / "sim" / "scene.json").read_text())
    assert scene["task"] == "pick_cup_on_dish" and scene["seed"] == 2
    assert scene["camera"]["elevation_deg"] == 60.0 and scene["camera"]["azimuth_deg"] == 10.0
    assert abs(scene["camera"]["effective"]["azimuth_deg"] - 10.0) <= 20.0
    assert scene["image_size"] == [96, 72] and "cup" in scene["params"]


def test_capture_validates_and_names_its_expected_stages(run_dir: Path) -> None:
    from typer.testing import CliRunner

    from omnimanip_cli.cli import app

    res = CliRunner().invoke(app, ["validate", str(run_dir)])
    assert res.exit_code == 0, res.output
    assert "observation/task.json" in res.output and "observation/camera_wrist.json" in res.output
    gt = json.loads((run_dir / "sim" / "ground_truth.json").read_text())
    assert gt["expected_stages"] == [{"action": "grasp", "active": None, "passive": "cup"},
                                     {"action": "lift", "active": "cup", "passive": "dish"}]


def test_the_wrist_camera_looks_at_the_task_objects_unless_told_home(run_dir: Path, tmp_path: Path) -> None:
    gt = json.loads((run_dir / "sim" / "ground_truth.json").read_text())
    scene = json.loads((run_dir / "sim" / "scene.json").read_text())
    assert scene["wrist_look"]["elevation_deg"] > 45 and len(scene["wrist_look"]["arm_q"]) == 7
    labels = np.load(run_dir / "sim" / "masks_wrist.npz")["labels"]
    assert {"cup", "dish"} <= {gt["mask_labels"][str(v)] for v in np.unique(labels) if v != 0}
    obs = read_observation(run_dir)
    assert np.linalg.norm(obs.cameras["wrist"].T_world_cam[:3, 3] - scene["wrist_look"]["camera_position"]) < 2e-3

    home = tmp_path / "home"
    capture("pick_cup_on_dish", 2, home, elevation=60.0, azimuth=10.0, image_size=(96, 72), wrist="home")
    assert json.loads((home / "sim" / "scene.json").read_text())["wrist_look"] is None
    labels = np.load(home / "sim" / "masks_wrist.npz")["labels"]
    assert not ({"cup", "dish"} <= {gt["mask_labels"][str(v)] for v in np.unique(labels) if v != 0})


def test_capture_refuses_an_unknown_wrist_mode(tmp_path: Path) -> None:
    from omnimanip_cli.sim.errors import SimConfigError

    with pytest.raises(SimConfigError, match="wrist: 'side' is not one of look, home"):
        capture("pick_cup_on_dish", 2, tmp_path / "x", image_size=(96, 72), wrist="side")
    assert not (tmp_path / "x").exists()
