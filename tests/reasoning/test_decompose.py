"""plan_task: the artifact the segment stage writes, from either backend."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from omnimanip_cli.artifacts.models import InstancesArtifact, TaskPlanArtifact
from omnimanip_cli.reasoning.config import ReasonerConfig
from omnimanip_cli.reasoning.decompose import plan_task
from omnimanip_cli.reasoning.errors import ReasonerError
from omnimanip_cli.reasoning.visual.marks import draw_set_of_marks
from tests.reasoning.fake_endpoint import FakeChatServer, Step
from tests.reasoning.scenes import task_scenes
from tests.reasoning.test_openai_backend import GOOD

INSTRUCTION, INSTANCES, STAGES, _ = task_scenes()["pour_tea"]


def _marked() -> np.ndarray:
    labels = np.zeros((60, 80), np.int32)
    labels[10:30, 5:25], labels[35:55, 30:50], labels[10:25, 55:75] = 1, 2, 3
    return draw_set_of_marks(np.full((60, 80, 3), 128, np.uint8), labels)[0]


def test_openai_plan_sends_the_marked_images(fake_server: FakeChatServer, openai_config: ReasonerConfig,
                                             tmp_path: Path) -> None:
    fake_server.script = [Step(content=GOOD)]
    plan = plan_task(openai_config, tmp_path, INSTRUCTION, INSTANCES, {"front": _marked(), "marked_side": _marked()})
    assert [(s.action, s.active, s.passive, s.part) for s in plan.stages] == STAGES
    assert plan.reasoner == "openai" and plan.obstacles == [1, 4]
    parts = fake_server.received[0]["messages"][1]["content"]
    names = [p["text"] for p in parts if p["type"] == "text"][1:]
    assert names == ["Image 'marked_front':", "Image 'marked_side':"]
    assert '"mark": 2' in parts[0]["text"]  # the instances' descriptors are in the prompt
    record = json.loads(next(tmp_path.glob("*.json")).read_text())
    assert set(record["images"]) == {"marked_front", "marked_side"}
    assert TaskPlanArtifact.model_validate(plan.to_json_dict()) == plan


def test_plan_validates_as_the_artifact(tmp_path: Path) -> None:
    plan = plan_task(ReasonerConfig(), tmp_path, INSTRUCTION, INSTANCES, {})
    data = plan.to_json_dict()
    assert data["schema"] == "omnimanip/task_plan" and data["version"] == 1
    assert TaskPlanArtifact.model_validate(data) == plan


def test_an_empty_scene_fails_clearly(tmp_path: Path) -> None:
    with pytest.raises(ReasonerError, match="no objects"):
        plan_task(ReasonerConfig(), tmp_path, INSTRUCTION, InstancesArtifact(backend="test", instances=[]), {})
