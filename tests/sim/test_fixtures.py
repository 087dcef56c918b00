"""Committed simulator captures must still be reproducible by the current task code."""

import json
from pathlib import Path

import pytest

from omnimanip_cli.sim.scene_file import environment_from_scene

FIXTURES = Path(__file__).resolve().parents[2] / "fixtures"
SCENES = sorted(FIXTURES.glob("sim_*/sim/scene.json"))


@pytest.mark.parametrize("scene_file", SCENES, ids=[p.parent.parent.name for p in SCENES])
def test_fixture_scene_rebuilds(scene_file: Path) -> None:
    record = json.loads(scene_file.read_text())
    env = environment_from_scene(scene_file, image_size=(64, 64))
    assert env.task.id == record["task"]
    gt = json.loads((scene_file.parent / "ground_truth.json").read_text())
    assert [o["name"] for o in gt["objects"]] == [o.name for o in env.scene.objects]
    for size in ("rgb_third_person.png", "task.json"):
        assert (scene_file.parent.parent / "observation" / size).exists()
    assert sum(f.stat().st_size for f in scene_file.parent.parent.rglob("*") if f.is_file()) < 1_000_000
